"""``fesmsk run``: run a spec.json (the one every command writes beside its results)."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import input_path, number

_EPILOG = """examples:
  fesmsk run results/sim/spec.json --out results/sim_again      (reproduces results/sim)
  edit one field of a copy (e.g. "controller": {"kp": 0.5, ...}) and run it: a variant
Every fesmsk command writes the complete resolved spec of its study (every default filled in,
with fesmsk's and CasADi's versions) as DIR/spec.json; `fesmsk run` computes it again and writes
the same files into --out. Unknown keys, wrong types and values out of range are refused with
one line naming the field (spec.controller.kp ...)."""


def register(subparsers) -> None:
    p = subparsers.add_parser("run", help="run a spec.json (reproduce or vary a result)",
                              description="Run the study described by a spec.json file.",
                              epilog=_EPILOG,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", metavar="SPEC_JSON", type=input_path,
                   help="a spec.json written by a fesmsk command (or edited from one)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--workers", type=number(0, 256, integer=True), default=None,
                   help="local worker processes of a tuning or seat study (default: the study's)")
    p.set_defaults(func=_run)


def _reporters():
    from fesmsk._commands._rowing import report_rowing, report_stroke
    from fesmsk._commands.optimise import report_predictive
    from fesmsk._commands.simulate import report_cycling
    from fesmsk._commands.design import report_design
    from fesmsk._commands.data import report_synthesis
    from fesmsk._commands.model import report_import, report_model
    from fesmsk._commands.muscle import report_plot
    from fesmsk._commands.seat import report_seat
    from fesmsk._commands.tune import report_tuning
    return {"cycling-run": ("simulate", report_cycling),
            "predictive-study": ("optimise", report_predictive),
            "rowing-run": ("simulate", report_rowing),
            "stroke-study": ("optimise", report_stroke),
            "tuning-study": ("tune", report_tuning),
            "seat-study": ("seat-study", report_seat),
            "design-study": ("design-study", report_design),
            "model-build": ("model build", report_model),
            "osim-import": ("model import-osim", report_import),
            "muscle-simulation": ("muscle simulate", _report_path),
            "moment-arm-table": ("muscle moment-arms", _report_path),
            "muscle-plot": ("muscle plot", report_plot),
            "data-synthesis": ("data synth", report_synthesis),
            "model-view": ("view", _report_path)}


def _report_path(res, out) -> None:
    print(res.path)


def _run(args) -> int:
    from fesmsk.io.outset import OutputSet
    from fesmsk.io.specs import kind_of
    from fesmsk.studies.specs import read_spec

    spec = read_spec(args.spec)
    if kind_of(spec) == "identification-job":      # writes subject by subject itself
        from fesmsk._commands.identify import report_identification
        rows = spec.run(args.out, progress=not args.no_progress, workers=args.workers)
        return report_identification(rows, args.out)
    command, report = _reporters()[kind_of(spec)]
    outs = OutputSet(args.out, command).begin()
    # studies that run tasks on a pool: a tuning/seat/design study, or a run's uncertainty
    # draws (cycling-run, predictive-study)
    extra = {"workers": args.workers} if kind_of(spec) in ("tuning-study", "seat-study",
                                                            "design-study", "cycling-run",
                                                            "predictive-study", "rowing-run") \
        and args.workers is not None else {}
    res = spec.run(progress=not args.no_progress, **extra)
    res.write(outs.tmp)
    out = outs.commit()
    report(res, out)
    return 0
