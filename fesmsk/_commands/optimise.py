"""``fesmsk optimise``: predictive optimal FES-cycling stimulation pattern (Coelho 2025 eq. 7)."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import number
from fesmsk._commands._plant import add_plant_args
from fesmsk._commands._rowing import add_rowing_optimise_args

_EPILOG = """examples:
  fesmsk optimise --height-m 1.75 --mass-kg 70 --sex male --duration-s 3 \\
        --cadence-rad-s 4.4 --power-w 20 --power-weight 100 --out out/optimal
  fesmsk optimise --params out/ident/S001/params.json --duration-s 1 --out out/S001_opt
  fesmsk optimise --height-m 1.75 --mass-kg 70 --sex male --periodic full \\
        --duration-s 1.43 --out out/revolution
Finds pulse widths (86-1200 us, one per pulse at 35 Hz) for every muscle (hamstrings, vasti,
rectus femoris of both legs; with --params the identified quadriceps and hamstrings)
minimising 5e2 cadence error^2 + 1e3 effort + 1e3 co-activation (+ --power-weight x power
error^2 on the viscous load power B w^2, the power Coelho reports) on Rothe's standard seat
with Coelho 2025's crank load (mu0 0.2 N m, B 1.0378 N m s/rad) and trike-on-trainer inertia
(--vehicle trainer). Horizons above 10 s are solved as a receding horizon of 1 s windows
(--mode); the summary says which. Writes DIR/controls.csv, trajectory.csv, summary.json,
motion.mot, controls.sto, activations.sto and optimal.png. A failed IPOPT solve exits with
status 2 and writes nothing: the folder is written as a unit (fesmsk.io.outset), an earlier
result there is kept and marked stale (STALE.json) if the run fails.

rowing (--ergometer rowing): one periodic stroke at --stroke-rate-spm with --seat-travel-m of
seat travel, minimising 1e2 seat tracking + effort (mean squared pulse amplitudes, 8 muscles,
one amplitude per pulse at 50 Hz) + arm effort, on the rowing plant with softened stops and
clutch (docs/rowing.md, "Predictive stroke"); the guess is a forward simulation of a PD law
tracking the target stroke; with --params the identified quadriceps/hamstrings knee-torque
map of the subject replaces Ramos's Hill muscles. The optimum is repeated over --duration-s. Writes DIR/trajectory.csv,
summary.json (ipopt_status, achieved vs target, target_met), motion.mot and optimal.png
(the same output-set rules):
  fesmsk optimise --ergometer rowing --height-m 1.80 --mass-kg 75 --sex male \\
        --stroke-rate-spm 24 --seat-travel-m 0.30 --duration-s 10 --out out/stroke"""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "optimise", help="predictive optimal control of FES cycling (pulse widths)",
        description="Trajectory optimisation of FES cycling (Coelho-Magalhaes 2025): reduced "
                    "crank dynamics, Ding 2007 muscles, IPOPT.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_plant_args(p, None, "start from a shipped cycle preset (e.g. coelho2025_tricycle) "
                   "instead of Rothe's standard seat with Abdulla's flywheel", "trainer")
    p.add_argument("--ergometer", choices=("cycle", "rowing"), default="cycle",
                   help="cycle (default): Coelho 2025's pulse-width OCP; rowing: the periodic "
                        "stroke OCP")
    add_rowing_optimise_args(p)
    o = p.add_argument_group("problem")
    o.add_argument("--duration-s", type=number(hi=600.0, above=0.0, unit="s"), required=True,
                   help="horizon T (s, at most 600)")
    o.add_argument("--cadence-rad-s", type=number(0.0, 30.0, "rad/s"), default=None,
                   help="target mean cadence (default 4.4 rad/s, Coelho 2025)")
    o.add_argument("--power-w", type=number(0.0, 2000.0, "W"), default=None,
                   help="power target (viscous load power; tracked with --power-weight > 0; "
                        "default 20 W, Coelho 2025)")
    o.add_argument("--power-weight", type=number(0.0, 1e6), default=None,
                   help="weight of ((P_mean - P*)/P*)^2 (default 0: Coelho eq. 7 as printed)")
    from fesmsk._commands._args import spec_default
    from fesmsk.studies.specs import PredictiveStudy
    o.add_argument("--frequency-hz", type=number(1.0, 100.0, "Hz"),
                   default=spec_default(PredictiveStudy, "frequency_hz"))
    o.add_argument("--initial-cadence-rad-s", type=number(-30.0, 30.0, "rad/s"), default=None,
                   help="x0 cadence (default: the target; 0 = start from rest)")
    o.add_argument("--periodic", choices=("full", "half"), default=None,
                   help="periodicity: crank +2pi, or +pi with left/right swap")
    o.add_argument("--method", choices=("collocation", "shooting"),
                   default=spec_default(PredictiveStudy, "method"))
    o.add_argument("--mode", choices=("auto", "direct", "receding"),
                   default=spec_default(PredictiveStudy, "mode"),
                   help="auto: one NLP up to 10 s, receding horizon (1 s windows) beyond or "
                        "when the direct solve fails")
    o.add_argument("--max-iter", type=number(1, 100000, integer=True),
                   default=spec_default(PredictiveStudy, "max_iter"))
    o.add_argument("--codegen", choices=("off", "on", "cached", "auto"), default=None,
                   help="interval derivatives as compiled C, cached on disk (default auto: "
                        "FESMSK_CODEGEN if set, else on when a C compiler is found; the first "
                        "solve of a problem pays a 5-40 s compile; summary.json says which)")
    from fesmsk._commands._args import add_uncertainty_args
    add_uncertainty_args(p, "replay the optimal pattern on N draws of the identified subject: summary.json -> uncertainty (P(target met), cadence and power intervals), uncertainty_draws.csv")
    p.add_argument("--robust", type=number(1, 200, integer=True), default=None, metavar="K",
                   help="also optimise one pattern over K drawn subjects (scenario OCP, every "
                        "scenario's mean cadence within 3 %% of the target): summary.json -> "
                        "robust (price of robustness; with --uncertainty N, P(target met) of "
                        "both patterns on N fresh draws), robust_controls.csv")
    p.add_argument("--uncertainty-linearised", action="store_true",
                   help="also the delta-method band of the optimal pattern (CasADi Jacobian of "
                        "the replay times the identified covariance, about 1 s): summary.json "
                        "-> uncertainty_linearised (with --params; docs/uncertainty.md)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.ergometer == "rowing":
        from fesmsk._commands._rowing import run_optimise
        return run_optimise(args)
    from fesmsk._commands._specs import predictive_study
    from fesmsk.io.outset import OutputSet

    study = predictive_study(args)                   # bad values: exit 2 before the lock
    outs = OutputSet(args.out, "optimise").begin()   # checked and locked before the solve
    res = study.run(progress=not args.no_progress,   # SolverError -> exit 2
                    workers=getattr(args, "workers", None),
                    scheduler=getattr(args, "scheduler", None))
    res.write(outs.tmp)
    out = outs.commit()
    report_predictive(res, out)
    return 0


def report_predictive(res, out) -> None:
    """What ``fesmsk optimise`` prints for a cycling result written to ``out``."""
    r = res.result
    sol = r.solution
    summ = res.summary()
    tg, st = summ["targets"], summ["metrics_steady"]
    print(f"{sol.status} ({r.mode}): {sol.iterations} iterations, build {r.build_s:.1f} s, "
          f"solve {r.solve_s:.1f} s; mean cadence {tg['cadence_achieved_rad_s']:.3f} rad/s "
          f"(SD {st['std_rad_s']:.3f}, ripple {st['cadence_ripple_rpm']:.1f} rpm), viscous "
          f"power {tg['power_achieved_W']:.2f} W, muscle power {st['mean_muscle_power_W']:.2f} "
          f"W -> {out}")
    if not tg["target_met"]:
        print(f"warning: target missed beyond tolerance (cadence {100 * tg['cadence_error_rel']:+.1f} %"
              f", power {100 * tg['power_error_rel']:+.1f} %)")
