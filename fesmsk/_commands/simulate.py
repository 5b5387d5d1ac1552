"""``fesmsk simulate``: forward simulation of FES cycling with closed-loop cadence control."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import number
from fesmsk._commands._controller import add_controller_args
from fesmsk._commands._plant import add_plant_args

_EPILOG = """examples:
  fesmsk simulate --height-m 1.75 --mass-kg 70 --sex male --duration-s 10 \\
        --cadence-rpm 35 --controller pi --out out/sim35
  fesmsk simulate --height-m 1.80 --mass-kg 75 --sex male --reference-profile ramos2017 \\
        --controller-preset qhg-pi --out out/ramos_qhg_pi
  fesmsk simulate --height-m 1.80 --mass-kg 75 --sex male --reference-profile ramos2017 \\
        --controller fuzzy --disturbance noise --disturbance load=3 --out out/fuzzy_noise_load
  fesmsk simulate --height-m 1.75 --mass-kg 70 --sex male --reference-profile \\
        rothe2001-staircase --controller rst --sensor rothe --out out/rst_staircase
  fesmsk simulate --params out/ident/S001/params.json --duration-s 10 --cadence-rpm 35 \\
        --out out/S001_sim
  fesmsk simulate --ergometer rowing --height-m 1.80 --mass-kg 75 --sex male \\
        --controller constant --activation 0.75 --duration-s 10 --out out/row075
Seat: by default Rothe 2001's standardised position (max knee extension 160 deg) with
l_y = 0.10 m, l_cr = 0.15 m, trunk 0.80 rad, Abdulla 2021's flywheel and a tricycle on a
trainer (--vehicle trainer: Rothe 2001's and Coelho 2025's trikes stood on trainers; Rothe
identified a 3.5 s rise time, "the huge inertia of the system"); any of
--seat-x-m/--seat-y-m/--crank-length-m/--trunk-rad overrides it; --preset NAME starts from a
shipped cycle preset instead. Muscles: rect_fem, vasti (quadriceps channel), hamstrings,
bifemsh (hamstrings), glut_max (gluteals) of both legs; with --params the identified
quadriceps and hamstrings. Controllers sit on Rothe 2001's windows (or a preset's / tuned
windows), left = right + 180 deg. Writes DIR/trajectory.csv, summary.json, motion.mot
(OpenSim coordinates, degrees), activations.sto and simulation.png (fuzzy: fuzzy_surface.png),
as a unit (fesmsk.io.outset): a failed run leaves an earlier result there intact and marked
stale (STALE.json)."""

def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate", help="forward FES-cycling simulation with cadence control",
        description="Simulate a scaled subject pedalling a recumbent cycle under FES: reduced "
                    "1-DOF crank dynamics (Pinocchio/CasADi), Ding 2007 muscles, stimulation "
                    "windows with delay compensation and a closed-loop cadence controller "
                    "(PI/PID, fuzzy PD, PI + coupled oscillators, ARX/RST) with the sensors, "
                    "protocols and disturbances of Rothe 2001 and Ramos 2017.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_plant_args(p, None, "start from a shipped cycle preset (e.g. coelho2025_tricycle, "
                   "abdulla2021_cycle) instead of Rothe's standard seat; flags override",
                   "trainer")
    add_controller_args(p)
    from fesmsk._commands._rowing import add_rowing_args
    p.add_argument("--ergometer", choices=("cycle", "rowing"), default="cycle",
                   help="cycle (default) or rowing (Ramos 2017 ch. 6: sliding seat, chain "
                        "and flywheel, arm pull; --preset defaults to ramos2017_rowing)")
    add_rowing_args(p)
    p.set_defaults(controller=None)          # the default depends on --ergometer
    c = p.add_argument_group("run")
    c.add_argument("--duration-s", type=number(1e-3, 3600.0, "s"), default=None,
                   help="run length (default: the reference profile's; required for constant)")
    c.add_argument("--initial-cadence-rpm", type=number(-200.0, 200.0, "rpm"), default=None,
                   help="cadence at t = 0 (default: the first reference level, a rolling start "
                        "as with Rothe 2001's start-up motor; 0 = from rest)")
    c.add_argument("--max-step-s", type=number(1e-6, 5e-3, "s"), default=None,
                   help="RK4 step bound (default 5e-4)")
    c.add_argument("--fatigue", action="store_true",
                   help="= --disturbance fatigue=ramos2017 (Ramos 2017, T_f = T_r = 30 s)")
    from fesmsk._commands._args import add_uncertainty_args
    add_uncertainty_args(p, "also run N draws of the identified subject from its params.json covariance: uncertainty_bands.csv, uncertainty_draws.csv, uncertainty.png and summary.json -> uncertainty")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=run)


def build_run(args, muscles=None):
    """(plant, subject summary, program, options, disturbances) of the flags (through the
    :class:`~fesmsk.studies.specs.CyclingRun` they describe; ``muscles`` None: its default,
    the muscles under Rothe 2001's three electrode channels)."""
    from fesmsk._commands._specs import cycling_run
    return cycling_run(args, muscles=muscles).build()


from fesmsk.studies.cycling_run import geometry_summary  # noqa: E402,F401  (moved there)


def run(args) -> int:
    if getattr(args, "ergometer", "cycle") == "rowing":   # tune runs its best without the flag
        from fesmsk._commands._rowing import run as run_rowing
        return run_rowing(args)
    from fesmsk._commands._rowing import ROWING_ONLY
    from fesmsk.errors import InputError
    if args.controller in ROWING_ONLY:
        raise InputError("--controller", args.controller, "is a rowing controller (add "
                         "--ergometer rowing); cycling: open, pi, pid, fuzzy, oscillator, rst")
    return _run_cycle(args)


def _run_cycle(args) -> int:
    from fesmsk._commands._specs import cycling_run
    from fesmsk.io.outset import OutputSet

    outs = OutputSet(args.out, "simulate").begin()   # checked and locked before the run
    res = cycling_run(args).run(progress=not args.no_progress,
                                workers=getattr(args, "workers", None),
                                scheduler=getattr(args, "scheduler", None))
    res.write(outs.tmp)
    out = outs.commit()
    report_cycling(res, out)
    return 0


def report_cycling(res, out) -> None:
    """The two lines ``fesmsk simulate`` prints for a cycling result written to ``out``."""
    import numpy as np

    from fesmsk.units import RPM_TO_RAD_S

    traj, m = res.trajectory, res.metrics
    w0 = m["windows"][0]
    print(f"mean cadence {m['mean_rpm']:.2f} rpm (reference "
          f"{float(np.mean(traj.reference_rad_s)) / RPM_TO_RAD_S:.3g} mean), RMSE "
          f"{m['rmse_rpm']:.2f} rpm ({m['rmse_rad_s']:.3f} rad/s), ripple "
          f"{m['cadence_ripple_rpm']:.1f} rpm, mean muscle power {m['mean_muscle_power_W']:.2f} "
          f"W in {w0['t0_s']:g}-{w0['t1_s']:g} s; rise time {m['rise_time_s']:.2f} s, "
          f"overshoot {m['overshoot_rad_s']:.2f} rad/s")
    print(f"wrote {out / 'trajectory.csv'}, {out / 'summary.json'}, {out / 'motion.mot'}, "
          f"{out / 'simulation.png'}")
    for w in res.targets()["windows"]:
        if not w["target_met"]:
            print(f"warning: target missed beyond tolerance: mean cadence {w['mean_rpm']:.1f} "
                  f"rpm for a {w['reference_rpm']:.1f} rpm reference in {w['t0_s']:g}-"
                  f"{w['t1_s']:g} s ({100 * w['error_rel']:+.1f} %)")


from fesmsk.viz.cycling_plots import plot_simulation  # noqa: E402,F401  (moved there)
