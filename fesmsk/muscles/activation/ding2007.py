"""Ding 2007 pulse-width model of FES force (Ding et al. 2007), Coelho-Magalhães 2025 variant.

Ding J, Chou L-W, Kesar TM, Lee SCK, Johnston TE, Wexler AS, Binder-Macleod SA. Mathematical
model that predicts the force-intensity and force-frequency relationships after spinal cord
injuries. Muscle Nerve 36(2):214-222, 2007. Equations as numbered in Coelho-Magalhães 2025:

    dc/dt = (1/τc) Σ R_i exp(−(t − t_i)/τc) − c/τc          (eq. 1, exact here: .pulses)
    R_i = 1 + (R0 − 1) exp(−(t_i − t_{i−1})/τc)               (eq. 2, inter-pulse interval)
    dF/dt = A c/(K_m + c) − F/(τ1 + τ2 c/(K_m + c))           (eq. 3)
    A(p_d, θ) = a(θ) (1 − exp(−(p_d − p_d0)/p_dt)),  0 for p_d ≤ p_d0   (eq. 4)

A uses the width of the most recent pulse. States: e, c_N, F_N; with fatigue also
A_N_per_s (the fatigued a_scale), tau1_s, km (Ding 2003 fatigue law applied to a_scale,
τ1, K_m, as in cocofest's DingModelPulseWidthFrequencyWithFatigue). Identifiable: a_scale
(or a(θ)), τ1, τ2, K_m; p_d0, p_dt, τc, R0 are fixed at published values in Coelho 2025.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping

import numpy as np

from fesmsk._backend import ops
from fesmsk.errors import InputError
from fesmsk.muscles.activation.ding2003 import DingFatigueParams, fatigue_rhs, force_rhs
from fesmsk.muscles.activation.hybrid import PulsedSystem, Trajectory, integrate
from fesmsk.muscles.activation.pulses import (calcium_between_pulses, check_pulse_train,
                                              r_jump)
from fesmsk.numerics import rk4_steps
from fesmsk.params import build, load_mapping

__all__ = ["Ding2007Params", "DING2007_DEFAULT", "COELHO2025", "pulse_amplitude", "force_scale", "force_rhs",
           "calcium_between_pulses", "r_jump", "a_of_theta", "interval_step", "system",
           "simulate", "load_params", "force_transition", "train_peak_force_N",
           "train_peak_forces_N"]

STATES = ("e", "c_N", "F_N")
FATIGUE_STATES = STATES + ("A_N_per_s", "tau1_s", "km")
IDENTIFIABLE = ("a_scale_N_per_s", "tau1_s", "tau2_s", "km")


@dataclass(frozen=True)
class Ding2007Params:
    """Ding 2007 parameters (SI: pulse widths in s, not µs).

    ``r0`` is R0. With ``r0_tracks_km`` (Ding's R0 = K_m + 1.04) fatigue shifts R0 with K_m:
    R0(t) = r0 + (K_m(t) − km); Coelho 2025 fixes R0 = 5 (``r0_tracks_km=False``).
    ``a_theta_poly`` (N/s, ascending powers of knee flexion in rad) is Coelho's a(θ) hook;
    empty means a(θ) = ``a_scale_N_per_s``. ``a_theta_range_rad`` = (θ_min, θ_max): the knee
    range the polynomial was identified on; outside it a(θ) is held at the end value (a
    5th-degree fit must not be extrapolated; Coelho's protocol covers 70–120°).
    """

    a_scale_N_per_s: float = 4920.0
    pd0_s: float = 131.405e-6
    pdt_s: float = 194.138e-6
    tau1_s: float = 0.060601
    tau2_s: float = 0.001
    km: float = 0.137
    tauc_s: float = 0.011
    r0: float = 0.137 + 1.04
    source: str = "Ding et al. 2007, Muscle Nerve 36:214 (SCI quadriceps averages)"
    r0_tracks_km: bool = True
    a_theta_poly: tuple = ()
    a_theta_range_rad: tuple = ()

    def __post_init__(self):
        for name in ("pd0_s", "pdt_s", "tau1_s", "tauc_s", "a_scale_N_per_s", "km"):
            v = getattr(self, name)
            if isinstance(v, (int, float)) and not v > 0:
                raise InputError(name, v, "must be > 0 (SI units: s, N/s)")
        if isinstance(self.pd0_s, float) and self.pd0_s > 0.01:
            raise InputError("pd0_s", self.pd0_s, "looks like microseconds; give seconds")
        object.__setattr__(self, "a_theta_poly", tuple(
            float(x) if isinstance(x, (int, float)) else x for x in self.a_theta_poly))
        rng = tuple(float(x) for x in self.a_theta_range_rad)
        if rng and not (len(rng) == 2 and rng[0] < rng[1]):
            raise InputError("a_theta_range_rad", rng, "must be (lower, upper) with lower < upper")
        object.__setattr__(self, "a_theta_range_rad", rng)


DING2007_DEFAULT = Ding2007Params()

#: Coelho-Magalhães et al. 2025: R0 = 5 and τc = 11 ms fixed, p_d0 and p_dt the Ding 2007
#: averages; τ1, τ2, K_m and a(θ) are identified per subject (not printed), so their nominal
#: values here are the Ding 2007 averages (the identification's starting guess).
COELHO2025 = Ding2007Params(
    r0=5.0, tauc_s=0.011, r0_tracks_km=False,
    source="Coelho-Magalhaes et al. 2025 (R0 = 5, tauc = 11 ms fixed; others nominal Ding 2007)")

COELHO2025_IDENTIFIABLE = ("tau1_s", "tau2_s", "km", "a_theta_poly")


def _field(p, name):
    return p[name] if isinstance(p, Mapping) else getattr(p, name)


def a_of_theta(knee_rad, coeffs):
    """a(θ) = Σ_k coeffs[k] θ^k (Horner; Coelho 2025's 5th-degree force scale). Backend-generic."""
    out = 0.0 * knee_rad
    for ck in reversed(tuple(coeffs)):
        out = out * knee_rad + ck
    return out


def force_scale(params, knee_rad=None):
    """a of eq. 4: a(θ) of ``a_theta_poly`` at the knee angle (held at the ends of
    ``a_theta_range_rad``) when both are given, else ``a_scale_N_per_s``. Backend-generic."""
    a = _field(params, "a_scale_N_per_s")
    poly = tuple(params.get("a_theta_poly", ()) if isinstance(params, Mapping)
                 else params.a_theta_poly)
    if knee_rad is None or not poly:
        return a
    rng = (params.get("a_theta_range_rad", ()) if isinstance(params, Mapping)
           else params.a_theta_range_rad)
    if rng:
        xk = ops(knee_rad)
        knee_rad = xk.fmin(xk.fmax(knee_rad, rng[0]), rng[1])
    return a_of_theta(knee_rad, poly)


def pulse_amplitude(pulse_width_s, params, *, a_scale=None, knee_rad=None):
    """A(p_d) = a (1 − exp(−(p_d − p_d0)/p_dt)), zero for p_d ≤ p_d0 (Coelho 2025 eq. 4).

    ``params``: a :class:`Ding2007Params` or a mapping with ``a_scale_N_per_s``, ``pd0_s``,
    ``pdt_s`` (values may be CasADi symbols). ``a_scale`` overrides a (e.g. the fatigued A);
    otherwise a = :func:`force_scale` (a(θ) with ``knee_rad``). Backend-generic.
    """
    pd0, pdt = _field(params, "pd0_s"), _field(params, "pdt_s")
    a = force_scale(params, knee_rad) if a_scale is None else a_scale
    xp = ops(pulse_width_s, a, pd0, pdt)
    return a * xp.fmax(1.0 - xp.exp(-(pulse_width_s - pd0) / pdt), 0.0)


def interval_step(F, e, c, dt, A, tau1, tau2, km, tauc, n_substeps: int = 4):
    """Advance (F, e, c) over a pulse-free interval ``dt``: exact calcium, RK4 force.

    Backend-generic building block for transcriptions aligned with pulses (apply the jump
    e += R_i at the interval start yourself). Returns ``(F, e, c)`` at the interval end.
    """
    def rhs(s, f):
        return force_rhs(f, calcium_between_pulses(e, c, s, tauc)[1], A, tau1, tau2, km)

    F = rk4_steps(rhs, 0.0 * dt, F, dt, n_substeps)
    e_end, c_end = calcium_between_pulses(e, c, dt, tauc)
    return F, e_end, c_end


def force_transition(e0, c0, s_eval, tau1, tau2, km, tauc, n_substeps: int = 48):
    """Exact-to-quadrature (Φ(s), Ψ(s)) of the force ODE after a pulse: F(s) = Φ F0 + Ψ A.

    Between pulses eq. 3 is linear in F with known coefficients: with g(s) = c/(K_m + c) and
    τ(s) = τ1 + τ2 g(s), c(s) the closed-form calcium from (e0, c0) just after the pulse,

        dΦ/ds = −Φ/τ(s), Φ(0) = 1;      dΨ/ds = g(s) − Ψ/τ(s), Ψ(0) = 0,

    so the force at any time of the interval is an exact linear function of the force at the
    pulse and of the amplitude A held since it. (Φ, Ψ) are integrated here by RK4 on
    ``n_substeps`` substeps per requested time (graded ×3 towards the pulse on the first
    segment, where g rises within ~1–2 ms); tests/test_plants.py checks them against a
    tight-tolerance ODE solution. numpy, broadcasting: e0, c0, tau1, tau2, km of any common
    shape B; ``s_eval`` increasing times ≥ 0 (S,). Returns (Φ, Ψ) of shape B + (S,).
    """
    s_eval = np.asarray(s_eval, float)
    if s_eval.ndim != 1 or np.any(np.diff(s_eval) < 0) or (s_eval.size and s_eval[0] < 0):
        raise InputError("s_eval", s_eval, "must be increasing times >= 0 s")
    e0, c0, tau1, tau2, km = (np.asarray(v, float) for v in (e0, c0, tau1, tau2, km))
    shape = np.broadcast_shapes(e0.shape, c0.shape, tau1.shape, tau2.shape, km.shape)
    # the calcium on e0, c0's own shape (it does not depend on τ1, τ2, K_m: parameter sets
    # batched against one pulse train share it), broadcast in g: the same values
    e0, c0 = np.broadcast_arrays(e0, c0)

    def rhs(s, y):
        c = calcium_between_pulses(e0, c0, s, tauc)[1]
        g = np.broadcast_to(c / (km + c), shape)
        inv_tau = 1.0 / (tau1 + tau2 * g)
        return np.stack([-y[0] * inv_tau, g - y[1] * inv_tau])

    y = np.stack([np.ones(shape), np.zeros(shape)])
    out = np.empty((2,) + shape + (s_eval.size,))
    s_prev = 0.0
    for j, s in enumerate(s_eval):
        if s > s_prev:
            y = rk4_steps(rhs, s_prev, y, s - s_prev, n_substeps, 3.0 if s_prev == 0 else 1.0)
        out[..., j] = y
        s_prev = s
    return out[0], out[1]


@lru_cache(maxsize=64)
def train_peak_force_N(params: Ding2007Params, frequency_hz: float, pulse_width_s: float,
                       duration_s: float = 2.0, knee_rad=None) -> float:
    """Peak force (N) of a constant train (``frequency_hz``, ``pulse_width_s``) from rest.

    The reference force F_ref that normalises Ding force to a muscle activation in the
    plants (``fesmsk.plants``): the force of the strongest train the stimulator delivers.
    Computed exactly per interval with :func:`force_transition` (F_{k+1} = Φ F_k + Ψ A),
    the peak taken on 17 samples per interval (cached per arguments)."""
    return train_peak_forces_N((params,), frequency_hz, pulse_width_s, duration_s,
                               knee_rad)[0]


def train_peak_forces_N(params_seq, frequency_hz: float, pulse_width_s: float,
                        duration_s: float = 2.0, knee_rad=None) -> list:
    """:func:`train_peak_force_N` of each of ``params_seq`` (Ding2007Params), those sharing
    R0 and τc integrated together: one :func:`force_transition` over all of them, so that N
    muscles cost about one (uncertainty draws build hundreds). Element by element the same
    floating-point operations as one at a time: the results are equal bitwise."""
    from fesmsk.muscles.activation.pulses import calcium_after_pulses, pulse_train  # noqa: PLC0415

    params_seq = tuple(params_seq)
    tp = pulse_train(frequency_hz, duration_s)
    s = np.linspace(0.0, 1.0 / frequency_hz, 17)
    amps = []
    for p in params_seq:
        A = float(pulse_amplitude(pulse_width_s, p, knee_rad=knee_rad))
        if not A > 0:
            raise InputError("pulse_width_s", pulse_width_s, f"must exceed p_d0 = "
                             f"{p.pd0_s * 1e6:.1f} µs to evoke force")
        amps.append(A)
    groups: dict = {}
    for i, p in enumerate(params_seq):
        groups.setdefault((float(p.r0), float(p.tauc_s)), []).append(i)
    out = [0.0] * len(params_seq)
    for (r0, tauc), idx in groups.items():
        e0, c0 = calcium_after_pulses(tp, r0, tauc)
        col = [np.array([[float(getattr(params_seq[i], k))] for i in idx])
               for k in ("tau1_s", "tau2_s", "km")]
        phi, psi = force_transition(e0, c0, s, *col, tauc)      # (B, pulses, 17)
        A = np.array([amps[i] for i in idx])
        F, peak = np.zeros(len(idx)), np.zeros(len(idx))
        for k in range(tp.size):
            Fk = phi[:, k] * F[:, None] + psi[:, k] * A[:, None]
            peak, F = np.maximum(peak, np.max(Fk, axis=1)), Fk[:, -1].copy()
        for j, i in enumerate(idx):
            out[i] = float(peak[j])
    return out


def load_params(path="muscles/ding2007.yaml") -> Ding2007Params:
    """Read a Ding 2007-form parameter file (also coelho2025.yaml) from models/."""
    data = load_mapping(path, "params")
    model = data.get("model", data)
    if not isinstance(model, Mapping):
        raise InputError(f"{path}:model", type(model).__name__, "must be a mapping")
    model = dict(model)
    if "a_theta_poly" in model:
        model["a_theta_poly"] = tuple(model["a_theta_poly"])
    return build(Ding2007Params, model, where=f"{path}:model")


def system(pulse_widths_s, params: Ding2007Params = DING2007_DEFAULT,
           fatigue: DingFatigueParams | None = None, knee_rad=None) -> PulsedSystem:
    """The Ding 2007 hybrid system for given per-pulse widths (s)."""
    p = params
    w = np.asarray(pulse_widths_s, float)
    a0 = float(force_scale(p, knee_rad))
    gain = np.asarray(pulse_amplitude(w, p, a_scale=1.0))   # A / a per pulse
    if fatigue is None:
        amp = a0 * gain
        return PulsedSystem(
            name="ding2007", slow_names=("F_N",), y0=np.zeros(1),
            rhs=lambda y, c, k: np.array([force_rhs(y[0], c, amp[k] if k >= 0 else 0.0,
                                                    p.tau1_s, p.tau2_s, p.km)]),
            r0=lambda y: p.r0, tauc_s=p.tauc_s,
            rhs_scalar=lambda F, c, k: force_rhs(F, c, amp[k] if k >= 0 else 0.0,
                                                 p.tau1_s, p.tau2_s, p.km))

    def rhs(y, c, k):
        F, A, tau1, km = y
        dA, dt1, dkm = fatigue_rhs(F, A, tau1, km, a0, p.tau1_s, p.km, fatigue)
        g = gain[k] if k >= 0 else 0.0
        return np.array([force_rhs(F, c, A * g, tau1, p.tau2_s, km), dA, dt1, dkm])

    r0 = (lambda y: p.r0 + (y[3] - p.km)) if p.r0_tracks_km else (lambda y: p.r0)
    return PulsedSystem(name="ding2007-fatigue", slow_names=FATIGUE_STATES[2:],
                        y0=np.array([0.0, a0, p.tau1_s, p.km]), rhs=rhs, r0=r0,
                        tauc_s=p.tauc_s)


def simulate(pulse_times_s, pulse_widths_s, t_end_s: float,
             params: Ding2007Params = DING2007_DEFAULT, fatigue: DingFatigueParams | None = None,
             knee_rad=None, **kwargs) -> Trajectory:
    """Force response to pulses at ``pulse_times_s`` with widths ``pulse_widths_s`` (s).

    kwargs (``max_step_s``, ``calcium``, ``n_history``, ``t_eval_s``) go to
    :func:`fesmsk.muscles.activation.hybrid.integrate`.
    """
    t, w = check_pulse_train(pulse_times_s, pulse_widths_s, t_end_s)
    return integrate(system(w, params, fatigue, knee_rad), t, t_end_s, **kwargs)
