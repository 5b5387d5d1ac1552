"""``fesmsk simulate --ergometer rowing``: an FES-rowing run (Ramos 2017 ch. 6) and its files."""

from __future__ import annotations

from fesmsk._commands._args import number

ROWING_ONLY = ("constant", "pd", "attractor")


def summary_blocks(plant, subject, preset, args) -> dict:
    """summary.json's ``subject``, ``ergometer`` and ``geometry`` blocks of a rowing run (what
    `fesmsk view` rebuilds the rower from)."""
    g = plant.spec.geometry
    return {"subject": {"height_m": subject.height_m, "mass_kg": subject.mass_kg,
                        "sex": subject.sex, "table": subject.table,
                        "segment_lengths_m": dict(subject.segment_lengths_m),
                        "muscles": list(plant.muscles), "passive": plant.spec.passive,
                        "actuation": plant.spec.actuation,
                        "params": getattr(args, "params", None)},
            "ergometer": "rowing",
            "geometry": {"kind": "rowing", "preset": preset,
                         "fit_stretcher": bool(getattr(args, "fit_stretcher", False)), **{
                             k: getattr(g, k) for k in (
                                 "hip_height_m", "seat_min_m", "seat_max_m", "rail_slope_rad",
                                 "foot_angle_rad", "trunk_rad", "trunk_rad_per_m",
                                 "trunk_rad_per_m2", "knee_extension_limit_deg",
                                 "handle_height_m", "seat_mass_kg", "handle_mass_kg", "name",
                                 "source")},
                         "chain": dict(plant.spec.chain.__dict__),
                         "constants": dict(plant.constants)}}


def _plant(make, args):
    """``make()`` (a rowing plant), an infeasible fit of the preset naming --fit-stretcher."""
    from fesmsk.errors import InfeasibleError  # noqa: PLC0415

    try:
        return make()
    except InfeasibleError as exc:
        if args.fit_stretcher:
            raise
        raise InfeasibleError(exc.field, exc.value, f"{exc.allowed} (the preset's stops are "
                              "set for a 1.80 m rower: try --fit-stretcher)", exc.where) from None


def _fatigue(args):
    """Ramos 2017's first-order fatigue (eq. 4.2-4.3, T_f = T_r = 30 s) with ``--fatigue``."""
    if not getattr(args, "fatigue", False):
        return None
    from fesmsk.muscles.activation.fatigue import RAMOS2017  # noqa: PLC0415
    return RAMOS2017


def add_rowing_args(p) -> None:
    r = p.add_argument_group("rowing (--ergometer rowing)")
    r.add_argument("--activation", type=number(0.0, 1.0), default=0.5,
                   help="constant controller's activation in [0, 1] (Ramos 2017: 0.25, 0.50, "
                        "0.75; default 0.5); the PD controller's hold level")
    r.add_argument("--stroke-rate-spm", type=number(1.0, 60.0, "strokes/min"), default=None,
                   help="target stroke rate: constant/pd: the Catch waits until 60/rate s "
                        "after the last Drive started (default: no pacing); attractor: the "
                        "Hopf frequency ω_ref = 2π rate/60 (default Table 6.3's)")
    r.add_argument("--attractor-variant", choices=("att", "att_amp", "att_osc", "att_osc_amp"),
                   default="att", help="attractor controller (Ramos 2017 sec. 6.2.2-6.2.4): "
                   "att (eq. 6.9), att_amp (+ amplitude control eq. 6.10), att_osc (coupled "
                   "oscillators eq. 6.13-6.14), att_osc_amp; Table 6.3 parameters")
    r.add_argument("--fit-stretcher", action="store_true",
                   help="move the foot stretcher for this subject: the catch at Ramos's knee "
                        "flexion 113.5 deg, the stops' distance kept (the presets' stops are "
                        "set for a 1.80 m rower)")
    r.add_argument("--attractor-gains", choices=("ramos2017", "fesmsk"), default="ramos2017",
                   help="attractor parameters: ramos2017 = Table 6.3 (GA-tuned on Ramos's "
                        "OpenSim model), fesmsk = Table 6.3 re-tuned by GA on fesmsk's plant "
                        "(att and att_osc only; docs/rowing.md)")
    r.add_argument("--arm-peak-force-n", type=number(0.0, 2000.0, "N"), default=150.0,
                   help="peak of the voluntary half-sine arm pull (N, default 150)")
    r.add_argument("--arm-pull-s", type=number(0.05, 10.0, "s"), default=0.6,
                   help="duration of the arm pull (s, default 0.6)")


def run(args) -> int:
    from fesmsk._commands._plant import _subject
    from fesmsk.control.rowing_loop import ArmPullProfile
    from fesmsk.errors import InputError, check_range
    from fesmsk.io.atomic import write_csv, write_json
    from fesmsk.io.opensim import write_mot
    from fesmsk.io.outset import OutputSet
    from fesmsk.studies.rowing import rowing_columns, rowing_plant, rowing_program, run_rowing
    from fesmsk.viz.rowing_plots import plot_rowing

    if args.controller not in ("constant", "pd", "fuzzy", "attractor"):
        raise InputError("--controller", args.controller, "for rowing one of constant, pd, "
                         "fuzzy, attractor")
    duration = check_range("duration_s", 10.0 if args.duration_s is None else args.duration_s,
                           0.1, 3600.0, "s")
    check_range("activation", args.activation, 0.0, 1.0)
    outs = OutputSet(args.out, "simulate").begin()   # checked and locked before the run
    subject, ident, _ = _subject(args)
    preset = args.preset or "ramos2017_rowing"
    fes = 1.0 if args.fes_strength is None else args.fes_strength
    plant = _plant(lambda: rowing_plant(subject, preset=preset, fes_strength=fes,
                                        passive=args.passive, params=ident,
                                        fatigue=_fatigue(args),
                                        fit_stretcher=args.fit_stretcher), args)
    arm = ArmPullProfile(peak_force_N=args.arm_peak_force_n, duration_s=args.arm_pull_s)
    extra = {"hold_level": args.activation} if args.controller in ("pd", "fuzzy") else {}
    kind, rate = args.controller, args.stroke_rate_spm
    if kind == "attractor":
        import dataclasses
        import math

        from fesmsk.control.rowing_attractor import FESMSK_RETUNED, RAMOS2017_TABLE_6_3
        kind = args.attractor_variant
        table = RAMOS2017_TABLE_6_3
        if args.attractor_gains == "fesmsk":
            if kind not in FESMSK_RETUNED:
                raise InputError("--attractor-gains", "fesmsk", f"re-tuned for "
                                 f"{', '.join(FESMSK_RETUNED)} only, not {kind}")
            table = FESMSK_RETUNED
        extra["params"] = table[kind]
        if rate is not None:
            w = 2 * math.pi * check_range("stroke_rate_spm", rate, 1.0, 60.0, "strokes/min") / 60
            extra["params"] = dataclasses.replace(table[kind], omega_ref_rad_s=w)
        rate = None
    program = rowing_program(plant, kind, activation=args.activation,
                             stroke_rate_spm=rate, arm=arm, **extra)
    traj = run_rowing(plant, program, duration, max_step_s=args.max_step_s,
                      progress=not args.no_progress)
    cols = rowing_columns(traj, program)
    out = outs.tmp
    write_csv(out / "trajectory.csv", columns=cols)
    q = traj.outputs["joint_angles_rad"]
    names = list(traj.joint_names)
    ang = {n: q[:, j] for j, n in enumerate(names)}
    write_mot(out / "motion.mot", traj.t_s, {**ang, "handle_slide": traj.states["handle"]},
              angular=[n for n in names if n != "seat_slide"], name="fesmsk_simulate_rowing")
    summary = {**summary_blocks(plant, subject, preset, args),
               "program": program.describe(),
               "stimulation": {"frequency_hz": program.stimulator.frequency_hz,
                               "fes_strength": plant.spec.fes_strength,
                               "muscle_scale": dict(plant.spec.muscle_scale),
                               "ts_s": program.ts_s},
               "metrics": traj.metrics}
    write_json(out / "summary.json", summary)
    plot_rowing(cols, traj.metrics, out / "simulation.png",
                title=f"FES rowing, {kind}"
                      + (f" {args.activation:g}" if args.controller == "constant" else ""))
    out = outs.commit()
    png = out / "simulation.png"
    m = traj.metrics
    print(f"{m['strokes_per_min']:.2f} strokes/min ({m['strokes']} drives), max seat velocity "
          f"{m['max_seat_velocity_m_s']:.3f} m/s, seat travel {m['seat_travel_m']:.3f} m, "
          f"handle travel {m['handle_travel_m']:.3f} m, efficiency {m['efficiency_pct']:.2f} %")
    print(f"wrote {out / 'trajectory.csv'}, {out / 'summary.json'}, {out / 'motion.mot'}, {png}")
    return 0


def add_rowing_optimise_args(p) -> None:
    r = p.add_argument_group("rowing stroke OCP (--ergometer rowing)")
    r.add_argument("--stroke-rate-spm", type=number(5.0, 40.0, "strokes/min"), default=24.0,
                   help="target stroke rate (strokes/min, default 24): the periodic stroke "
                        "lasts 60/rate s, rounded to whole pulse intervals")
    r.add_argument("--seat-travel-m", type=number(0.05, 0.5, "m"), default=0.30,
                   help="target seat travel per stroke (m, default 0.30)")
    r.add_argument("--stim-frequency-hz", type=number(10.0, 100.0, "Hz"), default=50.0,
                   help="rowing stimulation frequency (Hz, default 50; one amplitude per "
                        "pulse and muscle)")
    r.add_argument("--catch-offset-m", type=number(0.0, 0.3, "m"), default=0.02,
                   help="the stroke's catch behind the front rail stop (m, default 0.02): "
                        "where on the rail the target stroke lies")
    r.add_argument("--fit-stretcher", action="store_true",
                   help="move the foot stretcher for this subject: the catch at Ramos's knee "
                        "flexion 113.5 deg, the stops' distance kept (the presets' stops are "
                        "set for a 1.80 m rower)")
    r.add_argument("--fatigue", action="store_true",
                   help="Ramos 2017 first-order muscle fatigue (eq. 4.2-4.3, T_f = T_r = 30 s): "
                        "periodic fatigue states, their mean square in the objective")
    r.add_argument("--arm-weight", type=number(0.0, 1e3), default=10.0,
                   help="weight of the voluntary arm effort (default 10: the stimulated legs "
                        "row; lower lets the arms pull)")


def optimise_columns(plant, f, sol, duration_s: float) -> dict:
    """Table columns of the optimal stroke repeated over ``duration_s`` (the stroke is
    periodic, so stroke j is the optimum shifted by j T; work states accumulate)."""
    import numpy as np

    from fesmsk.control.rowing_stroke import stroke_angle_rad
    from fesmsk.ocp.predictive.rowing import WORK, group_activation

    N, h = f.n_intervals, f.interval_s
    n_str = int(np.ceil(duration_s / f.duration_s - 1e-9))
    k = np.arange(n_str * N + 1)
    k = k[k * h <= duration_s + 1e-9]
    node = np.where((k % N == 0) & (k > 0), N, k % N)      # node index within the stroke
    node[0] = 0
    stroke = np.minimum((k - 1) // N, n_str - 1)
    stroke[0] = 0
    t = k * h
    st, o = sol.states, sol.outputs
    ref = np.asarray(f.meta["seat_reference_m"])
    seat, seat_dot = st["seat"][node], st["seat_dot"][node]
    out = {"time_s": t, "stroke": stroke + 1, "seat_m": seat, "seat_reference_m": ref[node],
           "seat_velocity_m_s": seat_dot, "handle_m": st["handle"][node],
           "handle_velocity_m_s": st["handle_dot"][node],
           "flywheel_rad_s": st["flywheel_dot"][node],
           "stroke_angle_deg": np.degrees(stroke_angle_rad(
               seat, seat_dot, float(st["seat"].min()), float(st["seat"].max()))),
           "state": np.where(seat_dot >= 0.0, "drive", "recovery")}
    ki = np.minimum(node, N - 1)                  # the interval a node starts (the last: N-1)
    out["arm_force_N"] = sol.controls["arm_force_N"][ki]
    for name in ("arm_tension_N", "chain_tension_N", "seat_force_muscles_N",
                 "seat_force_passive_N", "seat_force_stops_N", "flywheel_power_W"):
        out[name] = np.asarray(o[name])[node]
    for w in WORK:
        step = st[w][-1] - st[w][0]
        out[w] = st[w][node] + step * stroke
    act = np.asarray(o["activation"])
    for g, a in group_activation(plant, act).items():
        out[f"{g}_activation_cmd"] = a.mean(axis=1)[node]
    q = np.asarray(o["joint_angles_rad"])
    for j, n in enumerate(plant.joint_names):
        out[f"{n}_m" if n == "seat_slide" else f"{n}_deg"] = (
            q[node, j] if n == "seat_slide" else np.degrees(q[node, j]))
    widths = plant.widths_of_controls(sol.U[:, :len(plant.muscles)])
    for i, m in enumerate(plant.muscles):
        out[f"{m}_amplitude"] = sol.controls[f"amplitude_{m}"][ki]
        out[f"{m}_pulse_width_us"] = 1e6 * widths[ki, i]
        out[f"{m}_force_N"] = st[f"F_{m}"][node]
        out[f"{m}_activation"] = act[node, i]
        if f"fatigue_{m}" in st:                 # periodic, so the node index repeats
            out[f"{m}_fatigue"] = st[f"fatigue_{m}"][node]
    return out


def run_optimise(args) -> int:
    """``fesmsk optimise --ergometer rowing``: the periodic-stroke OCP and its files (a failed
    IPOPT solve raises SolverError before anything is written: exit 2)."""
    import numpy as np

    from fesmsk._commands._plant import _subject
    from fesmsk.errors import check_range
    from fesmsk.io.atomic import write_csv, write_json
    from fesmsk.io.opensim import write_mot
    from fesmsk.io.outset import OutputSet
    from fesmsk.ocp.predictive.rowing import (OCP_SMOOTHING, replay_stroke, solve_stroke,
                                              stroke_ocp_plant)
    from fesmsk.viz.rowing_plots import plot_rowing

    check_range("max_iter", args.max_iter, 1, 100000)
    check_range("stroke_rate_spm", args.stroke_rate_spm, 5.0, 40.0, "strokes/min")
    period = 60.0 / args.stroke_rate_spm
    duration = check_range("duration_s", args.duration_s, period - 0.5 / args.stim_frequency_hz,
                           3600.0, "s (at least one stroke)")
    outs = OutputSet(args.out, "optimise").begin()   # checked and locked before the solve
    subject, ident, _ = _subject(args)
    preset = getattr(args, "preset", None) or "ramos2017_rowing"
    fes = 1.0 if getattr(args, "fes_strength", None) is None else args.fes_strength
    plant = _plant(lambda: stroke_ocp_plant(
        subject, preset=preset, fes_strength=fes,
        passive=getattr(args, "passive", None) or "silder2007", params=ident,
        fatigue=_fatigue(args), fit_stretcher=args.fit_stretcher), args)
    res = solve_stroke(plant, args.stroke_rate_spm, args.seat_travel_m,
                       frequency_hz=args.stim_frequency_hz, max_iter=args.max_iter,
                       catch_offset_m=args.catch_offset_m,
                       weights={"arm": args.arm_weight},
                       progress=not args.no_progress)        # SolverError -> exit 2
    f, sol, m = res.formulation, res.solution, res.metrics
    rep = replay_stroke(plant, f, sol, strokes=1)
    dev = {f"max_abs_{n}": float(np.max(np.abs(rep.states[n] - sol.states[n])))
           for n in ("seat", "seat_dot", "handle", "flywheel_dot")}
    cols = optimise_columns(plant, f, sol, duration)
    out = outs.tmp
    write_csv(out / "trajectory.csv", columns=cols)
    names = list(plant.joint_names)
    q = np.asarray(sol.outputs["joint_angles_rad"])
    N = f.n_intervals
    node = [int(round(t / f.interval_s)) for t in cols["time_s"]]
    node = [0 if j == 0 else (N if j % N == 0 else j % N) for j in node]
    ang = {n: q[node, j] for j, n in enumerate(names)}
    write_mot(out / "motion.mot", cols["time_s"], {**ang, "handle_slide": cols["handle_m"]},
              angular=[n for n in names if n != "seat_slide"], name="fesmsk_optimise_rowing")
    handle = sol.states["handle"]
    pm = {"strokes_per_min": m["achieved"]["stroke_rate_spm"],
          "max_seat_velocity_m_s": m["max_seat_velocity_m_s"],
          "seat_travel_m": m["achieved"]["seat_travel_m"],
          "handle_travel_m": float(handle.max() - handle.min())}
    summ = {**summary_blocks(plant, subject, preset, args), "problem": "periodic stroke OCP",
            "ipopt_status": sol.status, "iterations": sol.iterations,
            "method": sol.method, "objective": sol.objective, "cost_terms": sol.cost_terms,
            "formulation_s": res.formulation_s, "build_s": res.build_s, "solve_s": res.solve_s,
            "preset": preset, "fatigue": bool(getattr(args, "fatigue", False)),
            "ocp_smoothing": dict(OCP_SMOOTHING),
            "frequency_hz": f.meta["frequency_hz"], "weights": f.meta["weights"],
            "duration_s": duration, "strokes_written": int(max(cols["stroke"])),
            "targets": {**m["targets"], **{f"{k}_achieved": v for k, v in
                                           m["achieved"].items()},
                        "errors_rel": m["errors_rel"], "tolerances_rel": m["tolerances_rel"],
                        "target_met": m["target_met"]},
            "metrics": {k: v for k, v in m.items()
                        if k not in ("targets", "achieved", "errors_rel", "tolerances_rel",
                                     "target_met")} | {"handle_travel_m": pm["handle_travel_m"]},
            "forward_replay": {"what": "optimal pulses and arm force replayed by fesmsk.sim."
                                       "simulate (RK4 <= 0.5 ms, calcium from zero) from x(0)",
                               **dev}}
    write_json(out / "summary.json", summ)
    plot_rowing(cols, pm, out / "optimal.png", title=f"FES rowing, optimal stroke ({sol.status})")
    out = outs.commit()
    png = out / "optimal.png"
    a = m["mean_activation"]
    print(f"{sol.status}: {sol.iterations} iterations, build {res.build_s:.1f} s, solve "
          f"{res.solve_s:.1f} s; {m['achieved']['stroke_rate_spm']:.2f} strokes/min, seat "
          f"travel {m['achieved']['seat_travel_m']:.3f} m (target {args.seat_travel_m:g}), "
          f"mean activation Q {a['quadriceps']:.3f} / H {a['hamstrings']:.3f} -> {out}")
    if not m["target_met"]:
        print(f"warning: target missed beyond tolerance (travel "
              f"{100 * m['errors_rel']['seat_travel']:+.1f} %, period "
              f"{100 * m['errors_rel']['period']:+.1f} %)")
    print(f"wrote {out / 'trajectory.csv'}, {out / 'summary.json'}, {out / 'motion.mot'}, {png}")
    return 0
