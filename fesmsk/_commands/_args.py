"""Command-line arguments shared by several sub-commands: the subject and the cycle seat."""

from __future__ import annotations


def spec_default(cls, name: str):
    """The default of field ``name`` of spec class ``cls`` (a flag's default is read from the
    spec, so each default lives once, on its spec field)."""
    import dataclasses  # noqa: PLC0415
    f = {x.name: x for x in dataclasses.fields(cls)}[name]
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    raise KeyError(f"{cls.__name__}.{name} has no default")


def add_subject_args(group) -> None:
    """--height-m, --mass-kg, --sex, --table (validated by :class:`fesmsk.anthropometry.Subject`,
    whose InputError names the field and its allowed range)."""
    group.add_argument("--height-m", type=float, required=True, help="stature (m)")
    group.add_argument("--mass-kg", type=float, required=True, help="body mass (kg)")
    group.add_argument("--sex", required=True, help="male or female")
    from fesmsk.studies.specs import SubjectSpec  # noqa: PLC0415
    group.add_argument("--table", default=spec_default(SubjectSpec, "table"),
                       help="anthropometric table: winter or deleva (default deleva)")


def subject_from_args(args, **extra):
    """The :class:`~fesmsk.anthropometry.Subject` of :func:`add_subject_args`'s flags."""
    from fesmsk.anthropometry import Subject
    return Subject(height_m=args.height_m, mass_kg=args.mass_kg, sex=args.sex, table=args.table,
                   **extra)


def subject_summary(args) -> dict:
    """The subject flags as a JSON-ready mapping (SI units in the key names)."""
    return {"height_m": args.height_m, "mass_kg": args.mass_kg, "sex": args.sex,
            "table": args.table}


from fesmsk.studies.specs import SEAT_RANGES  # noqa: E402  (the spec's table, one copy)


def seat_number(dest: str):
    """The argparse type of seat flag ``dest`` (:data:`SEAT_RANGES`)."""
    return number(*SEAT_RANGES[dest])


def add_seat_args(group) -> None:
    """--seat-x-m, --seat-y-m, --crank-length-m, --trunk-rad, defaulting (None) to Rothe 2001's
    standard seat as resolved by the command."""
    for flag, text in (("--seat-x-m", "l_x (default: Rothe standard)"),
                       ("--seat-y-m", "l_y (default 0.10)"),
                       ("--crank-length-m", "l_cr (default 0.15)"),
                       ("--trunk-rad", "trunk angle (default 0.80)")):
        group.add_argument(flag, type=seat_number(flag[2:].replace("-", "_")), default=None,
                           help=text)


def number(lo: float | None = None, hi: float | None = None, unit: str = "", *,
           integer: bool = False, above: float | None = None):
    """argparse ``type=``: a finite number in [lo, hi] (``above``: strictly greater than it).

    The error names the allowed range (argparse prefixes the flag), e.g.
    ``argument --frames: '0': must be an integer in [2, 2000]``.
    """
    import argparse
    import math

    kind = "an integer" if integer else "a number"
    lo_s = f"({above:g}" if above is not None else ("[-inf" if lo is None else f"[{lo:g}")
    rng = f"{lo_s}, {'inf' if hi is None else f'{hi:g}'}]" + (f" {unit}" if unit else "")

    def parse(text: str):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: must be {kind} in {rng}") from None
        if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi) \
                or (above is not None and v <= above):
            raise argparse.ArgumentTypeError(f"{text!r}: must be {kind} in {rng}")
        return v

    parse.__name__ = "integer" if integer else "number"
    return parse


def input_path(text: str) -> str:
    """argparse ``type=`` of a flag that names an input file or folder: declares it
    (:func:`fesmsk.io.outset.declare_inputs`), so that no output of the command may be it, lie
    inside it or contain it."""
    from fesmsk.io.outset import declare_inputs
    declare_inputs(text)
    return text


def add_uncertainty_args(p, what: str) -> None:
    """``--uncertainty N`` (+ seed, workers, scheduler) of a command run on an identified
    subject (``simulate``, ``optimise``); ``what``: what the N draws do."""
    u = p.add_argument_group("uncertainty (with --params)")
    u.add_argument("--uncertainty", type=number(1, 100000, integer=True), default=None,
                   metavar="N", help=f"{what} (docs/uncertainty.md)")
    from fesmsk.studies.specs import CyclingRun  # noqa: PLC0415
    u.add_argument("--uncertainty-seed", type=number(0, 2 ** 32 - 1, integer=True),
                   default=spec_default(CyclingRun, "uncertainty_seed"))
    u.add_argument("--workers", type=number(0, 512, integer=True), default=None,
                   help="processes for the draws (default: CPU count; 0 = in process)")
    u.add_argument("--scheduler", default=None, help="Dask scheduler address for the draws")
