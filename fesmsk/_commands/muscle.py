"""``fesmsk muscle``: simulate FES force responses (Ding 2003/2007, Riener) and plot the curves."""

from __future__ import annotations

import argparse
from pathlib import Path

from fesmsk._commands._args import input_path, number
from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG

from fesmsk.studies.tool_specs import MUSCLE_MODELS as MODELS  # noqa: E402  (the spec's)

_EPILOG = """examples:
  fesmsk muscle simulate --model ding2007 --frequency-hz 33 --pulse-width-us 400 \\
        --duration-s 1 --out force.csv
  fesmsk muscle simulate --model ding2003-fatigue --frequency-hz 33 --duration-s 60 --out f.csv
  fesmsk muscle simulate --model riener --muscle vasti --frequency-hz 33 \\
        --pulse-width-file schedule.csv --duration-s 20 --out riener.csv
  fesmsk muscle plot --out figures/
A pulse-width file is a CSV with columns time_s,pulse_width_us (piecewise constant from each
time on; the first time must be 0)."""


def register(subparsers) -> None:
    p = subparsers.add_parser("muscle", help="FES muscle models: simulate force, plot curves",
                              description="Muscle activation (Ding 2003/2007, Riener) and "
                                          "contraction curves.",
                              epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="muscle_command", metavar="SUBCOMMAND", required=True)

    s = sub.add_parser("simulate", help="force response to a constant-frequency pulse train",
                       epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("--model", required=True, choices=MODELS)
    s.add_argument("--frequency-hz", type=float, required=True)
    pw = s.add_mutually_exclusive_group()
    pw.add_argument("--pulse-width-us", type=float, help="constant pulse width (µs)")
    pw.add_argument("--pulse-width-file", type=input_path, help="CSV time_s,pulse_width_us (piecewise constant)")
    s.add_argument("--duration-s", type=float, required=True)
    s.add_argument("--params", type=input_path, help="parameter YAML (default: the model's file in models/muscles)")
    from fesmsk._commands._args import spec_default
    from fesmsk.studies.specs import MuscleSimulation
    s.add_argument("--muscle", default=spec_default(MuscleSimulation, "muscle"),
                   choices=("vasti", "rectus_femoris"),
                   help="riener: which Abdulla 2021 Table 1 column (default vasti)")
    s.add_argument("--sample-s", type=float, default=spec_default(MuscleSimulation, "sample_s"),
                   help="output time step (default 1 ms)")
    s.add_argument("--out", required=True, help="output CSV (time_s, force_N, states)")
    s.set_defaults(func=run_simulate)

    pl = sub.add_parser("plot", help="PNGs of the muscle curves and a Ding pulse-train response")
    pl.add_argument("--out", required=True, help="output folder")
    pl.add_argument("--moment-arms", action="store_true",
                    help="also plot moment arms and crank torques (muscle geometry area)")
    subj = pl.add_argument_group("subject of the --moment-arms figures (default 1.80 m, 75 kg "
                                 "male, de Leva)")
    subj.add_argument("--height-m", type=number(*HEIGHT_RANGE_M, "m"))
    subj.add_argument("--mass-kg", type=number(*MASS_RANGE_KG, "kg"))
    subj.add_argument("--sex", choices=("male", "female"))
    subj.add_argument("--table", choices=("deleva", "winter"))
    pl.set_defaults(func=run_plot)

    from fesmsk._commands._muscle_geometry import register_muscle_subcommands
    register_muscle_subcommands(sub)          # the geometry area's ``moment-arms``


# ----------------------------------------------------------------------------------- simulate

def read_pulse_width_file(path: str):
    """(times_s, widths_us) of a piecewise-constant schedule CSV; InputError on any defect."""
    import csv

    import numpy as np

    from fesmsk.errors import InputError, check_range
    from fesmsk.muscles.activation.pulses import PULSE_WIDTH_RANGE_US

    p = Path(path)
    if not p.is_file():
        raise InputError("pulse_width_file", path, "file not found")
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError("pulse_width_file", path, f"is not a UTF-8 CSV file ({exc})") from None
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows or [c.strip() for c in rows[0]] != ["time_s", "pulse_width_us"]:
        raise InputError("pulse_width_file", path,
                         "header must be exactly 'time_s,pulse_width_us'", where="row 1")
    if len(rows) < 2:
        raise InputError("pulse_width_file", path, "needs at least one data row")
    t, w = [], []
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != 2:
            raise InputError("pulse_width_file", r, "each row needs 2 values", where=f"row {i}")
        t.append(check_range("time_s", r[0].strip(), 0.0, None, "s", where=f"{path} row {i}"))
        w.append(check_range("pulse_width_us", r[1].strip(), *PULSE_WIDTH_RANGE_US, "µs",
                             where=f"{path} row {i}"))
    t = np.array(t)
    if t[0] != 0.0:
        raise InputError("time_s", t[0], "first time must be 0 s", where=f"{path} row 2")
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0)) + 3
        raise InputError("time_s", float(t[i - 2]), "must be strictly increasing",
                         where=f"{path} row {i}")
    return t, np.array(w)


def run_simulate(args) -> int:
    from fesmsk.errors import InputError
    from fesmsk.io.outset import check_output_file
    from fesmsk.studies.specs import MuscleSimulation

    check_output_file(args.out)
    sched = ()
    if args.pulse_width_us is not None:
        sched = ((0.0, args.pulse_width_us),)
    elif args.pulse_width_file is not None:
        t, w = read_pulse_width_file(args.pulse_width_file)
        sched = tuple((float(a), float(b)) for a, b in zip(t, w))
    try:
        spec = MuscleSimulation(model=args.model, frequency_hz=args.frequency_hz,
                                duration_s=args.duration_s, pulse_widths_us=sched,
                                params=args.params, muscle=args.muscle, sample_s=args.sample_s)
    except InputError as exc:     # the schedule's fields under their flags' names
        if exc.field.startswith("pulse_widths_us"):
            flag = "pulse_width_file" if args.pulse_width_file is not None else "pulse_width_us"
            raise InputError(flag, exc.value, exc.allowed, exc.where) from None
        raise
    res = spec.run()
    path = res.write_file(args.out)
    print(res.message.replace("rows;", f"rows -> {path};"))
    return 0


def run_plot(args) -> int:
    from fesmsk.io.outset import OutputSet
    from fesmsk.studies.specs import MusclePlot

    spec = MusclePlot(moment_arms=args.moment_arms,
                      **{k: getattr(args, k) for k in ("height_m", "mass_kg", "sex", "table")
                         if getattr(args, k, None) is not None})
    outs = OutputSet(args.out, "muscle plot").begin()
    res = spec.run()
    res.write(outs.tmp)
    report_plot(res, outs.commit())
    return 0


def report_plot(res, out) -> None:
    for p in res.paths:
        print(Path(out) / p.name)
