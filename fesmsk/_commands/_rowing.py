"""``fesmsk simulate --ergometer rowing``: an FES-rowing run (Ramos 2017 ch. 6) and its files."""

from __future__ import annotations

from fesmsk._commands._args import number

ROWING_ONLY = ("constant", "pd", "attractor")


def add_rowing_args(p) -> None:
    r = p.add_argument_group("rowing (--ergometer rowing)")
    r.add_argument("--activation", type=number(0.0, 1.0), default=None,
                   help="constant controller's activation in [0, 1] (Ramos 2017: 0.25, 0.50, "
                        "0.75; default 0.5); the PD controller's hold level")
    r.add_argument("--stroke-rate-spm", type=number(1.0, 60.0, "strokes/min"), default=None,
                   help="target stroke rate: constant/pd: the Catch waits until 60/rate s "
                        "after the last Drive started (default: no pacing); attractor: the "
                        "Hopf frequency ω_ref = 2π rate/60 (default Table 6.3's); nmpc: the "
                        "stroke OCP reference's rate (default 24)")
    r.add_argument("--attractor-variant", choices=("att", "att_amp", "att_osc", "att_osc_amp"),
                   default=None, help="attractor controller (Ramos 2017 sec. 6.2.2-6.2.4): "
                   "att (eq. 6.9), att_amp (+ amplitude control eq. 6.10), att_osc (coupled "
                   "oscillators eq. 6.13-6.14; the default: with the re-tuned gains it rows "
                   "24 strokes/min), att_osc_amp")
    r.add_argument("--fit-stretcher", action="store_true",
                   help="move the foot stretcher for this subject: the catch at Ramos's knee "
                        "flexion 113.5 deg, the stops' distance kept (the presets' stops are "
                        "set for a 1.80 m rower)")
    r.add_argument("--attractor-gains", choices=("ramos2017", "fesmsk"), default=None,
                   help="attractor parameters: ramos2017 = Table 6.3 as printed (GA-tuned on "
                        "Ramos's OpenSim model; on fesmsk's plant ATT rows 13.4 strokes/min, "
                        "ATT+OSC stalls), fesmsk = Table 6.3 re-tuned by GA on fesmsk's plant "
                        "(att and att_osc only; docs/rowing.md). Default: fesmsk for att and "
                        "att_osc, else ramos2017")
    r.add_argument("--arm-peak-force-n", type=number(0.0, 2000.0, "N"), default=None,
                   help="peak of the voluntary half-sine arm pull (N, default 150)")
    r.add_argument("--arm-pull-s", type=number(0.05, 10.0, "s"), default=None,
                   help="duration of the arm pull (s, default 0.6)")


def run(args) -> int:
    """``fesmsk simulate --ergometer rowing``: argv -> RowingRun -> run -> write."""
    from fesmsk._commands._specs import rowing_run
    from fesmsk.io.outset import OutputSet

    spec = rowing_run(args)                          # bad values: exit 2 before the lock
    outs = OutputSet(args.out, "simulate").begin()   # checked and locked before the run
    res = spec.run(progress=not args.no_progress, workers=getattr(args, "workers", None),
                   scheduler=getattr(args, "scheduler", None))
    res.write(outs.tmp)
    out = outs.commit()
    report_rowing(res, out)
    return 0


def report_rowing(res, out) -> None:
    m = res.metrics
    print(f"{m['strokes_per_min']:.2f} strokes/min ({m['strokes']} drives), max seat velocity "
          f"{m['max_seat_velocity_m_s']:.3f} m/s, seat travel {m['seat_travel_m']:.3f} m, "
          f"handle travel {m['handle_travel_m']:.3f} m, efficiency {m['efficiency_pct']:.2f} %")
    print(f"wrote {out / 'trajectory.csv'}, {out / 'summary.json'}, {out / 'motion.mot'}, "
          f"{out / 'simulation.png'}")


def add_rowing_optimise_args(p) -> None:
    r = p.add_argument_group("rowing stroke OCP (--ergometer rowing)")
    r.add_argument("--stroke-rate-spm", type=number(5.0, 40.0, "strokes/min"), default=None,
                   help="target stroke rate (strokes/min, default 24): the periodic stroke "
                        "lasts 60/rate s, rounded to whole pulse intervals")
    r.add_argument("--seat-travel-m", type=number(0.05, 0.5, "m"), default=None,
                   help="target seat travel per stroke (m, default 0.30)")
    r.add_argument("--stim-frequency-hz", type=number(10.0, 100.0, "Hz"), default=None,
                   help="rowing stimulation frequency (Hz, default 50; one amplitude per "
                        "pulse and muscle)")
    r.add_argument("--catch-offset-m", type=number(0.0, 0.3, "m"), default=None,
                   help="the stroke's catch behind the front rail stop (m, default 0.02): "
                        "where on the rail the target stroke lies")
    r.add_argument("--fit-stretcher", action="store_true",
                   help="move the foot stretcher for this subject: the catch at Ramos's knee "
                        "flexion 113.5 deg, the stops' distance kept (the presets' stops are "
                        "set for a 1.80 m rower)")
    r.add_argument("--fatigue", action="store_true",
                   help="Ramos 2017 first-order muscle fatigue (eq. 4.2-4.3, T_f = T_r = 30 s): "
                        "periodic fatigue states, their mean square in the objective")
    r.add_argument("--arm-weight", type=number(0.0, 1e3), default=None,
                   help="weight of the voluntary arm effort (default 10: the stimulated legs "
                        "row; lower lets the arms pull)")


def run_optimise(args) -> int:
    """``fesmsk optimise --ergometer rowing``: argv -> StrokeStudy -> solve -> write (a failed
    IPOPT solve raises SolverError before anything is written: exit 2)."""
    from fesmsk._commands._specs import stroke_study
    from fesmsk.io.outset import OutputSet

    study = stroke_study(args)
    outs = OutputSet(args.out, "optimise").begin()   # checked and locked before the solve
    res = study.run(progress=not args.no_progress,   # SolverError -> exit 2
                    workers=getattr(args, "workers", None),
                    scheduler=getattr(args, "scheduler", None))
    res.write(outs.tmp)
    out = outs.commit()
    report_stroke(res, out)
    return 0


def report_stroke(res, out) -> None:
    sol, m = res.result.solution, res.metrics
    a = m["mean_activation"]
    print(f"{sol.status}: {sol.iterations} iterations, build {res.result.build_s:.1f} s, solve "
          f"{res.result.solve_s:.1f} s; {m['achieved']['stroke_rate_spm']:.2f} strokes/min, "
          f"seat travel {m['achieved']['seat_travel_m']:.3f} m (target "
          f"{res.spec.seat_travel_m:g}), mean activation Q {a['quadriceps']:.3f} / H "
          f"{a['hamstrings']:.3f} -> {out}")
    if not m["target_met"]:
        print(f"warning: target missed beyond tolerance (travel "
              f"{100 * m['errors_rel']['seat_travel']:+.1f} %, period "
              f"{100 * m['errors_rel']['period']:+.1f} %)")
    print(f"wrote {out / 'trajectory.csv'}, {out / 'summary.json'}, {out / 'motion.mot'}, "
          f"{out / 'optimal.png'}")
    if res.uncertainty:
        u = res.uncertainty["summary"]
        m = u["metrics"]
        print(f"on {u['draws']} draws ({u['failed']} failed): P(target met) "
              f"{u['probability_target_met']}, strokes/min {m['strokes_per_min']['median']:.2f} "
              f"({m['strokes_per_min']['low']:.2f}-{m['strokes_per_min']['high']:.2f}), "
              f"shortest stroke's travel {m['seat_travel_min_m']['median']:.3f} m "
              f"({m['seat_travel_min_m']['low']:.3f}-{m['seat_travel_min_m']['high']:.3f}) -> "
              f"{out / 'uncertainty.png'}")
