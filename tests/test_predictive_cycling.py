"""FES-cycling predictive OCP (Coelho 2025 eq. 5, 7) on a compiled plant: transcription
agreement, an independent forward simulation of the optimal pulses, behaviour, periodicity.
Short horizons (8–10 pulse intervals at 35 Hz) keep the file fast."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fesmsk.muscles import curves
from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.ocp.predictive import DirectCollocation, MultipleShooting, build_problem, solve

N = 8


@pytest.fixture(scope="module")
def plant():
    from fesmsk.anthropometry import Subject, segment_table
    from fesmsk.ergometers.seats import default_cycle_geometry
    from fesmsk.plants import compile_plant, nominal_cycling_spec

    table = segment_table(Subject(1.75, 70.0, "male"))
    return compile_plant(nominal_cycling_spec(table, default_cycle_geometry(table)))


@pytest.fixture(scope="module")
def collocation(plant):
    f = build_problem(plant, N)
    return f, solve(f, DirectCollocation(3, 1))


@pytest.fixture(scope="module")
def shooting(collocation):
    f, _ = collocation
    return solve(f, MultipleShooting(2))


def test_two_transcriptions_reach_the_same_optimum(collocation, shooting):
    # rockit-style: one formulation, two transcriptions (Radau 3 x 1, RK4 x 2 with the exact
    # force transition in both); they differ only by their discretisation of the mechanics
    f, dc = collocation
    ms = shooting
    assert ms.status == dc.status == "Solve_Succeeded"
    assert dc.objective == pytest.approx(ms.objective, rel=5e-3)
    np.testing.assert_allclose(dc.states["crank_dot"], ms.states["crank_dot"], atol=5e-3)
    # the evoked amplitudes (controls: ρ = A/a of eq. 4) agree
    np.testing.assert_allclose(dc.U, ms.U, atol=0.02)


def _replay(plant, f, sol):
    """Independent integrator: scipy DOP853 (rtol 1e-10) on M(θ)θ̈ + h = Σ_m τ_m + τ_passive
    + τ_load with the numpy (Pinocchio-kinematics) muscle layer and passive model, calcium
    as an ODE with jumps R_i = 1 + (R0 − 1) exp(−Δt/τc) at every pulse, A = a ρ (eq. 4)."""
    from fesmsk.ergometers.dynamics import ReducedCycleDynamics
    from fesmsk.muscles.layer import MuscleLayer

    asm, spec = plant.assembled, plant.spec
    p = spec.muscles[0].ding
    layer = MuscleLayer(asm, spec.muscle_set, muscles=list(plant.muscles))
    dyn = ReducedCycleDynamics(asm)
    M, h = dyn.M(), dyn.h()
    gain = spec.fes_strength / np.array(plant.reference_force_N)
    load, ws = spec.geometry.load, spec.coulomb_smoothing_rad_s
    iv = {n: asm.model.joints[asm.model.getJointId(n)].idx_v for n in plant.joint_names}
    iq = {n: asm.joint_q_index(n) for n in plant.joint_names}
    ankle = spec.geometry.ankle_dorsiflexion_rad
    rider = spec.table.total_mass_kg
    veh = spec.geometry.vehicle
    I_v = veh.reflected_inertia_kgm2(rider) if veh else 0.0
    nm = len(plant.muscles)

    def rhs(t, y, A):
        th, w, F, e, c = y[0], y[1], y[2:2 + nm], y[2 + nm], y[3 + nm]
        q, J = asm.q_from_reduced(th), asm.dq_dx(th)
        act = np.clip(gain * F, 0.0, 1.0)       # F >= 0 exactly; DOP853 may undershoot by 1e-12
        tau = layer.joint_torques(q, J * w, act) - layer.joint_torques(q, J * w, 0.0 * act)
        tc = float(J @ tau)
        tp = 0.0
        for s in "rl":
            mh, mk, _ = curves.silder2007_passive_moments(q[iq[f"hip_flexion_{s}"]],
                                                          q[iq[f"knee_flexion_{s}"]], ankle)
            jh, jk = J[iv[f"hip_flexion_{s}"]], J[iv[f"knee_flexion_{s}"]]
            tp += jh * mh + jk * mk - curves.PASSIVE_DAMPING_NMS_PER_RAD * (jh ** 2 + jk ** 2) * w
        tl = -load.coulomb_Nm * np.tanh(w / ws) - load.viscous_Nms_per_rad * w
        acc = (tc + tp + tl - float(h(th, w))) / (float(M(th)) + I_v)
        dF = d7.force_rhs(F, c, A, p.tau1_s, p.tau2_s, p.km)
        return np.r_[w, acc, dF, -e / p.tauc_s, (e - c) / p.tauc_s]

    a = np.array([m.ding.a_scale_N_per_s for m in spec.muscles])
    y = np.r_[0.0, f.meta["cadence_rad_s"], np.zeros(nm), 0.0, 0.0]
    T = f.interval_s
    out = [y.copy()]
    for k in range(f.n_intervals):
        y[2 + nm] += 1.0 if k == 0 else 1.0 + (p.r0 - 1.0) * np.exp(-T / p.tauc_s)
        r = solve_ivp(rhs, (k * T, (k + 1) * T), y, method="DOP853", rtol=1e-10, atol=1e-10,
                      args=(a * sol.U[k],))
        y = r.y[:, -1].copy()
        out.append(y.copy())
    return np.array(out)


@pytest.fixture(scope="module")
def replayed(plant, collocation):
    """The independent DOP853 replay of the collocation optimum (~10 s: shared by the two
    replay tests)."""
    return _replay(plant, *collocation)


def test_forward_simulation_reproduces_ocp_trajectory(plant, collocation, replayed):
    f, sol = collocation
    out = replayed
    err_w = np.max(np.abs(out[:, 1] - sol.states["crank_dot"]))
    err_th = np.max(np.abs(out[:, 0] - sol.states["crank"]))
    err_F = max(np.max(np.abs(out[:, 2 + i] - sol.states[f"F_{m}"]))
                for i, m in enumerate(plant.muscles))
    print(f"max |dw| {err_w:.2e} rad/s, |dth| {err_th:.2e} rad, |dF| {err_F:.2e} N")
    # the forces are exact up to the 1e-9 quadrature of (Φ, Ψ); the mechanics carry the
    # Radau 3 discretisation error of one 28.6 ms interval per node
    assert err_F < 1e-4
    assert err_w < 2e-3
    assert err_th < 2e-4


def test_event_simulator_replays_the_optimum(plant, collocation, replayed):
    # the forward simulator (RK4 events, widths p(ρ) delivered by PulseReplay) on the same
    # plant matches the independent DOP853 replay to its own step error
    from fesmsk.control.stimulation import PulseReplay
    from fesmsk.sim import SimulationOptions, simulate

    f, sol = collocation
    out = replayed
    widths = plant.widths_of_controls(sol.U)
    tr = simulate(plant, PulseReplay(sol.t_s[:-1], widths),
                  SimulationOptions(duration_s=f.duration_s, initial_qdot=4.4,
                                    max_step_s=1e-4, output_dt_s=f.interval_s))
    np.testing.assert_allclose(tr.crank_velocity_rad_s, out[:, 1], atol=1e-5)


def test_higher_cadence_target_needs_more_stimulation(plant, collocation):
    # behaviour: against B θ̇ + μ0 a faster target needs more muscle work, hence more drive
    f_hi, hi = collocation
    lo = solve(build_problem(plant, N, cadence_rad_s=3.0, initial_cadence_rad_s=4.4),
               DirectCollocation(3, 1))
    assert np.mean(hi.U) > np.mean(lo.U)
    assert hi.states["work_J"][-1] > lo.states["work_J"][-1]


def test_half_cycle_periodicity_pairs_and_steady_calcium(plant):
    f = build_problem(plant, 4, periodic="half")
    goal = f.goal("periodicity")
    assert goal.mode == "constraint"
    pairs = set(goal.pairs)
    assert ("crank", "crank", np.pi) in pairs
    assert ("F_vasti_r", "F_vasti_l", 0.0) in pairs and ("F_rect_fem_l", "F_rect_fem_r", 0.0) in pairs
    # periodic pulse train: e just after a pulse is the fixed point of e -> e q + R with
    # q = exp(-T/τc), R = 1 + (R0 - 1) q  =>  e* = R / (1 - q); c* from c -> (c + e T/τc) q
    p, T = plant.ding[0], f.interval_s
    q = np.exp(-T / p.tauc_s)
    e_star = (1 + (p.r0 - 1) * q) / (1 - q)
    c_star = e_star * T / p.tauc_s * q / (1 - q)
    nm = len(plant.muscles)
    np.testing.assert_allclose(f.interval_data[:, :nm], e_star, rtol=1e-10)
    np.testing.assert_allclose(f.interval_data[:, nm:], c_star, rtol=1e-10)
    # the initial muscle forces are free (periodic), the crank angle is fixed
    assert "F_vasti_r" not in f.initial and f.initial["crank"] == 0.0


def test_amplitude_controls_map_to_pulse_widths(plant):
    # eq. 4 inverted: p = p_d0 − p_dt ln(1 − ρ); ρ(p) = 1 − exp(−(p − p_d0)/p_dt), 0 below p_d0
    p = plant.ding[0]
    w = np.array([[50e-6, 131.405e-6, 300e-6, 800e-6, 1200e-6, 600e-6]])
    rho = plant.controls_of_widths(w)
    expect = np.maximum(1 - np.exp(-(w - p.pd0_s) / p.pdt_s), 0.0)
    np.testing.assert_allclose(rho, expect, atol=1e-15)
    back = plant.widths_of_controls(rho)
    np.testing.assert_allclose(back[w >= p.pd0_s], w[w >= p.pd0_s], rtol=1e-12)
    assert np.allclose(back[w < p.pd0_s], p.pd0_s)        # "off" is the threshold width
