"""Transcription, torque map and covariance of the identification, against independent references.

References: the activation area's event-driven simulator (``ding2007.simulate`` with 20 µs
RK4 steps) for the integrator error; finite differences of the closed-chain knee angle for
J_k; ordinary least squares (σ²(XᵀX)⁻¹) for the covariance of a linear model; an exact
synthetic contraction (noise-free, parameters known) for the parameter recovery.
"""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from fesmsk.errors import InputError, SolverError
from fesmsk.io.isometric import ErgometerSetup, Stimulator, SubjectMeta
from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.ocp.identification import steps as st
from fesmsk.ocp.identification import transcription as tr
from fesmsk.ocp.identification.estimation import covariance_fit
from fesmsk.ocp.identification.torque_map import (KNEE_MOMENT_ARMS_M, crank_angle_for_knee,
                                                  knee_kinematics)

META = SubjectMeta("T", 1.75, 70.0, "male", "right", (70.0, 120.0),
                   ErgometerSetup(0.60, 0.05, 0.20, 1.2), Stimulator(50, 1200, 150),
                   thigh_m=0.429, leg_m=0.499)


def _train(t0=0.3, n=17, pw=800e-6, t_end=1.6, phase=0.007):
    tp = t0 + np.arange(n) / 35.0
    ts = phase + np.arange(int(t_end * 50)) / 50.0
    return SimpleNamespace(trial_id="x", pulse_times_s=tp, pulse_widths_s=np.full(n, pw),
                           time_s=ts, torque_Nm=np.zeros_like(ts))


@pytest.mark.parametrize("tau2", [0.001, 0.05])
def test_rk4_on_pulse_intervals_converges_to_the_event_driven_reference(tau2):
    p = dataclasses.replace(d7.COELHO2025, tau2_s=tau2)
    trial = _train()
    ref = d7.simulate(trial.pulse_times_s, trial.pulse_widths_s, trial.time_s[-1], p,
                      max_step_s=2e-5, t_eval_s=trial.time_s)
    F_ref = np.interp(trial.time_s, ref.t, ref.force_N)
    grid = tr.make_grid(trial, 1.0, 1.5, p)
    errs = []
    for n_sub in (2, 4, tr.N_SUB_DEFAULT, 12):
        _, F = tr.simulate_grid(grid, p.tau1_s, p.tau2_s, p.km, p.a_scale_N_per_s, n_sub,
                                p.tauc_s)
        errs.append(np.max(np.abs(F - F_ref)))
    peak = F_ref.max()
    # the default substep count is accurate to < 0.15 % of the peak force, below the noise of
    # the torque data (0.05 N·m / (0.5 * 0.04 m) = 2.5 N of force, ~1 % of the peak)
    assert 4 < tr.N_SUB_DEFAULT <= 8 and errs[2] < 1.5e-3 * peak
    # converges: each halving of the step divides the error by > 3.5 (pre-asymptotic for
    # h = 14 ms > tau_c = 11 ms; 4th order is approached as h shrinks)
    assert errs[0] > 3.5 * errs[1] and errs[2] > 3.5 * errs[3] and errs[1] > errs[2]


def test_calcium_on_the_grid_equals_the_explicit_pulse_sum():
    # Coelho eq. 1 written as the explicit sum e(t) = sum_i R_i exp(-(t - t_i)/tau_c)
    from fesmsk.muscles.activation.pulses import calcium_continuous_sum_drive
    p = d7.COELHO2025
    trial = _train()
    grid = tr.make_grid(trial, 1.0, 1.5, p)
    tp = trial.pulse_times_s
    r = np.array([1.0] + [1 + (p.r0 - 1) * math.exp(-(tp[i] - tp[i - 1]) / p.tauc_s)
                          for i in range(1, tp.size)])
    e_sum = calcium_continuous_sum_drive(grid.node_t, tp, r, p.tauc_s)
    assert grid.e == pytest.approx(e_sum, rel=1e-12)


def test_knee_jacobian_matches_finite_difference_and_inverse_crank_angle():
    for side in ("right", "left"):
        for knee_deg in (70.0, 95.0, 120.0):
            phi = crank_angle_for_knee(META, math.radians(knee_deg), side, extending=True)
            knee, jac = knee_kinematics(META, phi, side)
            assert math.degrees(knee) == pytest.approx(knee_deg, abs=1e-8)
            h = 1e-6
            fd = (knee_kinematics(META, phi + h, side)[0]
                  - knee_kinematics(META, phi - h, side)[0]) / (2 * h)
            assert jac == pytest.approx(fd, rel=1e-6) and jac < 0   # knee-extension half
    with pytest.raises(InputError, match="not reached over the crank cycle"):
        crank_angle_for_knee(META, math.radians(20.0))


def test_linear_model_covariance_is_the_ols_formula():
    # for r = X b - y both estimates reduce to sigma^2 (X^T X)^-1 (ordinary least squares)
    rng = np.random.default_rng(0)
    X = np.column_stack([np.ones(50), np.linspace(0, 1, 50)])
    y = X @ [1.0, 2.0] + 0.1 * rng.standard_normal(50)
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    r = X @ b - y
    specs = [tr.ParamSpec(n, "1", 0, -10, 10, 1) for n in ("b0", "b1")]
    fit = covariance_fit(specs, b, r, X, y, "Solve_Succeeded", 1, 0.95, X.T @ X)
    s2 = r @ r / 48
    assert fit.cov == pytest.approx(s2 * np.linalg.inv(X.T @ X), rel=1e-10)
    from scipy import stats
    half = stats.t.ppf(0.975, 48) * math.sqrt(fit.cov[1, 1])
    assert fit["b1"].ci_low == pytest.approx(b[1] - half) and fit.cov_method == \
        "observed information"


def _exact_grids(truth, knees=(1.3, 1.75, 2.05)):
    grids = []
    for j, knee in enumerate(knees):
        trial = _train(phase=0.004 * (j + 1))
        a = truth["a"][j]
        p = dataclasses.replace(d7.COELHO2025, tau1_s=truth["tau1"], tau2_s=truth["tau2"],
                                km=truth["km"], a_scale_N_per_s=a)
        sim = d7.simulate(trial.pulse_times_s, trial.pulse_widths_s, trial.time_s[-1], p,
                          max_step_s=2e-4, t_eval_s=trial.time_s)
        trial.torque_Nm = -0.02 * np.interp(trial.time_s, sim.t, sim.force_N) + 0.3
        trial.trial_id = f"c{j}"
        grids.append(tr.make_grid(trial, -0.02, knee, d7.COELHO2025))
    return grids


def test_step1_recovers_exact_parameters_from_noise_free_data():
    truth = {"tau1": 0.07, "tau2": 0.04, "km": 0.18, "a": [4000.0, 5000.0, 4500.0]}
    grids = _exact_grids(truth)
    fit = st.step1(grids, st.IdentificationConfig())
    assert fit.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    # residual data are the 0.2 ms-step reference, so recovery is to the integrator's error
    assert fit["tau1_s"].value == pytest.approx(0.07, rel=2e-3)
    assert fit["tau2_s"].value == pytest.approx(0.04, rel=5e-3)
    assert fit["km"].value == pytest.approx(0.18, rel=5e-3)
    assert fit["a_c1"].value == pytest.approx(5000.0, rel=2e-3)
    assert fit["offset_c2"].value == pytest.approx(0.3, abs=1e-3)


def test_failed_solve_raises_solver_error_with_ipopt_status():
    grids = _exact_grids({"tau1": 0.07, "tau2": 0.04, "km": 0.18, "a": [4000.0] * 3})
    with pytest.raises(SolverError) as ei:
        st.step1(grids, st.IdentificationConfig(max_iter=1))
    assert ei.value.status == "Maximum_Iterations_Exceeded"
    assert "Maximum_Iterations_Exceeded" in str(ei.value)


def test_moment_arm_and_force_scale_are_one_scale():
    # torque = J * s * r * F and F is linear in a: (a, r) and (2a, r/2) give equal torques
    trial = _train()
    g = tr.make_grid(trial, 1.0, 1.5, d7.COELHO2025)
    p = d7.COELHO2025
    _, F1 = tr.simulate_grid(g, p.tau1_s, p.tau2_s, p.km, 4000.0)
    _, F2 = tr.simulate_grid(g, p.tau1_s, p.tau2_s, p.km, 8000.0)
    r = KNEE_MOMENT_ARMS_M["quadriceps"][1]
    assert (r * F1) == pytest.approx((r / 2) * F2, rel=1e-12)


def test_ding2007_tau2_of_1ms_is_not_resolvable_while_40ms_is():
    # Ding 2007's tau2 = 1 ms changes the force time constant tau1 + tau2 s by < 2 %: with
    # 0.05 N·m noise its 95 % CI is wider than the value itself, whereas on the same design
    # (same noise draw) a 40 ms tau2 is determined to better than 10 %
    rel = {}
    for tau2 in (0.001, 0.04):
        grids = _exact_grids({"tau1": 0.06, "tau2": tau2, "km": 0.137,
                              "a": [4000.0, 5000.0, 4500.0]})
        rng = np.random.default_rng(3)
        noisy = [dataclasses.replace(g, y=g.y + 0.05 * rng.standard_normal(g.y.size))
                 for g in grids]
        e = st.step1(noisy, st.IdentificationConfig())["tau2_s"]
        rel[tau2] = (e.ci_high - e.ci_low) / 2 / tau2
    assert rel[0.001] > 1.0 and rel[0.04] < 0.1


def test_trial_map_for_knee_torque_and_anthropometry_fallback():
    from fesmsk.anthropometry import Subject, segment_table
    from fesmsk.io.isometric import Trial
    from fesmsk.ocp.identification.torque_map import leg_lengths_of, trial_map
    base = dict(channel=1, side="right", protocol="knee_angle", contraction=1,
                hip_rad=math.nan, sample_rate_hz=50.0, pulse_times_s=np.zeros(1),
                pulse_widths_s=np.zeros(1), amplitudes_A=np.zeros(1), time_s=np.zeros(3),
                torque_Nm=np.zeros(3))
    # dynamometer knee torque: gain = s * r, no crank (extensor -> negative knee torque)
    knee = Trial("K1", "hamstrings", knee_rad=1.5, crank_rad=math.nan, torque_kind="knee",
                 **base)
    m = trial_map(META, knee)
    assert m.gain_m == KNEE_MOMENT_ARMS_M["hamstrings"][1] and m.jacobian == 1.0
    # crank torque: gain = J_k * s * r with J_k of the closed chain at the locked crank
    crank = Trial("C1", "vastus_medialis", knee_rad=math.nan, crank_rad=0.3,
                  torque_kind="crank", **base)
    m = trial_map(META, crank)
    k, j = knee_kinematics(META, 0.3, "right")
    assert m.gain_m == pytest.approx(j * -0.04) and m.knee_rad == pytest.approx(k)
    # without segment lengths in subject.json they come from the anthropometric table
    meta = dataclasses.replace(META, thigh_m=None, leg_m=None)
    t = segment_table(Subject(height_m=1.75, mass_kg=70.0, sex="male"))
    assert leg_lengths_of(meta) == pytest.approx((t.thigh_m, t.leg_m))


def test_multiple_and_single_shooting_and_the_kernel_reach_the_same_optimum():
    # three transcriptions of one estimation problem (rockit-style check): the multiple-shooting
    # optimum (gaps closed) must be the single-shooting one and the kernel's
    from fesmsk.ocp.identification.estimation import solve
    grids = _exact_grids({"tau1": 0.07, "tau2": 0.04, "km": 0.18, "a": [4000.0, 5000.0, 4500.0]})
    rng = np.random.default_rng(5)
    grids = [dataclasses.replace(g, y=g.y + 0.05 * rng.standard_normal(g.y.size)) for g in grids]
    n = len(grids)
    specs = [tr.ParamSpec("tau1_s", "s", 0.06, 0.005, 0.5, 0.1),
             tr.ParamSpec("tau2_s", "s", 0.01, 0.0, 0.5, 0.1),
             tr.ParamSpec("km", "1", 0.137, 0.005, 5.0, 0.1)]
    specs += [tr.ParamSpec(f"a{j}", "N/s", 4500.0, 1.0, 1e5, 4500.0) for j in range(n)]
    specs += [tr.ParamSpec(f"o{j}", "N·m", 0.0, -50.0, 50.0, 1.0) for j in range(n)]

    def param_of(j, th):
        return th[0], th[1], th[2], th[3 + j], th[3 + n + j]

    y = np.concatenate([g.y for g in grids])
    fits = [solve(tr.build_problem(grids, specs, param_of, method=m,
                                   ipopt_options={"ipopt.tol": 1e-12}), y)
            for m in ("multiple_shooting", "single_shooting")]
    assert fits[0].values == pytest.approx(fits[1].values, rel=1e-6)
    assert fits[0].rmse == pytest.approx(fits[1].rmse, rel=1e-9)
    # the identification's own transcription (fesmsk.ocp.identification.kernel: merged
    # pulse/sample grid, forward sensitivities, Gauss-Newton then exact Hessian) integrates on
    # another grid; with fine substeps both integrate eq. 3 to ~1e-7 of the peak, so the
    # optima and the observed-information covariances coincide to well inside the CIs
    from fesmsk.ocp.identification import kernel
    opts = {"ipopt.tol": 1e-12}
    fk = solve(kernel.build_problem(grids, specs, param_of, n_sub=24, ipopt_options=opts), y)
    fm = solve(tr.build_problem(grids, specs, param_of, n_sub=24, ipopt_options=opts), y)
    se = np.array([e.se for e in fk.estimates])
    assert np.max(np.abs(fk.values - fm.values) / se) < 0.01
    assert fk.rmse == pytest.approx(fm.rmse, rel=1e-5)
    assert np.allclose(fk.cov, fm.cov, rtol=2e-3, atol=0)
    assert fk.cov_method == fm.cov_method == "observed information"


@pytest.mark.parametrize("level", [0.90, 0.95])
def test_anderson_ci_uses_the_normal_quantile_of_the_level(level):
    from scipy import stats
    knee = np.radians([70.0, 80.0, 90.0, 100.0, 110.0, 120.0])
    a = 4000.0 * np.cos(np.pi * (knee - math.radians(95.0)) / math.radians(190.0))
    a = a + np.array([12.0, -8.0, 5.0, -15.0, 9.0, -4.0])
    fit, _ = st.fit_anderson(knee, a, np.diag(np.full(6, 20.0 ** 2)), level)
    e = fit["a_max_N_per_s"]
    assert (e.ci_high - e.value) / e.se == pytest.approx(stats.norm.ppf(0.5 + level / 2),
                                                         rel=1e-12)
