"""The rowing stimulation program: stroke state machine → rowing law → stimulator, arm pull.

:class:`RowingClosedLoop` is a :class:`~fesmsk.control.stimulation.StimulationController`
(the interface :func:`fesmsk.sim.simulate` drives, as the cycling ClosedLoop): at every
sample (``ts_s``, Ramos 2017: 0.02 s) it reads the true seat and handle state
(:meth:`observe`; Ramos reads OpenSim's state), advances the Catch → Drive → Handle Pull →
Recovery machine (:mod:`.rowing_stroke`), asks its law (:mod:`.rowing_laws`, or the
attractor controllers) for the quadriceps and hamstrings intensities, and sets the
voluntary arm force of the Handle Pull (:class:`ArmPullProfile`, Ramos 2017 sec. 6.1.5: "a
force actuator in the hands that activates when the model has to simulate the handle
pulling"). At each pulse instant every muscle of a channel receives the channel's width.

``log`` keeps one row per sample: t, state index, stroke angle θ (eq. 6.2), u_quadriceps,
u_hamstrings, arm force — the signals of Ramos's Fig. 6.3/6.10.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fesmsk.control.rowing_laws import RowingMeasurement
from fesmsk.control.rowing_stroke import (HANDLE_PULL, STATES, StrokeStateMachine,
                                          StrokeThresholds, stroke_angle_rad)
from fesmsk.control.stimulation import StimulationController
from fesmsk.errors import InputError, check_range
from fesmsk.muscles.channels import split_side, with_side

__all__ = ["ArmPullProfile", "RowingClosedLoop", "GROUPS"]

GROUPS = ("quadriceps", "hamstrings")


@dataclass(frozen=True)
class ArmPullProfile:
    """Voluntary arm force in the Handle Pull: F(τ) = F_peak sin(π τ / T) for τ ∈ [0, T]
    (τ the time since the pull started; ASSUMED half-sine, peak and duration the parameters;
    a shape exponent n gives F_peak sin(π τ/T)^n)."""

    peak_force_N: float = 150.0
    duration_s: float = 0.6
    shape_exponent: float = 1.0

    def __post_init__(self):
        check_range("arm peak_force_N", self.peak_force_N, 0.0, 2000.0, "N")
        check_range("arm duration_s", self.duration_s, 0.05, 5.0, "s")
        check_range("arm shape_exponent", self.shape_exponent, 0.1, 10.0)

    def force_N(self, tau_s: float) -> float:
        if not 0.0 <= tau_s <= self.duration_s:
            return 0.0
        return float(self.peak_force_N * math.sin(math.pi * tau_s / self.duration_s)
                     ** self.shape_exponent)


class RowingClosedLoop(StimulationController):
    """State machine + law + stimulator + arm pull on a rowing plant (module docstring)."""

    def __init__(self, plant, law, stimulator, thresholds: StrokeThresholds,
                 arm: ArmPullProfile | None = None, pace_period_s: float | None = None):
        if getattr(plant, "kind", "") != "rowing":
            raise InputError("plant.kind", getattr(plant, "kind", None), "must be 'rowing'")
        self.law, self.stimulator, self.th = law, stimulator, thresholds
        self.arm = arm if arm is not None else ArmPullProfile()
        self.ts_s = float(law.ts_s)
        self.muscles = tuple(plant.muscles)
        self.index = {}
        for i, m in enumerate(self.muscles):
            self.index.setdefault(with_side(plant.channels[m], split_side(m)[1]), []).append(i)
        for g in GROUPS:
            if not any(c.startswith(g) for c in self.index):
                raise InputError("plant muscles", self.muscles, f"no '{g}' channel")
        self._i = {n: plant.state_index(n) for n in ("seat", "seat_dot", "handle")}
        self.fsm = StrokeStateMachine(thresholds, self.arm.duration_s, pace_period_s)
        self.reset()

    @property
    def channel_muscles(self) -> dict:
        return {ch: [self.muscles[i] for i in idx] for ch, idx in self.index.items()}

    def reset(self, q=0.0, qdot=0.0):
        self.fsm.reset()
        self.law.reset()
        self._x = None
        self.u = {g: 0.0 for g in GROUPS}
        self.arm_force_N = 0.0
        self.intensity = 0.0
        self.log = []

    def observe(self, t_s, x) -> None:
        self._x = np.asarray(x, float)

    def sample(self, t_s, q, qdot, flywheel_rad_s=math.nan):
        x = self._x
        seat = float(x[self._i["seat"]]) if x is not None else float(q)
        v = float(x[self._i["seat_dot"]]) if x is not None else float(qdot)
        handle = float(x[self._i["handle"]]) if x is not None else 0.0
        state = self.fsm.update(t_s, seat, handle)
        th = float(stroke_angle_rad(seat, v, self.th.catch_m, self.th.handle_pull_m))
        m = RowingMeasurement(float(t_s), state, self.fsm.time_in_state(t_s), seat, v, handle,
                              th, self.th.catch_m, self.th.handle_pull_m)
        uq, uh = self.law.update(m)
        self.u = {"quadriceps": float(np.clip(uq, 0, 1)), "hamstrings": float(np.clip(uh, 0, 1))}
        self.arm_force_N = (self.arm.force_N(self.fsm.time_in_state(t_s)) if state == HANDLE_PULL
                            else 0.0)
        self.intensity = self.u["quadriceps"] - self.u["hamstrings"]
        self.log.append((float(t_s), STATES.index(state), th, self.u["quadriceps"],
                         self.u["hamstrings"], self.arm_force_N))

    def pulse(self, t_s, q, qdot) -> np.ndarray:
        chans = {c: self.u[c.rsplit("_", 1)[0]] for c in self.index}
        return self.stimulator.muscle_widths_s(chans, self.index, len(self.muscles))

    def plant_inputs(self) -> np.ndarray:
        return np.array([self.arm_force_N])

    def log_arrays(self) -> dict:
        """The sample log as arrays: t_s, state (index in STATES), stroke_angle_rad,
        u_quadriceps, u_hamstrings, arm_force_N."""
        a = np.array(self.log, float).reshape(-1, 6)
        return dict(zip(("t_s", "state", "stroke_angle_rad", "u_quadriceps", "u_hamstrings",
                         "arm_force_N"), a.T))

    def describe(self) -> dict:
        st = self.stimulator
        return {"controller": self.law.describe(),
                "thresholds": dict(self.th.__dict__),
                "arm_pull": dict(self.arm.__dict__),
                "stimulator": {"kind": type(st).__name__,
                               "max_pulse_width_us": st.max_pulse_width_us,
                               "frequency_hz": st.frequency_hz, "source": st.source}}
