"""Each default lives once, on its spec field: the command line's flags take theirs from the
spec (``_args.spec_default``) or default to None, so a spec built from argv with no option
equals the spec's own defaults.

Checked two ways: the sources of ``fesmsk/_commands`` carry no literal flag default except the
listed command-level ones (argparse's own values; checked by reading the files), and the
specs the commands build from minimal argv equal specs built with the dataclasses' defaults
(independent of the CLI)."""

from __future__ import annotations

import re
from pathlib import Path

import fesmsk

#: flag defaults that are the command's own, not a spec field's (with why)
ALLOWED = {
    'default=[]',                    # --disturbance: an empty append list
    'default=default_preset',        # simulate/optimise/tune pass their own preset
    'default=default_vehicle',       # ... and vehicle (the command's documented choice)
    'default=default',               # model build's seat flags (CycleGeometry has none)
    'default="cycle"',               # --ergometer: which spec to build
}


def test_no_literal_flag_defaults():
    src = Path(fesmsk.__file__).parent / "_commands"
    bad = []
    for p in sorted(src.glob("*.py")):
        for i, line in enumerate(p.read_text().splitlines(), 1):
            for m in re.finditer(r"default=([^,)\s]+)", line):
                d = m.group(0)
                if m.group(1) in ("None", "False", "True") or d in ALLOWED \
                        or m.group(1).startswith("spec_default") \
                        or m.group(1).startswith("_cycle_default"):
                    continue
                bad.append(f"{p.name}:{i}: {d}")
    assert not bad, "flag defaults not taken from a spec field:\n" + "\n".join(bad)


def test_minimal_argv_builds_the_specs_defaults():
    from fesmsk._commands._specs import cycling_run, predictive_study
    from fesmsk.cli import build_parser
    from fesmsk.studies.specs import (ControllerSpec, CycleSpec, CyclingRun, PredictiveStudy,
                                      SubjectSpec)
    p = build_parser()
    subj = ["--height-m", "1.8", "--mass-kg", "75", "--sex", "male"]
    run = cycling_run(p.parse_args(["simulate", *subj, "--cadence-rpm", "35", "--duration-s",
                                    "2", "--out", "x"]))
    ref = CyclingRun(subject=SubjectSpec(1.8, 75.0, "male"))
    assert run.controller == ControllerSpec() and run.subject == ref.subject
    assert run.uncertainty_seed == ref.uncertainty_seed and run.max_step_s == ref.max_step_s
    study = predictive_study(p.parse_args(["optimise", *subj, "--duration-s", "1",
                                           "--out", "x"]))
    base = PredictiveStudy(subject=SubjectSpec(1.8, 75.0, "male"), duration_s=1.0,
                           ergometer=study.ergometer)
    assert study == base
    assert study.ergometer.passive == CycleSpec().passive
