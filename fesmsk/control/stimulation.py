"""Stimulation programs on a plant: the true mechanism state in, one pulse width per muscle out.

This is the interface the simulator (:func:`fesmsk.sim.simulate`) drives, for every ergometer:
``q`` and ``qdot`` are the plant's coordinate and its velocity (``Plant.coordinate``: the
crank angle in rad on a cycle, the seat position in m on a rowing machine). It is sampled every
``ts_s`` (:meth:`StimulationController.sample`, with the *true* q and q̇: a program
measures them through its own sensor) and asked at every stimulator pulse instant
which muscles receive a pulse and how wide (:meth:`StimulationController.pulse`: one width per
plant muscle, seconds, 0 = no pulse). Implementations:

- :class:`ClosedLoop` — the closed-loop chain of the seeds: sensor (:mod:`.sensors`) →
  controller law on the finite-state window layer (:mod:`.fsc`, :mod:`.base`) → stimulator
  (:mod:`.stimulator`), with the reference of a profile (:mod:`.profiles`).
- :class:`PulseReplay` — widths given per pulse and muscle (e.g. an optimal pattern), every
  muscle pulsed at every instant (a width below p_d0 is a delivered, sub-threshold pulse).
"""

from __future__ import annotations

import math

import numpy as np

from fesmsk.control.base import Measurement
from fesmsk.errors import InputError
from fesmsk.muscles.channels import split_side, with_side

__all__ = ["StimulationController", "ClosedLoop", "PulseReplay", "PulseInputReplay",
           "describe_drive", "reference_value"]


class StimulationController:
    """Interface (see module docstring). ``intensity``: the last commanded level (logs);
    ``measured_velocity_rad_s``: the last measured cadence (NaN: the program measures none)."""

    ts_s: float = 0.02
    intensity: float = 0.0
    measured_velocity_rad_s: float = math.nan

    def reset(self, q: float = 0.0, qdot: float = 0.0) -> None:
        """Back to the initial state (called by the simulator before a run, with x(0))."""

    clutch: float = 0.0

    def sample(self, t_s: float, q: float, qdot: float,
               flywheel_rad_s: float = math.nan) -> None:
        """Controller update at a sample instant (zero-order hold until the next);
        ``flywheel_rad_s``: the clutched flywheel's speed (NaN without one)."""

    def pulse(self, t_s: float, q: float, qdot: float) -> np.ndarray:
        raise NotImplementedError

    def reference_at(self, t_s):
        """The reference cadence (rad/s) the program tracks at ``t_s`` (NaN: none)."""
        return np.full(np.shape(t_s), math.nan) if np.ndim(t_s) else math.nan


class ClosedLoop(StimulationController):
    """Sensor → :class:`~fesmsk.control.fsc.WindowedController` → stimulator.

    ``muscles``: the plant's muscle names; ``channels``: {muscle: base channel} (e.g.
    ``plant.channels``); ``reference``: a :class:`~fesmsk.control.profiles.ReferenceProfile`
    or a constant (rad/s). The sensor's sample time must equal the law's (its differencing
    runs at the controller's samples).
    """

    def __init__(self, muscles, channels, controller, sensor, stimulator, reference,
                 clutch=None, clutch_start_s: float = 0.0):
        if abs(sensor.ts_s - controller.ts_s) > 1e-12:
            raise InputError("sensor.ts_s", sensor.ts_s,
                             f"equal to the controller's sample time {controller.ts_s:g} s")
        self.controller, self.sensor, self.stimulator = controller, sensor, stimulator
        # clutch law: Measurement -> engagement in [0, 1] (Abdulla 2021's Sugeno FLC), active
        # from clutch_start_s (Abdulla's K11 "flywheel mechanism activation time")
        self.clutch_law, self.clutch_start_s = clutch, float(clutch_start_s)
        self.ts_s = controller.ts_s
        self.reference = reference
        self.muscles = tuple(muscles)
        self.index = {}
        for i, m in enumerate(self.muscles):
            ch = with_side(channels[m], split_side(m)[1])
            if ch in controller.layer.channels:
                self.index.setdefault(ch, []).append(i)
        if not self.index:
            raise InputError("windows", controller.layer.schedule.channels, "stimulate none "
                             f"of the plant's muscles ({', '.join(self.muscles)})")
        self.reset()

    @property
    def channel_muscles(self) -> dict:
        """{'<channel>_<side>': [muscle, ...]} of the stimulated channels."""
        return {ch: [self.muscles[i] for i in idx] for ch, idx in self.index.items()}

    def reference_at(self, t_s):
        return reference_value(self.reference, t_s)

    def reset(self, q=0.0, qdot=0.0):
        self.sensor.reset(q, qdot)
        self.controller.reset()
        self.intensity = 0.0
        self.measured_velocity_rad_s = float(qdot)
        self.clutch = 0.0
        self._chans = {}

    def _measurement(self, t, angle, velocity, flywheel=math.nan):
        return Measurement(float(t), float(angle), float(velocity), float(self.reference_at(t)),
                           float(flywheel))

    def sample(self, t_s, q, qdot, flywheel_rad_s=math.nan):
        a, w = self.sensor.sample(t_s, q, qdot)
        self.measured_velocity_rad_s = w
        m = self._measurement(t_s, a, w, flywheel_rad_s)
        self._chans = self.controller.step(m)
        self.intensity = float(self.controller.output.intensity)
        if self.clutch_law is not None:
            self.clutch = (float(self.clutch_law(m)) if t_s >= self.clutch_start_s - 1e-12
                           else 0.0)
        elif self.controller.output.clutch is not None:
            self.clutch = float(self.controller.output.clutch)

    def pulse(self, t_s, q, qdot):
        a = self.sensor.angle(t_s, q)
        chans = self.controller.channels(self._measurement(t_s, a, self.measured_velocity_rad_s))
        return self.stimulator.muscle_widths_s({c: chans[c] for c in self.index}, self.index,
                                               len(self.muscles))

    def describe(self) -> dict:
        return {"controller": self.controller.describe(), "sensor": self.sensor.describe(),
                **describe_drive(self.stimulator, self.reference)}


def reference_value(reference, t_s):
    """A program's reference cadence (rad/s) at ``t_s`` (scalar or array): a
    :class:`~fesmsk.control.profiles.ReferenceProfile` (any callable) or a constant."""
    if callable(reference):
        return reference(t_s)
    return np.full(np.shape(t_s), float(reference)) if np.ndim(t_s) else float(reference)


def describe_drive(stimulator, reference) -> dict:
    """The ``stimulator`` and ``reference`` blocks of a program's ``describe()``."""
    return {"stimulator": {"max_pulse_width_us": stimulator.max_pulse_width_us,
                           "us_per_percent": stimulator.us_per_percent,
                           "frequency_hz": stimulator.frequency_hz,
                           "current_mA": stimulator.current_mA, "source": stimulator.source},
            "reference": (reference.describe() if hasattr(reference, "describe")
                          else {"constant_rad_s": float(reference)})}


class PulseReplay(StimulationController):
    """Given widths: ``widths_s`` (N, n_muscles) delivered at ``times_s`` (N,) to every muscle."""

    def __init__(self, times_s, widths_s, ts_s: float = 0.02):
        self.times_s = np.asarray(times_s, float)
        self.widths_s = np.atleast_2d(np.asarray(widths_s, float))
        if self.widths_s.shape[0] != self.times_s.size:
            raise InputError("widths_s", self.widths_s.shape, f"needs one row per pulse time "
                             f"({self.times_s.size})")
        if np.any(self.widths_s < 0) or not np.all(np.isfinite(self.widths_s)):
            raise InputError("widths_s", "values", "must be finite and >= 0 s")
        self.ts_s = ts_s

    def pulse(self, t_s, q, qdot) -> np.ndarray:
        k = int(np.argmin(np.abs(self.times_s - t_s)))
        if abs(self.times_s[k] - t_s) > 1e-9:
            return np.zeros(self.widths_s.shape[1])
        # every muscle receives this pulse: a zero width is sent as the smallest pulse so that
        # the calcium jump happens as in the OCP (A = 0 below p_d0 either way)
        return np.maximum(self.widths_s[k], 1e-9)


class PulseInputReplay(PulseReplay):
    """:class:`PulseReplay` plus the plant's non-muscle inputs (e.g. the rowing arm force):
    ``inputs`` (N, n_extra) held from pulse time k until the next (``plant_inputs()``)."""

    def __init__(self, times_s, widths_s, inputs, ts_s: float = 0.02):
        super().__init__(times_s, widths_s, ts_s)
        self.inputs = np.atleast_2d(np.asarray(inputs, float))
        if self.inputs.shape[0] != self.times_s.size or not np.all(np.isfinite(self.inputs)):
            raise InputError("inputs", self.inputs.shape, f"needs finite values, one row per "
                             f"pulse time ({self.times_s.size})")
        self._k = 0

    def reset(self, q=0.0, qdot=0.0):
        super().reset(q, qdot)
        self._k = 0

    def pulse(self, t_s, q, qdot) -> np.ndarray:
        k = int(np.searchsorted(self.times_s, t_s + 1e-9, side="right")) - 1
        self._k = max(k, 0)
        return super().pulse(t_s, q, qdot)

    def plant_inputs(self) -> np.ndarray:
        return self.inputs[self._k]
