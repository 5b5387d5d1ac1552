"""``fesmsk muscle moment-arms`` and the moment-arm figures of ``fesmsk muscle plot --moment-arms``.

Called by the activation area's ``fesmsk/_commands/muscle.py``: :func:`register_muscle_subcommands`
inside its ``register``, :func:`plot_moment_arms` from ``muscle plot --moment-arms``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from fesmsk._commands._args import add_subject_args, subject_from_args

_EPILOG = """examples:
  fesmsk muscle moment-arms --height-m 1.80 --mass-kg 75 --sex male --out ma.csv
  fesmsk muscle moment-arms --height-m 1.62 --mass-kg 60 --sex female --table winter \\
        --side l --out ma_left.csv
Grid: hip flexion -10..100 deg, knee flexion 0..120 deg, 10 deg steps, ankle neutral (0).
Moment arms are -dl/dq (m): positive = the muscle's tension flexes the joint."""

HIP_GRID_DEG = tuple(range(-10, 101, 10))
KNEE_GRID_DEG = tuple(range(0, 121, 10))
COLUMNS = ("muscle", "hip_deg", "knee_deg", "mtu_length_m", "moment_arm_hip_m",
           "moment_arm_knee_m")


def _subject_args(p):
    add_subject_args(p)
    p.add_argument("--muscle-set", default="gait10dof18musc",
                   help="muscle set under models/muscles/ (default gait10dof18musc)")


def register_muscle_subcommands(muscle_subparsers) -> None:
    """Add ``moment-arms`` to the ``fesmsk muscle`` sub-parsers."""
    p = muscle_subparsers.add_parser(
        "moment-arms", help="muscle-tendon lengths and hip/knee moment arms on a joint grid",
        description="Muscle paths of a published set on the subject's scaled body: MTU length "
                    "and hip/knee moment arms (-dl/dq) per muscle on a hip x knee grid.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    _subject_args(p)
    p.add_argument("--side", default="r", choices=("r", "l"), help="leg (default r)")
    p.add_argument("--out", required=True, help="output CSV")
    p.set_defaults(func=run_moment_arms)


def _geometry(args, sides=("r",)):
    from fesmsk.anthropometry import segment_table
    from fesmsk.body import build_urdf, load_body
    from fesmsk.muscles.geometry import MuscleGeometry
    from fesmsk.muscles.musclesets import load_muscle_set

    subject = subject_from_args(args)
    body = load_body(build_urdf(segment_table(subject)))
    ms = load_muscle_set(args.muscle_set)
    return MuscleGeometry(body, ms, ms.names(sides))


def moment_arm_table(geometry, side: str = "r") -> list[dict]:
    """Rows of the moment-arm CSV on the fixed hip x knee grid (ankle neutral)."""
    import numpy as np

    hip, knee = np.meshgrid(np.array(HIP_GRID_DEG, float), np.array(KNEE_GRID_DEG, float),
                            indexing="ij")
    Q = geometry.q_from_angles(side, np.radians(hip.ravel()), np.radians(knee.ravel()), 0.0)
    L, R = geometry.lengths(Q), geometry.moment_arms(Q)
    ch = geometry.coordinates.index(f"hip_flexion_{side}")
    ck = geometry.coordinates.index(f"knee_flexion_{side}")
    rows = []
    for i, m in enumerate(geometry.names):
        for n in range(len(Q)):
            rows.append({"muscle": m, "hip_deg": int(hip.ravel()[n]), "knee_deg": int(knee.ravel()[n]),
                         "mtu_length_m": float(L[n, i]),
                         "moment_arm_hip_m": float(R[n, i, ch]) + 0.0,   # no "-0"
                         "moment_arm_knee_m": float(R[n, i, ck]) + 0.0})
    return rows


def run_moment_arms(args) -> int:
    from fesmsk.io.atomic import write_csv
    from fesmsk.io.outset import check_output_file

    check_output_file(args.out)
    g = _geometry(args, (args.side,))
    path = write_csv(args.out, rows=moment_arm_table(g, args.side), fieldnames=COLUMNS)
    print(f"wrote {path} ({len(g.names)} muscles x {len(HIP_GRID_DEG) * len(KNEE_GRID_DEG)} "
          "grid points)")
    return 0


def plot_moment_arms(out_dir, args) -> list[Path]:
    """PNGs of moment arms versus angle; subject from ``args`` if it has one (else 1.80 m, 75 kg
    male, de Leva), plus the crank torque of each muscle over a revolution (35 rpm, full
    activation) on a reference recumbent geometry."""
    from fesmsk.ergometers.cycle import CycleGeometry
    from fesmsk.muscles.layer import MuscleLayer
    from fesmsk.viz.muscle_plots import plot_crank_torques, plot_moment_arm_curves

    def given(name, default):           # 0 is a value (refused by the flag), not "not given"
        v = getattr(args, name, None)
        return default if v is None else v
    ns = argparse.Namespace(height_m=given("height_m", 1.80), mass_kg=given("mass_kg", 75.0),
                            sex=given("sex", "male"), table=given("table", "deleva"),
                            muscle_set=given("muscle_set", "gait10dof18musc"))
    g = _geometry(ns)
    who = f"{ns.height_m:g} m, {ns.mass_kg:g} kg {ns.sex} ({ns.table}), {ns.muscle_set}"
    paths = plot_moment_arm_curves(g, out_dir, "r", title=who)
    layer = MuscleLayer(g.model, g.muscle_set, muscles=g.names)
    geom = CycleGeometry(seat_x_m=0.70, seat_y_m=0.10, crank_length_m=0.15, trunk_rad=1.2)
    ct = layer.crank_torque_per_muscle(35.0, geom, activation=1.0, n=180)
    paths.append(plot_crank_torques(ct, Path(out_dir) / "crank_torque_per_muscle.png",
                                    title=f"crank torque per muscle, 35 rpm, a = 1\n{who}; "
                                          "l_x 0.70, l_y 0.10, l_cr 0.15 m, q_tr 1.2 rad"))
    return paths
