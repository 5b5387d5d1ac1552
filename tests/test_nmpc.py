"""Model-predictive stimulation (fesmsk.control.nmpc): each layer against an independent value.

- the receding-horizon SQP on a linear plant against the discrete LQR gain of scipy's Riccati
  solver (analytic RK4 transition matrices);
- the prediction model (the OCP's interval, 1 RK4 substep per pulse) against the event-driven
  simulator (0.5 ms RK4, its own calcium bookkeeping);
- the full-mode solution against IPOPT (exact Hessian) on the predictive OCP of the same horizon;
- the EKF from a wrong initial state against the simulated truth;
- a forced budget miss: the pulse comes from the shifted previous plan;
- ``fesmsk simulate --controller nmpc`` end to end (summary's nmpc block, target met).
"""

from __future__ import annotations

import dataclasses
import json
import math

import casadi as ca
import numpy as np
import pytest
import scipy.linalg as sl

from fesmsk.control.nmpc import (CrankEKF, IntervalModel, LeastSquaresCost, NMPCOptions,
                                 NMPCProgram, ObserverTuning, RecedingHorizon)
from fesmsk.plants.plant import Plant

H = 1.0 / 35.0
CHANNELS = tuple(f"{c}_{s}" for s in ("r", "l") for c in ("quadriceps", "hamstrings", "gluteals"))


@pytest.fixture(scope="module")
def ramos():
    """(plant, program-free run parts) of the Ramos protocol subject (1.80 m, 75 kg)."""
    from fesmsk.studies.specs import ControllerSpec, CyclingRun, ReferenceSpec, SubjectSpec
    run = CyclingRun(subject=SubjectSpec(height_m=1.80, mass_kg=75.0, sex="male"),
                     reference=ReferenceSpec(profile="ramos2017"),
                     controller=ControllerSpec(preset="qhg-pi")).resolved()
    plant, _, prog, opts, _ = run.build()
    return plant, prog.reference, opts


def _toy_plant(A, B):
    x, u, d, s = ca.SX.sym("x", 2), ca.SX.sym("u", 1), ca.SX.sym("d", 0), ca.SX.sym("s")
    xd, p = ca.SX.sym("xd", 2), ca.SX.sym("p", 1)
    f = ca.mtimes(ca.DM(A), x) + ca.mtimes(ca.DM(B), u)
    fns = {"ode": ca.Function("ode", [x, u, d, s], [f], ["x", "u", "d", "s"], ["xdot"]),
           "residual": ca.Function("residual", [x, xd, u, d, s], [xd - f]),
           "input": ca.Function("input", [x, p], [p]),
           "outputs": ca.Function("outputs", [x, u, d, s], [x[0]])}
    return Plant("toy_linear", None, ("crank", "crank_dot"), ("u",), ("p",), (), ("y",), fns,
                 np.array([-1e3]), np.array([1e3]))


def test_unconstrained_nmpc_equals_discrete_lqr():
    """x' = A x + B u, cost Σ x'Qx + u'Ru + x_N'P x_N with P the DARE solution: the first
    control of the horizon problem is −K x0 for any horizon (Bellman); K from scipy's Riccati
    solver on the exact RK4 transition (I + hA + … + (hA)⁴/24, constant input)."""
    A = np.array([[0.0, 1.0], [-2.0, -0.5]])
    B = np.array([[0.0], [1.5]])
    h, N = 0.05, 12
    plant = _toy_plant(A, B)
    m = IntervalModel(plant, N, h, codegen="off")
    hA = h * A
    I2 = np.eye(2)
    Ad = I2 + hA + hA @ hA / 2 + hA @ hA @ hA / 6 + hA @ hA @ hA @ hA / 24
    Bd = (h * I2 + h * hA / 2 + h * hA @ hA / 6 + h * hA @ hA @ hA / 24) @ B
    Q, R = np.diag([3.0, 0.7]), np.array([[0.2]])
    P = sl.solve_discrete_are(Ad, Bd, Q, R)
    K = np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    Lq, Lr, Lp = (np.linalg.cholesky(M).T for M in (Q, R, P))

    def residual(X, U, D, ref):
        return math.sqrt(2.0) * ca.vertcat(*[ca.mtimes(ca.DM(Lq), X[:, k]) for k in range(N)],
                                           *[ca.mtimes(ca.DM(Lr), U[:, k]) for k in range(N)],
                                           ca.mtimes(ca.DM(Lp), X[:, N]))

    cost = LeastSquaresCost(residual, 2, 1, N, 1, np.ones(2), np.eye(1))
    for solver in ("daqp", "qrqp"):
        rh = RecedingHorizon(m, cost, np.eye(1), -1e3, 1e3, qp_solver=solver)
        for x0 in (np.array([0.7, -0.4]), np.array([-1.2, 2.0])):
            plan = rh.solve(rh.initial_plan(x0, 0, np.zeros(1)), x0, np.zeros((1, N + 1)))
            assert plan.d[0, 0] == pytest.approx(-(K @ x0)[0], rel=1e-6, abs=1e-9)


def test_prediction_model_matches_the_simulator(ramos):
    """18 pulses (0.51 s) of a fixed pattern from a rolling start: the model's one-RK4-substep
    intervals against the simulator (0.5 ms RK4, exact calcium between its own events)."""
    from fesmsk.control.stimulation import PulseReplay
    from fesmsk.ocp.predictive.cycling import state_bounds
    from fesmsk.sim import SimulationOptions, simulate

    plant, _, _ = ramos
    N = 18
    _, _, sc = state_bounds(plant, 1.0, 20.0)
    m = IntervalModel(plant, N, H, sc, codegen="off")
    rng = np.random.default_rng(3)
    widths = rng.uniform(150e-6, 450e-6, (N, len(plant.muscles)))
    x0 = plant.initial_state(0.3, 4.0)
    tr = simulate(plant, PulseReplay(np.arange(N) * H, widths),
                  SimulationOptions(duration_s=N * H, initial_q=0.3,
                                    initial_qdot=4.0, output_dt_s=H))
    xs = x0 / sc
    rho = plant.controls_of_widths(widths)
    for k in range(N):
        xs, *_ = m.step(xs, rho[k], k)
    x = xs * sc
    i_w = plant.state_index("crank_dot")
    assert abs(x[i_w] - tr.crank_velocity_rad_s[-1]) < 2e-3
    assert abs(x[plant.state_index("crank")] - tr.crank_rad[-1]) < 1e-3
    F_sim = np.array([tr.states[f"F_{mu}"][-1] for mu in plant.muscles])
    F_mod = np.array([x[plant.state_index(f"F_{mu}")] for mu in plant.muscles])
    assert np.max(np.abs(F_mod - F_sim)) < 1e-6 * max(1.0, np.max(F_sim))


def test_full_mode_equals_the_ipopt_ocp_of_the_same_horizon(ramos):
    """Coelho 2025's cost (eq. 7: cadence over nodes 0…N−1, effort on widths normalised to
    86–1200 µs, right/left co-activation) on 10 pulses from a rolling start: the Gauss–Newton
    SQP iterated to convergence reproduces IPOPT's exact-Hessian optimum of the predictive
    OCP (same transcription: multiple shooting, 1 RK4 substep)."""
    from fesmsk.ocp.predictive import MultipleShooting
    from fesmsk.ocp.predictive.cycling import COELHO2025_WEIGHTS, build_problem, state_bounds
    from fesmsk.ocp.predictive.solve import solve

    plant, _, _ = ramos
    N, target = 10, 4.4
    f = build_problem(plant, N, cadence_rad_s=target, pulse_width_bounds_us=(86.0, 500.0))
    sol = solve(f, MultipleShooting(n_substeps=1, grading=1.0), codegen="off")
    _, _, sc = state_bounds(plant, 1.0, 20.0)
    m = IntervalModel(plant, N, H, sc, codegen="off")
    w = COELHO2025_WEIGHTS
    i_w = plant.state_index("crank_dot")
    nm = len(plant.muscles)
    pairs = [(i, plant.muscles.index(mu[:-2] + "_l")) for i, mu in enumerate(plant.muscles)
             if mu.endswith("_r")]
    lo, hi = 86e-6, 500e-6

    def residual(X, P, D, ref):
        un = (plant.functions["pulse_width"](P) - lo) / (hi - lo)
        co = ca.vertcat(*[ca.vec(un[a, :] * un[b, :]) for a, b in pairs])
        return ca.vertcat(math.sqrt(2 * w["cadence"] / N) * (X[i_w, :N] - target).T,
                          math.sqrt(2 * w["effort"] / (N * nm)) * ca.vec(un),
                          math.sqrt(2 * w["coactivation"] / (N * len(pairs))) * co)

    cost = LeastSquaresCost(residual, plant.nx, nm, N, 1, sc, np.eye(nm))
    rh = RecedingHorizon(m, cost, np.eye(nm), f.u_lower, f.u_upper)
    xs0 = f.x_guess[0] / sc
    xs0[i_w] = target / sc[i_w]
    plan = rh.solve(rh.initial_plan(xs0, 0, f.u_guess[0]), xs0, np.zeros((1, N + 1)),
                    iterations=200, tol=1e-10)
    assert plan.step_norm < 1e-8
    np.testing.assert_allclose(plan.d.T, sol.U, atol=2e-4)
    assert rh.cost_of(plan, np.zeros((1, N + 1))) == pytest.approx(
        sol.objective, rel=1e-5)


def test_observer_converges_from_a_wrong_initial_state(ramos):
    """EKF started 0.5 rad/s and 30 % of F_ref off on every force, fed the simulated crank
    at each pulse of a fixed pattern: after 1.5 s the estimates follow the truth."""
    from fesmsk.control.stimulation import PulseReplay
    from fesmsk.ocp.predictive.cycling import state_bounds
    from fesmsk.sim import SimulationOptions, simulate

    plant, _, _ = ramos
    n = 70
    _, _, sc = state_bounds(plant, 1.0, 20.0)
    m = IntervalModel(plant, 1, H, sc, codegen="off")
    rng = np.random.default_rng(5)
    widths = rng.uniform(130e-6, 400e-6, (n, len(plant.muscles)))
    tr = simulate(plant, PulseReplay(np.arange(n) * H, widths),
                  SimulationOptions(duration_s=(n - 1) * H, initial_qdot=4.0,
                                    output_dt_s=H))
    forces = [plant.state_index(f"F_{mu}") for mu in plant.muscles]
    ekf = CrankEKF(m, plant.state_index("crank"), plant.state_index("crank_dot"), forces,
                   plant.reference_force_N, ObserverTuning())
    x0 = plant.initial_state(0.0, 4.5)
    x0[forces] = 0.3 * np.asarray(plant.reference_force_N)
    ekf.reset(x0 / sc)
    rho = plant.controls_of_widths(widths)
    for k in range(n):
        if k:
            ekf.update(tr.crank_rad[k] % (2 * math.pi), tr.crank_velocity_rad_s[k])
        if k == n - 1:
            break
        ekf.predict(rho[k], k)
    est = ekf.state
    F_true = np.array([tr.states[f"F_{mu}"][-1] for mu in plant.muscles])
    assert abs(est[plant.state_index("crank_dot")] - tr.crank_velocity_rad_s[-1]) < 0.01
    assert np.max(np.abs(est[forces] - F_true)) < 0.02 * max(plant.reference_force_N)
    assert abs(ekf.a) < 0.5            # no load disturbance in the truth


def test_a_missed_budget_applies_the_shifted_plan(ramos):
    """budget_s = 0: every solve is discarded, so the pulses are the start-up plan's, shifted
    one pulse per sample (and its last decision repeated past the horizon)."""
    from fesmsk.control.sensors import IdealSensor
    from fesmsk.control.stimulator import Stimulator

    plant, ref, _ = ramos
    prog = NMPCProgram(plant, CHANNELS, IdealSensor(H), Stimulator(), ref,
                       NMPCOptions(horizon_s=0.2, budget_s=0.0, codegen="off"))
    prog.reset(0.0, ref(0.0))
    start = prog.plan.d.copy()
    x = plant.initial_state(0.0, ref(0.0))
    got = []
    for k in range(start.shape[1] + 2):
        prog.sample(k * H, x[0] + k * H * ref(0.0), ref(0.0))
        got.append(prog.d_now.copy())
    expect = np.hstack([start, start[:, -1:], start[:, -1:]]).T
    np.testing.assert_array_equal(np.array(got), expect)
    st = prog.solve_statistics()
    assert st["budget_misses"] == st["solves"] == len(got)


def test_simulate_nmpc_cli(tmp_path):
    """``fesmsk simulate --controller nmpc`` (docs/control.md, shortened): target met, the
    summary's nmpc block (one solve per pulse, t = 0 … 2 s), the figure, the spec."""
    from fesmsk.cli import main

    out = tmp_path / "nmpc"
    assert main(["simulate", "--height-m", "1.8", "--mass-kg", "75", "--sex", "male",
                 "--controller", "nmpc", "--horizon-s", "0.2", "--cadence-rpm", "40",
                 "--duration-s", "2", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["controller"]["kind"] == "nmpc"
    assert s["targets"]["target_met"]
    assert s["metrics"]["rmse_rad_s"] < 0.05
    assert s["nmpc"]["solves"] == 71 and s["nmpc"]["qp_failures"] == 0
    assert (out / "simulation.png").stat().st_size > 10_000
    spec = json.loads((out / "spec.json").read_text())
    assert spec["spec"]["controller"]["law"] == "nmpc"


def test_nmpc_spec_errors_name_the_field():
    from fesmsk.errors import InputError
    from fesmsk.studies.specs import ControllerSpec, check_disturbances
    with pytest.raises(InputError, match="horizon_s"):
        ControllerSpec(law="nmpc", horizon_s=0.0)
    with pytest.raises(InputError, match="km"):
        check_disturbances(["km=9"])
    with pytest.raises(InputError, match="mode"):
        NMPCOptions(mode="sqp")
    assert dataclasses.replace(NMPCOptions(), mode="full").mode == "full"


def test_truth_as_identification_builds_the_true_subject(identified, tmp_path):
    """The identified-model-on-truth case's plant: a synthetic subject's truth in params.json
    form (here laid on the layout of the example subject's identification: the same protocol,
    knee angles 70-120°) is accepted by the identification checks and carries the truth.json
    values (τ1, τ2, K_m; a(θ) through the true values at the protocol's knee angles)."""
    from fesmsk.cli import main
    from fesmsk.ocp.identification.synthetic import truth_as_identification
    from fesmsk.studies.specs import IdentifiedSubject

    assert main(["data", "synth", "--subjects", "1", "--seed", "7", "--out",
                 str(tmp_path / "d")]) == 0
    params = json.loads(identified[1].read_text())
    truth = json.loads((tmp_path / "d" / "S001" / "truth.json").read_text())
    subj = IdentifiedSubject(truth_as_identification(params, truth), "truth")
    for g, m in subj.muscles.items():
        t = truth["muscles"][g]
        assert (m.tau1_s, m.tau2_s, m.km) == (t["tau1_s"], t["tau2_s"], t["km"])
        knees = np.radians(m.a_theta_knee_deg)
        a = np.polynomial.polynomial.polyval(knees, m.a_theta_poly_N_per_s)
        expect = [t["a_N_per_s_at_knee_deg"][str(int(round(k)))] for k in m.a_theta_knee_deg]
        np.testing.assert_allclose(a, expect, rtol=1e-8)
    est = IdentifiedSubject(params, "p").muscles["quadriceps"]
    assert est.tau1_s != truth["muscles"]["quadriceps"]["tau1_s"]


def test_nmpc_weighting_follows_the_plant_channels():
    from fesmsk.control.nmpc import NMPC_PRESETS, NMPCOptions, preset_for
    assert preset_for(("quadriceps", "hamstrings", "gluteals")) == "quad-sparing"
    assert preset_for(("quadriceps", "hamstrings")) == "tracking"
    d = NMPCOptions()
    assert {"effort_weight": d.effort_weight, "group_effort": d.group_effort} == \
        NMPC_PRESETS["quad-sparing"]


def test_rothe_tuning_and_an_angle_only_update():
    """Rothe's encoder (10 bits, truncating): the EKF's angle noise is one count's uniform
    error, σ = (2π/1024)/√12, centred by + half a count; its filtered cadence is not used
    (σ = inf), so an update equals the scalar Kalman update of the angle row alone, written
    out here by hand (K = P hᵀ/(h P hᵀ + r))."""
    from fesmsk.control.sensors import NoisySensor, RotheEncoder

    c = 2 * math.pi / 1024
    t = ObserverTuning.for_sensor(RotheEncoder())
    assert t.sigma_crank_rad == pytest.approx(c / math.sqrt(12.0), rel=1e-12)
    assert t.angle_offset_rad == pytest.approx(c / 2, rel=1e-12)
    assert math.isinf(t.sigma_velocity_rad_s) and t.describe()["sigma_velocity_rad_s"] is None
    tn = ObserverTuning.for_sensor(NoisySensor(RotheEncoder(), 5.0))
    assert tn.sigma_crank_rad ** 2 == pytest.approx(c * c / 12 + math.radians(5) ** 2 / 3)

    plant = _toy_plant(np.array([[0.0, 1.0], [0.0, -0.3]]), np.array([[0.0], [1.0]]))
    m = IntervalModel(plant, 1, 0.05, codegen="off")
    ekf = CrankEKF(m, 0, 1, tuning=t)
    ekf.reset(np.array([1.0, 2.0]))
    ekf.P = np.array([[0.04, 0.01, 0.0], [0.01, 0.09, 0.002], [0.0, 0.002, 0.5]])
    P0, y = ekf.P.copy(), 1.03
    ekf.update(y, 123.0)                               # the velocity value is never read
    hrow = np.array([1.0, 0.0, 0.0])
    K = P0 @ hrow / (hrow @ P0 @ hrow + t.sigma_crank_rad ** 2)
    innov = y + c / 2 - 1.0
    np.testing.assert_allclose(ekf.xs, np.array([1.0, 2.0]) + K[:2] * innov, rtol=1e-12)
    assert ekf.a == pytest.approx(K[2] * innov, rel=1e-12)
    np.testing.assert_allclose(ekf.P, P0 - np.outer(K, hrow @ P0), atol=1e-14)


def test_nmpc_with_rothe_sensor_cli(tmp_path):
    """``--controller nmpc --sensor rothe``: the EKF predicts at every pulse and updates
    with the encoder's angle every 0.1 s; 3 s at 40 rpm from rest at 40 rpm: every pulse
    solved, the 1.5–3 s cadence RMSE under 0.08 rad/s (measured 0.033 over 2–4 s, against
    0.05 asserted for the ideal sensor above: the observer only sees 0.35° counts at 10 Hz)
    and the mean within 2 % of 40 rpm."""
    from fesmsk.cli import main

    out = tmp_path / "rothe"
    assert main(["simulate", "--height-m", "1.8", "--mass-kg", "75", "--sex", "male",
                 "--controller", "nmpc", "--sensor", "rothe", "--horizon-s", "0.2",
                 "--cadence-rpm", "40", "--duration-s", "3", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["sensor"]["kind"] == "RotheEncoder" and s["sensor"]["ts_s"] == 0.1
    assert "angle only, every 0.1 s" in s["controller"]["observer"]
    assert s["nmpc"]["solves"] == 106 and s["nmpc"]["qp_failures"] == 0
    assert s["metrics"]["rmse_rad_s"] < 0.08
    assert s["metrics"]["mean_rpm"] == pytest.approx(40.0, rel=0.02)


def test_no_preview_holds_the_current_reference():
    """``preview=False``: the horizon's reference is the value at the solving pulse k0 − 1,
    held; with preview the nodes read Ramos's profile ahead across its 200 → 300°/s step at
    20 s (the profile's definition, docs/control.md)."""
    import types

    from fesmsk.control.profiles import reference_profile
    from fesmsk.control.stimulation import reference_value

    prof = reference_profile("ramos2017")
    for preview in (True, False):
        ns = types.SimpleNamespace(N=18, ts_s=H, options=NMPCOptions(preview=preview),
                                   reference_at=lambda t: reference_value(prof, t))
        k0 = round(19.8 / H)
        r = NMPCProgram._ref_nodes(ns, k0).ravel()
        if preview:
            assert r[0] == pytest.approx(math.radians(200)) and r[-1] == pytest.approx(
                math.radians(300))
        else:
            np.testing.assert_allclose(r, math.radians(200), rtol=1e-12)
    with pytest.raises(Exception, match="nmpc_preview"):
        from fesmsk.studies.specs import ControllerSpec
        ControllerSpec(law="nmpc", nmpc_preview="no")


def test_offline_optimum_is_a_stationary_point(ramos):
    """The offline OCP of the NMPC's cost (6 pulses from a rolling start at 4 rad/s under the
    200°/s reference): two starts reach the same cost, and finite differences of the
    rollout cost (every interval integrated from x0) certify the optimum: ∂J/∂d ≈ 0 on free
    decisions, ≥ 0 at the lower bound, ≤ 0 at the upper (projected gradient under 1e-3 of
    the cost's scale)."""
    from fesmsk.control.sensors import IdealSensor
    from fesmsk.control.stimulator import Stimulator

    plant, ref, _ = ramos
    prog = NMPCProgram(plant, CHANNELS, IdealSensor(H), Stimulator(), ref,
                       NMPCOptions(horizon_s=0.1, codegen="off", startup_iterations=1))
    n, x0 = 6, plant.initial_state(0.4, 4.0)
    a = prog.offline_optimum(x0, 0, n, iterations=200, tol=1e-9)
    b = prog.offline_optimum(x0, 0, n, iterations=200, tol=1e-9,
                             d_guess=np.tile(prog.d_lo[:, None], (1, n)))
    assert a.cost == pytest.approx(b.cost, rel=1e-4)
    assert a.cost == pytest.approx(prog.window_cost(a.Xs * prog.x_scale[:, None], a.d, 0),
                                   rel=1e-9)

    def J(d):
        X = np.zeros((plant.nx, n + 1))
        X[:, 0] = x0 / prog.x_scale
        for k in range(n):
            X[:, k + 1], *_ = prog.interval.step(X[:, k], prog.S @ d[:, k], k)
        return prog.window_cost(X * prog.x_scale[:, None], d, 0)

    eps, worst = 1e-6, 0.0
    for j in range(n):
        for i in range(len(prog.decisions)):
            dp, dm = a.d.copy(), a.d.copy()
            dp[i, j] += eps
            dm[i, j] -= eps
            g = (J(dp) - J(dm)) / (2 * eps)
            if a.d[i, j] <= prog.d_lo[i] + 1e-7:
                g = min(g, 0.0)
            elif a.d[i, j] >= prog.d_hi[i] - 1e-7:
                g = max(g, 0.0)
            worst = max(worst, abs(g))
    assert worst < 1e-3 * max(1.0, a.cost)


def test_no_preview_flag_reaches_the_spec():
    """``--no-nmpc-preview`` sets ControllerSpec.nmpc_preview False (absent: the field's
    default, True); with ``--ergometer rowing`` it is refused, naming the flag."""
    from fesmsk._commands._specs import cycling_run, rowing_run
    from fesmsk.cli import build_parser
    from fesmsk.errors import InputError

    p = build_parser()
    base = ["simulate", "--height-m", "1.8", "--mass-kg", "75", "--sex", "male",
            "--controller", "nmpc", "--cadence-rpm", "35", "--duration-s", "2", "--out", "x"]
    assert cycling_run(p.parse_args(base)).controller.nmpc_preview is True
    assert cycling_run(p.parse_args([*base, "--no-nmpc-preview"])).controller.nmpc_preview \
        is False
    row = ["simulate", "--ergometer", "rowing", "--height-m", "1.8", "--mass-kg", "75", "--sex",
           "male", "--controller", "nmpc", "--no-nmpc-preview", "--out", "x"]
    with pytest.raises(InputError, match="--no-nmpc-preview"):
        rowing_run(p.parse_args(row))
