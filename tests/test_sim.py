"""Forward FES-cycling simulation on a compiled plant: conservation, convergence, Ding
consistency, windows, behaviour.

Independent references: Pinocchio's kinetic and potential energy of the full tree at q(φ),
v = J φ̇ (not the reduced dynamics); the activation area's own Ding 2007 integrator
(fesmsk.muscles.activation.ding2007.simulate) driven by the recorded pulse trains; the
geometry area's numpy MuscleLayer.crank_torque_per_muscle; hand-evaluated windows; Ramos
eq. 4.2 by scipy's solve_ivp.
"""

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from fesmsk.anthropometry import Subject, segment_table
from fesmsk.control.build import closed_loop, make_law
from fesmsk.control.laws import OpenLaw, PIDLaw
from fesmsk.control.pid import RAMOS2017_GAINS
from fesmsk.control.stimulation import StimulationController
from fesmsk.control.windows import in_window, rothe2001_schedule, rothe_zero_rad
from fesmsk.ergometers.cycle import CrankLoad
from fesmsk.ergometers.drivetrain import Tricycle
from fesmsk.ergometers.seats import rothe_standard_geometry
from fesmsk.errors import InputError
from fesmsk.muscles.activation import ding2007
from fesmsk.muscles.activation.fatigue import Ramos2017FatigueParams
from fesmsk.plants import compile_plant, nominal_cycling_spec
from fesmsk.sim import SimulationOptions, simulate
from fesmsk.units import RPM_TO_RAD_S

LOAD = CrankLoad(0.2, 1.0378)          # Coelho 2025
#: the trike on a trainer (the CLI default): without its inertia the bare legs + flywheel
#: (0.18-0.49 kg m^2) cannot carry the crank through the dead spots at this FES strength
TRAINER = Tricycle(rolling_coefficient=0.0)
MUSCLES = tuple(f"{m}_{s}" for s in ("r", "l")
                for m in ("rect_fem", "vasti", "hamstrings", "bifemsh", "glut_max"))


class _Silent(StimulationController):
    """Never stimulates."""

    def pulse(self, t, crank, w):
        return np.zeros(len(MUSCLES))


@pytest.fixture(scope="module")
def table():
    return segment_table(Subject(1.75, 70.0, "male"))


@pytest.fixture(scope="module")
def geometry(table):
    return rothe_standard_geometry(table, load=LOAD, vehicle=TRAINER)


@pytest.fixture(scope="module")
def plant(table, geometry):
    return compile_plant(nominal_cycling_spec(table, geometry, muscles=MUSCLES, passive="none"))


@pytest.fixture(scope="module")
def schedule(plant):
    L = plant.assembled.leg
    return rothe2001_schedule(rothe_zero_rad(L.thigh_m, L.leg_m, plant.spec.geometry,
                                             L.leg_angle0 - L.thigh_angle0))


def _controller(plant, schedule, mode="pi", open_loop_intensity=0.6,
                reference_rad_s=35 * RPM_TO_RAD_S):
    """Rothe windows + Ramos QHG-PI with braking 0.59 on every channel, or open loop."""
    law = (OpenLaw(open_loop_intensity) if mode == "open"
           else PIDLaw(RAMOS2017_GAINS["qhg-pi"], 0.02, braking=True))
    return closed_loop(plant, law, schedule, reference_rad_s, braking_gain=0.59)


@pytest.fixture(scope="module")
def closed_run(plant, schedule):
    return simulate(plant, _controller(plant, schedule),
                    SimulationOptions(3.0, initial_qdot=30 * RPM_TO_RAD_S,
                                      reference_rad_s=35 * RPM_TO_RAD_S))


def _energy(plant, phi, omega):
    """Kinetic + potential energy of the full Pinocchio tree (independent of ReducedDynamics)
    plus the vehicle's ½ I_v ω² (I_v = (m_vehicle + m_rider)(r_w G)², computed here)."""
    asm = plant.assembled
    m, d = asm.model, asm.model.createData()
    veh = plant.spec.geometry.vehicle
    I_v = ((veh.vehicle_mass_kg + plant.spec.table.total_mass_kg)
           * (veh.wheel_radius_m * veh.gear_ratio) ** 2) if veh else 0.0
    out = []
    for p, w in zip(phi, omega):
        q = asm.q_from_reduced(float(p))
        v = asm.dq_dx(float(p)) * float(w)
        out.append(pin.computeKineticEnergy(m, d, q, v) + pin.computePotentialEnergy(m, d, q)
                   + 0.5 * I_v * float(w) ** 2)
    return np.array(out)


def test_passive_linkage_conserves_energy(plant):
    free = compile_plant(dataclasses.replace(plant.spec, geometry=dataclasses.replace(
        plant.spec.geometry, load=CrankLoad(0.0, 0.0), vehicle=None)))
    tr = simulate(free, _Silent(), SimulationOptions(2.0, initial_qdot=2 * math.pi,
                                                     output_dt_s=0.01))
    E = _energy(free, tr.crank_rad, tr.crank_velocity_rad_s)
    ke0 = E[0] - _energy(free, [tr.crank_rad[0]], [0.0])[0]
    assert tr.crank_rad[-1] > 6.0                       # it really turns (~2 revolutions)
    assert np.max(np.abs(E - E[0])) / ke0 < 1e-5


def test_work_energy_balance_with_muscles_and_load(plant, schedule):
    # no Coulomb part: the load's work is exactly −viscous_work_J (a plant state)
    p = compile_plant(dataclasses.replace(plant.spec, geometry=dataclasses.replace(
        plant.spec.geometry, load=CrankLoad(0.0, 1.0378))))
    tr = simulate(p, _controller(p, schedule), SimulationOptions(2.0, initial_qdot=3.0))
    E = _energy(p, tr.crank_rad[::10], tr.crank_velocity_rad_s[::10])
    W = (tr.states["work_J"] - tr.states["viscous_work_J"])[::10]
    assert np.max(np.abs(tr.states["work_J"])) > 10.0      # muscles did real work
    np.testing.assert_allclose(E - E[0], W, atol=1e-4 * np.max(np.abs(tr.states["work_J"])))


def test_step_size_convergence(plant, schedule):
    # The gait10dof18musc conditional path points (rect_fem/vasti patella points switching at
    # knee flexion 81-84 deg, crossed twice per revolution) make the muscle torque jump, so the
    # fixed-step RK4 converges at about first order across those events (smooth stretches at
    # fourth order). Assert the error shrinks with the step and is small at the default step,
    # against a 4x finer reference, over the whole 0.5 s trajectory.
    runs = {}
    for h in (2e-3, 5e-4, 1.25e-4):
        tr = simulate(plant, _controller(plant, schedule, mode="open", open_loop_intensity=0.8),
                      SimulationOptions(0.5, initial_qdot=30 * RPM_TO_RAD_S,
                                        max_step_s=h, output_dt_s=0.01))
        runs[h] = np.array([tr.crank_rad, tr.crank_velocity_rad_s])
    err = {h: np.abs(runs[h] - runs[1.25e-4]).max(axis=1) for h in (2e-3, 5e-4)}
    assert np.all(err[2e-3] > 2.5 * err[5e-4])
    assert err[5e-4][0] < 5e-5 and err[5e-4][1] < 1e-3      # rad, rad/s (1e-3 rad/s = 0.01 rpm)


def test_ding_force_matches_activation_module(plant, closed_run):
    tr = closed_run
    for m in ("vasti_r", "hamstrings_l", "glut_max_r"):
        times, widths = tr.pulses.muscle_train(m)
        assert times.size > 10
        ref = ding2007.simulate(times, widths, float(tr.t_s[-1]), plant.spec.muscle(m).ding,
                                t_eval_s=tr.t_s)
        # both are RK4 with exact calcium, on different substep grids (2.5e-4 vs 5e-4 s)
        np.testing.assert_allclose(tr.force_N(m), ref.force_N, atol=1e-5 * ref.force_N.max())


def test_pulses_follow_windows_and_braking(plant, schedule):
    # start above the reference so that the PI output turns negative (braking) and back
    tr = simulate(plant, _controller(plant, schedule),
                  SimulationOptions(2.0, initial_qdot=45 * RPM_TO_RAD_S))
    p = tr.pulses
    d = schedule.delay_s
    assert np.any(p.intensity > 0) and np.any(p.intensity < 0)   # drive and braking occur
    for w in schedule.windows:
        for side, off in (("r", 0.0), ("l", math.pi)):
            m = tr.channels[f"{w.channel}_{side}"][0]
            width = p.width_s[:, p.muscles.index(m)]
            lead = p.crank_rad + np.maximum(p.measured_velocity_rad_s, 0.0) * d
            own = in_window(lead, w.on_rad + off, w.off_rad + off)
            other = in_window(lead, w.on_rad + off + math.pi, w.off_rad + off + math.pi)
            expected = np.where(p.intensity > 0, own, np.where(p.intensity < 0, other, False))
            np.testing.assert_array_equal(width > 0, expected)
            # width: Rothe map 500 us * u, braking 0.59 * |u| (Ramos QHG-PI)
            level = np.where(p.intensity > 0, p.intensity, -0.59 * p.intensity)
            np.testing.assert_allclose(width[expected], 500e-6 * np.minimum(level[expected], 1.0),
                                       rtol=1e-12)


def test_crank_torque_matches_numpy_layer(table, geometry):
    from fesmsk.muscles.layer import MuscleLayer

    hill = compile_plant(nominal_cycling_spec(table, geometry, muscles=MUSCLES, passive="hill"))
    phi, omega, a = 1.1, 3.5, 0.3
    x = np.zeros(hill.nx)
    x[hill.state_index("crank")], x[hill.state_index("crank_dot")] = phi, omega
    for i, m in enumerate(hill.muscles):        # a = s_FES F / F_ref
        x[hill.state_index(f"F_{m}")] = a * hill.reference_force_N[i] / hill.spec.fes_strength
    out = np.array(hill.functions["crank_torque_per_muscle"](x)).ravel()
    layer = MuscleLayer(hill.assembled, muscles=list(hill.muscles))
    ref = layer.crank_torque_per_muscle(omega / RPM_TO_RAD_S, geometry,
                                        activation={m: a for m in hill.muscles},
                                        crank_angle=[phi])
    for i, m in enumerate(hill.muscles):
        assert out[i] == pytest.approx(float(ref[m][0]), rel=1e-8, abs=1e-9)


def test_closed_loop_cadence_rises_toward_reference(closed_run):
    tr = closed_run
    t, cad = tr.t_s, tr.cadence_rpm
    late = cad[t >= 2.0]
    assert abs(late.mean() - 35.0) < 4.0               # reference 35 rpm (mean over ~0.6 rev)
    assert cad[t < 0.5].mean() < late.mean()
    assert tr.metrics["revolutions"] > 1.0


def _open(plant, schedule, intensity, T=2.0):
    return simulate(plant, _controller(plant, schedule, mode="open",
                                       open_loop_intensity=intensity),
                    SimulationOptions(T, initial_qdot=30 * RPM_TO_RAD_S,
                                      metric_windows_s=((1.0, T),), output_dt_s=0.01))


def test_more_stimulation_more_power_and_load_slows(plant, schedule):
    low, high = _open(plant, schedule, 0.5), _open(plant, schedule, 0.9)
    assert high.metrics["mean_muscle_power_W"] > low.metrics["mean_muscle_power_W"] + 1.0

    def with_load(B):
        g = dataclasses.replace(plant.spec.geometry, load=CrankLoad(0.2, B))
        return compile_plant(dataclasses.replace(plant.spec, geometry=g))

    light = _open(with_load(0.5), schedule, 0.8)
    heavy = _open(with_load(3.0), schedule, 0.8)
    assert heavy.metrics["mean_rpm"] < light.metrics["mean_rpm"] - 3.0


def test_fatigue_state_and_effect(plant, schedule):
    fast = Ramos2017FatigueParams(t_fatigue_s=1.0, t_recovery_s=30.0)
    tired_plant = compile_plant(dataclasses.replace(plant.spec, fatigue=fast))
    fresh = _open(plant, schedule, 0.8, T=1.5)
    tired = _open(tired_plant, schedule, 0.8, T=1.5)
    m = "vasti_r"
    f_m = tired.states[f"fatigue_{m}"]
    assert f_m[-1] > 0.05 and f"fatigue_{m}" not in fresh.states
    # independent: Ramos eq. 4.2 by solve_ivp with u = A/A_ref held from each pulse, A from
    # eq. 4 (ρ(p)), A_ref = A at the plant's reference width 1200 µs
    p = tired.pulses
    ding = tired_plant.spec.muscle(m).ding
    u = np.asarray(ding2007.pulse_amplitude(p.width_s[:, p.muscles.index(m)], ding, a_scale=1.0))
    u_ref = float(ding2007.pulse_amplitude(1200e-6, ding, a_scale=1.0))
    fired = p.width_s[:, p.muscles.index(m)] > 0
    f, t_prev, uk = 0.0, 0.0, 0.0
    for k in range(len(p.t_s) + 1):
        t_next = p.t_s[k] if k < len(p.t_s) else tired.t_s[-1]
        if t_next > t_prev:
            sol = solve_ivp(lambda t, x: [(1 - x[0]) * uk / 1.0 - x[0] / 30.0],
                            (t_prev, t_next), [f], rtol=1e-11, atol=1e-13)
            f = float(sol.y[0, -1])
        if k < len(p.t_s) and fired[k]:
            uk = u[k] / u_ref
        t_prev = t_next
    assert f_m[-1] == pytest.approx(f, abs=1e-7)
    # activation reduced by (1 - f) (Ramos eq. 4.3): less power at the same stimulation
    assert tired.metrics["mean_muscle_power_W"] < fresh.metrics["mean_muscle_power_W"]


def test_rothe_standard_seat_reaches_160_deg(table):
    from fesmsk.ergometers.cycle import leg_kinematics, leg_lengths

    g = rothe_standard_geometry(table)
    th, leg, dl = leg_lengths(table, g)
    phi = np.radians(np.arange(0.0, 360.0, 0.01))
    k = leg_kinematics(phi, th, leg, g.crank_length_m, g.seat_x_m, g.seat_y_m, g.trunk_rad, dl)
    # Rothe 2001 sec. 3.3.1: largest interior knee angle about 160 deg
    assert math.degrees(np.max(np.pi - k.knee_flexion)) == pytest.approx(160.0, abs=1e-3)
    with pytest.raises(InputError):
        rothe_standard_geometry(table, seat_y_m=1.5)


def test_bad_options_raise(plant, schedule):
    with pytest.raises(InputError):
        SimulationOptions(-1.0)
    with pytest.raises(InputError):
        SimulationOptions(1.0, metric_windows_s=((0.5, 2.0),))
    with pytest.raises(InputError):
        make_law("bang-bang")


def _held_drive(tired, tired_plant, m):
    """u = A/A_ref held from each pulse muscle ``m`` received (A from eq. 4, A_ref at 1200 µs)."""
    p = tired.pulses
    ding = tired_plant.spec.muscle(m).ding
    w = p.width_s[:, p.muscles.index(m)]
    u = np.asarray(ding2007.pulse_amplitude(w, ding, a_scale=1.0))
    u_ref = float(ding2007.pulse_amplitude(1200e-6, ding, a_scale=1.0))
    return p.t_s, np.where(w > 0, u / u_ref, np.nan)


def test_riener_fitness_fatigue_in_the_plant(plant, schedule):
    # Abdulla 2021 eq. 9-10 by solve_ivp (written here): dfit/dt = (fit_min - fit) u lam/T_fat
    # + (1 - fit)(1 - u lam)/T_rec, lam = 1 - beta + beta (f/100)^2 at 35 Hz; the plant holds
    # f = 1 - fit. Fast constants (T_fat 1 s) so that 1.5 s shows it.
    from fesmsk.muscles.activation.fatigue import RienerFitnessParams

    prm = RienerFitnessParams(fit_min=0.1, t_fat_s=1.0, t_rec_s=30.0, beta=0.6)
    tired_plant = compile_plant(dataclasses.replace(plant.spec, fatigue=prm))
    tired = _open(tired_plant, schedule, 0.8, T=1.5)
    m = "vasti_r"
    lam = 1 - 0.6 + 0.6 * 0.35 ** 2
    ts, us = _held_drive(tired, tired_plant, m)
    fit, t_prev, uk = 1.0, 0.0, 0.0
    for k in range(len(ts) + 1):
        t_next = ts[k] if k < len(ts) else tired.t_s[-1]
        if t_next > t_prev:
            sol = solve_ivp(lambda t, x: [(0.1 - x[0]) * uk * lam / 1.0
                                          + (1 - x[0]) * (1 - uk * lam) / 30.0],
                            (t_prev, t_next), [fit], rtol=1e-11, atol=1e-13)
            fit = float(sol.y[0, -1])
        if k < len(ts) and np.isfinite(us[k]):
            uk = us[k]
        t_prev = t_next
    assert tired.states[f"fatigue_{m}"][-1] == pytest.approx(1.0 - fit, abs=1e-7)
    assert 1.0 - fit > 0.05


def test_ding2003_fatigue_in_the_plant(plant, schedule):
    # Ding 2003 eq. 1-2, 5, 9, 11 for one muscle by solve_ivp, written here from the paper:
    # calcium C_N from the pulse train (sum of exponentials with R_i), force
    # dF/dt = A s - F/(tau1 + tau2 s), s = C/(K_m + C), and dA/dt = -(A - A_rest)/tau_fat
    # + alpha_A F, dtau1/dt = -(tau1 - tau1_rest)/tau_fat + alpha_tau1 F, dK_m/dt = -(K_m -
    # K_m,rest)/tau_fat + alpha_Km F (Doll 2015's alpha_A). Fast fatigue (alpha x 200) so 1.5 s
    # shows it. R0 stays at rest (the plant's calcium is outside its ODE).
    from fesmsk.muscles.activation.ding2003 import DingFatigueParams

    fp = DingFatigueParams(alpha_a_per_s2=-0.40 * 200, alpha_tau1_per_N=2.1e-5 * 200,
                           alpha_km_per_s_N=1.9e-5 * 200, tau_fat_s=127.0)
    tired_plant = compile_plant(dataclasses.replace(plant.spec, fatigue=fp))
    tired = _open(tired_plant, schedule, 0.8, T=1.5)
    m = "vasti_r"
    d = tired_plant.spec.muscle(m).ding
    p = tired.pulses
    w = p.width_s[:, p.muscles.index(m)]
    tp, wp = p.t_s[w > 0], w[w > 0]
    A_p = np.asarray(ding2007.pulse_amplitude(wp, d))        # A of each pulse (eq. 4), N/s
    R = np.ones(tp.size)
    R[1:] = 1 + (d.r0 - 1) * np.exp(-np.diff(tp) / d.tauc_s)

    def rhs(t, x):
        F, Ar, t1, km = x
        past = tp <= t + 1e-12
        if not np.any(past):
            return [0.0, -(Ar - 1) / 127.0, -(t1 - d.tau1_s) / 127.0, -(km - d.km) / 127.0]
        k = np.nonzero(past)[0]
        # C_N = sum_i R_i (t - t_i)/tauc exp(-(t - t_i)/tauc) (the solution of Ding eq. 1)
        dt_i = t - tp[k]
        C = np.sum(R[k] * dt_i / d.tauc_s * np.exp(-dt_i / d.tauc_s))
        s = C / (km + C)
        A = A_p[k[-1]] * Ar
        return [A * s - F / (t1 + d.tau2_s * s),
                -(Ar - 1) / 127.0 + fp.alpha_a_per_s2 / d.a_scale_N_per_s * F,
                -(t1 - d.tau1_s) / 127.0 + fp.alpha_tau1_per_N * F,
                -(km - d.km) / 127.0 + fp.alpha_km_per_s_N * F]

    edges = np.concatenate([[0.0], tp, [tired.t_s[-1]]])
    x = [0.0, 1.0, d.tau1_s, d.km]
    for a, b in zip(edges[:-1], edges[1:]):
        if b > a:
            x = solve_ivp(rhs, (a, b), x, rtol=1e-10, atol=1e-12, max_step=1e-3).y[:, -1]
    st = tired.states
    assert st[f"A_ratio_{m}"][-1] == pytest.approx(x[1], rel=2e-4)
    assert st[f"tau1_{m}"][-1] == pytest.approx(x[2], rel=2e-4)
    assert st[f"km_{m}"][-1] == pytest.approx(x[3], rel=2e-4)
    assert st[f"F_{m}"][-1] == pytest.approx(x[0], rel=2e-3, abs=1e-3 * np.max(st[f"F_{m}"]))
    assert x[1] < 0.97 and x[2] > d.tau1_s * 1.02           # it really fatigued


def test_buffered_stepper_equals_the_mapaccum_call(plant):
    """PlantStepper.advance (a FunctionBuffer on numpy arrays, the substep times computed
    inside) gives the state of the plain mapaccum call on DMs bitwise; so does the buffered
    pulse-input Function."""
    import casadi as ca

    from fesmsk.sim import PlantStepper
    from fesmsk.sim.integrator import NumpyFunction
    rng = np.random.default_rng(3)
    st = PlantStepper(plant)
    nm = len(plant.muscles)
    for span in (2e-4, 1.3e-3, 5e-3):
        x = np.array(plant.rest_state, float)
        x[:2 + nm] += rng.uniform(0.0, 1.0, 2 + nm) * np.r_[6.0, 4.0, [60.0] * nm]
        u, d = rng.uniform(0, 3000, plant.nu), rng.uniform(0, 1, plant.n_data)
        n = max(1, math.ceil(span / st.max_step_s - 1e-9))
        h = span / n
        ref = np.array(st._chain(n)(x, u, d, ca.DM(np.arange(n) * h).T, h)[:, -1]).ravel()
        np.testing.assert_array_equal(st.advance(x, u, d, span), ref)
        p = rng.uniform(0, 0.9, plant.np_)
        np.testing.assert_array_equal(NumpyFunction(plant.input)(x, p)[0],
                                      np.array(plant.input(x, p)).ravel())
    assert PlantStepper(plant)._substep is st._substep        # shared per plant
