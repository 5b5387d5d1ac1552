"""Fixed-step integration of a plant between events: RK4 substeps as one CasADi call.

Between two consecutive events (pulses, controller samples, output samples) the plant's
inputs u and interval data d are constant, so the state follows ``plant.ode(x, u, d, s)``
with s the time since d was set. :class:`PlantStepper` integrates it by ⌈Δ/h_max⌉ equal
classical RK4 substeps (:func:`fesmsk.numerics.rk4_step`); the substep is one cached
``mapaccum`` Function per substep count, so an event interval costs one Function call.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from fesmsk.errors import check_range
from fesmsk.numerics import rk4_step

__all__ = ["PlantStepper"]


class PlantStepper:
    """Workspace of RK4 integration for one plant (the plant itself is never modified).

    A plant derived from a compiled template (``plant.template``, an uncertainty draw) is
    integrated with the template's substep, its parameters ``plant.theta`` an input: that
    substep is the same for every draw of a subject, so with ``codegen`` on (:mod:`fesmsk.codegen`,
    default ``auto``) it is compiled to C once and cached on disk; with ``off`` (the test
    suite) the plant's own VM substep is used, unchanged."""

    def __init__(self, plant, max_step_s: float = 5e-4, codegen: str | None = None):
        from fesmsk.codegen import codegen_mode, compiled  # noqa: PLC0415
        self.plant = plant
        self.max_step_s = check_range("max_step_s", max_step_s, 1e-6, 5e-3, "s")
        x = ca.SX.sym("x", plant.nx)
        u, d = ca.SX.sym("u", plant.nu), ca.SX.sym("d", plant.n_data)
        s0, h = ca.SX.sym("s0"), ca.SX.sym("h")
        tpl = getattr(plant, "template", None)
        self._theta = None
        if tpl is not None and codegen_mode(codegen) != "off":
            th = ca.SX.sym("theta", len(plant.theta))
            ode = tpl.functions["ode_theta"]
            x1 = rk4_step(lambda s, y: ode(y, u, d, s, th), s0, x, h)
            f = ca.Function(f"{tpl.name}_rk4_substep_theta", [x, u, d, s0, h, th], [x1],
                            ["x", "u", "d", "s0", "h", "theta"], ["x1"], {"cse": True})
            self._substep = compiled({"substep": f}, codegen, tag="fesmsk_sim")["substep"]
            self._theta = ca.DM(np.asarray(plant.theta, float))
        else:
            x1 = rk4_step(lambda s, y: plant.ode(y, u, d, s), s0, x, h)
            self._substep = ca.Function(f"{plant.name}_rk4_substep", [x, u, d, s0, h], [x1],
                                        ["x", "u", "d", "s0", "h"], ["x1"], {"cse": True})
        self._cache = {}

    def _chain(self, n: int) -> ca.Function:
        if n not in self._cache:
            self._cache[n] = self._substep.mapaccum(f"{self.plant.name}_rk4_x{n}", n)
        return self._cache[n]

    def advance(self, x, u, d, span_s: float) -> np.ndarray:
        """State after ``span_s`` seconds with inputs u and data d held (d set at s = 0)."""
        n = max(1, math.ceil(span_s / self.max_step_s - 1e-9))
        h = span_s / n
        args = (x, u, d, ca.DM(np.arange(n) * h).T, h)
        if self._theta is not None:
            args = (*args, self._theta)
        xs = self._chain(n)(*args)
        return np.array(xs[:, -1]).ravel()
