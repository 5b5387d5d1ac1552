"""The compiled FES-rowing plant against independent references.

Subject 1.80 m, 75 kg male (de Leva), the Ramos 2017 rowing ergometer preset (constant trunk)
and the shipped rowing preset (trunk posture law). References:
(1) energy: a passive frictionless run (muscles silent, no passive joints, undamped stops and
    arms) must keep kinetic + potential energy — Pinocchio's computeKineticEnergy /
    computePotentialEnergy on q(s), plus handle, flywheel, bungee and stop energies — equal
    to its start less the energy the plant books as dissipated (flywheel drag, clutch slip);
(2) Pinocchio's own constraintDynamics on the full tree with the feet welded to the
    stretcher (RigidConstraintModel) gives the seat acceleration at random states, with
    the joint torques of the numeric (Pinocchio-path) muscle layer and Silder passive
    moments — no reduced coordinate involved;
(3) loop closure: the feet weld residuals at q(s) vanish along the rail;
(4) the flywheel spin-down ω(t) = ω0 / (1 + k ω0 t / I) (the drag-factor law, solved
    analytically) when the chain is at rest.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from fesmsk.anthropometry import Subject, segment_table
from fesmsk.ergometers import load_rowing_preset
from fesmsk.ergometers.loops import LoopClosure
from fesmsk.ergometers.rowing_drivetrain import ArmLink, ChainFlywheel, RailStops
from fesmsk.errors import InputError
from fesmsk.muscles import curves
from fesmsk.plants import compile_plant, nominal_rowing_spec
from fesmsk.plants.rowing_spec import RAMOS2017_MUSCLE_SCALE

TABLE = segment_table(Subject(1.80, 75.0, "male"))
RAMOS = load_rowing_preset("ramos2017_rowing")


@pytest.fixture(scope="module")
def plant():
    return compile_plant(nominal_rowing_spec(TABLE, RAMOS, fes_strength=1.0,
                                             muscle_scale=RAMOS2017_MUSCLE_SCALE))


def _handle_for_distance(plant, seat, d_target):
    """x_h on the front side of the shoulder where d(seat, x_h) = d_target (grid + bisection)."""
    dist = plant.functions["shoulder_handle_m"]
    grid = np.linspace(-1.0, 3.0, 4001)
    d = np.array(dist.map(grid.size)(np.full(grid.size, seat), grid)).ravel()
    lo, hi = -1.0, float(grid[int(np.argmin(d))])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(dist(seat, mid)) > d_target else (lo, mid)
    return 0.5 * (lo + hi)


def _zero_inputs(plant):
    return np.zeros(plant.nu), np.zeros(plant.n_data)


def test_feet_welds_close_along_the_rail(plant):
    asm = plant.assembled
    for s in np.linspace(RAMOS.seat_min_m, RAMOS.seat_max_m, 7):
        r = asm.loop_residual(asm.q_from_reduced(float(s)))
        assert np.max(np.abs(r)) < 1e-10, (s, r)


@pytest.mark.parametrize("preset", ["ramos2017_rowing", "rowing_ergometer"])
def test_passive_linkage_conserves_energy(preset):
    g = load_rowing_preset(preset)
    spec = nominal_rowing_spec(
        TABLE, g, passive="none", arm=ArmLink(damping_Ns_per_m=0.0, stop_damping_s_per_m=0.0),
        stops=RailStops(damping_s_per_m=0.0), handle_stops=RailStops(damping_s_per_m=0.0),
        chain=ChainFlywheel(drag_factor=110.0))
    pl = compile_plant(spec)
    asm, model = pl.assembled, pl.assembled.model
    data = model.createData()
    c = pl.constants
    ch, arm, st = spec.chain, spec.arm, spec.stops
    m_h, reach = c["handle_mass_kg"], c["arm_reach_m"]
    dist = pl.functions["shoulder_handle_m"]
    i = {n: pl.state_index(n) for n in ("seat", "seat_dot", "handle", "handle_dot",
                                        "flywheel_dot", "drag_work_J", "clutch_loss_J")}

    def energy(x):
        s, sd, xh, xhd, wf = (x[i[n]] for n in ("seat", "seat_dot", "handle", "handle_dot",
                                               "flywheel_dot"))
        q = asm.q_from_reduced(s)
        v = asm.dq_dx(s) * sd
        ke = pin.computeKineticEnergy(model, data, q, v)
        pe = pin.computePotentialEnergy(model, data, q)
        d = float(dist(s, xh))
        k = arm.stop_stiffness_N_per_m2
        e_arm = k * (max(d - reach, 0.0) ** 3 + max(arm.chest_m - d, 0.0) ** 3) / 3.0
        e_bungee = ch.bungee_tension_N * xh + 0.5 * ch.bungee_stiffness_N_per_m * xh ** 2
        e_stops = (float(st.potential_J(s, g.seat_min_m, g.seat_max_m))
                   + float(spec.handle_stops.potential_J(xh, 0.0, 3.0)))
        return (ke + pe + 0.5 * m_h * xhd ** 2 + 0.5 * ch.inertia_kgm2 * wf ** 2 + e_arm
                + e_bungee + e_stops), ke

    u, d = _zero_inputs(pl)
    x0 = pl.rest_state.copy()
    x0[i["seat"]] = 0.5 * (g.seat_min_m + g.seat_max_m)
    x0[i["seat_dot"]] = 0.4
    x0[i["handle"]] = _handle_for_distance(pl, x0[i["seat"]], reach)
    x0[i["flywheel_dot"]] = 5.0
    f = lambda t, x: np.array(pl.ode(x, u, d, 0.0)).ravel()  # noqa: E731
    sol = solve_ivp(f, (0.0, 1.0), x0, method="DOP853", rtol=1e-11, atol=1e-12)
    e0, ke0 = energy(x0)
    drift = max(abs(energy(x)[0] + x[i["drag_work_J"]] + x[i["clutch_loss_J"]] - e0)
                for x in sol.y.T)
    booked = sol.y[i["drag_work_J"], -1] + sol.y[i["clutch_loss_J"], -1]
    print(f"\n[energy] {preset}: max |E + W_drag + W_clutch − E0| = {drift:.2e} J "
          f"(KE0 {ke0:.2f} J, dissipated {booked:.3f} J, seat {sol.y[0].min():.3f}…"
          f"{sol.y[0].max():.3f} m)")
    assert booked > 0.0                      # the chain really drove the flywheel
    assert drift / ke0 < 1e-6


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_seat_acceleration_matches_constraint_dynamics(plant, seed):
    # Reference: pin.constraintDynamics on the full tree (trunk joint and handle locked at
    # their constant values, Ramos's fixed trunk), feet welded by RigidConstraintModels, with
    # the numeric muscle layer's joint torques and the Silder passive moments + damping.
    rng = np.random.default_rng(seed)
    asm, spec = plant.assembled, plant.spec
    s = float(rng.uniform(RAMOS.seat_min_m + 0.03, RAMOS.seat_max_m - 0.03))
    sd = float(rng.uniform(-0.8, 0.8))
    x = plant.rest_state.copy()
    x[plant.state_index("seat")], x[plant.state_index("seat_dot")] = s, sd
    mid = 0.5 * (spec.arm.chest_m + plant.constants["arm_reach_m"])   # arms bent: no tension
    x[plant.state_index("handle")] = _handle_for_distance(plant, s, mid)
    for j, m in enumerate(plant.muscles):
        x[plant.state_index(f"F_{m}")] = rng.uniform(0.0, 0.6) * plant.reference_force_N[j]
    u, d = _zero_inputs(plant)
    out = dict(zip(plant.output_names, plant.outputs(x, u, d, 0.0)))
    act = np.array(out["activation"]).ravel()
    assert abs(float(out["seat_force_stops_N"])) == 0
    # bent arms: only the passive arm damping c ḋ acts; with the trunk fixed the shoulder moves
    # with the seat, so its generalised force is −T_a ∂d/∂s on seat_slide (∂d/∂s by central
    # differences of the shoulder–handle distance)
    xh = float(x[plant.state_index("handle")])
    dist = plant.functions["shoulder_handle_m"]
    dd_ds = (float(dist(s + 1e-6, xh)) - float(dist(s - 1e-6, xh))) / 2e-6
    T_a = spec.arm.damping_Ns_per_m * dd_ds * sd
    assert abs(float(out["arm_tension_N"]) - T_a) < 1e-6

    model = asm.model
    q = asm.q_from_reduced(s, float(x[plant.state_index("handle")]))
    v = asm.dq_dx(s) * sd
    # active fibre force only (the plant's Silder moments stand for the passive tissues):
    # F = F_max (a f_L f_V + f_PE) cos α is affine in a, so τ(a) − τ(0) is the active part
    layer = plant.muscle_layer
    tau = layer.joint_torques(q, v, act) - layer.joint_torques(q, v, np.zeros_like(act))
    b = curves.PASSIVE_DAMPING_NMS_PER_RAD
    for side in "rl":
        names = [f"hip_flexion_{side}", f"knee_flexion_{side}", f"ankle_dorsiflexion_{side}"]
        idx = [asm.joint_q_index(n) for n in names]
        moments = curves.silder2007_passive_moments(*(q[k] for k in idx))
        for k, mom in zip(idx, moments):
            tau[k] += float(mom) - b * v[k]
    tau[asm.joint_q_index("seat_slide")] += -T_a * dd_ds
    locked = [model.getJointId("pelvis_tilt"), model.getJointId("handle_slide")]
    keep = [k for k in range(model.nv) if k not in
            [model.joints[j].idx_v for j in locked]]
    red = pin.buildReducedModel(model, locked, q)
    red.gravity.linear = model.gravity.linear
    rd = red.createData()
    cms = pin.StdVec_RigidConstraintModel()
    for side in "rl":
        cm = LoopClosure(f"foot_{side}", red, f"ankle_{side}", f"stretcher_{side}",
                         "weld").rigid_constraint_model()
        cms.append(cm)
    cds = pin.StdVec_RigidConstraintData([cm.createData() for cm in cms])
    pin.initConstraintDynamics(red, rd, cms, cds)
    prox = pin.ProximalSettings(1e-14, 1e-8, 200)
    ddq = pin.constraintDynamics(red, rd, q[keep], v[keep], tau[keep], cms, cds, prox)
    ref = float(ddq[red.joints[red.getJointId("seat_slide")].idx_v])
    got = float(out["seat_ddot"])
    print(f"\n[pinocchio] s = {s:.3f} m, ṡ = {sd:+.2f} m/s: s̈ plant {got:+.6f}, "
          f"constraintDynamics {ref:+.6f} m/s²")
    assert abs(got - ref) < 1e-6 * max(1.0, abs(ref))


def test_flywheel_spin_down_follows_the_drag_factor_law(plant):
    # Reference: I dω/dt = −k ω² ⇒ ω(t) = ω0 / (1 + k ω0 t / I), k = DF·1e-6 (Dudhia). The
    # chain is at rest (clutch open), so the flywheel is decoupled from the body.
    ch = plant.spec.chain
    x0 = plant.rest_state.copy()
    x0[plant.state_index("flywheel_dot")] = 120.0
    u, d = _zero_inputs(plant)
    iw = plant.state_index("flywheel_dot")
    f = lambda t, y: np.array([float(plant.ode(np.r_[x0[:iw], y, x0[iw + 1:]], u, d, 0)[iw])])  # noqa: E731
    sol = solve_ivp(f, (0.0, 3.0), [120.0], rtol=1e-10, atol=1e-10, t_eval=[3.0])
    exact = 120.0 / (1.0 + ch.drag_k_Nms2 * 120.0 * 3.0 / ch.inertia_kgm2)
    assert abs(sol.y[0, -1] - exact) < 1e-6


def test_clutch_is_one_sided():
    ch = ChainFlywheel()
    assert ch.clutch_torque_Nm(0.5, 100.0) == 0.0          # sprocket slower: open
    assert ch.clutch_torque_Nm(0.0, 0.0) == 0.0             # no slip, no torque
    slip = 10.0 / ch.sprocket_radius_m                      # z ≫ ε: τ → k_c (z − ε)
    assert abs(ch.clutch_torque_Nm(10.0, 0.0) - ch.clutch_gain_Nms * (slip - 0.5)) < 1e-3


def test_bad_force_element_input_names_the_field():
    with pytest.raises(InputError, match="ChainFlywheel.drag_factor"):
        ChainFlywheel(drag_factor=0.0)
    with pytest.raises(InputError, match="ArmLink.chest_m"):
        ArmLink(chest_m=2.0)
    with pytest.raises(InputError, match="passive"):
        nominal_rowing_spec(TABLE, RAMOS, passive="riener1999")
    with pytest.raises(InputError, match="muscle_scale"):
        dataclasses.replace(nominal_rowing_spec(TABLE, RAMOS), muscle_scale={"vasti": -1.0})


def test_rest_state_is_the_catch_with_straight_arms(plant):
    x = plant.rest_state
    s = x[plant.state_index("seat")]
    assert s == RAMOS.seat_min_m
    d = float(plant.functions["shoulder_handle_m"](s, x[plant.state_index("handle")]))
    assert abs(d - plant.constants["arm_reach_m"]) < 1e-9
    assert math.isclose(plant.initial_state(None)[0], s)


def test_seat_acceleration_with_the_trunk_law_matches_pinocchio_crba_and_nle():
    # Preset with the trunk posture law (pelvis tilt prescribed by s): reference from
    # Pinocchio's CRBA M(q) and nonLinearEffects on q(s), with J = dq/ds and J' by central
    # differences of the assembly's numeric q_from_reduced (Lagrange on the constrained
    # coordinate): s̈ = (Q − Jᵀ(M J' ṡ² + nle(q, J ṡ))) / (Jᵀ M J); Q = −T_a ∂d/∂s (arms).
    g = load_rowing_preset("rowing_ergometer")
    pl = compile_plant(nominal_rowing_spec(TABLE, g, passive="none"))
    asm, model = pl.assembled, pl.assembled.model
    data = model.createData()
    dist = pl.functions["shoulder_handle_m"]
    rng = np.random.default_rng(7)
    for _ in range(3):
        s = float(rng.uniform(g.seat_min_m + 0.03, g.seat_max_m - 0.03))
        sd = float(rng.uniform(-0.8, 0.8))
        x = pl.rest_state.copy()
        x[0], x[1] = s, sd
        mid = 0.5 * (pl.spec.arm.chest_m + pl.constants["arm_reach_m"])
        xh = _handle_for_distance(pl, s, mid)
        x[pl.state_index("handle")] = xh
        out = dict(zip(pl.output_names, pl.outputs(x, *_zero_inputs(pl), 0.0)))
        e = 1e-5
        J = (asm.q_from_reduced(s + e) - asm.q_from_reduced(s - e)) / (2 * e)
        dJ = (asm.q_from_reduced(s + e) - 2 * asm.q_from_reduced(s)
              + asm.q_from_reduced(s - e)) / e ** 2
        q, v = asm.q_from_reduced(s), J * sd
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = J @ (M @ dJ * sd ** 2 + pin.nonLinearEffects(model, data, q, v))
        dd_ds = (float(dist(s + e, xh)) - float(dist(s - e, xh))) / (2 * e)
        Q = -float(out["arm_tension_N"]) * dd_ds
        ref = (Q - h) / (J @ M @ J)
        assert abs(float(out["seat_ddot"]) - ref) < 1e-5 * max(1.0, abs(ref)), (s, ref)


# ----------------------------------------------------------------- Ramos 2017 fatigue states
def test_fatigue_scales_the_muscle_force_by_one_minus_f(plant):
    """Eq. 4.3: the fatigued plant at (F, f) gives the seat exactly the force the unfatigued
    plant gives at (1 − f) F (both Hill, same path and velocity)."""
    from fesmsk.muscles.activation.fatigue import RAMOS2017

    fp = compile_plant(dataclasses.replace(plant.spec, fatigue=RAMOS2017))
    assert fp.nx == plant.nx + len(plant.muscles)
    rng = np.random.default_rng(3)
    u, d = _zero_inputs(plant)
    for _ in range(4):
        x = np.array(plant.rest_state, float)
        x[0], x[1] = rng.uniform(0.45, 0.75), rng.uniform(-0.5, 0.5)
        F = rng.uniform(50.0, 500.0, len(plant.muscles))
        f = rng.uniform(0.0, 0.6, len(plant.muscles))
        xf = np.r_[x, f]
        for i, m in enumerate(plant.muscles):
            x[plant.state_index(f"F_{m}")] = F[i] * (1.0 - f[i])
            xf[fp.state_index(f"F_{m}")] = F[i]
        a = dict(zip(plant.output_names, plant.outputs(x, u, d, 0.01)))
        b = dict(zip(fp.output_names, fp.outputs(xf, np.zeros(fp.nu), d, 0.01)))
        assert float(b["seat_force_muscles_N"]) == pytest.approx(float(a["seat_force_muscles_N"]),
                                                                 rel=1e-10, abs=1e-9)


def test_fatigue_state_follows_the_analytic_solution_of_eq_4_2(plant):
    """Constant pulses on every muscle: the drive u = A/A_ref is constant from the first pulse,
    so eq. 4.2 has the closed form f(t) = f∞ (1 − exp(−k t)), k = u/T_f + 1/T_r,
    f∞ = (u/T_f)/k."""
    from fesmsk.control.stimulation import PulseInputReplay
    from fesmsk.muscles.activation.fatigue import Ramos2017FatigueParams
    from fesmsk.sim import SimulationOptions, simulate

    fat = Ramos2017FatigueParams(t_fatigue_s=2.0, t_recovery_s=3.0)   # fast: visible in 2 s
    fp = compile_plant(dataclasses.replace(plant.spec, fatigue=fat))
    nm = len(fp.muscles)
    rho = 0.6 * fp.control_upper[:nm]
    times = 0.02 * np.arange(100)
    widths = np.tile(fp.widths_of_controls(rho[None, :]), (times.size, 1))
    prog = PulseInputReplay(times, widths, np.zeros((times.size, 1)), ts_s=0.02)
    traj = simulate(fp, prog, SimulationOptions(duration_s=2.0, frequency_hz=50.0,
                                                initial_q=None, output_dt_s=0.01))
    A = np.array(fp.input(fp.rest_state, np.r_[rho, 0.0])).ravel()[:nm]
    u = A / fp.input_scale[:nm]
    t = traj.t_s
    for i, m in enumerate(fp.muscles):
        k = u[i] / fat.t_fatigue_s + 1.0 / fat.t_recovery_s
        expect = (u[i] / fat.t_fatigue_s) / k * (1.0 - np.exp(-k * t))
        assert np.max(np.abs(traj.states[f"fatigue_{m}"] - expect)) < 1e-6, m


# ------------------------------------------------------------------ stretcher fitted to the leg
@pytest.mark.parametrize("height_m,sex", [(1.60, "male"), (1.80, "male"), (1.95, "male"),
                                          (1.55, "female")])
def test_fit_stretcher_puts_the_catch_at_ramos_knee_angle(height_m, sex):
    """The fitted front stop gives the knee flexion of Ramos's Table 6.1 (113.461°) by the law
    of cosines on the hip–ankle distance (hip at (−s cos α, h − s sin α) from the ankles), and
    the stops keep their 0.36 m distance."""
    from fesmsk.ergometers.assembly import rowing_leg_lengths
    from fesmsk.ergometers.rowing import fit_stretcher

    table = segment_table(Subject(height_m, 70.0, sex))
    th, sh = rowing_leg_lengths(table)
    g = fit_stretcher(RAMOS, th, sh)
    s, a, h = g.seat_min_m, g.rail_slope_rad, g.hip_height_m
    L2 = (s * math.cos(a)) ** 2 + (h - s * math.sin(a)) ** 2
    flex = math.degrees(math.acos((L2 - th * th - sh * sh) / (2 * th * sh)))
    assert flex == pytest.approx(113.461, abs=1e-6)
    assert g.seat_max_m - g.seat_min_m == pytest.approx(RAMOS.seat_max_m - RAMOS.seat_min_m)


def test_short_subject_needs_the_fitted_stretcher():
    from fesmsk.errors import InfeasibleError
    from fesmsk.studies.rowing import rowing_plant

    with pytest.raises(InfeasibleError, match="hip_to_ankle_m"):
        rowing_plant(Subject(1.60, 60.0, "male"))
    p = rowing_plant(Subject(1.60, 60.0, "male"), fit_stretcher=True)
    assert p.spec.geometry.seat_min_m < RAMOS.seat_min_m
