"""``fesmsk muscle moment-arms`` (the spec :class:`~fesmsk.studies.specs.MomentArmTable`).

Called by the activation area's ``fesmsk/_commands/muscle.py``: :func:`register_muscle_subcommands`
inside its ``register``.
"""

from __future__ import annotations

import argparse

from fesmsk._commands._args import add_subject_args, spec_default

_EPILOG = """examples:
  fesmsk muscle moment-arms --height-m 1.80 --mass-kg 75 --sex male --out ma.csv
  fesmsk muscle moment-arms --height-m 1.62 --mass-kg 60 --sex female --table winter \\
        --side l --out ma_left.csv
Grid: hip flexion -10..100 deg, knee flexion 0..120 deg, 10 deg steps, ankle neutral (0).
Moment arms are -dl/dq (m): positive = the muscle's tension flexes the joint."""


def _subject_args(p):
    add_subject_args(p)
    from fesmsk.studies.specs import MomentArmTable
    p.add_argument("--muscle-set", default=spec_default(MomentArmTable, "muscle_set"),
                   help="muscle set under models/muscles/ (default gait10dof18musc)")


def register_muscle_subcommands(muscle_subparsers) -> None:
    """Add ``moment-arms`` to the ``fesmsk muscle`` sub-parsers."""
    p = muscle_subparsers.add_parser(
        "moment-arms", help="muscle-tendon lengths and hip/knee moment arms on a joint grid",
        description="Muscle paths of a published set on the subject's scaled body: MTU length "
                    "and hip/knee moment arms (-dl/dq) per muscle on a hip x knee grid.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    _subject_args(p)
    from fesmsk.studies.specs import MomentArmTable
    p.add_argument("--side", default=spec_default(MomentArmTable, "side"), choices=("r", "l"),
                   help="leg (default r)")
    p.add_argument("--out", required=True, help="output CSV")
    p.set_defaults(func=run_moment_arms)


def run_moment_arms(args) -> int:
    from fesmsk.io.outset import check_output_file
    from fesmsk.muscles.geometry_table import HIP_GRID_DEG, KNEE_GRID_DEG
    from fesmsk.studies.specs import MomentArmTable

    check_output_file(args.out)
    spec = MomentArmTable(height_m=args.height_m, mass_kg=args.mass_kg, sex=args.sex,
                          table=args.table, muscle_set=args.muscle_set, side=args.side)
    res = spec.run()
    path = res.write_file(args.out)
    print(f"wrote {path} ({res.n_muscles} muscles x {len(HIP_GRID_DEG) * len(KNEE_GRID_DEG)} "
          "grid points)")
    return 0
