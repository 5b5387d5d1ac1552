"""Low-level rowing laws: per stroke state, the quadriceps and hamstrings intensities.

A rowing law is sampled every ``ts_s`` with a :class:`RowingMeasurement` and returns
(u_quadriceps, u_hamstrings) ∈ [0, 1]² (the same for both legs: Ramos 2017 sec. 6.2, "the
activation is the same for both legs"). Implementations:

- :class:`ConstantRowingLaw` — the finite-state controller with constant activation (Ramos
  2017 sec. 6.2.1, levels 0.25 / 0.50 / 0.75): hamstrings at the Catch and in the Recovery,
  quadriceps in the Drive and the Handle Pull.
- :class:`PDRowingLaw` — Davoodi & Andrews 2003 (as summarised by Ramos 2017 sec. 3.2): in the
  Drive the target is the Handle Pull position, in the Recovery the Catch position;
  u = K_p e + K_d ė with e = σ (s_target − s) the distance left (σ = +1 in the Drive, −1 in
  the Recovery) and ė = −σ ṡ; u > 0 stimulates the phase's agonist (Drive: quadriceps,
  Recovery: hamstrings), u < 0 its antagonist ("a negative output stimulates the muscles
  which decelerate the movement"); |u| ≤ ``u_max``. Catch and Handle Pull hold at
  ``hold_level`` as the constant controller. The gains are ASSUMED (the seed gives none).
- :class:`SeatTrackingLaw` — fesmsk's PD tracking of a periodic seat reference
  s_ref(t) = s_0 + X (1 − cos 2πt/T)/2 (the stroke OCP's target, fesmsk.ocp.predictive.rowing):
  u = K_p (s_ref − s) + K_d (ṡ_ref − ṡ), u > 0 quadriceps (the seat moves back), u < 0
  hamstrings, |u| ≤ ``u_max``; it ignores the stroke state (time, not events, sets the
  phase). Its use: the forward simulation that starts the stroke OCP close to the target
  stroke (docs/rowing.md). Gains ASSUMED (K_p = 40 /m, K_d = 4 s/m: within 1 cm RMS of the
  reference after two strokes on the nominal 1.80 m subject).
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from fesmsk.control.rowing_stroke import CATCH, DRIVE, HANDLE_PULL
from fesmsk.errors import check_range

__all__ = ["RowingMeasurement", "ConstantRowingLaw", "PDRowingLaw", "SeatTrackingLaw"]


@dataclass(frozen=True)
class RowingMeasurement:
    """What a rowing law sees at a sample (SI): the stroke state and the time spent in it,
    seat position and velocity, handle position, the stroke angle θ (Ramos eq. 6.2), and the
    stroke's catch / handle-pull seat positions s_c, s_hp."""

    t_s: float
    state: str
    time_in_state_s: float
    seat_m: float
    seat_velocity_m_s: float
    handle_m: float
    stroke_angle_rad: float
    catch_m: float
    handle_pull_m: float


class ConstantRowingLaw:
    """Finite-state control with one constant activation (module docstring)."""

    name = "constant"

    def __init__(self, activation: float = 0.5, ts_s: float = 0.02):
        self.activation = check_range("activation", activation, 0.0, 1.0)
        self.ts_s = float(ts_s)

    def reset(self) -> None:
        pass

    def update(self, m: RowingMeasurement) -> tuple[float, float]:
        a = self.activation
        return (a, 0.0) if m.state in (DRIVE, HANDLE_PULL) else (0.0, a)

    def describe(self) -> dict:
        return {"kind": self.name, "activation": self.activation, "ts_s": self.ts_s,
                "source": "Ramos 2017 sec. 6.2.1 (FSC after Davoodi et al. 2002)"}


class PDRowingLaw:
    """PD on seat position and velocity (Davoodi & Andrews 2003; module docstring)."""

    name = "pd"

    def __init__(self, kp_per_m: float = 6.0, kd_s_per_m: float = 0.6, u_max: float = 0.75,
                 hold_level: float = 0.5, ts_s: float = 0.02):
        self.kp = check_range("kp_per_m", kp_per_m, 0.0, 1e3, "1/m")
        self.kd = check_range("kd_s_per_m", kd_s_per_m, 0.0, 1e3, "s/m")
        self.u_max = check_range("u_max", u_max, 0.0, 1.0)
        self.hold = check_range("hold_level", hold_level, 0.0, 1.0)
        self.ts_s = float(ts_s)

    def reset(self) -> None:
        pass

    def update(self, m: RowingMeasurement) -> tuple[float, float]:
        if m.state == CATCH:
            return 0.0, self.hold
        if m.state == HANDLE_PULL:
            return self.hold, 0.0
        sigma, target = (1.0, m.handle_pull_m) if m.state == DRIVE else (-1.0, m.catch_m)
        e = sigma * (target - m.seat_m)
        de = -sigma * m.seat_velocity_m_s
        u = float(np.clip(self.kp * e + self.kd * de, -self.u_max, self.u_max))
        agonist, antagonist = (max(u, 0.0), max(-u, 0.0))
        return (agonist, antagonist) if m.state == DRIVE else (antagonist, agonist)

    def describe(self) -> dict:
        return {"kind": self.name, "kp_per_m": self.kp, "kd_s_per_m": self.kd,
                "u_max": self.u_max, "hold_level": self.hold, "ts_s": self.ts_s,
                "source": "Davoodi & Andrews 2003 (structure, via Ramos 2017 sec. 3.2); "
                          "gains ASSUMED"}


class SeatTrackingLaw:
    """PD tracking of the periodic seat reference (module docstring)."""

    name = "seat_tracking"

    def __init__(self, period_s: float, catch_m: float, travel_m: float,
                 kp_per_m: float = 40.0, kd_s_per_m: float = 4.0, u_max: float = 1.0,
                 ts_s: float = 0.02):
        self.period_s = check_range("period_s", period_s, 0.5, 20.0, "s")
        self.catch_m = float(catch_m)
        self.travel_m = check_range("travel_m", travel_m, 0.0, 1.0, "m")
        self.kp = check_range("kp_per_m", kp_per_m, 0.0, 1e4, "1/m")
        self.kd = check_range("kd_s_per_m", kd_s_per_m, 0.0, 1e3, "s/m")
        self.u_max = check_range("u_max", u_max, 0.0, 1.0)
        self.ts_s = float(ts_s)

    def reset(self) -> None:
        pass

    def reference(self, t_s: float) -> tuple[float, float]:
        """(s_ref, ṡ_ref) at ``t_s``."""
        w = 2.0 * math.pi / self.period_s
        return (self.catch_m + 0.5 * self.travel_m * (1.0 - math.cos(w * t_s)),
                0.5 * self.travel_m * w * math.sin(w * t_s))

    def update(self, m: RowingMeasurement) -> tuple[float, float]:
        s_ref, v_ref = self.reference(m.t_s)
        u = self.kp * (s_ref - m.seat_m) + self.kd * (v_ref - m.seat_velocity_m_s)
        u = float(np.clip(u, -self.u_max, self.u_max))
        return max(u, 0.0), max(-u, 0.0)

    def describe(self) -> dict:
        return {"kind": self.name, "period_s": self.period_s, "catch_m": self.catch_m,
                "travel_m": self.travel_m, "kp_per_m": self.kp, "kd_s_per_m": self.kd,
                "u_max": self.u_max, "ts_s": self.ts_s,
                "source": "fesmsk: PD on s_ref(t) (the stroke OCP's target); gains ASSUMED"}
