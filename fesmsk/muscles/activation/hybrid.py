"""Event-driven integration of Ding-type models: pulses are events, calcium is exact between them.

The hybrid system has a linear calcium part (e, c) that jumps by R_i at each pulse and is
propagated in closed form between pulses (:func:`pulses.calcium_between_pulses`), and a
"slow" part (force F and, with fatigue, A, τ1, K_m) integrated by classical RK4 with
``ceil(Δ/max_step)`` equal substeps on every inter-pulse interval, the exact c(t) being
evaluated at each RK4 stage. Pulse instants are always step boundaries, so the integrator
never steps across a jump.

``calcium="truncated"`` instead integrates c by RK4 as an ODE whose drive is the explicit sum
over the last ``n_history`` pulses (Coelho-Magalhães 2025 eq. 1) — the conventional form,
kept to measure its error and cost against the exact one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from fesmsk.errors import InputError, check_range
from fesmsk.muscles.activation.pulses import calcium_between_pulses, check_pulse_train, r_jump


@dataclass(frozen=True)
class Trajectory:
    """A simulated response: times (s), named state arrays (units in names) and force (N)."""

    t: np.ndarray
    states: dict = field(default_factory=dict)
    force_N: np.ndarray = None
    pulse_times_s: np.ndarray = None
    model: str = ""

    def at(self, t_s: float) -> dict:
        """States linearly interpolated at time ``t_s`` (for reporting)."""
        return {k: float(np.interp(t_s, self.t, v)) for k, v in self.states.items()}


@dataclass(frozen=True)
class PulsedSystem:
    """What the integrator needs from a Ding-type model (built by each model module).

    ``rhs(y, c, k)`` returns dy/dt of the slow states ``y`` (F first) given calcium ``c`` and
    the index ``k`` of the last pulse (−1 before the first); ``r0(y)`` is R0 at a pulse.
    """

    name: str
    slow_names: Sequence[str]
    y0: np.ndarray
    rhs: Callable
    r0: Callable
    tauc_s: float
    #: for a one-state system (the force alone): the same dF/dt on floats,
    #: ``rhs_scalar(F, c, k) -> float``; :func:`integrate` then steps in Python floats
    #: (the same IEEE operations in the same order as ``rhs`` on length-1 arrays: equal
    #: results bitwise, ~4× faster without numpy's per-call array overhead)
    rhs_scalar: Callable | None = None


def integrate(system: PulsedSystem, pulse_times_s, t_end_s: float, *, max_step_s: float = 2.5e-4,
              calcium: str = "exact", n_history: int | None = None,
              t_eval_s=None) -> Trajectory:
    """Simulate ``system`` driven by pulses at ``pulse_times_s`` from t = 0 to ``t_end_s``.

    Returns every substep node (or only ``t_eval_s``, which are then made step boundaries).
    """
    t_end = check_range("t_end_s", t_end_s, 0.0, None, "s")
    h_max = check_range("max_step_s", max_step_s, 1e-7, 0.05, "s")
    if calcium not in ("exact", "truncated"):
        raise InputError("calcium", calcium, "must be 'exact' or 'truncated'")
    if calcium == "truncated" and (n_history is None or int(n_history) < 1):
        raise InputError("n_history", n_history, "truncated calcium needs n_history >= 1")
    pt, _ = check_pulse_train(pulse_times_s, None, t_end)
    tauc = float(system.tauc_s)
    te = None if t_eval_s is None else np.unique(np.clip(np.asarray(t_eval_s, float), 0, t_end))
    bps = np.unique(np.concatenate([[0.0, t_end], pt, [] if te is None else te]))
    is_pulse = np.isin(bps, pt)
    is_out = np.ones(bps.size, bool) if te is None else np.isin(bps, te)

    y = np.array(system.y0, float)
    e = c = 0.0
    k = -1                        # index of the last pulse applied
    r_hist = np.empty(pt.size)    # R_i of applied pulses (truncated drive)
    ts, cs, es, ys = [], [], [], []

    def record(t):
        ts.append(t); es.append(e); cs.append(c); ys.append(y.copy())

    def drive(t):  # truncated calcium drive e(t) over the last n_history pulses
        lo = max(0, k + 1 - n_history)
        return float(np.sum(r_hist[lo:k + 1] * np.exp(-(t - pt[lo:k + 1]) / tauc)))

    for j, tb in enumerate(bps):
        if is_pulse[j]:
            k += 1
            dt_prev = pt[k] - pt[k - 1] if k > 0 else math.inf
            r = float(r_jump(dt_prev, float(system.r0(y)), tauc)) if k > 0 else 1.0
            r_hist[k] = r
            e += r
        if is_out[j]:
            record(tb)
        if j == len(bps) - 1:
            break
        span = bps[j + 1] - tb
        n = max(1, math.ceil(span / h_max - 1e-9))
        h = span / n
        e0, c0, t0 = e, c, tb
        if calcium == "exact":   # exact c at every RK4 stage time of this interval, at once
            e_nodes, c_nodes = calcium_between_pulses(e0, c0, np.arange(2 * n + 1) * (0.5 * h),
                                                      tauc)
            c_nodes, e_nodes = c_nodes.tolist(), e_nodes.tolist()
        if calcium == "exact" and system.rhs_scalar is not None and y.size == 1:
            f, F = system.rhs_scalar, float(y[0])
            for s in range(n):   # the loop below on floats (same operations, same order)
                cm = c_nodes[2 * s + 1]
                k1 = f(F, c_nodes[2 * s], k)
                k2 = f(F + 0.5 * h * k1, cm, k)
                k3 = f(F + 0.5 * h * k2, cm, k)
                k4 = f(F + h * k3, c_nodes[2 * s + 2], k)
                F = F + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
                if te is None and s < n - 1:
                    e, c, y = e_nodes[2 * s + 2], c_nodes[2 * s + 2], np.array([F])
                    record(t0 + s * h + h)
            e, c, y = e_nodes[2 * n], c_nodes[2 * n], np.array([F])
            continue
        for s in range(n):
            ta = t0 + s * h
            if calcium == "exact":
                cm = c_nodes[2 * s + 1]
                k1 = system.rhs(y, c_nodes[2 * s], k)
                k2 = system.rhs(y + 0.5 * h * k1, cm, k)
                k3 = system.rhs(y + 0.5 * h * k2, cm, k)
                k4 = system.rhs(y + h * k3, c_nodes[2 * s + 2], k)
                y = y + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
                e, c = e_nodes[2 * s + 2], c_nodes[2 * s + 2]
            else:
                z = np.concatenate([[c], y])

                def f(tt, zz):
                    return np.concatenate([[(drive(tt) - zz[0]) / tauc],
                                           system.rhs(zz[1:], zz[0], k)])
                q1 = f(ta, z)
                q2 = f(ta + 0.5 * h, z + 0.5 * h * q1)
                q3 = f(ta + 0.5 * h, z + 0.5 * h * q2)
                q4 = f(ta + h, z + h * q3)
                z = z + (h / 6.0) * (q1 + 2 * q2 + 2 * q3 + q4)
                c, y = float(z[0]), z[1:]
                e = drive(ta + h)
            if te is None and s < n - 1:
                record(ta + h)
    t = np.array(ts)
    yarr = np.array(ys).reshape(len(ts), -1)
    states = {"e": np.array(es), "c_N": np.array(cs)}
    for i, name in enumerate(system.slow_names):
        states[name] = yarr[:, i]
    return Trajectory(t=t, states=states, force_N=yarr[:, 0].copy(), pulse_times_s=pt,
                      model=system.name)
