"""``fesmsk tune``: GA tuning of a cadence controller's gains and windows (Ramos 2017)."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import number
from fesmsk._commands._cluster import add_parallel_args, checked_tls
from fesmsk._commands._controller import add_controller_args
from fesmsk._commands._plant import add_plant_args

_EPILOG = """examples:
  fesmsk tune --height-m 1.80 --mass-kg 75 --sex male --controller pi \\
        --reference-profile ramos2017 --workers 2 --out out/tune_pi
  fesmsk simulate --height-m 1.80 --mass-kg 75 --sex male --reference-profile ramos2017 \\
        --gains out/tune_pi/best.yaml --out out/tuned_pi
GA as Ramos 2017 sec. 4.4: population 10, 10 generations, crossover 0.8, mutation 0.15,
roulette-wheel selection with elitism; fitness = integral of |reference - cadence| over the
run (rad). Evaluations run on a local process pool (--workers, default all cores) or a Dask
cluster (--scheduler tcp://HOST:PORT). The first individual is the controller given by the
flags (its gains and Rothe's windows) unless --no-seed-current. Writes DIR/best.yaml (read by
fesmsk simulate --gains), history.csv, evaluations.csv, summary.json, convergence.png and
DIR/best/ (the best controller simulated: trajectory.csv, summary.json, simulation.png), as
a unit (fesmsk.io.outset): a failed or interrupted run leaves an earlier result there intact
and marked stale (STALE.json)."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "tune", help="GA tuning of a cadence controller (gains, braking, windows)",
        description="Tune a closed-loop FES-cycling controller by genetic algorithm (pymoo) "
                    "on simulations of the subject's plant, in parallel.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_plant_args(p, None, "start from a shipped cycle preset instead of Rothe's standard "
                   "seat; flags override", "trainer")
    add_controller_args(p)
    r = p.add_argument_group("evaluation runs")
    r.add_argument("--duration-s", type=number(1e-3, 3600.0, "s"), default=None,
                   help="run length (default: the reference profile's)")
    r.add_argument("--initial-cadence-rpm", type=number(-200.0, 200.0, "rpm"), default=None)
    r.add_argument("--max-step-s", type=number(1e-6, 5e-3, "s"), default=None,
                   help="RK4 step bound (default 5e-4)")
    r.add_argument("--fatigue", action="store_true")
    g = p.add_argument_group("genetic algorithm")
    g.add_argument("--population", type=number(2, 1000, integer=True), default=None,
                   help="individuals per generation (default 10, Ramos 2017)")
    g.add_argument("--generations", type=number(1, 10000, integer=True), default=None,
                   help="generations (default 10)")
    g.add_argument("--crossover", type=number(0.0, 1.0), default=None,
                   help="crossover probability (default 0.8)")
    g.add_argument("--mutation", type=number(0.0, 1.0), default=None,
                   help="probability of mutating each variable (default 0.15, Ramos 2017)")
    g.add_argument("--ga-seed", type=number(0, 2 ** 32 - 1, integer=True), default=None,
                   help="random seed of the GA (default 0)")
    g.add_argument("--no-windows", action="store_true", help="keep the windows fixed")
    g.add_argument("--no-seed-current", action="store_true",
                   help="start from a random population only")
    add_parallel_args(p.add_argument_group("parallel"))
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--out", required=True)
    p.set_defaults(func=run)


def run(args) -> int:
    from fesmsk._commands._specs import tuning_study
    from fesmsk.io.outset import OutputSet

    study = tuning_study(args)           # bad values: exit 2 before the lock
    tls = checked_tls(args)              # a bad --scheduler/TLS set fails before the GA
    outs = OutputSet(args.out, "tune").begin()     # checked and locked before the GA
    res = study.run(progress=not args.no_progress, workers=args.workers,
                    scheduler=args.scheduler, tls=tls)
    res.write(outs.tmp)
    out = outs.commit()
    report_tuning(res, out)
    return 0


def report_tuning(res, out) -> None:
    s = res.summary()
    print(f"best fitness {res.ga.best_fitness:.4g} rad after {len(res.ga.evaluations)} runs in "
          f"{res.ga.wall_s:.1f} s on {res.ga.workers} worker(s) (mean run "
          f"{s['mean_run_wall_s']:.2f} s, speed-up {s['speedup_vs_serial']:.2f}x); wrote "
          f"{out / 'best.yaml'}")

