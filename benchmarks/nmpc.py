"""NMPC benchmark: solve time per pulse and tracking on Ramos 2017's protocol, one line per case.

Run: ``python benchmarks/nmpc.py [--cases none,noise,...] [--mode rti|full] [--horizon-s 0.5]``
(from the repository root). Each case is one ``fesmsk simulate --controller nmpc
--reference-profile ramos2017`` run (1.80 m, 75 kg male, QHG channels, 35 Hz, 500 µs cap,
30 s: 200°/s then 300°/s at 20 s; metric windows t1 = 14–19 s and t2 = 24–29 s), built from
its :class:`~fesmsk.studies.specs.CyclingRun` spec exactly as the command line builds it, with
the default code generation. BLAS is pinned to one thread (the matrices are small: threading
them only adds contention), so the figures are one core's. Cases:

``none`` no disturbance; ``noise`` Ramos's ±5° / ±5°/s sensor noise; ``load`` +2 N·m·s/rad
crank damping; ``fatigue`` Ramos's first-order fatigue (T_f = T_r = 30 s) in the plant only;
``km-30`` / ``km+30`` every muscle's K_m × 0.7 / × 1.3 in the plant only (the model keeps the
nominal K_m; with Coelho 2025's R0 = 5 the calcium term C_N/(K_m + C_N) is ≈ 0.97 either way,
so ±30 % K_m moves the force by ~1 %); ``strength-30`` / ``strength+30`` the plant's FES
strength (every muscle's force scale) × 0.7 / × 1.3, the model's nominal; ``identified``
(:func:`identified_case`): a synthetic subject's identified params.json as the model, its
truth as the plant, 20 rpm for 20 s (baseline: ``--controller pi``); ``abdulla``
(:func:`abdulla_case`): Abdulla 2021's 35 / 45 / 55 rpm on his cycle preset, quadriceps only,
33 Hz (max error against his ±5 rpm claim); ``rowing`` (:func:`rowing_case`): ``fesmsk
simulate --ergometer rowing --controller nmpc`` (1.80 m / 75 kg male, ramos2017_rowing, 24
strokes/min target, 50 Hz, 30 s) beside the re-tuned ATT+OSC (``--controller attractor``, the
same plant and duration), printed as ``BENCHMARK nmpc rowing median_ms= p95_ms= max_ms= misses=
stroke_rate_spm= mean_activation_q= mean_activation_h=`` and ``BASELINE att_osc rowing
stroke_rate_spm= mean_activation_q= mean_activation_h=``; ``rothe``: the undisturbed protocol
with Rothe 2001's encoder chain as the sensor (``--sensor rothe``: the EKF updates with the
10-bit angle every 0.1 s; QHG-PI beside on the same sensor, at its 0.1 s sample time);
``no-preview``: the undisturbed protocol with the reference held at its current value over
the horizon (``--no-nmpc-preview``, the seed controllers' information); ``ocp_lower_bound``
(:func:`ocp_lower_bound_case`): the offline OCP of the NMPC's cost on each 5 s metric window
from the closed-loop run's state, printed as ``BENCHMARK nmpc ocp_lower_bound window=
cost_nmpc= cost_ocp= ratio= tracking_nmpc/ocp= effort_nmpc/ocp= coactivation_nmpc/ocp=
rmse_nmpc/ocp_rad_s= gamma_<group>_nmpc/ocp/qhg-pi= ...``. Printed per case::

    BENCHMARK nmpc <case> median_ms= p95_ms= max_ms= misses= rmse_200_rad_s= rmse_300_rad_s=
        rmse_step_19_24s_rad_s= (over the step's transient) mean_activation= (quadriceps γ
        over t1, Ramos's measure) wall_s=

and, for comparison in the same run, the QHG-PI preset (Ramos's best seed controller on
fesmsk, docs/control.md) on the same case: ``BASELINE qhg-pi <case> rmse_200_rad_s=
rmse_300_rad_s= mean_activation=`` and the ratio of RMSEs.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")      # before numpy is imported
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

CASES = {"none": (), "noise": ("noise=5",), "load": ("load=2",),
         "fatigue": ("fatigue=ramos2017",), "km-30": ("km=0.7",), "km+30": ("km=1.3",),
         "strength-30": ("strength=0.7",), "strength+30": ("strength=1.3",)}


#: cases of the NMPC's own options on the undisturbed protocol: ControllerSpec fields of the
#: NMPC run (and of the QHG-PI baseline: the same sensor)
OPTION_CASES = {"rothe": {"sensor": "rothe"}, "no-preview": {"nmpc_preview": False}}


def ramos_run(law="nmpc", mode="rti", horizon_s=0.5, dist=(), **fields):
    """The Ramos-protocol :class:`~fesmsk.studies.specs.CyclingRun` of the NMPC (or the
    QHG-PI preset), ``fields`` further ControllerSpec fields."""
    from fesmsk.studies.specs import ControllerSpec, CyclingRun, ReferenceSpec, SubjectSpec

    ctrl = (ControllerSpec(law="nmpc", nmpc_mode=mode, horizon_s=horizon_s, **fields)
            if law == "nmpc" else ControllerSpec(preset="qhg-pi", **fields))
    return CyclingRun(subject=SubjectSpec(height_m=1.80, mass_kg=75.0, sex="male"),
                      reference=ReferenceSpec(profile="ramos2017"), controller=ctrl,
                      disturbances=dist).resolved()


#: the 200 → 300°/s step's transient (s): where reading the reference ahead matters (the
#: metric windows start 4 s after the step)
STEP_WINDOW_S = (19.0, 24.0)


def run_case(dist, law="nmpc", mode="rti", horizon_s=0.5, **fields):
    import numpy as np

    from fesmsk.sim import simulate

    run = ramos_run(law, mode, horizon_s, dist, **fields)
    plant, _, program, opts, _ = run.build()
    t0 = time.perf_counter()
    tr = simulate(plant, program, opts)
    wall = time.perf_counter() - t0
    w1, w2 = tr.metrics["windows"][:2]
    step = (tr.t_s >= STEP_WINDOW_S[0]) & (tr.t_s <= STEP_WINDOW_S[1])
    out = {"rmse_200_rad_s": w1["rmse_rad_s"], "rmse_300_rad_s": w2["rmse_rad_s"],
           "rmse_step_rad_s": float(np.sqrt(np.mean(
               (tr.crank_velocity_rad_s[step] - tr.reference_rad_s[step]) ** 2))),
           "mean_activation": w1["mean_activation"].get("quadriceps", float("nan")),
           "wall_s": wall}
    if hasattr(program, "solve_statistics"):
        out.update(program.solve_statistics())
    return out


def ocp_lower_bound_case(mode="rti", horizon_s=0.5, windows_s=((14.0, 19.0), (24.0, 29.0))):
    """The offline OCP of the NMPC's cost on each metric window (:meth:`~fesmsk.control.nmpc.
    NMPCProgram.offline_optimum`): from the closed-loop NMPC run's true state at the window's
    start, the whole reference known, no disturbance, no observer, no delay, one horizon of
    the window's 175 pulses (the 30 s protocol is 1050 pulses × 6 channels: one dense
    condensed QP of 6300 decisions is too big, so the two 5 s metric windows, where the
    effort is measured, are solved). Returns per window the NMPC's realised cost and the
    OCP's (total and parts, the same weights and per-node normalisation), the cadence RMSE
    at the pulse nodes (the OCP's in its own model) and the group γ (Ramos's measure,
    :func:`fesmsk.sim.metrics.group_activation`) over the same pulses for the NMPC, the OCP
    and QHG-PI."""
    import dataclasses
    import types

    import numpy as np

    from fesmsk.sim import simulate
    from fesmsk.sim.metrics import group_activation

    run = ramos_run("nmpc", mode, horizon_s)
    plant, _, prog, opts, _ = run.build()
    h = prog.ts_s
    opts = dataclasses.replace(opts, output_dt_s=h)     # the states at every pulse node
    tr = simulate(plant, prog, opts)
    brun = ramos_run("pi")
    bplant, _, bprog, bopts, _ = brun.build()
    btr = simulate(bplant, bprog, bopts)
    full = 100.0 * run.controller.us_per_percent * 1e-6
    chans = prog.channel_muscles

    def gamma(t, widths):
        pl = types.SimpleNamespace(t_s=np.asarray(t), width_s=np.asarray(widths),
                                   muscles=list(plant.muscles))
        return {g: v["mean"] for g, v in
                group_activation(pl, chans, full, t[0], t[-1]).items()}

    def pulses_at(pl, ti):
        idx = [int(np.argmin(np.abs(pl.t_s - t))) for t in ti]
        assert np.max(np.abs(pl.t_s[idx] - ti)) < 1e-9
        return pl.width_s[idx]

    out = []
    i_w = prog.i_w
    for t0, t1 in windows_s:
        k0, n = round(t0 / h), round((t1 - t0) / h)
        ti = (k0 + np.arange(n + 1)) * h
        idx = [int(np.argmin(np.abs(tr.t_s - t))) for t in ti]
        X = np.array([tr.states[s][idx] for s in plant.state_names])
        w_n = pulses_at(tr.pulses, ti[:-1])
        d_n = prog.decisions_of_widths(w_n)
        ref = prog._ref_nodes(k0, n, True).ravel()
        c_n = prog.window_cost(X, d_n, k0, parts=True)
        c0 = time.perf_counter()
        plan = prog.offline_optimum(X[:, 0], k0, n, d_guess=d_n)
        wall = time.perf_counter() - c0
        Xo = plan.Xs * prog.x_scale[:, None]
        c_o = prog.window_cost(Xo, plan.d, k0, parts=True)
        # the OCP's pulses as the NMPC delivers a decision (ũ under off_below: no pulse)
        w_o = np.array([prog.widths_of(plan.d[:, j]) for j in range(n)])
        out.append({"t0_s": t0, "t1_s": t1, "cost_nmpc": c_n, "cost_ocp": c_o,
                    "rmse_nmpc_rad_s": float(np.sqrt(np.mean((X[i_w, 1:] - ref[1:]) ** 2))),
                    "rmse_ocp_rad_s": float(np.sqrt(np.mean((Xo[i_w, 1:] - ref[1:]) ** 2))),
                    "gamma_nmpc": gamma(ti[:-1], w_n), "gamma_ocp": gamma(ti[:-1], w_o),
                    "gamma_qhg_pi": gamma(ti[:-1], pulses_at(btr.pulses, ti[:-1])),
                    "qps": plan.iterations, "wall_s": wall})
    return out


def identified_case(mode="rti", horizon_s=0.5, rpm=20.0, law="nmpc"):
    """The identified-model-on-truth case: one synthetic subject (seed 7, Coelho 2025 protocol +
    frequency series) identified by ``fesmsk identify``; the plant is its truth
    (:func:`~fesmsk.ocp.identification.synthetic.truth_as_identification`), the NMPC's model
    the identified params.json; constant ``rpm`` for 20 s (the knee-torque subject's range)."""
    import json
    import tempfile
    from pathlib import Path

    from fesmsk.cli import main as cli
    from fesmsk.ocp.identification.synthetic import truth_as_identification
    from fesmsk.sim import simulate
    from fesmsk.studies.specs import (ControllerSpec, CyclingRun, IdentifiedSubject,
                                      ReferenceSpec, SubjectSpec)

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cli(["data", "synth", "--subjects", "1", "--seed", "7", "--out", str(tmp / "data"),
             "--protocol", "coelho2025+frequency"])
        cli(["identify", str(tmp / "data"), "--out", str(tmp / "ident"), "--workers", "0",
             "--no-plot", "--no-progress"])
        params = json.loads((tmp / "ident" / "S001" / "params.json").read_text())
        truth = json.loads((tmp / "data" / "S001" / "truth.json").read_text())
    ctrl = (ControllerSpec(law="nmpc", nmpc_mode=mode, horizon_s=horizon_s,
                           model=IdentifiedSubject(params, "S001/params.json"))
            if law == "nmpc" else ControllerSpec(law="pi"))
    run = CyclingRun(subject=SubjectSpec(identified=IdentifiedSubject(
        truth_as_identification(params, truth), "S001 truth")),
        reference=ReferenceSpec(profile="constant", cadence_rpm=rpm), controller=ctrl,
        duration_s=20.0).resolved()
    plant, _, program, opts, _ = run.build()
    t0 = time.perf_counter()
    tr = simulate(plant, program, opts)
    w = tr.metrics["windows"][0]
    out = {"rmse_rad_s": w["rmse_rad_s"], "wall_s": time.perf_counter() - t0,
           "mean_activation": w["mean_activation"].get("quadriceps", float("nan"))}
    if hasattr(program, "solve_statistics"):
        out.update(program.solve_statistics())
    return out


def abdulla_case(rpm, mode="rti", horizon_s=0.5):
    """Abdulla 2021's protocol: preset abdulla2021_cycle (1.75 m, 70 kg), quadriceps only,
    33 Hz, constant ``rpm`` for 20 s (his Table 4 claim: within ±5 rpm); the flywheel is fixed
    (the NMPC does not drive Abdulla's clutch)."""
    from fesmsk.sim import simulate
    from fesmsk.studies.specs import (ControllerSpec, CycleSpec, CyclingRun, ReferenceSpec,
                                      SubjectSpec)
    run = CyclingRun(subject=SubjectSpec(height_m=1.75, mass_kg=70.0, sex="male"),
                     ergometer=CycleSpec(preset="abdulla2021_cycle"),
                     reference=ReferenceSpec(profile="constant", cadence_rpm=rpm),
                     controller=ControllerSpec(law="nmpc", channels="Q", frequency_hz=33.0,
                                               nmpc_mode=mode, horizon_s=horizon_s),
                     duration_s=20.0).resolved()
    plant, _, program, opts, _ = run.build()
    tr = simulate(plant, program, opts)
    w = tr.metrics["windows"][0]
    return {"mean_rpm": w["mean_rpm"], "max_error_rpm": w["max_error_rpm"],
            **program.solve_statistics()}


def rowing_case(law="nmpc", mode="rti", horizon_s=0.5, duration_s=30.0):
    """One rowing run of the NMPC (or ``law="attractor"``: the re-tuned ATT+OSC default) on
    the nominal subject, built from its :class:`~fesmsk.studies.specs.RowingRun` spec as the
    command line builds it."""
    from fesmsk.studies.specs import RowingControllerSpec, RowingRun, SubjectSpec

    ctrl = (RowingControllerSpec(law="nmpc", nmpc_mode=mode, horizon_s=horizon_s)
            if law == "nmpc" else RowingControllerSpec(law="attractor"))
    run = RowingRun(subject=SubjectSpec(height_m=1.80, mass_kg=75.0, sex="male"),
                    controller=ctrl, duration_s=duration_s)
    t0 = time.perf_counter()
    res = run.run()
    m = res.metrics
    out = {"stroke_rate_spm": m["strokes_per_min"], "strokes": m["strokes"],
           "stalls": m["stalls"], "q": m["mean_activation"]["quadriceps"],
           "h": m["mean_activation"]["hamstrings"], "wall_s": time.perf_counter() - t0}
    if hasattr(res.program, "solve_statistics"):
        out.update(res.program.solve_statistics())
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", default=",".join([*CASES, *OPTION_CASES, "ocp_lower_bound",
                                                "identified", "abdulla", "rowing"]))
    p.add_argument("--mode", choices=("rti", "full"), default="rti")
    p.add_argument("--horizon-s", type=float, default=0.5)
    p.add_argument("--no-baseline", action="store_true", help="skip the QHG-PI runs")
    a = p.parse_args(argv)
    for case in a.cases.split(","):
        if case == "rowing":
            r = rowing_case("nmpc", a.mode, a.horizon_s)
            print(f"BENCHMARK nmpc rowing median_ms={r['median_ms']:.2f} p95_ms={r['p95_ms']:.2f} "
                  f"max_ms={r['max_ms']:.2f} misses={r['budget_misses']} "
                  f"stroke_rate_spm={r['stroke_rate_spm']:.2f} mean_activation_q={r['q']:.3f} "
                  f"mean_activation_h={r['h']:.3f} strokes={r['strokes']} stalls={r['stalls']} "
                  f"mode={a.mode} horizon_s={a.horizon_s:g} wall_s={r['wall_s']:.1f}", flush=True)
            if not a.no_baseline:
                b = rowing_case("attractor")
                print(f"BASELINE att_osc rowing stroke_rate_spm={b['stroke_rate_spm']:.2f} "
                      f"mean_activation_q={b['q']:.3f} mean_activation_h={b['h']:.3f} "
                      f"strokes={b['strokes']} stalls={b['stalls']}", flush=True)
            continue
        if case == "abdulla":
            for rpm in (35.0, 45.0, 55.0):
                r = abdulla_case(rpm, a.mode, a.horizon_s)
                print(f"BENCHMARK nmpc abdulla_{rpm:g}rpm median_ms={r['median_ms']:.2f} "
                      f"p95_ms={r['p95_ms']:.2f} max_ms={r['max_ms']:.2f} "
                      f"misses={r['budget_misses']} mean_rpm={r['mean_rpm']:.2f} "
                      f"max_error_rpm={r['max_error_rpm']:.2f} within_5rpm="
                      f"{'yes' if r['max_error_rpm'] <= 5 else 'no'}", flush=True)
            continue
        if case == "ocp_lower_bound":
            for w in ocp_lower_bound_case(a.mode, a.horizon_s):
                cn, co = w["cost_nmpc"], w["cost_ocp"]
                g = " ".join(f"gamma_{k[0]}_nmpc/ocp/qhg-pi={w['gamma_nmpc'][k]:.3f}/"
                             f"{w['gamma_ocp'][k]:.3f}/{w['gamma_qhg_pi'][k]:.3f}"
                             for k in w["gamma_nmpc"])
                print(f"BENCHMARK nmpc ocp_lower_bound window={w['t0_s']:g}-{w['t1_s']:g}s "
                      f"cost_nmpc={cn['total']:.3f} cost_ocp={co['total']:.3f} "
                      f"ratio={co['total'] / cn['total']:.3f} "
                      f"tracking_nmpc/ocp={cn['cadence'] + cn['terminal']:.3f}/"
                      f"{co['cadence'] + co['terminal']:.3f} "
                      f"effort_nmpc/ocp={cn['effort']:.3f}/{co['effort']:.3f} "
                      f"coactivation_nmpc/ocp={cn['coactivation']:.3f}/{co['coactivation']:.3f} "
                      f"rmse_nmpc/ocp_rad_s={w['rmse_nmpc_rad_s']:.4f}/{w['rmse_ocp_rad_s']:.4f} "
                      f"{g} qps={w['qps']} ocp_wall_s={w['wall_s']:.1f}", flush=True)
            continue
        if case in OPTION_CASES:
            f = OPTION_CASES[case]
            r = run_case((), "nmpc", a.mode, a.horizon_s, **f)
            print(f"BENCHMARK nmpc {case} median_ms={r['median_ms']:.2f} "
                  f"p95_ms={r['p95_ms']:.2f} max_ms={r['max_ms']:.2f} "
                  f"misses={r['budget_misses']} rmse_200_rad_s={r['rmse_200_rad_s']:.4f} "
                  f"rmse_300_rad_s={r['rmse_300_rad_s']:.4f} "
                  f"rmse_step_19_24s_rad_s={r['rmse_step_rad_s']:.4f} "
                  f"mean_activation={r['mean_activation']:.3f} mode={a.mode} "
                  f"horizon_s={a.horizon_s:g} wall_s={r['wall_s']:.1f}", flush=True)
            bf = {k: v for k, v in f.items() if k == "sensor"}
            if not a.no_baseline:
                b = run_case((), "pi", **bf)
                print(f"BASELINE qhg-pi {case} rmse_200_rad_s={b['rmse_200_rad_s']:.4f} "
                      f"rmse_300_rad_s={b['rmse_300_rad_s']:.4f} "
                      f"rmse_step_19_24s_rad_s={b['rmse_step_rad_s']:.4f} "
                      f"mean_activation={b['mean_activation']:.3f}  ratio nmpc/qhg-pi RMSE "
                      f"200: {r['rmse_200_rad_s'] / b['rmse_200_rad_s']:.2f}, 300: "
                      f"{r['rmse_300_rad_s'] / b['rmse_300_rad_s']:.2f}", flush=True)
            continue
        if case == "identified":
            r = identified_case(a.mode, a.horizon_s)
            print(f"BENCHMARK nmpc identified-on-truth median_ms={r['median_ms']:.2f} "
                  f"p95_ms={r['p95_ms']:.2f} max_ms={r['max_ms']:.2f} "
                  f"misses={r['budget_misses']} rmse_20rpm_rad_s={r['rmse_rad_s']:.4f} "
                  f"mean_activation={r['mean_activation']:.3f} mode={a.mode} "
                  f"wall_s={r['wall_s']:.1f}", flush=True)
            if not a.no_baseline:
                b = identified_case(rpm=20.0, law="pi")
                print(f"BASELINE pi identified-on-truth rmse_20rpm_rad_s={b['rmse_rad_s']:.4f} "
                      f"mean_activation={b['mean_activation']:.3f}  ratio nmpc/pi RMSE "
                      f"{r['rmse_rad_s'] / b['rmse_rad_s']:.2f}", flush=True)
            continue
        dist = CASES[case]
        r = run_case(dist, "nmpc", a.mode, a.horizon_s)
        print(f"BENCHMARK nmpc {case} median_ms={r['median_ms']:.2f} p95_ms={r['p95_ms']:.2f} "
              f"max_ms={r['max_ms']:.2f} misses={r['budget_misses']} "
              f"rmse_200_rad_s={r['rmse_200_rad_s']:.4f} rmse_300_rad_s={r['rmse_300_rad_s']:.4f} "
              f"rmse_step_19_24s_rad_s={r['rmse_step_rad_s']:.4f} "
              f"mean_activation={r['mean_activation']:.3f} iterations={r['mean_iterations']:.1f} "
              f"mode={a.mode} horizon_s={a.horizon_s:g} wall_s={r['wall_s']:.1f}", flush=True)
        if not a.no_baseline:
            b = run_case(dist, "pi")
            print(f"BASELINE qhg-pi {case} rmse_200_rad_s={b['rmse_200_rad_s']:.4f} "
                  f"rmse_300_rad_s={b['rmse_300_rad_s']:.4f} "
                  f"mean_activation={b['mean_activation']:.3f}  ratio nmpc/qhg-pi RMSE "
                  f"200: {r['rmse_200_rad_s'] / b['rmse_200_rad_s']:.2f}, 300: "
                  f"{r['rmse_300_rad_s'] / b['rmse_300_rad_s']:.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
