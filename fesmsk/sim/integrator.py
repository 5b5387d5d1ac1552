"""Fixed-step integration of a plant between events: RK4 substeps as one CasADi call.

Between two consecutive events (pulses, controller samples, output samples) the plant's
inputs u and interval data d are constant, so the state follows ``plant.ode(x, u, d, s)``
with s the time since d was set. :class:`PlantStepper` integrates it by ⌈Δ/h_max⌉ equal
classical RK4 substeps (:func:`fesmsk.numerics.rk4_step`); the substep is one cached
``mapaccum`` Function per substep count, so an event interval costs one Function call.

That call goes through a CasADi ``FunctionBuffer`` bound to numpy arrays the stepper owns
(the substep times s_k = k h computed inside the Function, only the last state returned):
~1 µs of call overhead instead of the ~60–150 µs of a Python ``Function`` call that converts
its arguments to ``DM`` and its result back, which was most of a short interval's cost (an
uncertainty draw's 2300 intervals of ≤ 10 substeps). The arithmetic is the same ``mapaccum``
of the same substep: the states are equal bitwise (``tests/test_sim.py``).
"""

from __future__ import annotations

import math
import weakref

import casadi as ca
import numpy as np

from fesmsk.errors import check_range
from fesmsk.numerics import rk4_step

__all__ = ["PlantStepper", "NumpyFunction"]


#: per plant (or draw template) and kind: the RK4 substep and its n-substep Functions, so
#: that the simulations of one plant — every uncertainty draw of a subject — build, generate
#: and load them once per process
_SHARED = weakref.WeakKeyDictionary()


class PlantStepper:
    """Workspace of RK4 integration for one plant (the plant itself is never modified).

    A plant derived from a compiled template (``plant.template``, an uncertainty draw) is
    integrated with the template's substep, its parameters ``plant.theta`` an input: that
    substep is the same for every draw of a subject, so with ``codegen`` on (:mod:`fesmsk.codegen`,
    default ``auto``) it is compiled to C once and cached on disk; with ``off`` (the test
    suite) the plant's own VM substep is used, unchanged. The substep and its chains are
    shared by the steppers of one plant (or template) in a process."""

    def __init__(self, plant, max_step_s: float = 5e-4, codegen: str | None = None):
        from fesmsk.codegen import codegen_mode  # noqa: PLC0415
        self.plant = plant
        self.max_step_s = check_range("max_step_s", max_step_s, 1e-6, 5e-3, "s")
        tpl = getattr(plant, "template", None)
        self._theta = None
        if tpl is not None and codegen_mode(codegen) != "off":
            mode = codegen_mode(codegen)
            self._shared = _SHARED.setdefault(tpl, {}).setdefault(("theta", mode), {})
            if "substep" not in self._shared:
                self._shared["substep"] = _theta_substep(tpl, len(plant.theta), codegen)
            self._theta = ca.DM(np.asarray(plant.theta, float))
        else:
            self._shared = _SHARED.setdefault(plant, {}).setdefault(("vm",), {})
            if "substep" not in self._shared:
                self._shared["substep"] = _substep(plant)
        self._substep = self._shared["substep"]
        self._cache = self._shared.setdefault("chain", {})
        self._functions = self._shared.setdefault("final", {})
        # the buffers the compiled chains read and write (FunctionBuffer, see advance)
        self._x, self._u = np.zeros(plant.nx), np.zeros(plant.nu)
        self._d, self._h = np.zeros(plant.n_data), np.zeros(1)
        self._th = (np.zeros(0) if self._theta is None
                    else np.array(self._theta, float).ravel())
        self._out = np.zeros(plant.nx)
        self._final = {}

    def _chain(self, n: int) -> ca.Function:
        """(x, u, d, s0 (1 x n), h[, theta]) -> the n states after each substep."""
        if n not in self._cache:
            self._cache[n] = self._substep.mapaccum(f"{self.plant.name}_rk4_x{n}", n)
        return self._cache[n]

    def _trigger(self, n: int):
        """The evaluation of (x, u, d, h[, theta]) -> the state after n substeps of h (the
        substep times k h, k < n, as numpy's ``arange(n) * h``), bound to the stepper's
        buffers."""
        if n not in self._final:
            f = self._functions.get(n)
            if f is None:
                x, u = ca.MX.sym("x", self.plant.nx), ca.MX.sym("u", self.plant.nu)
                d, h = ca.MX.sym("d", self.plant.n_data), ca.MX.sym("h")
                ins = [x, u, d, h]
                args = [x, u, d, h * ca.DM(np.arange(n, dtype=float)).T, h]
                if self._theta is not None:
                    th = ca.MX.sym("theta", self._th.size)
                    ins.append(th)
                    args.append(th)
                xs = self._chain(n)(*args)
                f = self._functions[n] = ca.Function(f"{self.plant.name}_rk4_final{n}", ins,
                                                     [xs[:, n - 1]])
            buf, trigger = f.buffer()
            for i, a in enumerate((self._x, self._u, self._d, self._h, self._th)[:f.n_in()]):
                buf.set_arg(i, memoryview(a))
            buf.set_res(0, memoryview(self._out))
            self._final[n] = (f, buf, trigger)      # f and buf must outlive the trigger
        return self._final[n][2]

    def advance(self, x, u, d, span_s: float) -> np.ndarray:
        """State after ``span_s`` seconds with inputs u and data d held (d set at s = 0)."""
        n = max(1, math.ceil(span_s / self.max_step_s - 1e-9))
        trigger = self._trigger(n)
        self._x[:], self._u[:], self._d[:] = x, u, d
        self._h[0] = span_s / n
        trigger()
        return self._out.copy()


def _substep(plant) -> ca.Function:
    """The plant's RK4 substep (x, u, d, s0, h) -> x1 (CasADi VM)."""
    x = ca.SX.sym("x", plant.nx)
    u, d = ca.SX.sym("u", plant.nu), ca.SX.sym("d", plant.n_data)
    s0, h = ca.SX.sym("s0"), ca.SX.sym("h")
    x1 = rk4_step(lambda s, y: plant.ode(y, u, d, s), s0, x, h)
    return ca.Function(f"{plant.name}_rk4_substep", [x, u, d, s0, h], [x1],
                       ["x", "u", "d", "s0", "h"], ["x1"], {"cse": True})


def _theta_substep(tpl, n_theta: int, codegen) -> ca.Function:
    """A template's RK4 substep (x, u, d, s0, h, theta) -> x1, compiled (:mod:`fesmsk.codegen`)."""
    from fesmsk.codegen import compiled  # noqa: PLC0415
    x = ca.SX.sym("x", tpl.nx)
    u, d = ca.SX.sym("u", tpl.nu), ca.SX.sym("d", tpl.n_data)
    s0, h = ca.SX.sym("s0"), ca.SX.sym("h")
    th = ca.SX.sym("theta", n_theta)
    ode = tpl.functions["ode_theta"]
    x1 = rk4_step(lambda s, y: ode(y, u, d, s, th), s0, x, h)
    f = ca.Function(f"{tpl.name}_rk4_substep_theta", [x, u, d, s0, h, th], [x1],
                    ["x", "u", "d", "s0", "h", "theta"], ["x1"], {"cse": True})
    return compiled({"substep": f}, codegen, tag="fesmsk_sim")["substep"]


class NumpyFunction:
    """A CasADi Function called with numpy vectors with minimal overhead: through a
    ``FunctionBuffer`` bound to numpy arrays (``fn(*vectors)`` -> tuple of copies, each
    output flattened column-major). The same evaluation as ``fn(...)`` on DMs, without the
    conversions; a Function with a sparse or matrix argument takes the plain call."""

    def __init__(self, fn: ca.Function):
        self.fn = fn
        sps = [fn.sparsity_in(i) for i in range(fn.n_in())] + \
            [fn.sparsity_out(i) for i in range(fn.n_out())]
        self._buffered = all(sp.is_dense() and min(sp.size1(), sp.size2()) <= 1 for sp in sps)
        if not self._buffered:
            return
        self._in = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._out = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        self._buf, self._trigger = fn.buffer()
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self._out):
            self._buf.set_res(i, memoryview(a))

    def __call__(self, *args) -> tuple:
        if not self._buffered:
            out = self.fn(*args)
            out = out if isinstance(out, (tuple, list)) else (out,)
            return tuple(np.array(o).ravel(order="F") for o in out)
        for a, v in zip(self._in, args):
            a[:] = np.ravel(v)
        self._trigger()
        return tuple(a.copy() for a in self._out)
