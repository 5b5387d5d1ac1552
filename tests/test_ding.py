"""Ding 2003 / 2007 FES force models: exact calcium, force integration, fatigue, backends."""

import dataclasses

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fesmsk.errors import InputError
from fesmsk.muscles.activation import ding2003, ding2007
from fesmsk.muscles.activation.pulses import (calcium_between_pulses,
                                              calcium_continuous_sum_drive, pulse_train, r_jump)

P07 = ding2007.DING2007_DEFAULT


def _r_list(pt, r0, tauc):
    dt = np.diff(pt, prepend=-np.inf)
    return np.where(np.isinf(dt), 1.0, r_jump(dt, r0, tauc))


def _reference_ode(pt, r, t_end, tauc, A, tau1, tau2, km):
    """High-accuracy solve_ivp of the continuous-sum form (Ding eq. 1 + 3), piecewise per pulse."""
    y = np.zeros(2)  # c, F
    grid = np.concatenate([pt, [t_end]])
    for a, b in zip(grid[:-1], grid[1:]):
        def f(t, z):
            drive = calcium_continuous_sum_drive(t, pt, r, tauc)
            s = z[0] / (km + z[0])
            return [(drive - z[0]) / tauc, A * s - z[1] / (tau1 + tau2 * s)]
        y = solve_ivp(f, (a, b), y, rtol=1e-12, atol=1e-12, method="DOP853").y[:, -1]
    return y


def test_exact_calcium_matches_continuous_sum_ode():
    # Reference: DOP853 at rtol 1e-12 on dc/dt = (1/tauc) sum R_i exp(-(t-t_i)/tauc) - c/tauc
    pt = np.array([0.0, 0.013, 0.04, 0.051, 0.09])  # irregular intervals
    r = _r_list(pt, P07.r0, P07.tauc_s)
    t_end = 0.12
    tr = ding2007.simulate(pt, 400e-6, t_end, t_eval_s=[0.02, 0.05, 0.0705, t_end])
    for t_check, c_sim in zip(tr.t, tr.states["c_N"]):
        sol = solve_ivp(lambda t, c: (calcium_continuous_sum_drive(t, pt, r, P07.tauc_s) - c)
                        / P07.tauc_s, (0, t_check), [0.0], rtol=1e-12, atol=1e-14,
                        method="DOP853", max_step=1e-3)
        assert c_sim == pytest.approx(sol.y[0, -1], rel=1e-8, abs=1e-12)


def test_e_state_equals_explicit_sum():
    # e(t) of the two-state system is by construction sum R_i exp(-(t-t_i)/tauc)
    pt = pulse_train(33.0, 0.3)
    tr = ding2007.simulate(pt, 300e-6, 0.3, t_eval_s=[0.1, 0.2, 0.29])
    ref = calcium_continuous_sum_drive(tr.t, pt, _r_list(pt, P07.r0, P07.tauc_s), P07.tauc_s)
    np.testing.assert_allclose(tr.states["e"], ref, rtol=1e-12)


def test_force_matches_reference_ode():
    # RK4 substeps with exact calcium vs DOP853 (rtol 1e-12) on the full continuous-sum ODE
    pt = pulse_train(33.0, 0.25)
    t_end = 0.3
    A = float(ding2007.pulse_amplitude(400e-6, P07))
    y_ref = _reference_ode(pt, _r_list(pt, P07.r0, P07.tauc_s), t_end, P07.tauc_s, A,
                              P07.tau1_s, P07.tau2_s, P07.km)
    tr = ding2007.simulate(pt, 400e-6, t_end)
    assert tr.force_N[-1] == pytest.approx(y_ref[1], rel=1e-7)
    assert tr.states["c_N"][-1] == pytest.approx(y_ref[0], rel=1e-9)


def test_r_jump_values():
    # R_1 = 1 (dt = inf); dt -> 0 gives R0; dt = tauc gives 1 + (R0-1)/e (eq. 2 closed form)
    assert r_jump(np.inf, 5.0, 0.011) == 1.0
    assert r_jump(0.0, 5.0, 0.011) == pytest.approx(5.0)
    assert r_jump(0.011, 5.0, 0.011) == pytest.approx(1 + 4 / np.e)


def test_pulse_amplitude_eq4():
    # zero at/below p_d0; a(1 - 1/e) at p_d0 + p_dt; tends to a_scale (eq. 4)
    pw = np.array([0.0, P07.pd0_s, P07.pd0_s + P07.pdt_s, 0.02])
    A = ding2007.pulse_amplitude(pw, P07)
    np.testing.assert_allclose(A, [0, 0, 4920 * (1 - np.exp(-1)), 4920], rtol=1e-12, atol=1e-9)
    fields = {"a_scale_N_per_s": 100.0, "pd0_s": 1e-4, "pdt_s": 2e-4}
    assert ding2007.pulse_amplitude(3e-4, fields) == pytest.approx(100 * (1 - np.exp(-1)))


def test_a_theta_polynomial_hook():
    # a(theta) = 1000 + 200 theta - 50 theta^2 at theta = 1.5 rad -> 1187.5 N/s
    p = dataclasses.replace(ding2007.COELHO2025, a_theta_poly=(1000.0, 200.0, -50.0))
    big = ding2007.pulse_amplitude(1.0, p, knee_rad=1.5)   # 1 s pulse: saturated factor 1
    assert big == pytest.approx(1187.5)


def test_force_increases_with_pulse_width():
    # Ding 2007: A(p_d) increases monotonically with p_d -> force at 1 s increases
    pt = pulse_train(33.0, 1.0)
    f = [ding2007.simulate(pt, w * 1e-6, 1.0, max_step_s=1e-3).force_N[-1]
         for w in (150, 200, 300, 400, 600)]
    assert np.all(np.diff(f) > 0)
    assert ding2007.simulate(pt, 120e-6, 1.0).force_N.max() == 0.0  # below p_d0: no force


def test_periodic_steady_state_calcium():
    # Periodic pulses with period T: e just after a pulse -> R/(1 - exp(-T/tauc)) (geometric
    # series), and the period mean of c equals the period mean of e = R tauc / T.
    T, tauc = 0.03, P07.tauc_s
    pt = np.arange(0, 1.0, T)
    tr = ding2007.simulate(pt, 400e-6, pt[-1], max_step_s=T / 1000)
    R = r_jump(T, P07.r0, tauc)
    assert tr.states["e"][-1] == pytest.approx(R / (1 - np.exp(-T / tauc)), rel=1e-12)
    sel = tr.t >= pt[-2]
    c_mean = np.trapezoid(tr.states["c_N"][sel], tr.t[sel]) / T
    # trapezoid error ~ h^2 / (12 tauc^2) = 6e-7 relative at h = T/1000
    assert c_mean == pytest.approx(R * tauc / T, rel=5e-6)


def test_fused_tetanus_force_steady_state():
    # With slow calcium (tauc = 0.5 s) at 100 Hz, c is nearly constant; F_ss = A s (tau1 +
    # tau2 s), s = c/(Km + c), from dF/dt = 0 in eq. 3.
    p = dataclasses.replace(P07, tauc_s=0.5, r0=1.0)
    pt = pulse_train(100.0, 6.0)
    tr = ding2007.simulate(pt, 400e-6, 6.0, params=p, max_step_s=2e-3)
    c = tr.states["c_N"][-1]
    s = c / (p.km + c)
    A = ding2007.pulse_amplitude(400e-6, p)
    assert tr.force_N[-1] == pytest.approx(A * s * (p.tau1_s + p.tau2_s * s), rel=2e-3)


def test_fatigue_reduces_force():
    # Ding 2003 fatigue (alpha_A < 0, alpha_Km > 0) lowers force over a 30 s continuous train
    pt = pulse_train(33.0, 30.0)
    te = [29.9]
    f0 = ding2003.simulate(pt, 30.0, max_step_s=1e-3, t_eval_s=te).force_N[-1]
    f1 = ding2003.simulate(pt, 30.0, fatigue=ding2003.DING2003_FATIGUE, max_step_s=1e-3,
                           t_eval_s=te)
    assert f1.force_N[-1] < 0.8 * f0
    assert f1.states["A_N_per_s"][-1] < ding2003.DING2003_DEFAULT.a_N_per_s
    assert f1.states["km"][-1] > ding2003.DING2003_DEFAULT.km


def test_ding2007_fatigue_reduces_force_on_long_trains():
    # The Ding 2003 fatigue law on Ding 2007 parameters (tau1 dominates relaxation) first
    # raises force (tau1 grows) and then lowers it as A decays: 90 s of 33 Hz, 400 us.
    pt = pulse_train(33.0, 90.0)
    te = [5.0, 89.9]
    fat = ding2007.simulate(pt, 400e-6, 90.0, fatigue=ding2003.DING2003_FATIGUE,
                            max_step_s=2e-3, t_eval_s=te)
    ref = ding2007.simulate(pt, 400e-6, 90.0, max_step_s=2e-3, t_eval_s=te)
    assert fat.force_N[-1] < 0.8 * ref.force_N[-1]
    assert fat.states["tau1_s"][0] > P07.tau1_s          # early: slower relaxation
    assert fat.states["A_N_per_s"][-1] < 0.5 * P07.a_scale_N_per_s


def test_truncated_sum_converges_to_exact():
    # Coelho eq. 1 with the last p pulses: error falls with p (dropped terms ~ exp(-pT/tauc))
    pt = pulse_train(33.0, 0.5)
    ref = ding2007.simulate(pt, 400e-6, 0.5).force_N
    err = [np.max(np.abs(ding2007.simulate(pt, 400e-6, 0.5, calcium="truncated",
                                           n_history=p).force_N - ref)) for p in (1, 2, 4, 8)]
    assert np.all(np.diff(err) < 0)
    assert err[-1] < 1e-6 * ref.max()


def test_yaml_equals_python_defaults():
    # the shipped YAML files and the Python constants are the same numbers
    assert ding2003.load_params() == (ding2003.DING2003_DEFAULT, ding2003.DING2003_FATIGUE)
    assert ding2007.load_params() == ding2007.DING2007_DEFAULT
    assert ding2007.load_params("muscles/coelho2025.yaml") == ding2007.COELHO2025


def test_interval_step_matches_simulate():
    # one inter-pulse interval with the backend-generic step == the event simulator
    T = 1 / 33
    tr = ding2007.simulate([0.0], 400e-6, T, max_step_s=T / 16)
    A = float(ding2007.pulse_amplitude(400e-6, P07))
    F, e, c = ding2007.interval_step(0.0, 1.0, 0.0, T, A, P07.tau1_s, P07.tau2_s, P07.km,
                                     P07.tauc_s, n_substeps=16)
    assert F == pytest.approx(tr.force_N[-1], rel=1e-13)
    assert c == pytest.approx(tr.states["c_N"][-1], rel=1e-13)


def test_numpy_and_casadi_agree():
    names = ["F", "e", "c", "dt", "A", "tau1", "tau2", "km", "tauc", "pw"]
    sx = {n: ca.SX.sym(n) for n in names}
    vals = {"F": 120.0, "e": 1.7, "c": 0.8, "dt": 0.03, "A": 3000.0, "tau1": 0.06,
            "tau2": 0.001, "km": 0.137, "tauc": 0.011, "pw": 350e-6}
    exprs = {
        "force_rhs": lambda d: ding2007.force_rhs(d["F"], d["c"], d["A"], d["tau1"], d["tau2"],
                                                  d["km"]),
        "calcium": lambda d: calcium_between_pulses(d["e"], d["c"], d["dt"], d["tauc"])[1],
        "r_jump": lambda d: r_jump(d["dt"], 5.0, d["tauc"]),
        "amp": lambda d: ding2007.pulse_amplitude(d["pw"], {"a_scale_N_per_s": d["A"],
                                                            "pd0_s": P07.pd0_s, "pdt_s": P07.pdt_s}),
        "fatigue_km": lambda d: ding2003.fatigue_rhs(d["F"], d["A"], d["tau1"], d["km"], 3009.0,
                                                     0.05, 0.1, ding2003.DING2003_FATIGUE)[2],
        "fatigue_a": lambda d: ding2003.fatigue_rhs(d["F"], d["A"], d["tau1"], d["km"], 3009.0,
                                                    0.05, 0.1, ding2003.DING2003_FATIGUE)[0],
        "step": lambda d: ding2007.interval_step(d["F"], d["e"], d["c"], d["dt"], d["A"],
                                                 d["tau1"], d["tau2"], d["km"], d["tauc"])[0],
    }
    for name, fn in exprs.items():
        f = ca.Function(name, [sx[n] for n in names], [fn(sx)])
        sym = float(f(*[vals[n] for n in names]))
        num = float(fn(vals))
        assert sym == pytest.approx(num, rel=1e-12, abs=1e-12), name


def test_bad_pulse_trains_raise():
    with pytest.raises(InputError, match="strictly increasing"):
        ding2007.simulate([0.0, 0.02, 0.01], 300e-6, 0.1)
    with pytest.raises(InputError, match="pulse_widths_s"):
        ding2007.simulate([0.0, 0.02], -1e-6, 0.1)
    with pytest.raises(InputError, match="frequency_hz"):
        pulse_train(-5.0, 1.0)


def test_calcium_after_pulses_matches_the_pulse_sum():
    """Independent reference: the pulse-sum form of Ding 2003 eq. 1. Each pulse j adds an
    impulse R_j to e; the double pole gives e = Σ R_j exp(−s_j/τc), c = Σ R_j (s_j/τc) exp(−s_j/τc)
    with s_j = t − t_j (impulse response of de/dt = −e/τc, dc/dt = (e − c)/τc)."""
    from fesmsk.muscles.activation.pulses import calcium_after_pulses

    tp = np.array([0.0, 0.025, 0.05, 0.09, 0.1, 0.2])  # irregular train (doublet inside)
    r0, tauc = 1.8, 0.02
    e, c = calcium_after_pulses(tp, r0, tauc)
    R = np.concatenate([[1.0], 1.0 + (r0 - 1.0) * np.exp(-np.diff(tp) / tauc)])
    for i, t in enumerate(tp):
        s = t - tp[: i + 1]
        np.testing.assert_allclose(e[i], np.sum(R[: i + 1] * np.exp(-s / tauc)), rtol=1e-13)
        np.testing.assert_allclose(c[i], np.sum(R[: i + 1] * s / tauc * np.exp(-s / tauc)),
                                   rtol=1e-13, atol=1e-300)


def test_batched_reference_trains_equal_one_at_a_time():
    """train_peak_forces_N (one force_transition over many parameter sets, grouped by R0 and
    τc) gives each set's train_peak_force_N bitwise."""
    base = ding2007.COELHO2025
    sets = [dataclasses.replace(base, tau1_s=t1, km=km, a_scale_N_per_s=a)
            for t1, km, a in ((0.04, 0.2, 2000.0), (0.09, 0.5, 3500.0), (0.06, 0.1, 900.0))]
    sets.append(dataclasses.replace(sets[0], r0=2.0, tauc_s=0.02))
    got = ding2007.train_peak_forces_N(sets, 35.0, 500e-6)
    assert got == [ding2007.train_peak_force_N.__wrapped__(p, 35.0, 500e-6) for p in sets]
    assert len(set(got)) == 4


def test_scalar_force_path_equals_the_array_path_bitwise():
    """The pulsed integrator's float loop for one-state systems (``rhs_scalar``) takes the
    same IEEE operations in the same order as its array loop (``rhs`` on length-1 arrays):
    forces, calcium and output times equal bitwise, with and without ``t_eval_s``, for
    Ding 2007 (per-pulse widths) and Ding 2003."""
    import dataclasses

    from fesmsk.muscles.activation import ding2003 as d3
    from fesmsk.muscles.activation import ding2007 as d7
    from fesmsk.muscles.activation.hybrid import integrate
    rng = np.random.default_rng(0)
    pt = np.sort(rng.uniform(0.0, 1.0, 40))
    pw = rng.uniform(100e-6, 600e-6, 40)
    for system in (d7.system(pw), d3.system()):
        assert system.rhs_scalar is not None
        arrays = dataclasses.replace(system, rhs_scalar=None)
        for te in (None, np.linspace(0.0, 1.2, 61)):
            a = integrate(system, pt, 1.2, t_eval_s=te)
            b = integrate(arrays, pt, 1.2, t_eval_s=te)
            np.testing.assert_array_equal(a.t, b.t)
            for k in b.states:
                np.testing.assert_array_equal(a.states[k], b.states[k])
