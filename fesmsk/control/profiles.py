"""Reference cadence profiles of the seeds' protocols, with their metric windows.

- ``ramos2017`` (Ramos 2017 sec. 5.3): 30 s; 200°/s for the first 20 s, then 300°/s (a step,
  or a ramp of eq. 4.1 with ``ramp_s`` > 0); steady-state windows t_1 = 14–19 s and
  t_2 = 24–29 s; rise time and overshoot of the first level.
- ``rothe2001-staircase`` (Rothe 2001 sec. 4.3): [50 30 60 30 40 80 70 30] rpm, 10 s each
  (80 s); fesmsk's metric windows: the last 5 s of every stair (Rothe plots the tracking, no
  windows are printed).
- ``constant``: one level for the whole run; window = the second half.

A profile is piecewise constant (``levels_rad_s`` from ``start_s``) with optional linear ramps
of ``ramp_s`` at each change (Ramos eq. 4.1: ω = (ω_2 − ω_1)(t − t_r1)/(t_r2 − t_r1) + ω_1).
"""

from __future__ import annotations

import bisect

import math
from dataclasses import dataclass

import numpy as np

from fesmsk.errors import InputError, check_range
from fesmsk.units import RPM_TO_RAD_S

__all__ = ["ReferenceProfile", "reference_profile", "PROFILES"]

DEG_S = math.pi / 180.0


@dataclass(frozen=True)
class ReferenceProfile:
    """Piecewise-constant reference with ramps (module docstring); SI."""

    name: str
    start_s: tuple
    levels_rad_s: tuple
    duration_s: float
    metric_windows_s: tuple
    ramp_s: float = 0.0
    source: str = "user"

    def __post_init__(self):
        if len(self.start_s) != len(self.levels_rad_s) or not self.start_s:
            raise InputError("profile.levels_rad_s", self.levels_rad_s,
                             "one level per start time, at least one")
        if self.start_s[0] != 0 or np.any(np.diff(self.start_s) <= 0):
            raise InputError("profile.start_s", self.start_s, "increasing, starting at 0 s")
        check_range("profile.duration_s", self.duration_s, self.start_s[-1] + 1e-9, 3600.0, "s")
        check_range("profile.ramp_s", self.ramp_s, 0.0, 60.0, "s")
        for v in self.levels_rad_s:
            check_range("profile.levels_rad_s", v, 0.0, 25.0, "rad/s")
        for w in self.metric_windows_s:
            if len(w) != 2 or not (0 <= w[0] < w[1] <= self.duration_s + 1e-9):
                raise InputError("profile.metric_windows_s", w,
                                 f"(t0, t1) with 0 <= t0 < t1 <= {self.duration_s:g} s")

    def __call__(self, t_s):
        """Reference (rad/s) at ``t_s`` (scalar or array)."""
        if np.ndim(t_s) == 0:                  # a float path, the same arithmetic
            t = float(t_s)
            k = min(max(bisect.bisect_right(self.start_s, t) - 1, 0), len(self.start_s) - 1)
            out = float(self.levels_rad_s[k])
            if self.ramp_s > 0 and len(self.start_s) > 1 and k > 0:
                prev = float(self.levels_rad_s[k - 1])
                frac = min(max((t - float(self.start_s[k])) / self.ramp_s, 0.0), 1.0)
                out = prev + (out - prev) * frac
            return out
        t = np.asarray(t_s, float)
        s, v = np.asarray(self.start_s, float), np.asarray(self.levels_rad_s, float)
        k = np.clip(np.searchsorted(s, t, side="right") - 1, 0, len(s) - 1)
        out = v[k]
        if self.ramp_s > 0 and len(s) > 1:
            prev = v[np.maximum(k - 1, 0)]
            frac = np.clip((t - s[k]) / self.ramp_s, 0.0, 1.0)
            out = np.where(k > 0, prev + (v[k] - prev) * frac, out)
        return float(out) if np.ndim(out) == 0 else out

    @property
    def first_level_end_s(self) -> float:
        return self.start_s[1] if len(self.start_s) > 1 else self.duration_s

    def describe(self) -> dict:
        return {"name": self.name, "start_s": list(self.start_s),
                "levels_rad_s": list(self.levels_rad_s), "duration_s": self.duration_s,
                "ramp_s": self.ramp_s, "metric_windows_s": [list(w) for w in
                                                            self.metric_windows_s],
                "source": self.source}


def _ramos(ramp_s=0.0):
    return ReferenceProfile("ramos2017", (0.0, 20.0), (200 * DEG_S, 300 * DEG_S), 30.0,
                            ((14.0, 19.0), (24.0, 29.0)), ramp_s,
                            "Ramos 2017 sec. 5.3 (200 deg/s, 300 deg/s at 20 s; t1 14-19 s, "
                            "t2 24-29 s)")


def _staircase(ramp_s=0.0):
    rpm = (50, 30, 60, 30, 40, 80, 70, 30)
    start = tuple(10.0 * i for i in range(len(rpm)))
    return ReferenceProfile("rothe2001-staircase", start, tuple(r * RPM_TO_RAD_S for r in rpm),
                            80.0, tuple((s + 5.0, s + 10.0) for s in start), ramp_s,
                            "Rothe 2001 sec. 4.3 staircase [50 30 60 30 40 80 70 30] rpm, 10 s "
                            "each; windows: last 5 s of each stair (fesmsk)")


PROFILES = ("constant", "ramos2017", "rothe2001-staircase")


def reference_profile(name: str, cadence_rpm: float | None = None,
                      duration_s: float | None = None, ramp_s: float = 0.0
                      ) -> ReferenceProfile:
    """A named profile; ``constant`` needs ``cadence_rpm`` and ``duration_s``."""
    if name == "ramos2017":
        return _ramos(ramp_s)
    if name == "rothe2001-staircase":
        return _staircase(ramp_s)
    if name == "constant":
        if cadence_rpm is None or duration_s is None:
            raise InputError("cadence_rpm/duration_s", (cadence_rpm, duration_s),
                             "both needed for the constant profile")
        check_range("cadence_rpm", cadence_rpm, 0.0, 200.0, "rpm")
        T = check_range("duration_s", duration_s, 1e-3, 3600.0, "s")
        return ReferenceProfile("constant", (0.0,), (cadence_rpm * RPM_TO_RAD_S,), T,
                                ((0.5 * T, T),), 0.0, "constant reference")
    raise InputError("reference profile", name, f"one of {', '.join(PROFILES)}")
