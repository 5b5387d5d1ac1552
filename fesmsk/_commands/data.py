"""``fesmsk data``: synthetic isometric datasets and validation of subject folders."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import number, spec_default


def register(subparsers) -> None:
    p = subparsers.add_parser("data", help="isometric stimulation data: synthesise, validate")
    sub = p.add_subparsers(dest="data_command", metavar="ACTION", required=True)
    s = sub.add_parser(
        "synth", help="virtual subjects measured by the Coelho-Magalhaes 2025 protocol",
        description="Write N virtual subjects (folders S001, S002, ...) in the fesmsk-isometric "
                    "v1 format with a truth.json each: knee 70-120 deg in 10 deg steps, two "
                    "contractions each (quadriceps, hamstrings), 500 ms trains at 35 Hz, a "
                    "quadriceps pulse-width series 500-1200 us, four quadriceps isokinetic trials "
                    "(15-60 rpm), crank torque at 50 Hz with offset and noise.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    s.add_argument("--subjects", type=number(1, 10000, integer=True), required=True,
                   help="number of subjects (1-10000)")
    s.add_argument("--seed", type=number(0, 2 ** 32 - 1, integer=True), required=True,
                   help="random seed (reproducible output)")
    s.add_argument("--out", required=True, help="output folder (written as a unit)")
    from fesmsk.studies.specs import DataSynthesis
    s.add_argument("--noise-nm", type=number(0.0, 10.0, "N·m"),
                   default=spec_default(DataSynthesis, "noise_Nm"),
                   help="torque noise sigma (N·m; DataSynthesis.noise_Nm)")
    s.add_argument("--protocol", default=spec_default(DataSynthesis, "protocol"),
                   choices=("coelho2025", "coelho2025+frequency"),
                   help="coelho2025+frequency adds 20 Hz and 50 Hz trains at knee 80-110 deg "
                        "for both muscles (identifies K_m; docs/identification.md)")
    s.set_defaults(func=_synth)
    v = sub.add_parser("validate", help="check subject folders against the format",
                       description="Load and validate each subject folder (or folder of "
                                   "subject folders); print one line per subject.")
    v.add_argument("dirs", nargs="+", metavar="DIR")
    v.set_defaults(func=_validate)


def _synth(args) -> int:
    from fesmsk.io.outset import OutputSet
    from fesmsk.studies.specs import DataSynthesis

    spec = DataSynthesis(subjects=args.subjects, seed=args.seed, noise_Nm=args.noise_nm,
                         protocol=args.protocol)
    outs = OutputSet(args.out, "data synth").begin()
    res = spec.run()
    res.write(outs.tmp)
    report_synthesis(res, outs.commit())
    return 0


def report_synthesis(res, out) -> None:
    from pathlib import Path
    for path in res.paths:
        print(Path(out) / path.name)


def _validate(args) -> int:
    from fesmsk.io.isometric import find_subjects, load_subject
    for d in find_subjects(args.dirs):
        data = load_subject(d)
        print(f"{d}: ok ({len(data.trials)} trials, muscles {', '.join(data.muscles)})")
    return 0
