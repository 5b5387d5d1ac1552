"""Compile a :class:`~fesmsk.plants.rowing_spec.RowingPlantSpec` into the FES-rowing Plant.

States x = [s (``seat``, m behind the ankles along the rail), ṡ (``seat_dot``), x_h
(``handle``, chain drawn out, m), ẋ_h (``handle_dot``), ω_f (``flywheel_dot``, rad/s),
F_m (``F_<muscle>``, Ding force, N), W (``work_J``, muscle work on the seat), W_arm
(``arm_work_J``, the voluntary arm pull's work), W_drag (``drag_work_J``, energy taken by the
flywheel's air drag), W_c (``clutch_loss_J``, the one-way clutch's slip loss), f_m
(``fatigue_<muscle>``, with ``spec.fatigue`` only: Ramos 2017 eq. 4.2, df/dt = (1 − f) u/T_f
− f/T_r with u = A_m/A_ref,m, the force acting as (1 − f) F_m, eq. 4.3, as in the cycling
plant)]; inputs u = [A_m (``A_<muscle>``, N/s), F_arm (``arm_force_N``, the
voluntary pull ≥ 0)]; controls p = [ρ_m (``amplitude_<muscle>``), F_arm (``arm_force_N``)]:
the pulse amplitudes map to A_m exactly as in the cycling plant (Coelho 2025 eq. 4 at the
pulse's knee angle) and the arm force passes through (``input``(x, p) = [A, F_arm]); data:
calcium (e_m, c_m) after the interval's pulse. The simulator sets the arm force from the
program (``plant_inputs``), the OCPs choose it per interval.

Mechanics (two rigid subsystems coupled by the arm link and the chain; docs/rowing.md):

- seat (:class:`fesmsk.ergometers.dynamics.ReducedRowingDynamics`: q = q(s), feet welded,
  trunk by the posture law q_tr(s), ankles follow the closure):
  M_red(s) s̈ + h_red(s, ṡ) = Σ_m f_m + Q_pas + F_stop − T_a ∂d/∂s,
  f_m = −F_T,m ∂l_m/∂s the seat force of muscle m's tendon force F_T,m (Hill, De Groote 2016,
  rigid tendon, activation a_m = s_FES k_m F_m / F_ref,m, k_m the spec's ``muscle_scale``) or,
  for an identified subject (``knee_torque``), f_m = J_knee s_m r_m F_m A_TV(s_m J_knee ṡ)
  (the identification's torque map, a_m = F_m / F_ref,m), Q_pas = Σ_j J_j M_j(q) − b Σ_j J_j² ṡ
  (Silder 2007 moments at hip, knee and ankle; linear damping), F_stop the rail stops;
- handle: m_h ẍ_h = −T_a ∂d/∂x_h − T_chain + F_handle_stop, m_h = handle + forearms and hands
  (Winter 2009 0.044 M);
- flywheel: I_f ω̇_f = τ_c − k ω_f² (Dudhia's drag law);
- d = |p_shoulder(s) − p_handle(x_h)| with p_shoulder = hip(s) + L_trunk (−cos q_tr, sin q_tr).

Ding force (Coelho 2025 eq. 3): dF_m/dt = A_m g_m(s) − F_m / (τ1 + τ2 g_m(s)).
"""

from __future__ import annotations

import math
from functools import lru_cache

import casadi as ca
import numpy as np

from fesmsk.ergometers.kind import Ergometer
from fesmsk._backend import ops
from fesmsk.ergometers.rowing_drivetrain import WINTER_FOREARM_HAND_MASS_FRACTION
from fesmsk.muscles import curves
from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.plants.plant import Plant
from fesmsk.plants.rowing_spec import RowingPlantSpec

__all__ = ["compile_rowing", "ROWING_JOINTS", "ROWING_OUTPUTS"]

ROWING_JOINTS = ("seat_slide", "pelvis_tilt", "hip_flexion_r", "knee_flexion_r",
                 "ankle_dorsiflexion_r", "hip_flexion_l", "knee_flexion_l",
                 "ankle_dorsiflexion_l")
ROWING_OUTPUTS = ("seat_ddot", "handle_ddot", "flywheel_ddot", "seat_force_muscles_N",
                  "seat_force_passive_N", "seat_force_stops_N", "arm_tension_N",
                  "chain_tension_N", "clutch_torque_Nm", "power_muscles_W", "activation",
                  "seat_force_per_muscle_N", "joint_angles_rad", "calcium", "mtu_length_m",
                  "mtu_velocity_m_s", "shoulder_handle_m", "flywheel_power_W",
                  "handle_x_m")


def shoulder_xy(s, geometry, trunk_m: float):
    """Shoulder (x forward, y up) relative to the ankle centres at seat position s (numpy or
    CasADi): hip(s) + L_trunk (−cos q_tr, sin q_tr)."""
    xp = ops(s)
    g = geometry
    q_tr = g.trunk(s)[0]
    a = g.rail_slope_rad
    return (-s * math.cos(a) - trunk_m * xp.cos(q_tr),
            g.hip_height_m - s * math.sin(a) + trunk_m * xp.sin(q_tr))


def handle_front_x_m(geometry, trunk_m: float, reach_m: float, margin_m: float = 0.05) -> float:
    """x of the handle's front stop (chain fully wound): straight arms at the catch
    (seat_min_m) plus ``margin_m``, so that the arms, not the stop, hold it at the catch."""
    sx, sy = shoulder_xy(geometry.seat_min_m, geometry, trunk_m)
    dy = sy - geometry.handle_height_m
    if not reach_m > abs(dy):
        from fesmsk.errors import InfeasibleError  # noqa: PLC0415
        raise InfeasibleError("arm reach", round(reach_m, 4), f"must exceed the shoulder–handle "
                              f"height difference {abs(dy):.4f} m", "at the catch")
    return float(sx + math.sqrt(reach_m ** 2 - dy ** 2) + margin_m)


def handle_xy(x_h, geometry, front_x_m: float):
    """Handle (x forward, y up): the chain drawn out by x_h from the front stop, along −X at
    handle height (the ``handle_slide`` joint)."""
    return (front_x_m - x_h, geometry.handle_height_m + 0.0 * x_h)


@lru_cache(maxsize=8)
def compile_rowing(spec: RowingPlantSpec) -> Plant:
    """The FES-rowing plant of ``spec`` (built once per spec and cached; immutable)."""
    from fesmsk.ergometers import build_rowing_model  # noqa: PLC0415
    from fesmsk.ergometers.dynamics import ReducedRowingDynamics  # noqa: PLC0415
    from fesmsk.muscles.layer import MuscleLayer  # noqa: PLC0415
    from fesmsk.plants.cycling import _reference, knee_torque_forces  # noqa: PLC0415

    g = spec.geometry
    asm = build_rowing_model(spec.table, g, check=spec.check_feasibility)
    dyn = ReducedRowingDynamics(asm)
    names = spec.muscle_names
    ms = spec.muscles
    nm = len(ms)
    refs = [_reference(m.ding, spec) for m in ms]
    height = float(spec.table.subject.height_m)
    mass = float(spec.table.total_mass_kg)
    trunk_m = float(spec.table.segments["trunk"].length_m)
    reach = spec.arm.reach(height)
    m_h = float(g.handle_mass_kg) + WINTER_FOREARM_HAND_MASS_FRACTION * mass
    ch = spec.chain

    s, sd = ca.SX.sym("seat"), ca.SX.sym("seat_dot")
    xh, xhd, wf = ca.SX.sym("handle"), ca.SX.sym("handle_dot"), ca.SX.sym("flywheel_dot")
    F = ca.SX.sym("F", nm)
    W, Wa, Wd = ca.SX.sym("work_J"), ca.SX.sym("arm_work_J"), ca.SX.sym("drag_work_J")
    Wc = ca.SX.sym("clutch_loss_J")
    fat = spec.fatigue
    fz = ca.SX.sym("fatigue", nm) if fat is not None else ca.SX.zeros(0)
    keep = (1.0 - fz) if fat is not None else ca.SX.ones(nm)      # Ramos 2017 eq. 4.3
    x = ca.vertcat(s, sd, xh, xhd, wf, F, W, Wa, Wd, Wc, fz)
    nx = x.shape[0]
    xdot = ca.SX.sym("xdot", nx)
    A, f_arm = ca.SX.sym("A", nm), ca.SX.sym("arm_force_N")
    u = ca.vertcat(A, f_arm)
    d = ca.SX.sym("calcium", 2 * nm)
    tsp = ca.SX.sym("s")
    p = ca.SX.sym("amplitude", nm)
    c_arm = ca.SX.sym("arm_force_N")
    pw = ca.SX.sym("pulse_width_s", nm)

    q, J, _ = dyn.q_map()(s)
    qi = {n: asm.joint_q_index(n) for n in ROWING_JOINTS}
    vi = {n: asm.model.joints[asm.model.getJointId(n)].idx_v for n in ROWING_JOINTS}
    M_red = dyn.M()(s)
    h_red = dyn.h()(s, sd)

    # --- muscles: Hill on paths (rigid tendon) or the identified knee-torque map ------------
    if spec.actuation == "hill":
        layer = MuscleLayer(asm, spec.muscle_set, muscles=list(names))
        scale = dict(spec.muscle_scale)
        gain = ca.DM([spec.fes_strength * scale.get(m.base, 1.0) / fr
                      for m, (fr, _) in zip(ms, refs)])
        act = gain * F * keep
        l_mt = layer.geometry.lengths_and_moment_arms(q)[0]
        dl = ca.jacobian(l_mt, s)
        v_mt = dl * sd
        Ft = layer.tendon_force(l_mt, v_mt, act, passive=spec.passive == "hill")
        f_m = -Ft * dl
    else:                  # τ_knee = s_m r_m F_m A_TV(s_m θ̇_knee), seat force J_knee τ_knee
        layer = None
        act = F * keep / ca.DM([fr for fr, _ in refs])
        l_mt = v_mt = ca.SX.zeros(nm)
        f_m = knee_torque_forces(ms, F * keep,
                                 {k: J[vi[f"knee_flexion_{k}"]] for k in "rl"}, sd)
    f_mus = ca.sum1(f_m)

    # --- passive joints (Silder 2007 + damping), stops --------------------------------------
    f_pas = ca.SX(0.0)
    if spec.passive == "silder2007":
        b = (curves.PASSIVE_DAMPING_NMS_PER_RAD if spec.passive_damping_Nms_per_rad is None
             else spec.passive_damping_Nms_per_rad)
        for side in "rl":
            hn, kn, an = (f"hip_flexion_{side}", f"knee_flexion_{side}",
                          f"ankle_dorsiflexion_{side}")
            mh, mk, ma = curves.silder2007_passive_moments(q[qi[hn]], q[qi[kn]], q[qi[an]])
            jh, jk, ja = J[vi[hn]], J[vi[kn]], J[vi[an]]
            f_pas = f_pas + jh * mh + jk * mk + ja * ma - b * (jh * jh + jk * jk + ja * ja) * sd
    f_stop = spec.stops.force_N(s, sd, g.seat_min_m, g.seat_max_m)

    # --- arm link, chain, flywheel ------------------------------------------------------------
    sx, sy = shoulder_xy(s, g, trunk_m)
    front = handle_front_x_m(g, trunk_m, reach)
    hx, hy = handle_xy(xh, g, front)
    dist = ca.sqrt((sx - hx) ** 2 + (sy - hy) ** 2)
    dd_ds, dd_dh = ca.jacobian(dist, s), ca.jacobian(dist, xh)
    d_dot = dd_ds * sd + dd_dh * xhd
    T_a = spec.arm.tension_N(dist, d_dot, f_arm, reach)
    tau_c = ch.clutch_torque_Nm(xhd, wf)
    T_chain = ch.bungee_N(xh) + tau_c / ch.sprocket_radius_m
    f_hstop = spec.handle_stops.force_N(xh, xhd, 0.0, 3.0)
    Q_s = f_mus + f_pas + f_stop - T_a * dd_ds
    Q_h = -T_a * dd_dh - T_chain + f_hstop
    sdd = (Q_s - h_red) / M_red
    hdd = Q_h / m_h
    drag = ch.drag_torque_Nm(wf)
    wfd = (tau_c - drag) / ch.inertia_kgm2

    # --- Ding force -----------------------------------------------------------------------------
    cal, dF = [], []
    for i, m in enumerate(ms):
        pm = m.ding
        c_i = d7.calcium_between_pulses(d[i], d[nm + i], tsp, pm.tauc_s)[1]
        cal.append(c_i)
        dF.append(d7.force_rhs(F[i], c_i, A[i], pm.tau1_s, pm.tau2_s, pm.km))
    dF, cal = ca.vertcat(*dF), ca.vertcat(*cal)
    dfat = ca.SX.zeros(0)
    if fat is not None:          # Ramos 2017 eq. 4.2, drive u = A/A_ref (normalised amplitude)
        from fesmsk.muscles.activation.fatigue import fatigue_rhs  # noqa: PLC0415
        dfat = ca.vertcat(*[fatigue_rhs(fz[i], A[i] / refs[i][1], fat.t_fatigue_s,
                                        fat.t_recovery_s) for i in range(nm)])
    p_arm = -f_arm * d_dot                       # the pull shortens d: positive work
    p_drag = drag * wf
    p_clutch = tau_c * (xhd / ch.sprocket_radius_m - wf)     # slip loss >= 0
    ode = ca.vertcat(sd, sdd, xhd, hdd, wfd, dF, f_mus * sd, p_arm, p_drag, p_clutch, dfat)
    res = ca.vertcat(xdot[0] - sd, M_red * xdot[1] + h_red - Q_s, xdot[2] - xhd,
                     m_h * xdot[3] - Q_h, ch.inertia_kgm2 * xdot[4] - (tau_c - drag),
                     xdot[5:5 + nm] - dF, xdot[5 + nm] - f_mus * sd, xdot[6 + nm] - p_arm,
                     xdot[7 + nm] - p_drag, xdot[8 + nm] - p_clutch, xdot[9 + nm:] - dfat)

    knee = {side: q[qi[f"knee_flexion_{side}"]] for side in "rl"}
    amp, rho, width = [], [], []
    for i, m in enumerate(ms):
        kr = knee[m.side] if m.ding.a_theta_poly else None
        amp.append(d7.force_scale(m.ding, kr) * p[i])
        rho.append(d7.pulse_amplitude(pw[i], m.ding, a_scale=1.0))
        width.append(m.ding.pd0_s - m.ding.pdt_s * ca.log(1.0 - p[i]))
    ang = ca.vertcat(*[q[qi[n]] for n in ROWING_JOINTS])

    state_names = ("seat", "seat_dot", "handle", "handle_dot", "flywheel_dot",
                   *[f"F_{n}" for n in names], "work_J", "arm_work_J", "drag_work_J",
                   "clutch_loss_J", *([f"fatigue_{n}" for n in names] if fat is not None
                                      else []))
    opts = {"cse": True}
    xa = ["x", "u", "d", "s"]
    outs = [sdd, hdd, wfd, f_mus, f_pas, f_stop, T_a, T_chain, tau_c, f_mus * sd, act, f_m, ang,
            cal, l_mt, v_mt, dist, tau_c * wf, hx]
    fns = {
        "ode": ca.Function("rowing_ode", [x, u, d, tsp], [ode], xa, ["xdot"], opts),
        "residual": ca.Function("rowing_residual", [x, xdot, u, d, tsp], [res],
                                ["x", "xdot", "u", "d", "s"], ["r"], opts),
        "input": ca.Function("rowing_input", [x, ca.vertcat(p, c_arm)],
                             [ca.vertcat(*amp, c_arm)], ["x", "p"], ["u"], opts),
        "amplitude_of_width": ca.Function("rowing_amplitude_of_width", [pw], [ca.vertcat(*rho)],
                                          ["pulse_width_s"], ["p"], opts),
        "pulse_width": ca.Function("rowing_pulse_width", [p], [ca.vertcat(*width)], ["p"],
                                   ["pulse_width_s"], opts),
        "outputs": ca.Function("rowing_outputs", [x, u, d, tsp], outs, xa,
                               list(ROWING_OUTPUTS), opts),
        "joint_angles": ca.Function("rowing_joint_angles", [s], [ang], ["seat"], ["q"], opts),
        "shoulder_handle_m": ca.Function("rowing_shoulder_handle", [s, xh], [dist],
                                         ["seat", "handle"], ["d"], opts),
    }
    rest = np.zeros(nx)
    rest[0] = g.seat_min_m
    rest[2] = 0.05                                # straight arms at the catch
    return Plant(
        name=spec.name, spec=spec, state_names=state_names,
        input_names=tuple(f"A_{n}" for n in names) + ("arm_force_N",),
        control_names=tuple(f"amplitude_{n}" for n in names) + ("arm_force_N",),
        data_names=tuple(f"e_{n}" for n in names) + tuple(f"c_{n}" for n in names),
        output_names=ROWING_OUTPUTS, functions=fns,
        control_lower=np.zeros(nm + 1),
        control_upper=np.array([float(d7.pulse_amplitude(spec.reference_pulse_width_s, m.ding,
                                                         a_scale=1.0)) for m in ms]
                               + [spec.arm.max_force_N]),
        muscles=names, channels={m.name: m.channel for m in ms},
        exact_states=tuple(f"F_{n}" for n in names), exact_inputs=tuple(f"A_{n}" for n in names),
        ding=tuple(m.ding for m in ms), reference_force_N=tuple(fr for fr, _ in refs),
        assembled=asm, joint_names=ROWING_JOINTS, locked_joints={}, muscle_layer=layer,
        input_scale=np.array([a_ref for _, a_ref in refs] + [100.0]), rest_state=rest,
        coordinate="seat", kind=Ergometer.ROWING,
        constants={"handle_mass_kg": m_h, "arm_reach_m": reach, "trunk_m": trunk_m,
                   "handle_front_x_m": front, "seat_min_m": g.seat_min_m, "seat_max_m": g.seat_max_m})

