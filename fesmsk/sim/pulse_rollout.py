"""Pulse-synchronous simulation: every muscle pulsed at every stimulator instant (OCP layout).

The predictive OCPs (``fesmsk.ocp.predictive``) deliver a pulse to every muscle at every
instant t_k = k/f (a width at or below p_d0 is a delivered, force-free pulse), so the
calcium is the plant's :meth:`~fesmsk.plants.Plant.calcium_after_pulses` schedule and the
state is only needed at the pulses. :func:`pulse_rollout` simulates exactly that, with the
controller sampled at the pulses (so a window controller gives a physically consistent
initial guess, states at the N+1 nodes and widths per interval) and RK4 over each interval.
It is the fast path for guesses and for replaying an optimum on the OCP's own grid;
:func:`fesmsk.sim.simulate` is the general event simulator.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from fesmsk.errors import SolverError
from fesmsk.numerics import rk4_steps

__all__ = ["pulse_rollout"]


def pulse_rollout(plant, controller, x0, n_pulses: int, frequency_hz: float,
                  width_bounds_s=(0.0, np.inf), data=None, n_substeps: int = 8,
                  grading: float = 2.0):
    """(X (N+1, nx), W (N, n_muscles)): states at the pulses and the widths delivered (s).

    The controller is sampled and asked for widths at every pulse; widths are clipped to
    ``width_bounds_s`` (a 0 from the controller becomes the lower bound: the OCP's "off");
    the plant's inputs follow from the widths (``plant.controls_of_widths``).
    ``data``: calcium per interval (default: every muscle pulsed from t = 0, from rest).
    """
    N = int(n_pulses)
    period = 1.0 / frequency_hz
    D = plant.calcium_after_pulses(period * np.arange(N)) if data is None else np.asarray(data)
    x = ca.SX.sym("x", plant.nx)
    u, d, h = ca.SX.sym("u", plant.nu), ca.SX.sym("d", plant.n_data), ca.SX.sym("h")
    step = ca.Function("pulse_interval", [x, u, d, h],
                       [rk4_steps(lambda s, y: plant.ode(y, u, d, s), 0.0, x, h, n_substeps,
                                  grading)])
    i_q, i_qd = plant.state_index(plant.coordinate), plant.state_index(f"{plant.coordinate}_dot")
    lo, hi = width_bounds_s
    X = np.zeros((N + 1, plant.nx))
    P = np.zeros((N, plant.np_))
    X[0] = x0
    controller.reset(float(X[0, i_q]), float(X[0, i_qd]))
    for k in range(N):
        t = k * period
        controller.sample(t, X[k, i_q], X[k, i_qd])
        P[k] = np.clip(controller.pulse(t, X[k, i_q], X[k, i_qd]), lo, hi)
        uk = np.array(plant.input(X[k], plant.controls_of_widths(P[k]))).ravel()
        X[k + 1] = np.array(step(X[k], uk, D[k], period)).ravel()
        if not np.all(np.isfinite(X[k + 1])):
            raise SolverError(f"pulse rollout diverged at t = {t:.4f} s", "non-finite state")
    return X, P
