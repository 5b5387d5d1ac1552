"""The finite-state controller layer: a law's intensity to one intensity per channel.

Ramos 2017 sec. 4.2 / Fig. 4.2: a higher-level finite-state controller (FSC) chooses which
muscle groups the lower-level controller's signal goes to, from the crank angle; Rothe 2001
sec. 3.2.3: the pattern generator compares the crank angle with each channel's start/stop
angles (:mod:`.windows`, left = right + π, windows moved earlier by cadence × delay).

Opposing-muscle braking (Ramos 2017 sec. 5.3.2): for u < 0 "an opposing force can be
obtained activating the same muscle group of the opposing leg", scaled by a gain < 1
(Table 5.2 QH-PI 2: 0.9294, quadriceps only; Table 5.3 QHG-PI: 0.59, quadriceps and gluteus;
QHG-PI+OSC 0.75): each braking channel fires in the *other* leg's window with intensity
gain·|u|; non-braking channels are off.

:class:`WindowedController` is a controller in the issue's sense: state + ``step(measurement)
→ {channel: intensity}``; between samples :meth:`WindowedController.channels` re-evaluates the
windows at a new angle with the held law output (the pattern generator's rate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

from fesmsk.control.base import CadenceLaw, LawOutput, Measurement
from fesmsk.control.windows import SIDES, WindowSchedule
from fesmsk.errors import InputError, check_range

__all__ = ["FiniteStateLayer", "WindowedController"]


def _other(channel: str) -> str:
    base, side = channel.rsplit("_", 1)
    return f"{base}_{'l' if side == 'r' else 'r'}"


@dataclass(frozen=True)
class FiniteStateLayer:
    """Windows + braking (module docstring). ``braking_channels``: base channel names that
    brake (default: all windowed channels); ``braking_gain`` 0 disables braking."""

    schedule: WindowSchedule
    braking_gain: float = 0.0
    braking_channels: tuple | None = None

    def __post_init__(self):
        check_range("braking_gain", self.braking_gain, 0.0, 1.0)
        if self.braking_channels is not None:
            bad = set(self.braking_channels) - set(self.schedule.channels)
            if bad:
                raise InputError("braking_channels", sorted(bad),
                                 f"subset of the windowed channels {self.schedule.channels}")

    @cached_property
    def channels(self) -> tuple:
        """'<channel>_<side>' of every windowed channel."""
        return tuple(f"{c}_{s}" for s in SIDES for c in self.schedule.channels)

    def distribute(self, intensity: float, angle_rad: float, velocity_rad_s: float) -> dict:
        """{channel_side: intensity in [0, 1]} at this angle and (measured) velocity."""
        if not math.isfinite(intensity):
            raise InputError("intensity", intensity, "finite")
        on = self.schedule.active(angle_rad, velocity_rad_s)
        u = float(intensity)
        if u >= 0.0:
            return {ch: min(u, 1.0) if bool(on[ch]) else 0.0 for ch in self.channels}
        level = min(self.braking_gain * -u, 1.0)
        brakes = set(self.braking_channels or self.schedule.channels)
        return {ch: level if (ch.rsplit("_", 1)[0] in brakes and bool(on[_other(ch)])) else 0.0
                for ch in self.channels}


class WindowedController:
    """A law on the window layer: ``step(m)`` samples the law and returns the channel
    intensities at ``m``; ``channels(m)`` re-evaluates the windows with the held output."""

    def __init__(self, law: CadenceLaw, layer: FiniteStateLayer, supervisor=None):
        """``supervisor``: an online window optimiser sampled with the law (e.g.
        :class:`fesmsk.control.hill_climbing.HillClimbingWindow`, Rothe 2001 ch. 5):
        ``update(m, schedule, intensity) -> schedule``; the layer takes each schedule it
        returns, ``reset()`` restores the initial windows."""
        self.law, self._layer0, self.supervisor = law, layer, supervisor
        self.reset()

    @property
    def ts_s(self) -> float:
        return self.law.ts_s

    def reset(self) -> None:
        self.law.reset()
        self.layer = self._layer0
        if self.supervisor is not None:
            self.supervisor.reset()
        self.output = LawOutput(0.0)
        self._phase_offset = 0.0

    def step(self, m: Measurement) -> dict:
        self.output = self.law.update(m)
        if self.supervisor is not None:
            sched = self.supervisor.update(m, self.layer.schedule,
                                           intensity=max(float(self.output.intensity), 0.0))
            if sched is not self.layer.schedule:
                self.layer = replace(self.layer, schedule=sched)
        # a law that steers the phase (oscillator) gives the FSC angle at the sample; between
        # samples the FSC angle advances with the measured crank
        self._phase_offset = (0.0 if self.output.phase_rad is None
                              else float(self.output.phase_rad) - float(m.crank_rad))
        return self.channels(m)

    def channels(self, m: Measurement) -> dict:
        return self.layer.distribute(self.output.intensity, m.crank_rad + self._phase_offset,
                                     m.crank_velocity_rad_s)

    def describe(self) -> dict:
        s = self.layer.schedule
        return {**self.law.describe(), "braking_gain": self.layer.braking_gain,
                "braking_channels": list(self.layer.braking_channels or s.channels),
                "windows_deg": {w.channel: [math.degrees(w.on_rad), math.degrees(w.off_rad)]
                                for w in s.windows},
                "delay_s": s.delay_s, "windows_source": s.source,
                **({"hill_climbing": self.supervisor.describe()} if self.supervisor is not None
                   and hasattr(self.supervisor, "describe") else {})}
