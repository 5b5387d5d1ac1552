"""Finite-state stimulation windows: which muscle channel is stimulated at which crank angle.

A window is a crank-angle interval [on, off) of the **right** leg's channel, taken in the
pedalling direction and allowed to wrap through 0 (on > off means on → 2π → off). The left
channel uses the same window shifted by π (Rothe 2001 App. C ``offset = [0 180]``; Ramos 2017
Table 5.2: "left = right delayed by 180°"). Because stimulated muscle answers with a delay
(Rothe 2001 sec. 3.2.4: 0.1–0.4 s, 0.2 s chosen in sec. 3.4), each window is moved **earlier**
by the angle the crank turns during the delay, Δ = max(ω, 0) · d: at crank velocity ω the
channel is on when (φ + Δ) lies in [on, off).

Crank-angle conventions. fesmsk: φ = 0 with the right crank pointing up, positive in the
pedalling direction (docs/architecture.md). Rothe 2001 sets the encoder zero "in a position of
the right leg where the distance between the knee and the upper body of the cyclist is a
minimum" (sec. 3.3.1), i.e. at the right leg's maximum hip flexion, and counts in the
pedalling direction. So φ_fesmsk = φ_Rothe + φ_0 with φ_0 the crank angle of maximum right hip
flexion of the subject on that ergometer (:func:`rothe_zero_rad`; ≈ 328° for a 1.75 m subject
on the ``recumbent_cycle`` preset). Rothe's right-side windows (App. C ``fescyclingstart``):
quadriceps 0–145°, hamstrings 150–325°, gluteals 50–165°.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from fesmsk.errors import InputError, check_range

__all__ = ["StimulationWindow", "WindowSchedule", "in_window", "rothe_zero_rad",
           "rothe2001_schedule", "ROTHE2001_WINDOWS_DEG", "ROTHE2001_DELAY_S",
           "CHANNEL_MUSCLES", "SIDES"]

TWO_PI = 2.0 * math.pi
SIDES = ("r", "l")

#: Rothe 2001 App. C (``a1, a3, a5`` / ``b1, b3, b5``), right side, Rothe's encoder zero, deg.
ROTHE2001_WINDOWS_DEG = {"quadriceps": (0.0, 145.0), "hamstrings": (150.0, 325.0),
                         "gluteals": (50.0, 165.0)}
#: Stimulation-to-force delay chosen by Rothe 2001 (sec. 3.4, "a typical ... delay of 0.2 s").
ROTHE2001_DELAY_S = 0.2
#: Stimulation channel -> muscles of the gait10dof18musc set under its surface electrodes
#: (models/muscles/channels.yaml through fesmsk.muscles.channels)
from fesmsk.muscles.channels import channel_map as _channel_map  # noqa: E402

CHANNEL_MUSCLES = dict(_channel_map()["channels"])


def in_window(angle_rad, on_rad, off_rad):
    """True where ``angle_rad`` lies in [on, off) on the circle (wraps through 0 if on > off).

    Vectorised over all arguments. on == off is an empty window; use (0, 2π) for always-on.
    Scalars take a float path (Python's % is numpy's mod bitwise; a numpy bool returned).
    """
    if np.ndim(angle_rad) == 0 and np.ndim(on_rad) == 0 and np.ndim(off_rad) == 0:
        return _in_window_scalar(float(angle_rad), float(on_rad), float(off_rad))
    a = np.mod(np.asarray(angle_rad, float), TWO_PI)
    on = np.mod(np.asarray(on_rad, float), TWO_PI)
    span = np.asarray(off_rad, float) - np.asarray(on_rad, float)
    span = np.where(np.abs(span) >= TWO_PI, TWO_PI, np.mod(span, TWO_PI))
    return np.mod(a - on, TWO_PI) < span


def _in_window_scalar(a: float, on: float, off: float):
    span = off - on
    span = TWO_PI if abs(span) >= TWO_PI else span % TWO_PI
    return np.bool_((a % TWO_PI - on % TWO_PI) % TWO_PI < span)


@dataclass(frozen=True)
class StimulationWindow:
    """One channel's right-leg window [on, off) in fesmsk crank angle (rad), wrap allowed."""

    channel: str
    on_rad: float
    off_rad: float

    def __post_init__(self):
        check_range(f"{self.channel}.on_rad", self.on_rad, -TWO_PI, 2 * TWO_PI, "rad")
        check_range(f"{self.channel}.off_rad", self.off_rad, -TWO_PI, 2 * TWO_PI, "rad")


@dataclass(frozen=True)
class WindowSchedule:
    """The finite-state controller layer: windows per channel, left = right + π, delay shift.

    ``delay_s`` is the stimulation-to-force delay compensated by shifting every window earlier
    by max(ω, 0)·delay (Rothe 2001 sec. 3.2.4); 0 disables the compensation.
    ``left_offset_rad`` is the left leg's phase (π, Rothe App. C / Ramos Table 5.2).
    """

    windows: tuple
    delay_s: float = ROTHE2001_DELAY_S
    left_offset_rad: float = math.pi
    source: str = "user"

    def __post_init__(self):
        check_range("WindowSchedule.delay_s", self.delay_s, 0.0, 1.0, "s")
        names = [w.channel for w in self.windows]
        if len(set(names)) != len(names):
            raise InputError("WindowSchedule.windows", names, "channel names must be unique")

    @cached_property
    def channels(self) -> tuple:
        return tuple(w.channel for w in self.windows)

    def shift_rad(self, crank_velocity_rad_s):
        """Delay compensation angle Δ = max(ω, 0)·delay (rad)."""
        return np.maximum(np.asarray(crank_velocity_rad_s, float), 0.0) * self.delay_s

    def active(self, crank_angle_rad, crank_velocity_rad_s=0.0) -> dict:
        """{'<channel>_<side>': bool (array)}: channels on at this crank angle and velocity."""
        if np.ndim(crank_angle_rad) == 0 and np.ndim(crank_velocity_rad_s) == 0:
            lead = float(crank_angle_rad) + max(float(crank_velocity_rad_s), 0.0) * self.delay_s
            out = {}
            for side, phase in (("r", 0.0), ("l", self.left_offset_rad)):
                for w in self.windows:
                    out[f"{w.channel}_{side}"] = _in_window_scalar(lead, w.on_rad + phase,
                                                                   w.off_rad + phase)
            return out
        lead = np.asarray(crank_angle_rad, float) + self.shift_rad(crank_velocity_rad_s)
        out = {}
        for side, phase in (("r", 0.0), ("l", self.left_offset_rad)):
            for w in self.windows:
                out[f"{w.channel}_{side}"] = in_window(lead, w.on_rad + phase, w.off_rad + phase)
        return out


def rothe_zero_rad(thigh_m, leg_m, geometry, leg_offset_rad=0.0, n: int = 3600) -> float:
    """fesmsk crank angle of Rothe's encoder zero: the right leg's maximum hip flexion (rad).

    Grid search over ``n`` crank angles then Newton steps on ∂θ_h/∂φ = 0 (exact derivatives
    from :func:`fesmsk.ergometers.cycle.leg_kinematics`). Returns a value in [0, 2π).
    """
    from fesmsk.ergometers.cycle import leg_kinematics

    g = geometry
    args = (thigh_m, leg_m, g.crank_length_m, g.seat_x_m, g.seat_y_m, g.trunk_rad,
            leg_offset_rad)
    phi = np.linspace(0.0, TWO_PI, int(n), endpoint=False)
    k = leg_kinematics(phi, *args)
    if not np.all(np.isfinite(k.hip_flexion)):
        raise InputError("geometry", g.name, "leg cannot follow the crank over a full cycle "
                         "(see check_cycle_feasible)")
    p = float(phi[int(np.argmax(k.hip_flexion))])
    for _ in range(5):
        kk = leg_kinematics(p, *args)
        if float(kk.dd_hip) >= 0:
            break
        p -= float(kk.d_hip) / float(kk.dd_hip)
    return float(np.mod(p, TWO_PI))


def rothe2001_schedule(zero_rad: float = 0.0, delay_s: float = ROTHE2001_DELAY_S,
                       channels=("quadriceps", "hamstrings", "gluteals")) -> WindowSchedule:
    """Rothe 2001's windows (Q 0–145°, H 150–325°, G 50–165°, right side) in fesmsk angles.

    ``zero_rad`` = φ_0 of :func:`rothe_zero_rad` (Rothe's zero in fesmsk crank angle).
    """
    wins = []
    for c in channels:
        if c not in ROTHE2001_WINDOWS_DEG:
            raise InputError("channel", c, f"one of {', '.join(ROTHE2001_WINDOWS_DEG)}")
        on, off = ROTHE2001_WINDOWS_DEG[c]
        wins.append(StimulationWindow(c, float(np.mod(math.radians(on) + zero_rad, TWO_PI)),
                                      float(np.mod(math.radians(off) + zero_rad, TWO_PI))))
    return WindowSchedule(tuple(wins), delay_s=delay_s,
                          source=f"Rothe 2001 App. C windows, zero at {math.degrees(zero_rad):.1f}"
                                 " deg fesmsk (max right hip flexion), delay "
                                 f"{delay_s:g} s (sec. 3.4)")
