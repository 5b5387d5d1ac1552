"""Ding 2003 frequency model of FES force (Ding, Wexler & Binder-Macleod 2003), with fatigue.

Ding J, Wexler AS, Binder-Macleod SA. Mathematical models for fatigue minimization during
functional electrical stimulation. J Electromyogr Kinesiol 13(6):575-588, 2003.

States: calcium pair (e, c_N) (exact between pulses, see :mod:`.pulses`), force F (N); with
fatigue also A (N/s), τ1 (s), K_m (–).

    dF/dt = A s − F/(τ1 + τ2 s),   s = c/(K_m + c)                      (force, eq. 2)
    R_i = 1 + (R0 − 1) exp(−(t_i − t_{i−1})/τc),   R0 = K_m + 1.04       (eq. 1)

Fatigue (Ding 2003 eq. 5, 9, 11; same form in cocofest's DingModelFrequencyWithFatigue)::

    dA/dt  = −(A − A_rest)/τ_fat + α_A F
    dτ1/dt = −(τ1 − τ1_rest)/τ_fat + α_τ1 F
    dK_m/dt = −(K_m − K_m,rest)/τ_fat + α_Km F

α_A = −0.40 s⁻² is the value as corrected by Doll et al. 2015 (IFAC-PapersOnLine 48:338).
Under fatigue R0 = K_m + 1.04 follows the current K_m (the relation is Ding's).
Default parameters: Ding 2003 averages (SEEDS.md). Identifiable: A, τ1, τ2, K_m (and the
fatigue constants from long trains).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fesmsk.errors import InputError
from fesmsk.muscles.activation.hybrid import PulsedSystem, Trajectory, integrate
from fesmsk.params import build, load_mapping

STATES = ("e", "c_N", "F_N")
FATIGUE_STATES = STATES + ("A_N_per_s", "tau1_s", "km")
IDENTIFIABLE = ("a_N_per_s", "tau1_s", "tau2_s", "km")


@dataclass(frozen=True)
class Ding2003Params:
    """Ding 2003 force-model parameters (SI units in the names)."""

    a_N_per_s: float = 3009.0          # force scaling A
    tau1_s: float = 0.050957           # force decline without strongly bound cross-bridges
    tau2_s: float = 0.060              # force decline due to friction
    km: float = 0.103                  # sensitivity of strongly bound cross-bridges to c_N
    tauc_s: float = 0.020              # calcium time constant
    r0_km_offset: float = 1.04         # R0 = K_m + 1.04
    source: str = "Ding, Wexler & Binder-Macleod 2003, J Electromyogr Kinesiol 13:575 (averages)"

    def __post_init__(self):
        for name in ("a_N_per_s", "tau1_s", "km", "tauc_s"):
            v = getattr(self, name)
            if isinstance(v, (int, float)) and not v > 0:
                raise InputError(name, v, "must be > 0 (SI units: s, N/s)")

    @property
    def r0(self) -> float:
        return self.km + self.r0_km_offset


@dataclass(frozen=True)
class DingFatigueParams:
    """Ding 2003 fatigue parameters (eq. 5, 9, 11), SI units."""

    alpha_a_per_s2: float = -0.40      # α_A (s⁻²), Doll 2015 correction of Ding 2003
    alpha_tau1_per_N: float = 2.1e-5   # α_τ1 (N⁻¹)
    alpha_km_per_s_N: float = 1.9e-5   # α_Km (s⁻¹ N⁻¹)
    tau_fat_s: float = 127.0           # recovery time constant
    source: str = "Ding, Wexler & Binder-Macleod 2003 (alpha_A as corrected by Doll et al. 2015)"


DING2003_DEFAULT = Ding2003Params()
DING2003_FATIGUE = DingFatigueParams()


def force_rhs(F, c, A, tau1, tau2, km):
    """dF/dt = A c/(K_m + c) − F/(τ1 + τ2 c/(K_m + c)) (Ding 2003 eq. 2 = Coelho 2025 eq. 3).

    Backend-generic (only arithmetic). ``A`` in N/s, ``tau1``, ``tau2`` in s.
    """
    s = c / (km + c)
    return A * s - F / (tau1 + tau2 * s)


def fatigue_rhs(F, A, tau1, km, a_rest, tau1_rest, km_rest, fatigue: DingFatigueParams):
    """(dA/dt, dτ1/dt, dK_m/dt) of Ding 2003 eq. 5, 9, 11. Backend-generic."""
    return (-(A - a_rest) / fatigue.tau_fat_s + fatigue.alpha_a_per_s2 * F,
            -(tau1 - tau1_rest) / fatigue.tau_fat_s + fatigue.alpha_tau1_per_N * F,
            -(km - km_rest) / fatigue.tau_fat_s + fatigue.alpha_km_per_s_N * F)


def load_params(path="muscles/ding2003.yaml") -> tuple[Ding2003Params, DingFatigueParams]:
    """Read a Ding 2003 parameter file (keys ``model`` and ``fatigue``) from models/."""
    data = load_mapping(path, "params")
    return (build(Ding2003Params, data.get("model", {}), where=f"{path}:model"),
            build(DingFatigueParams, data.get("fatigue", {}), where=f"{path}:fatigue"))


def system(params: Ding2003Params = DING2003_DEFAULT,
           fatigue: DingFatigueParams | None = None) -> PulsedSystem:
    """The Ding 2003 hybrid system (without fatigue if ``fatigue`` is None)."""
    p = params
    if fatigue is None:
        return PulsedSystem(
            name="ding2003", slow_names=("F_N",), y0=np.zeros(1),
            rhs=lambda y, c, k: np.array([force_rhs(y[0], c, p.a_N_per_s, p.tau1_s,
                                                    p.tau2_s, p.km)]),
            r0=lambda y: p.r0, tauc_s=p.tauc_s,
            rhs_scalar=lambda F, c, k: force_rhs(F, c, p.a_N_per_s, p.tau1_s, p.tau2_s, p.km))

    def rhs(y, c, k):
        F, A, tau1, km = y
        dA, dt1, dkm = fatigue_rhs(F, A, tau1, km, p.a_N_per_s, p.tau1_s, p.km, fatigue)
        return np.array([force_rhs(F, c, A, tau1, p.tau2_s, km), dA, dt1, dkm])

    return PulsedSystem(name="ding2003-fatigue", slow_names=FATIGUE_STATES[2:],
                        y0=np.array([0.0, p.a_N_per_s, p.tau1_s, p.km]), rhs=rhs,
                        r0=lambda y: y[3] + p.r0_km_offset, tauc_s=p.tauc_s)


def simulate(pulse_times_s, t_end_s: float, params: Ding2003Params = DING2003_DEFAULT,
             fatigue: DingFatigueParams | None = None, **kwargs) -> Trajectory:
    """Force response to pulses at ``pulse_times_s`` (s). kwargs go to :func:`hybrid.integrate`."""
    return integrate(system(params, fatigue), pulse_times_s, t_end_s, **kwargs)
