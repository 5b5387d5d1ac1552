"""The compiled plant: an immutable set of named CasADi Functions and its variable layout.

A :class:`Plant` is what both the forward simulator (``fesmsk.sim``) and the optimal-control
problems (``fesmsk.ocp``) consume; neither builds dynamics of its own. Its signals:

- ``x`` the state (``state_names``), ``u`` the inputs held over an interval
  (``input_names``; FES plants: the Ding amplitude A_m of each muscle's latest pulse, N/s),
  ``p`` the controls chosen at a pulse (``control_names``; FES plants: pulse widths, s),
  ``d`` the interval data known in advance (``data_names``; FES plants: the exact calcium
  state (e_m, c_m) just after the interval's pulse), ``s`` the time since the interval start.

Functions (``plant.functions[name]``, all with named inputs/outputs):

- ``ode(x, u, d, s) -> xdot`` explicit dynamics (simulation, shooting);
- ``residual(x, xdot, u, d, s) -> r`` the same dynamics in implicit form (collocation; the
  mechanics as the inverse-dynamics residual M(θ) θ̈ + h(θ, θ̇) − τ, no division by M);
- ``input(x, p) -> u`` what a pulse of controls p delivered at state x sets the inputs to
  (FES: Coelho 2025 eq. 4 at the knee angle of the pulse);
- ``outputs(x, u, d, s) -> …`` named algebraic outputs (``output_names``);
- cycling plants also ``joint_angles(crank) -> q_joints`` and ``crank_torque_per_muscle``.

``exact_states`` lists states whose evolution over an interval is an exact linear map,
x_e(s) = Φ(s) ∘ x_e(0) + Ψ(s) ∘ u_e (Ding force between pulses, eq. 3 with the exact
calcium): :meth:`Plant.force_transition` gives (Φ, Ψ), so transcriptions need not resolve
the fast calcium transient after each pulse by collocation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import casadi as ca
import numpy as np

from fesmsk.ergometers.kind import Ergometer
from fesmsk.errors import InputError

__all__ = ["Plant"]


def _frozen(mapping) -> Mapping:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True, eq=False)
class Plant:
    """A compiled plant (see module docstring). Never mutated after :func:`compile_plant`."""

    name: str
    spec: object
    state_names: tuple
    input_names: tuple
    control_names: tuple
    data_names: tuple
    output_names: tuple
    functions: Mapping
    control_lower: np.ndarray
    control_upper: np.ndarray
    muscles: tuple = ()
    channels: Mapping = field(default_factory=dict)     # muscle -> stimulation channel
    exact_states: tuple = ()                            # states with an exact linear map
    exact_inputs: tuple = ()                            # the input driving each of them
    ding: tuple = ()                                    # Ding2007Params per muscle
    reference_force_N: tuple = ()                       # F_ref per muscle (activation scale)
    assembled: object = None                            # AssembledModel (viz, .mot export)
    joint_names: tuple = ()                             # rows of joint_angles
    locked_joints: Mapping = field(default_factory=dict)
    input_scale: np.ndarray = None                      # typical |u| per input (NLP scaling)
    rest_state: np.ndarray = None                       # x of the resting plant (default 0)
    muscle_layer: object = None                         # MuscleLayer of Hill plants (energetics)
    coordinate: str = "crank"                           # the mechanism's coordinate state
    kind: Ergometer = Ergometer.CYCLE                   # the ergometer (one name everywhere)
    constants: Mapping = field(default_factory=dict)    # named scalars of the build (SI)
    #: a plant derived from a compiled template (fesmsk.plants.cycling.plant_at): the
    #: template, whose ``ode_theta`` at ``theta`` is this plant's ode (the simulator may
    #: integrate the template's compiled substep instead of this plant's VM one)
    template: object = None
    theta: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "kind", Ergometer.of(self.kind))
        object.__setattr__(self, "functions", _frozen(self.functions))
        object.__setattr__(self, "channels", _frozen(self.channels))
        object.__setattr__(self, "locked_joints", _frozen(self.locked_joints))
        object.__setattr__(self, "constants", _frozen(self.constants))
        if self.input_scale is None:
            object.__setattr__(self, "input_scale", np.ones(len(self.input_names)))
        if self.rest_state is None:
            object.__setattr__(self, "rest_state", np.zeros(len(self.state_names)))
        for a in ("control_lower", "control_upper", "input_scale", "rest_state"):
            v = np.asarray(getattr(self, a), float).copy()
            v.setflags(write=False)
            object.__setattr__(self, a, v)
        for n in ("ode", "residual", "input", "outputs"):
            if n not in self.functions:
                raise InputError("plant functions", sorted(self.functions), f"missing '{n}'")

    def initial_state(self, q: float | None = 0.0,
                      qdot: float = 0.0) -> np.ndarray:
        """The resting state (no force, fresh muscles) at a value and velocity of the
        mechanism's coordinate (``coordinate``: crank angle, rad; rowing seat position, m;
        None keeps the rest state's value)."""
        x = self.rest_state.copy()
        if q is not None:
            x[self.state_index(self.coordinate)] = q
        x[self.state_index(f"{self.coordinate}_dot")] = qdot
        return x

    # ------------------------------------------------------------------ layout
    @property
    def nx(self) -> int:
        return len(self.state_names)

    @property
    def nu(self) -> int:
        return len(self.input_names)

    @property
    def np_(self) -> int:
        return len(self.control_names)

    @property
    def n_data(self) -> int:
        return len(self.data_names)

    def _index(self, kind, names, name):
        if name not in names:
            raise InputError(kind, name, f"unknown; {kind}s: {', '.join(names)}")
        return names.index(name)

    def state_index(self, name: str) -> int:
        return self._index("state", self.state_names, name)

    def control_index(self, name: str) -> int:
        return self._index("control", self.control_names, name)

    def input_index(self, name: str) -> int:
        return self._index("input", self.input_names, name)

    def output_index(self, name: str) -> int:
        return self._index("output", self.output_names, name)

    @property
    def ode(self) -> ca.Function:
        return self.functions["ode"]

    @property
    def residual(self) -> ca.Function:
        return self.functions["residual"]

    @property
    def input(self) -> ca.Function:
        return self.functions["input"]

    @property
    def outputs(self) -> ca.Function:
        return self.functions["outputs"]

    # ------------------------------------------------------------------ pulses
    def controls_of_widths(self, widths_s) -> np.ndarray:
        """Controls of pulse widths (s), (..., n_muscles) numpy; identity for plants whose
        controls are not FES amplitudes."""
        fn = self.functions.get("amplitude_of_width")
        w = np.asarray(widths_s, float)
        if fn is None:
            return w
        flat = w.reshape(-1, w.shape[-1])
        return np.array(fn.map(flat.shape[0])(flat.T)).T.reshape(w.shape)

    def widths_of_controls(self, controls) -> np.ndarray:
        """Pulse widths (s) of controls (..., n_muscles); a control 0 gives p_d0 ("off")."""
        fn = self.functions.get("pulse_width")
        c = np.asarray(controls, float)
        if fn is None:
            return c
        flat = c.reshape(-1, c.shape[-1])
        return np.array(fn.map(flat.shape[0])(flat.T)).T.reshape(c.shape)

    def calcium_after_pulses(self, pulse_times_s) -> np.ndarray:
        """(N, n_data) exact calcium (e_m, c_m) just after each of N pulses delivered to every
        muscle at ``pulse_times_s`` from rest (Ding 2003 eq. 1, R_1 = 1; each muscle's R0,
        τc)."""
        from fesmsk.muscles.activation.pulses import calcium_after_pulses  # noqa: PLC0415

        if not self.ding:
            return np.zeros((len(np.atleast_1d(pulse_times_s)), self.n_data))
        ec = [calcium_after_pulses(pulse_times_s, p.r0, p.tauc_s) for p in self.ding]
        return np.column_stack([e for e, _ in ec] + [c for _, c in ec])

    def force_transition(self, data, s_eval) -> tuple[np.ndarray, np.ndarray]:
        """(Φ, Ψ), each (N, n_exact, S): x_e(s) = Φ x_e(0) + Ψ u_e for each interval's data
        row (N, n_data) at the times ``s_eval`` (S,) since its pulse (see module docstring)."""
        from fesmsk.muscles.activation.ding2007 import force_transition  # noqa: PLC0415

        d = np.atleast_2d(np.asarray(data, float))
        nm = len(self.ding)
        if nm == 0:
            z = np.zeros((d.shape[0], 0, len(s_eval)))
            return z, z
        e0, c0 = d[:, :nm], d[:, nm:2 * nm]
        phi = np.empty((d.shape[0], nm, len(s_eval)))
        psi = np.empty_like(phi)
        for i, p in enumerate(self.ding):
            phi[:, i], psi[:, i] = force_transition(e0[:, i], c0[:, i], s_eval, p.tau1_s,
                                                    p.tau2_s, p.km, p.tauc_s)
        return phi, psi

    def pulse_jump(self, e, dt_since_last) -> np.ndarray:
        """e after a pulse to every muscle: e + R_i with R_i from each muscle's last interval
        (``dt_since_last`` per muscle, inf for a first pulse). numpy."""
        from fesmsk.muscles.activation.pulses import r_jump  # noqa: PLC0415

        r0 = np.array([p.r0 for p in self.ding])
        tauc = np.array([p.tauc_s for p in self.ding])
        return np.asarray(e, float) + r_jump(np.asarray(dt_since_last, float), r0, tauc)
