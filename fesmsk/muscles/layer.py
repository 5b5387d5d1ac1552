"""Muscle layers: activation × contraction (Hill) × geometry -> joint torques and crank torques.

:class:`MuscleLayer` (Hill-type muscles on paths, De Groote et al. 2016 curves from
:mod:`fesmsk.muscles.curves`) and :class:`AndersonTorqueLayer` (joint-level torque
generators of Anderson et al. 2007 as used by Jafari 2022 eq. 1–3) share one interface:

- ``joint_torques(q, qdot, activation)`` -> τ over the model's nv (numpy (N, nv) / (nv,), or
  CasADi (nv x 1)); muscles act only on the leg joints they cross;
- ``crank_torque_per_muscle(cadence_rpm, geometry, activation=1.0, n=72, crank_angle=None)``
  -> :class:`CrankTorques` {muscle: crank torque (N·m) per crank angle}, the leg posture
  q(φ) and q̇ = J φ̇ from :func:`fesmsk.ergometers.cycle.leg_kinematics` (left leg at φ + π),
  τ_crank = J_hip τ_hip + J_knee τ_knee (the ankle is held by the orthosis).

Hill-type contraction of one muscle-tendon unit (DESIGN.md "Muscles"), all SI:

- rigid tendon (default): fibre length at constant thickness h = l_opt sin α0,
  l_m = sqrt(h² + (l_mt − l_ts)²), cos α = (l_mt − l_ts)/l_m, fibre velocity
  v_m = v_mt cos α with v_mt = ∂l/∂q q̇ = −rᵀ q̇;
- normalised l̃ = l_m/l_opt, ṽ = v_m/(v_max l_opt) (clipped to [−1, 1], lengthening > 0);
- tendon force F = F_max (a f_L(l̃) f_V(ṽ) + f_PE(l̃)) cos α, the Hill factors applied to the
  force output and the passive force (clipped at 0) added separately;
- compliant tendon (``tendon='compliant'``): the state is the normalised tendon force
  F̃_T (De Groote 2016 explicit formulation): l_t = l_ts f_T⁻¹(F̃_T) gives the fibre
  length, f_V⁻¹((F̃_T/cos α − f_PE)/(a f_L)) the fibre velocity and
  dF̃_T/dt = f_T'(l̃_T) (v_mt − v_m/cos α)/l_ts (:meth:`MuscleLayer.tendon_force_rate`),
  with v_m/cos α the fibre's contribution to MTU velocity at constant thickness;
  :meth:`MuscleLayer.equilibrium_tendon_force` solves the isometric equilibrium
  (numpy, bisection) for initial states.

Joint torques τ = −(∂l/∂q)ᵀ F = rᵀ F (fesmsk sign: flexion positive).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from fesmsk._backend import is_symbolic, ops
from fesmsk.errors import InputError, check_choice
from fesmsk.muscles import curves
from fesmsk.muscles.geometry import MuscleGeometry
from fesmsk.units import RPM_TO_RAD_S

__all__ = ["MuscleLayer", "AndersonTorqueLayer", "TorqueGenerator", "CrankTorques"]

_MIN_ACTIVE = 1e-3       # floor of a f_L in the inverse force-velocity (compliant tendon)


class CrankTorques(dict):
    """{muscle: crank torque (N·m) at each crank angle}; ``.crank_angle`` (rad) alongside."""

    def __init__(self, torques: dict, crank_angle, cadence_rpm: float):
        super().__init__(torques)
        self.crank_angle = np.asarray(crank_angle, float)
        self.cadence_rpm = float(cadence_rpm)

    def total(self):
        return sum(self.values())


class _CrankMixin:
    """crank_torque_per_muscle for any layer with ``_per_muscle_joint_torques``."""

    def _leg_dims(self):
        g = self.geometry if hasattr(self, "geometry") else self._geom
        model, data = g.model, g.data
        import pinocchio as pin
        pin.framesForwardKinematics(model, data, g.q0)
        p = {n: np.array(data.oMf[model.getFrameId(n)].translation)
             for n in ("hip_r", "knee_r", "ankle_r", "pedal_r")}
        return {"thigh_m": float(np.linalg.norm(p["knee_r"] - p["hip_r"])),
                "shank_m": float(np.linalg.norm(p["ankle_r"] - p["knee_r"])),
                "ankle_height_m": float(np.linalg.norm(p["pedal_r"] - p["ankle_r"]))}

    def crank_torque_per_muscle(self, cadence_rpm, geometry, activation=1.0, n=72,
                                crank_angle=None) -> CrankTorques:
        """Crank torque of each muscle over a revolution (or at ``crank_angle``, rad).

        ``geometry``: :class:`fesmsk.ergometers.cycle.CycleGeometry`; ``activation``: scalar
        or {muscle: value} (constant over the revolution); cadence ≥ 0 rpm (0: isometric).
        """
        from fesmsk.ergometers.cycle import check_cycle_feasible, leg_kinematics, leg_lengths

        if not (np.isfinite(cadence_rpm) and 0 <= cadence_rpm <= 200):
            raise InputError("cadence_rpm", cadence_rpm, "must lie in [0, 200] rpm")
        if crank_angle is None:
            if int(n) < 2:
                raise InputError("n", n, "must be >= 2 samples per revolution")
            crank_angle = np.linspace(0.0, 2.0 * np.pi, int(n), endpoint=False)
        shape = np.shape(crank_angle)
        phi = np.ravel(np.asarray(crank_angle, float))
        dims = self._leg_dims()
        check_cycle_feasible(dims, geometry)
        thigh, leg, delta = leg_lengths(dims, geometry)
        omega = cadence_rpm * RPM_TO_RAD_S
        out = {}
        for side, shift in (("r", 0.0), ("l", np.pi)):
            names = [m for m in self.muscle_names if m.endswith(f"_{side}")]
            if not names:
                continue
            kin = leg_kinematics(phi + shift, thigh, leg, geometry.crank_length_m,
                                 geometry.seat_x_m, geometry.seat_y_m, geometry.trunk_rad, delta)
            tau = self._per_muscle_joint_torques(side, kin.hip_flexion, kin.knee_flexion,
                                                 geometry.ankle_dorsiflexion_rad,
                                                 kin.d_hip * omega, kin.d_knee * omega,
                                                 names, activation)
            for m in names:
                th, tk = tau[m]
                out[m] = np.reshape(kin.d_hip * th + kin.d_knee * tk, shape)
        return CrankTorques(out, np.reshape(phi, shape), cadence_rpm)


class MuscleLayer(_CrankMixin):
    """Hill-type muscles on the paths of a muscle set, attached to a body or assembled model.

    ``activation_model``: the FES activation dynamics (e.g. a Ding 2007 or Riener model) whose
    normalised output a ∈ [0, 1] is the ``activation`` passed to the methods; the layer is
    stateless apart from the tendon-force state of the compliant option. ``muscles`` selects
    muscles by exact name ``'<muscle>_<side>'`` (default: all of both legs).
    ``numeric_backend``: see :class:`~fesmsk.muscles.geometry.MuscleGeometry` (``'casadi'``
    maps the compiled geometry over numpy batches, for seat grids and long revolutions).
    """

    def __init__(self, body_or_assembled, muscle_set="gait10dof18musc", activation_model=None,
                 muscles=None, tendon: str = "rigid", numeric_backend: str = "pinocchio",
                 curve_constants: str = curves.DEFAULT_CURVES):
        self.geometry = MuscleGeometry(body_or_assembled, muscle_set, muscles, numeric_backend)
        self.activation_model = activation_model
        self.tendon = check_choice("tendon", tendon, ("rigid", "compliant"))
        #: the De Groote 2016 curve constants (:data:`fesmsk.muscles.curves.CURVE_SETS`;
        #: default OpenSim's DeGrooteFregly2016Muscle constants)
        self.curve_constants = curves.curve_constants(curve_constants)
        self.muscle_names = list(self.geometry.names)
        ms = self.geometry.muscle_set
        specs = [ms.lookup(m)[0].mtu for m in self.muscle_names]
        # OpenSim's Scale tool (Muscle::postScale): l_opt and l_ts scale with the MTU length
        # at the default pose (all coordinates 0, ankle included: computed from the segment
        # scale factors, so a locked ankle does not change it), so that the scaled subject's
        # fibres sit at the generic normalised lengths; without it a 10 % longer path
        # stretches a 0.11 m fibre by 0.35 l_opt (docs/muscles.md)
        base = [ms.lookup(m) for m in self.muscle_names]
        self.length_scale = np.array([
            ms.default_length_m(spec.name, self.geometry.scales[side])
            / ms.default_length_m(spec.name) for spec, side in base])
        self.f_max = np.array([s.f_max_N for s in specs])
        self.l_opt = np.array([s.l_opt_m for s in specs]) * self.length_scale
        self.l_ts = np.array([s.l_ts_m for s in specs]) * self.length_scale
        self.alpha0 = np.array([s.pennation_rad for s in specs])
        self.v_max = np.array([s.v_max_lopt_per_s for s in specs])
        self.nv = self.geometry.model.nv
        self._cols = [self.geometry.v_index[c] for c in self.geometry.coordinates]

    @property
    def muscles(self):
        return self.muscle_names

    def index(self, name: str) -> int:
        """Column of muscle ``name`` (exact match; InputError listing the known names)."""
        if name not in self.muscle_names:
            raise InputError("muscle", name, f"unknown; known: {', '.join(self.muscle_names)}")
        return self.muscle_names.index(name)

    # ------------------------------------------------------------------ inputs
    def _activation(self, activation, like):
        if is_symbolic(activation):
            return activation
        if isinstance(activation, dict):
            for k in activation:
                self.index(k)
            activation = [float(activation.get(m, 0.0)) for m in self.muscle_names]
        a = np.asarray(activation, float)
        if a.ndim and a.shape[-1] != len(self.muscle_names):
            raise InputError("activation", a.shape, f"needs {len(self.muscle_names)} values "
                             "(one per muscle) or a scalar or a {muscle: value} dict")
        if np.any((a < 0) | (a > 1)):
            raise InputError("activation", float(a.min() if np.any(a < 0) else a.max()),
                             "must lie in [0, 1]")
        if is_symbolic(like):
            return ca.DM(np.broadcast_to(a, (len(self.muscle_names),)))
        return a

    def _kinematics(self, q, qdot):
        """(l_mt, v_mt, r): numpy (N, m), (N, m), (N, m, c) or CasADi (m x 1), (m x 1), (m x c)."""
        g = self.geometry
        if is_symbolic(q, qdot):
            l, r = g.lengths_and_moment_arms(q)
            qd = ca.vertcat(*[qdot[c] for c in self._cols])
            return l, -ca.mtimes(r, qd), r
        Q = g._as_batch(q)
        Qd = np.atleast_2d(np.asarray(qdot, float))
        l, r = g.lengths_and_moment_arms(Q)
        v = -np.einsum("nmc,nc->nm", r, Qd[:, self._cols])
        return l, v, r

    def mtu_kinematics(self, q, qdot):
        """(l_mt, v_mt): path lengths (m) and lengthening velocities (m/s) per muscle, numpy
        (N, m) / (m,) or CasADi (m x 1) (the inputs of :meth:`fibre_state`)."""
        l_mt, v_mt, _ = self._kinematics(q, qdot)
        if not is_symbolic(l_mt) and np.ndim(q) == 1:
            return l_mt[0], v_mt[0]
        return l_mt, v_mt

    def _params(self, like):
        if is_symbolic(like):
            return tuple(ca.DM(x) for x in (self.f_max, self.l_opt, self.l_ts, self.alpha0, self.v_max))
        return self.f_max, self.l_opt, self.l_ts, self.alpha0, self.v_max

    # ------------------------------------------------------------------ contraction
    def _fibre_length(self, l_mt, l_t):
        """(l_m, cos α): fibre length at constant thickness l_opt sin α0 for tendon length l_t."""
        xp = ops(l_mt, l_t)
        _, l_opt, _, a0, _ = self._params(l_mt)
        h = l_opt * ops(l_mt).sin(a0)
        x = xp.fmax(l_mt - l_t, 1e-6)
        l_m = xp.sqrt(h * h + x * x)
        return l_m, x / l_m

    def fibre_state(self, l_mt, v_mt):
        """Rigid tendon: (l̃_m, ṽ_m, cos α) from MTU length and velocity (backend-generic)."""
        xp = ops(l_mt, v_mt)
        _, l_opt, l_ts, _, vmax = self._params(l_mt)
        l_m, cos_a = self._fibre_length(l_mt, l_ts)
        v_norm = xp.clip(v_mt * cos_a / (vmax * l_opt), -1.0, 1.0)
        return l_m / l_opt, v_norm, cos_a

    def _forces(self, q, qdot, activation, tendon_force_norm, passive=True):
        """(F, r): tendon forces (batch or CasADi) and the moment arms used for them.

        ``passive=False`` drops the fibres' passive force f_PE (rigid tendon), for plants whose
        passive joint moments come from a joint-level model (e.g. Riener & Edrich 1999) that
        already contains the muscles' passive tissue."""
        a = self._activation(activation, q)
        f_max = self._params(q)[0]
        if self.tendon == "compliant":
            if tendon_force_norm is None:
                raise InputError("tendon_force_norm", None, "required with tendon='compliant' "
                                 "(state; equilibrium_tendon_force gives an initial value)")
            qs = q if is_symbolic(q) else self.geometry._as_batch(q)
            return f_max * tendon_force_norm, self.geometry.moment_arms(qs)
        l_mt, v_mt, r = self._kinematics(q, qdot)
        return self.tendon_force(l_mt, v_mt, a, passive), r

    def tendon_force(self, l_mt, v_mt, activation, passive=True):
        """Rigid tendon: F_max (a f_L(l̃) f_V(ṽ) [+ f_PE(l̃)]) cos α from MTU length and
        lengthening velocity (per muscle; backend-generic), the contraction part of
        :meth:`muscle_forces` for callers that have l_mt, v_mt (e.g. crank tables)."""
        xp = ops(l_mt)
        f_max = self._params(l_mt)[0]
        l_n, v_n, cos_a = self.fibre_state(l_mt, v_mt)
        k = self.curve_constants
        active = activation * curves.active_force_length(l_n, k) * curves.force_velocity(v_n, k)
        if not passive:
            return f_max * active * cos_a
        f_pe = xp.fmax(curves.passive_force_length(l_n, k), 0.0)
        return f_max * (active + f_pe) * cos_a

    def muscle_forces(self, q, qdot, activation, tendon_force_norm=None, passive=True):
        """Tendon forces (N) along the paths: numpy (N, m) / (m,), CasADi (m x 1).

        Rigid tendon: from q, q̇ and activation (``passive=False``: active fibre force only).
        Compliant: ``F_max · tendon_force_norm`` (the state).
        """
        F, _ = self._forces(q, qdot, activation, tendon_force_norm, passive)
        return F[0] if (not is_symbolic(F) and np.ndim(q) == 1 and np.ndim(F) == 2) else F

    def joint_torques(self, q, qdot, activation, tendon_force_norm=None):
        """τ = −(∂l/∂q)ᵀ F over nv: numpy (N, nv) / (nv,), CasADi (nv x 1)."""
        F, r = self._forces(q, qdot, activation, tendon_force_norm)
        if is_symbolic(q, qdot, activation, F):
            tau = ca.SX.zeros(self.nv) if isinstance(r, ca.SX) else ca.MX.zeros(self.nv)
            tc = ca.mtimes(r.T, F)
            for j, col in enumerate(self._cols):
                tau[col] = tc[j]
            return tau
        r = np.atleast_3d(r) if np.ndim(r) == 3 else r[None]
        Fb = np.atleast_2d(F)
        tau = np.zeros((r.shape[0], self.nv))
        tau[:, self._cols] = np.einsum("nmc,nm->nc", r, Fb)
        return tau[0] if np.ndim(q) == 1 else tau

    def functions(self) -> dict:
        """Cached named casadi.Functions ``muscle_forces`` and ``joint_torques`` (q, qdot, a)."""
        if not hasattr(self, "_fns"):
            nq, m = self.geometry.model.nq, len(self.muscle_names)
            q, qd, a = ca.SX.sym("q", nq), ca.SX.sym("qdot", self.nv), ca.SX.sym("a", m)
            args = (q, qd, a) if self.tendon == "rigid" else (q, qd, a, ca.SX.sym("ft", m))
            names = ["q", "qdot", "a"] + ([] if self.tendon == "rigid" else ["ft_norm"])
            self._fns = {
                "muscle_forces": ca.Function("muscle_forces", list(args),
                                             [self.muscle_forces(*args)], names, ["F"],
                                             {"cse": True}),
                "joint_torques": ca.Function("joint_torques", list(args),
                                             [self.joint_torques(*args)], names, ["tau"],
                                             {"cse": True})}
        return self._fns

    # ------------------------------------------------------------------ compliant tendon
    def tendon_force_rate(self, q, qdot, activation, tendon_force_norm):
        """dF̃_T/dt (1/s) of the explicit compliant-tendon state (De Groote 2016), generic."""
        a = self._activation(activation, q)
        l_mt, v_mt, _ = self._kinematics(q, qdot)
        xp = ops(l_mt, tendon_force_norm)
        _, l_opt, l_ts, _, vmax = self._params(l_mt)
        k = self.curve_constants
        c3, kt = k.tendon_c[2], curves.tendon_kt(constants=k)
        ft = xp.fmax(tendon_force_norm, 0.0)
        l_m, cos_a = self._fibre_length(l_mt, l_ts * curves.tendon_force_length_inverse(
            ft, constants=k))
        l_n = l_m / l_opt
        f_v = (ft / cos_a - xp.fmax(curves.passive_force_length(l_n, k), 0.0)) / \
            xp.fmax(a * curves.active_force_length(l_n, k), _MIN_ACTIVE)
        f_v = xp.clip(f_v, float(curves.force_velocity(-1.0, k)),
                      float(curves.force_velocity(1.0, k)))
        v_m = curves.force_velocity_inverse(f_v, k) * vmax * l_opt
        rate = kt * (ft + c3) * (v_mt - v_m / cos_a) / l_ts
        return rate[0] if (not is_symbolic(rate) and np.ndim(q) == 1) else rate

    def equilibrium_tendon_force(self, q, activation, iterations: int = 60):
        """Isometric equilibrium F̃_T = (a f_L f_V(0) + f_PE) cos α, numpy bisection on F̃_T.

        (f_V(0) of the layer's constants: 1 for OpenSim's, 1.0023 for the paper's, so that
        :meth:`tendon_force_rate` is 0 there.)
        """
        a = self._activation(activation, q)
        k = self.curve_constants
        l_mt, _, _ = self._kinematics(q, np.zeros(self.nv))
        lo, hi = np.zeros_like(l_mt), np.full_like(l_mt, 2.0)

        def residual(ft):
            l_m, cos_a = self._fibre_length(l_mt, self.l_ts * curves.tendon_force_length_inverse(
                ft, constants=k))
            l_n = l_m / self.l_opt
            fm = (a * curves.active_force_length(l_n, k) * curves.force_velocity(0.0, k)
                  + np.maximum(curves.passive_force_length(l_n, k), 0))
            return ft - fm * cos_a            # increasing in ft
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            pos = residual(mid) > 0
            hi, lo = np.where(pos, mid, hi), np.where(pos, lo, mid)
        out = 0.5 * (lo + hi)
        return out[0] if np.ndim(q) == 1 else out

    # ------------------------------------------------------------------ crank helper
    def _per_muscle_joint_torques(self, side, hip, knee, ankle, hip_dot, knee_dot, names,
                                  activation):
        g = self.geometry
        hip, knee = np.broadcast_arrays(np.asarray(hip, float), np.asarray(knee, float))
        Q = g.q_from_angles(side, hip.ravel(), knee.ravel(), np.full(hip.size, ankle))
        Qd = np.zeros((hip.size, self.nv))
        if f"ankle_dorsiflexion_{side}" in g.locked and \
                abs(g.locked[f"ankle_dorsiflexion_{side}"] - ankle) > 1e-9:
            raise InputError("geometry.ankle_dorsiflexion_rad", ankle, "must equal the ankle "
                             f"lock of the model ({g.locked[f'ankle_dorsiflexion_{side}']} rad)")
        Qd[:, g.v_index[f"hip_flexion_{side}"]] = np.ravel(hip_dot)
        Qd[:, g.v_index[f"knee_flexion_{side}"]] = np.ravel(knee_dot)
        if isinstance(activation, dict):
            a = self._activation(activation, Q)
        else:
            a = np.full(len(self.muscle_names), float(activation))
            self._activation(a, Q)
        if self.tendon == "compliant":
            raise InputError("tendon", self.tendon, "crank_torque_per_muscle needs the rigid "
                             "tendon (a compliant tendon needs a simulated tendon-force state)")
        F, r = self._forces(Q, Qd, a, None)
        ch, ck = g.coordinates.index(f"hip_flexion_{side}"), g.coordinates.index(f"knee_flexion_{side}")
        out = {}
        for m in names:
            i = self.index(m)
            out[m] = (r[:, i, ch] * F[:, i], r[:, i, ck] * F[:, i])
        return out


@dataclass(frozen=True)
class TorqueGenerator:
    """Joint-level muscle group (Anderson 2007): T = a T_max A_TA(θ) A_TV(ω), sign ±1.

    ``sign`` = +1 flexor, −1 extensor (the direction of its torque on ``joint``); its
    shortening velocity is ω = sign · θ̇.
    """

    name: str
    joint: str             # 'hip_flexion' or 'knee_flexion'
    sign: float
    t_max_Nm: float
    theta0_rad: float
    delta_theta_rad: float
    omega1_rad_s: float
    omega2_rad_s: float


class AndersonTorqueLayer(_CrankMixin):
    """Joint-level torque generators per leg (``'<group>_<side>'``) on a body model."""

    JAFARI_GROUPS = {"glut": ("hip_flexion", -1.0), "quad": ("knee_flexion", -1.0),
                     "hams": ("knee_flexion", 1.0)}

    def __init__(self, body_or_assembled, generators, sides=("r", "l")):
        self._geom = MuscleGeometry(body_or_assembled, muscles=[f"vasti_{s}" for s in sides])
        self.generators = tuple(generators)
        self.muscle_names = [f"{g.name}_{s}" for s in sides for g in self.generators]
        self.nv = self._geom.model.nv

    @classmethod
    def from_jafari2022(cls, body_or_assembled, subject: str = "S1"):
        """Groups glut/quad/hams of Jafari 2022 Table II (models/subjects/jafari2022.yaml)."""
        from fesmsk.params import load_yaml
        raw = load_yaml("subjects/jafari2022.yaml")
        if subject not in raw["subjects"]:
            raise InputError("subject", subject, f"one of {', '.join(raw['subjects'])}")
        s = raw["subjects"][subject]
        mgh = s["mass_kg"] * raw["gravity_m_per_s2"] * s["height_cm"] / 100.0
        gens = [TorqueGenerator(k, *cls.JAFARI_GROUPS[k], v["t_max_per_mgh"] * mgh,
                                v["theta0_rad"], np.pi / v["pi_over_delta_theta_per_rad"],
                                v["omega1_rad_per_s"], v["omega2_rad_per_s"])
                for k, v in s["muscles"].items()]
        return cls(body_or_assembled, gens)

    def _torque(self, g, theta, theta_dot, a):
        ta = curves.anderson_torque_angle(theta, g.theta0_rad, g.delta_theta_rad)
        tv = curves.anderson_torque_velocity(g.sign * theta_dot, g.omega1_rad_s, g.omega2_rad_s)
        return g.sign * a * g.t_max_Nm * ta * tv

    def joint_torques(self, q, qdot, activation=1.0):
        """τ over nv (numpy (N, nv) / (nv,), CasADi (nv x 1)); activation scalar or per group."""
        sym = is_symbolic(q, qdot, activation)
        m = self._geom.model
        a_all = activation if (sym or np.ndim(activation)) else np.full(len(self.muscle_names),
                                                                         float(activation))
        if sym:
            tau = ca.SX.zeros(self.nv) if not isinstance(q, ca.MX) else ca.MX.zeros(self.nv)
        else:
            Q, Qd = np.atleast_2d(q), np.atleast_2d(qdot)
            tau = np.zeros((Q.shape[0], self.nv))
        for k, name in enumerate(self.muscle_names):
            base, side = name.rsplit("_", 1)
            g = next(x for x in self.generators if x.name == base)
            jid = m.getJointId(f"{g.joint}_{side}")
            iq, iv = m.joints[jid].idx_q, m.joints[jid].idx_v
            if sym:
                tau[iv] = tau[iv] + self._torque(g, q[iq], qdot[iv], a_all[k])
            else:
                tau[:, iv] += self._torque(g, Q[:, iq], Qd[:, iv], a_all[k])
        return tau if sym or np.ndim(q) > 1 else tau[0]

    def _per_muscle_joint_torques(self, side, hip, knee, ankle, hip_dot, knee_dot, names,
                                  activation):
        out = {}
        for m in names:
            base = m.rsplit("_", 1)[0]
            g = next(x for x in self.generators if x.name == base)
            a = float(activation.get(m, 0.0)) if isinstance(activation, dict) else float(activation)
            th, thd = (hip, hip_dot) if g.joint == "hip_flexion" else (knee, knee_dot)
            t = self._torque(g, np.asarray(th), np.asarray(thd), a)
            zero = np.zeros_like(t)
            out[m] = (t, zero) if g.joint == "hip_flexion" else (zero, t)
        return out
