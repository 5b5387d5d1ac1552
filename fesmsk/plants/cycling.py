"""Compile a :class:`~fesmsk.plants.spec.CyclingPlantSpec` into the FES-cycling :class:`Plant`.

States x = [θ (``crank``), θ̇ (``crank_dot``), F_m (``F_<muscle>``, N), W (``work_J``,
muscle work on the crank), W_B (``viscous_work_J``, energy taken by the viscous load B θ̇²),
f_m (``fatigue_<muscle>``, with Ramos fatigue only)]; inputs
u = A_m (``A_<muscle>``, N/s, held since the muscle's last pulse); controls c_m = the pulse's
amplitude factor (``amplitude_<muscle>``) ρ = 1 − exp(−(p − p_d0)/p_dt) ∈ [0, 1) of eq. 4,
so that A_m = a_m(θ_knee) ρ_m is linear in the control and the kink of eq. 4 at p = p_d0
(every width ≤ p_d0 is "off", ρ = 0) is no longer inside the problem; ``pulse_width`` /
``amplitude_of_width`` convert (p = p_d0 − p_dt ln(1 − ρ)); data d = (e_m, c_m) calcium just
after the interval's pulse.

- Mechanics (:class:`fesmsk.ergometers.dynamics.ReducedCycleDynamics`, q = q(θ) the loop
  closed posture): M(θ) θ̈ + h(θ, θ̇) = τ_mus + τ_pas + τ_load with M = Jᵀ M_tree J + I_crank
  (flywheel geared to the crank, Abdulla 2021 eq. 4, 19) + I_vehicle (moving tricycle:
  (m_vehicle + m_rider)(r_w G)²).
- Muscles, Ding 2007 (Coelho 2025 eq. 3): dF_m/dt = A_m g_m(s) − F_m/(τ1 + τ2 g_m(s)),
  g = c/(K_m + c), c(s) exact from d (eq. 1–2); the pulse sets A_m = a_m(θ_knee)(1 −
  exp(−(p − p_d0)/p_dt)) (eq. 4; ``input``). Crank torque of muscle m:
  Hill actuation τ_m = F_T,m Σ_c r_mc(q) J_c (tendon force along the path, moment arms
  r = −∂l/∂q, DESIGN.md), knee-torque actuation τ_m = J_knee s_m r_m F_m A_TV(s_m θ̇_knee).
- Passive (``silder2007`` default, or ``riener1999``): Σ_sides J_hip M_hip + J_knee M_knee of
  the joint-level passive moments at the posture (ankle at its lock) − b Σ_sides (J_hip² +
  J_knee²) θ̇ (linear joint damping b); ``hill``: the muscles' passive fibre force instead.
- Load: −μ0 tanh(θ̇/ω_s) − B θ̇ (Coelho 2025) + the tricycle's rolling resistance.
- Controlled clutch (``Flywheel(controlled_clutch=True)``, Abdulla 2021): states ω_f
  (``flywheel_dot``) and the clutch's dissipated energy (``clutch_loss_J``), input e
  (``clutch``, after the muscles' A): the clutch torque τ_c = e k (θ̇/R − ω_f) accelerates
  the flywheel, I_fw ω̇_f = τ_c, and loads the crank with −τ_c/R (output ``tau_clutch_Nm``);
  the slip dissipates τ_c (θ̇/R − ω_f) ≥ 0.
- Fatigue (``spec.fatigue``), drive u = A/A_ref (the pulse's normalised amplitude):
  Ramos 2017 eq. 4.2–4.3 df/dt = (1 − f) u/T_f − f/T_r, output × (1 − f)
  (``fatigue_<muscle>``); Riener fitness (Abdulla 2021 eq. 9–10) held as f = 1 − fit, output
  × (1 − f); Ding 2003 (eq. 5, 9, 11): states ``A_ratio_<m>`` (A/A_rest), ``tau1_<m>``,
  ``km_<m>`` driven by the muscle's force F; the force ODE then uses A·A_ratio and the
  fatigued τ1, K_m (and the exact force transition of the OCPs is off: ``exact_states`` ()).
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

import casadi as ca
import numpy as np

from fesmsk.errors import InputError
from fesmsk.muscles import curves
from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.muscles.activation.ding2003 import DingFatigueParams
from fesmsk.muscles.activation.ding2003 import fatigue_rhs as ding_fatigue_rhs
from fesmsk.muscles.activation.fatigue import RienerFitnessParams, fatigue_rhs, riener_fatigue_rhs
from fesmsk.plants.plant import Plant
from fesmsk.plants.spec import CyclingPlantSpec

__all__ = ["compile_cycling", "JOINTS"]

JOINTS = ("hip_flexion_r", "knee_flexion_r", "hip_flexion_l", "knee_flexion_l")
_OUTPUTS = ("crank_ddot", "tau_muscles_Nm", "tau_passive_Nm", "tau_load_Nm", "power_muscles_W",
            "activation", "tau_crank_per_muscle_Nm", "joint_angles_rad", "calcium",
            "tau_clutch_Nm", "mtu_length_m", "mtu_velocity_m_s")


def _a_max(ding: d7.Ding2007Params) -> float:
    """Largest force scale a over the identified knee range (a(θ)), or a_scale."""
    if not ding.a_theta_poly:
        return float(ding.a_scale_N_per_s)
    lo, hi = ding.a_theta_range_rad or (math.radians(40.0), math.radians(140.0))
    th = np.linspace(lo, hi, 201)
    return float(np.max(d7.a_of_theta(th, ding.a_theta_poly)))


def _reference(ding: d7.Ding2007Params, spec: CyclingPlantSpec) -> tuple[float, float]:
    """(F_ref, A_ref): peak force and amplitude of the strongest train at a(θ)'s maximum."""
    return _reference_of(ding, float(spec.reference_frequency_hz),
                         float(spec.reference_pulse_width_s))


#: (Ding parameters, frequency, width) -> (F_ref, A_ref) of :func:`_reference_of`
_REFERENCES: dict = {}
_REFERENCES_MAX = 4096


def _reference_of(ding: d7.Ding2007Params, frequency_hz: float, pulse_width_s: float):
    """:func:`_reference` cached per Ding parameters (the two legs share theirs)."""
    key = (ding, float(frequency_hz), float(pulse_width_s))
    if key not in _REFERENCES:
        prime_references((ding,), frequency_hz, pulse_width_s)
    return _REFERENCES[key]


def prime_references(dings, frequency_hz: float, pulse_width_s: float) -> None:
    """Compute the (F_ref, A_ref) of many Ding parameter sets at once into the cache of
    :func:`_reference_of` (:func:`~fesmsk.muscles.activation.ding2007.train_peak_forces_N`:
    one batched integration, equal bitwise to one at a time): a chunk of uncertainty draws
    pays ~one reference train instead of one per draw (0.1 s each)."""
    f, pw = float(frequency_hz), float(pulse_width_s)
    todo = list(dict.fromkeys(d for d in dings if (d, f, pw) not in _REFERENCES))
    if not todo:
        return
    flats = [dataclasses.replace(d, a_scale_N_per_s=_a_max(d), a_theta_poly=(),
                                 a_theta_range_rad=()) for d in todo]
    peaks = d7.train_peak_forces_N(flats, f, pw)
    if len(_REFERENCES) + len(todo) > _REFERENCES_MAX:
        _REFERENCES.clear()
    for d, flat, f_ref in zip(todo, flats, peaks):
        _REFERENCES[(d, f, pw)] = (f_ref, float(d7.pulse_amplitude(pw, flat)))


def reference_entry(key):
    """The cached (F_ref, A_ref) of ``key`` = (Ding parameters, frequency, width), or None."""
    return _REFERENCES.get(key)


#: the ``theta`` input of the ``*_theta`` functions (``ding_parameters``): per muscle, in the
#: plant's order, τ1 (s), τ2 (s), K_m, then the a(θ) coefficients a_0 … a_D (N/s, knee flexion
#: in rad); after the muscles, per muscle F_ref (N) and A_ref (N/s), the activation and
#: fatigue scales that depend on the Ding values (:func:`_reference`)
THETA_LAYOUT = ("tau1_s", "tau2_s", "km", "a_theta_poly_k", "...", "F_ref_N", "A_ref_N_per_s")


def theta_of(spec, refs=None) -> np.ndarray:
    """The ``theta`` (:data:`THETA_LAYOUT`) of the muscles of ``spec`` (a CyclingPlantSpec;
    ``refs``: their (F_ref, A_ref) when already computed)."""
    ms = spec.muscles
    refs = [_reference(m.ding, spec) for m in ms] if refs is None else refs
    return np.concatenate([np.concatenate([[m.ding.tau1_s, m.ding.tau2_s, m.ding.km,
                                            *m.ding.a_theta_poly] for m in ms]),
                           [fr for fr, _ in refs], [ar for _, ar in refs]])


def _ding_theta(spec, ms, refs):
    """(theta symbol or None, per muscle {tau1_s, tau2_s, km, scale, F_ref, A_ref}):
    the Ding values the dynamics use — numbers, or with ``spec.ding_parameters`` entries of
    one SX ``theta`` (:data:`THETA_LAYOUT`; ``scale`` is what ``force_scale`` reads)."""
    if not spec.ding_parameters:
        return None, [{"tau1_s": m.ding.tau1_s, "tau2_s": m.ding.tau2_s, "km": m.ding.km,
                       "scale": m.ding, "F_ref": fr, "A_ref": ar}
                      for m, (fr, ar) in zip(ms, refs)]
    if isinstance(spec.fatigue, DingFatigueParams) or not all(m.ding.a_theta_poly
                                                              for m in ms):
        raise InputError("ding_parameters", True, "needs a(θ) polynomials (identified "
                         "muscles) and no Ding 2003 fatigue")
    nm = len(ms)
    n_head = int(sum(3 + len(m.ding.a_theta_poly) for m in ms))
    theta = ca.SX.sym("theta", n_head + 2 * nm)
    out, k = [], 0
    for i, m in enumerate(ms):
        n = 3 + len(m.ding.a_theta_poly)
        t = theta[k:k + n]
        k += n
        out.append({"tau1_s": t[0], "tau2_s": t[1], "km": t[2],
                    "scale": {"a_scale_N_per_s": m.ding.a_scale_N_per_s,
                              "a_theta_poly": tuple(t[3 + j] for j in range(n - 3)),
                              "a_theta_range_rad": m.ding.a_theta_range_rad},
                    "F_ref": theta[n_head + i], "A_ref": theta[n_head + nm + i]})
    return theta, out


def knee_torque_forces(ms, F, J_knee: dict, qdot):
    """Generalized forces of knee-torque actuation on a 1-DOF plant (cycling crank, rowing
    seat): per muscle J_knee,side τ_knee with τ_knee = s_m r_m F_m A_TV(s_m J_knee q̇) (Anderson
    2007 torque-velocity when ω1, ω2 are given); ``J_knee``: {'r': ∂θ_knee,r/∂q, 'l': …},
    ``F`` the (fatigue-scaled) forces."""
    rows = []
    for i, m in enumerate(ms):
        jk = J_knee[m.side]
        tau_k = m.knee_sign * m.knee_moment_arm_m * F[i]
        if math.isfinite(m.omega1_rad_s) and math.isfinite(m.omega2_rad_s):
            tau_k = tau_k * curves.anderson_torque_velocity(m.knee_sign * jk * qdot,
                                                            m.omega1_rad_s, m.omega2_rad_s)
        rows.append(jk * tau_k)
    return ca.vertcat(*rows)


def _position_terms(spec, asm, dyn, layer, th, q, J, qi, vi) -> dict:
    """Exact crank-angle functions: {'M': [M_red], 'G': [gravity torque], 'passive':
    [elastic crank torque, damping coefficient], 'l_mt': path lengths, 'J_knee': [r, l]}."""
    g = spec.geometry
    out = {"M": [dyn.M()(th)], "G": [dyn.h()(th, 0.0)]}
    if spec.actuation == "knee_torque":
        out["J_knee"] = [J[vi["knee_flexion_r"]], J[vi["knee_flexion_l"]]]
    if spec.passive in ("silder2007", "riener1999"):
        moments = (curves.silder2007_passive_moments if spec.passive == "silder2007"
                   else curves.riener_passive_moments)
        b = (curves.PASSIVE_DAMPING_NMS_PER_RAD if spec.passive_damping_Nms_per_rad is None
             else spec.passive_damping_Nms_per_rad)
        tau_e, b_eff = ca.SX(0.0), ca.SX(0.0)
        for side in "rl":
            h_, k_ = f"hip_flexion_{side}", f"knee_flexion_{side}"
            mh, mk, _ = moments(q[qi[h_]], q[qi[k_]], g.ankle_dorsiflexion_rad)
            jh, jk = J[vi[h_]], J[vi[k_]]
            tau_e = tau_e + jh * mh + jk * mk
            b_eff = b_eff + b * (jh * jh + jk * jk)
        out["passive"] = [tau_e, b_eff]
    if layer is not None:
        out["l_mt"] = layer.geometry.lengths_and_moment_arms(q)[0]
    return out


@lru_cache(maxsize=16)
def compile_cycling(spec: CyclingPlantSpec) -> Plant:
    """The FES-cycling plant of ``spec`` (built once per spec and cached; immutable)."""
    from fesmsk.ergometers import build_cycle_model  # noqa: PLC0415
    from fesmsk.ergometers.dynamics import ReducedCycleDynamics  # noqa: PLC0415

    g = spec.geometry
    asm = build_cycle_model(spec.table, g, check=spec.check_feasibility)
    dyn = ReducedCycleDynamics(asm)
    ms = spec.muscles
    names = spec.muscle_names
    nm = len(ms)
    fat = spec.fatigue
    ding_fat = isinstance(fat, DingFatigueParams)
    refs = [_reference(m.ding, spec) for m in ms]

    th, w = ca.SX.sym("crank"), ca.SX.sym("crank_dot")
    F, W, WB = ca.SX.sym("F", nm), ca.SX.sym("work_J"), ca.SX.sym("viscous_work_J")
    if ding_fat:
        f = ca.SX.sym("ding_fatigue", 3 * nm)        # A/A_rest, tau1, K_m per muscle
        a_ratio, tau1_f, km_f = f[:nm], f[nm:2 * nm], f[2 * nm:]
    else:
        f = ca.SX.sym("fatigue", nm) if fat is not None else ca.SX.zeros(0)
    fw = g.flywheel if (g.flywheel is not None and g.flywheel.controlled_clutch) else None
    wf = (ca.vertcat(ca.SX.sym("flywheel_dot"), ca.SX.sym("clutch_loss_J")) if fw is not None
          else ca.SX.zeros(0))
    x = ca.vertcat(th, w, F, W, WB, f, wf)
    nx = x.shape[0]
    xdot = ca.SX.sym("xdot", nx)
    A = ca.SX.sym("A", nm)
    e_cl = ca.SX.sym("clutch") if fw is not None else ca.SX.zeros(0)
    u_all = ca.vertcat(A, e_cl)
    d = ca.SX.sym("calcium", 2 * nm)
    s = ca.SX.sym("s")
    p = ca.SX.sym("amplitude", nm)
    pw = ca.SX.sym("pulse_width_s", nm)

    q, J, _ = dyn.q_map()(th)
    qi = {n: asm.joint_q_index(n) for n in JOINTS}
    vi = {n: asm.model.joints[asm.model.getJointId(n)].idx_v for n in JOINTS}
    knee = {side: q[qi[f"knee_flexion_{side}"]] for side in "rl"}
    keep = (1.0 - f) if (fat is not None and not ding_fat) else ca.SX.ones(nm)
    layer = None
    if spec.actuation == "hill":
        from fesmsk.muscles.layer import MuscleLayer  # noqa: PLC0415
        layer = MuscleLayer(asm, spec.muscle_set, muscles=list(names))

    # --- everything that depends on the crank angle only -------------------------------
    pos = _position_terms(spec, asm, dyn, layer, th, q, J, qi, vi)
    M0, G_grav = pos["M"][0], pos["G"][0]
    dM = ca.jacobian(M0, th)

    # the Ding values of the dynamics: numbers, or entries of the input theta
    theta, ding_sym = _ding_theta(spec, ms, refs)

    # --- muscle crank torques ---------------------------------------------------------
    if layer is not None:
        gain = ca.DM([spec.fes_strength / fr for fr, _ in refs])
        act = gain * F * keep
        l_mt = pos["l_mt"]
        dl = ca.jacobian(l_mt, th)                       # (nm x 1): −(crank moment arm)
        v_mt = dl * w
        Ft = layer.tendon_force(l_mt, v_mt, act, passive=spec.passive == "hill")
        tc_m = -Ft * dl
    else:
        act = F * keep / (ca.DM([fr for fr, _ in refs]) if theta is None
                          else ca.vertcat(*[ds["F_ref"] for ds in ding_sym]))
        l_mt = v_mt = ca.SX.zeros(nm)                   # no paths: joint-level actuation
        tc_m = knee_torque_forces(ms, F * keep, dict(zip("rl", pos["J_knee"])), w)
    tau_mus = ca.sum1(tc_m)

    # --- passive joints, load, inertia ---------------------------------------------------
    tau_pas = ca.SX(0.0)
    if "passive" in pos:
        tau_pas = pos["passive"][0] - pos["passive"][1] * w
    ws = spec.coulomb_smoothing_rad_s
    tau_load = g.load.torque_Nm(w, ws)
    inertia_extra = 0.0
    rider = float(spec.table.total_mass_kg)
    if g.vehicle is not None:
        tau_load = tau_load + g.vehicle.rolling_torque_Nm(w, rider, ws)
        inertia_extra = g.vehicle.reflected_inertia_kgm2(rider)
    M = M0 + inertia_extra
    h = G_grav + 0.5 * dM * w * w          # h_red = G + ½ M' θ̇² (1-DOF reduced system)
    tau_cl, dwf = ca.SX(0.0), ca.SX.zeros(0)
    if fw is not None:                     # slipping clutch (Flywheel docstring)
        slip = w / fw.gear_ratio - wf[0]
        t_c = e_cl * fw.clutch_gain_Nms * slip
        tau_cl = -t_c / fw.gear_ratio
        dwf = ca.vertcat(t_c / fw.inertia_kgm2, t_c * slip)      # ω̇_f, dissipated power
    tau = tau_mus + tau_pas + tau_load + tau_cl
    acc = (tau - h) / M

    # --- Ding force, fatigue --------------------------------------------------------------
    cal, dF, dfat = [], [], []
    for i, m in enumerate(ms):
        pm = m.ding
        c_i = d7.calcium_between_pulses(d[i], d[nm + i], s, pm.tauc_s)[1]
        cal.append(c_i)
        tau1, km = (tau1_f[i], km_f[i]) if ding_fat else (ding_sym[i]["tau1_s"],
                                                          ding_sym[i]["km"])
        A_i = A[i] * a_ratio[i] if ding_fat else A[i]          # Ding 2003: A fatigues
        dF.append(d7.force_rhs(F[i], c_i, A_i, tau1, ding_sym[i]["tau2_s"], km))
        u_i = A[i] / ding_sym[i]["A_ref"]
        if ding_fat:
            dfat.append(ding_fatigue_rhs(F[i], a_ratio[i], tau1_f[i], km_f[i], 1.0, pm.tau1_s,
                                         pm.km, dataclasses.replace(
                                             fat, alpha_a_per_s2=fat.alpha_a_per_s2
                                             / _a_max(pm))))
        elif isinstance(fat, RienerFitnessParams):
            dfat.append(riener_fatigue_rhs(f[i], u_i, fat))
        elif fat is not None:
            dfat.append(fatigue_rhs(f[i], u_i, fat.t_fatigue_s, fat.t_recovery_s))
    dF, cal = ca.vertcat(*dF), ca.vertcat(*cal)
    if ding_fat:       # (dA, dtau1, dKm) per muscle -> [all dA, all dtau1, all dKm]
        dfat = ca.vertcat(*[d[0] for d in dfat], *[d[1] for d in dfat], *[d[2] for d in dfat])
    else:
        dfat = ca.vertcat(*dfat) if dfat else ca.SX.zeros(0)
    p_visc = g.load.viscous_Nms_per_rad * w * w
    ode = ca.vertcat(w, acc, dF, tau_mus * w, p_visc, dfat, dwf)
    nf = dfat.shape[0]
    res = ca.vertcat(xdot[0] - w, M * xdot[1] + h - tau, xdot[2:2 + nm] - dF,
                     xdot[2 + nm] - tau_mus * w, xdot[3 + nm] - p_visc,
                     xdot[4 + nm:4 + nm + nf] - dfat, xdot[4 + nm + nf:] - dwf)

    amp, rho, width = [], [], []
    for i, m in enumerate(ms):
        kr = knee[m.side] if m.ding.a_theta_poly else None
        amp.append(d7.force_scale(ding_sym[i]["scale"], kr) * p[i])
        rho.append(d7.pulse_amplitude(pw[i], m.ding, a_scale=1.0))
        width.append(m.ding.pd0_s - m.ding.pdt_s * ca.log(1.0 - p[i]))
    ang = ca.vertcat(*[q[qi[n]] for n in JOINTS])

    fat_names = (tuple(f"A_ratio_{n}" for n in names) + tuple(f"tau1_{n}" for n in names)
                 + tuple(f"km_{n}" for n in names)) if ding_fat else (
        tuple(f"fatigue_{n}" for n in names) if fat is not None else ())
    state_names = ("crank", "crank_dot", *[f"F_{n}" for n in names], "work_J", "viscous_work_J",
                   *fat_names, *(("flywheel_dot", "clutch_loss_J") if fw is not None else ()))
    opts = {"cse": True}
    xa = ["x", "u", "d", "s"]
    outs = [acc, tau_mus, tau_pas, tau_load, tau_mus * w, act, tc_m, ang, cal, tau_cl, l_mt,
            v_mt]
    extra = {}
    if theta is not None:        # the θ-dependent functions with θ an input, and each at θ
        extra = {"ode_theta": ca.Function("cycling_ode_theta", [x, u_all, d, s, theta], [ode],
                                          [*xa, "theta"], ["xdot"], opts),
                 "residual_theta": ca.Function("cycling_residual_theta",
                                               [x, xdot, u_all, d, s, theta], [res],
                                               ["x", "xdot", "u", "d", "s", "theta"], ["r"],
                                               opts),
                 "input_theta": ca.Function("cycling_input_theta", [x, p, theta],
                                            [ca.vertcat(*amp)], ["x", "p", "theta"], ["u"],
                                            opts),
                 "outputs_theta": ca.Function("cycling_outputs_theta", [x, u_all, d, s, theta],
                                              outs, [*xa, "theta"], list(_OUTPUTS), opts)}
        th0 = ca.DM(theta_of(spec))
        ode, res = ca.substitute(ode, theta, th0), ca.substitute(res, theta, th0)
        amp = [ca.substitute(a, theta, th0) for a in amp]
        outs = [ca.substitute(o, theta, th0) for o in outs]
    fns = {
        **extra,
        "ode": ca.Function("cycling_ode", [x, u_all, d, s], [ode], xa, ["xdot"], opts),
        "residual": ca.Function("cycling_residual", [x, xdot, u_all, d, s], [res],
                                ["x", "xdot", "u", "d", "s"], ["r"], opts),
        "input": ca.Function("cycling_input", [x, p], [ca.vertcat(*amp)], ["x", "p"], ["u"],
                             opts),
        "amplitude_of_width": ca.Function("cycling_amplitude_of_width", [pw],
                                          [ca.vertcat(*rho)], ["pulse_width_s"], ["p"], opts),
        "pulse_width": ca.Function("cycling_pulse_width", [p], [ca.vertcat(*width)], ["p"],
                                   ["pulse_width_s"], opts),
        "outputs": ca.Function("cycling_outputs", [x, u_all, d, s], outs, xa, list(_OUTPUTS),
                               opts),
        "joint_angles": ca.Function("cycling_joint_angles", [th], [ang], ["crank"], ["q"], opts),
        "crank_torque_per_muscle": ca.Function("cycling_crank_torque_per_muscle", [x], [tc_m],
                                               ["x"], ["tau_Nm"], opts),
    }
    return Plant(
        name=spec.name, spec=spec, state_names=state_names,
        input_names=tuple(f"A_{n}" for n in names) + (("clutch",) if fw is not None else ()),
        control_names=tuple(f"amplitude_{n}" for n in names),
        data_names=tuple(f"e_{n}" for n in names) + tuple(f"c_{n}" for n in names),
        output_names=_OUTPUTS, functions=fns,
        control_lower=np.zeros(nm),
        control_upper=np.array([float(d7.pulse_amplitude(spec.reference_pulse_width_s, m.ding,
                                                         a_scale=1.0)) for m in ms]),
        muscles=names, channels={m.name: m.channel for m in ms},
        exact_states=() if ding_fat else tuple(f"F_{n}" for n in names),
        exact_inputs=() if ding_fat else tuple(f"A_{n}" for n in names),
        ding=tuple(m.ding for m in ms), reference_force_N=tuple(fr for fr, _ in refs),
        assembled=asm, joint_names=JOINTS, locked_joints=dict(asm.locked_joints),
        muscle_layer=layer,
        # the vehicle's reflected inertia added to the legs' M_red (not a multibody body)
        constants={"vehicle_inertia_kgm2": float(inertia_extra)},
        input_scale=np.array([a_ref for _, a_ref in refs] + ([1.0] if fw is not None else [])),
        rest_state=np.concatenate([np.zeros(4 + nm), np.concatenate(
            [np.ones(nm), [m.ding.tau1_s for m in ms], [m.ding.km for m in ms]])
            if ding_fat else np.zeros(f.shape[0]), np.zeros(wf.shape[0])]))



def _template(spec: CyclingPlantSpec) -> CyclingPlantSpec:
    """``spec`` with the Ding values a draw changes (τ1, τ2, K_m, a(θ) coefficients, the
    sources naming the draw) set to fixed placeholders and ``ding_parameters``: every draw of
    one identified subject maps to the same template, compiled once (:func:`plant_at`)."""
    def canon(m):
        d = dataclasses.replace(m.ding, tau1_s=0.05, tau2_s=0.1, km=0.3,
                                a_theta_poly=(1000.0,) + (0.0,) * (len(m.ding.a_theta_poly) - 1),
                                a_scale_N_per_s=1000.0, source="template")
        return dataclasses.replace(m, ding=d, source="template")
    return dataclasses.replace(spec, muscles=tuple(canon(m) for m in spec.muscles),
                               ding_parameters=True, source="template")


def shares_template(spec) -> bool:
    """Whether ``spec`` can be built from a compiled template (:func:`plant_at`): identified
    knee-torque muscles with a(θ), no Ding 2003 fatigue."""
    return (isinstance(spec, CyclingPlantSpec) and spec.actuation == "knee_torque"
            and not spec.ding_parameters and all(m.ding.a_theta_poly for m in spec.muscles)
            and not isinstance(spec.fatigue, DingFatigueParams))


@lru_cache(maxsize=64)
def plant_at(spec: CyclingPlantSpec) -> Plant:
    """The plant of ``spec`` from the compiled template of its subject (:func:`_template`):
    the θ-dependent Functions evaluated at ``theta_of(spec)`` (an SX graph of the template's,
    no new mechanics), the Ding tuple and scales of ``spec``. Equal to
    ``compile_cycling(spec)`` (tests/test_uncertainty.py) at a fraction of its build time —
    what makes a draw of an identified subject cost its simulation only."""
    base = compile_cycling(_template(spec))
    refs = [_reference(m.ding, spec) for m in spec.muscles]
    th = ca.DM(theta_of(spec, refs))
    fns = dict(base.functions)
    for name in ("ode", "residual", "input", "outputs"):
        ft = base.functions[f"{name}_theta"]
        args = [ca.SX.sym(ft.name_in(i), ft.sparsity_in(i)) for i in range(ft.n_in() - 1)]
        out = ft.call([*args, th])
        fns[name] = ca.Function(base.functions[name].name(), args, out,
                                [ft.name_in(i) for i in range(ft.n_in() - 1)],
                                [ft.name_out(i) for i in range(ft.n_out())], {"cse": True})
    for name in ("ode_theta", "residual_theta", "input_theta", "outputs_theta"):
        del fns[name]
    fw = base.nu > len(spec.muscles)
    return dataclasses.replace(
        base, name=spec.name, spec=spec, functions=fns, ding=tuple(m.ding for m in spec.muscles),
        reference_force_N=tuple(fr for fr, _ in refs),
        input_scale=np.array([a_ref for _, a_ref in refs] + ([1.0] if fw else [])),
        template=base, theta=tuple(float(v) for v in np.array(th).ravel()))
