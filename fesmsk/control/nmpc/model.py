"""The prediction model of the NMPC: the OCP's multiple-shooting interval on a compiled plant.

One interval is one stimulator pulse period h = 1/f. Its residual is exactly the predictive
OCP's (:class:`fesmsk.ocp.predictive.transcription.MultipleShooting`, local variables
v = (x_k, p_k, z_k, x_{k+1}) scaled, z_k = u_k the pulse's Ding amplitudes): r = (z_k −
input(x_k, p_k), x_{k+1} − Φ(x_k, z_k)) with Φ RK4 on ``plant.ode`` for the integrated
states and the exact Ding force transition (Φ, Ψ of the interval's calcium) for the forces.
:class:`IntervalModel` compiles r and its Jacobian ∂r/∂v into one Function (no Hessian: the
NMPC is Gauss–Newton) and evaluates it over N intervals at once (``map``), then eliminates
(z, x_{k+1}) per interval — the square block [∂r/∂z ∂r/∂x_{k+1}] — which gives the affine
interval map Δx_{k+1} = a_k + A_k Δx_k + B_k Δp_k about the linearisation point (an RTI
step's sensitivities, and the EKF's transition Jacobian).

**Calcium schedule.** The NMPC pulses every muscle at every period (an "off" pulse is the
smallest width, A = 0, Coelho 2025 eq. 4), so the calcium just after pulse k is known in
advance: :meth:`IntervalModel.data` returns the interval data of absolute pulse indices k
(the exact calcium from rest, Ding 2003 eq. 1, and its force-transition coefficients), held
at their periodic steady state after :data:`STEADY_PULSES`.

**Substeps.** ``n_substeps`` RK4 substeps per interval (default 1: a 28.6 ms step of the
crank mechanics; the forces are exact either way). Measured against the simulator (0.5 ms
RK4) on the Ramos plant at 3.5–5.2 rad/s: 0.5 s open-loop cadence prediction error
< 2e-3 rad/s with 1 substep (tests/test_nmpc.py), while its compiled Jacobian over 18
intervals costs 1.4 ms against 4.3 ms with 2 substeps (docs/control.md, "NMPC").
"""

from __future__ import annotations

import types
from functools import lru_cache

import casadi as ca
import numpy as np

from fesmsk.codegen import codegen_mode, compiled
from fesmsk.errors import InputError
from fesmsk.ocp.predictive.transcription import MultipleShooting, _data, _Layout, _Shell

__all__ = ["IntervalModel", "STEADY_PULSES"]

#: pulses after which the calcium schedule is held at its periodic steady state (the jump
#: R_i = 1 + (R0 − 1) exp(−Δt/τc) and the decay are both converged to 1e-12 by then)
STEADY_PULSES = 120


@lru_cache(maxsize=16)
def _functions(plant, n_substeps, interval_s, x_scale, u_scale, horizon, codegen):
    shell = _Shell(plant, interval_s, np.array(x_scale), np.array(u_scale))
    lay = _Layout(plant)
    v, dl, r, s_eval, nz = MultipleShooting(n_substeps=n_substeps, grading=1.0).local(shell, lay)
    J = ca.jacobian(r, v)
    rows, cols = J.sparsity().get_triplet()
    f = ca.Function("nmpc_interval", [v, dl], [r, J.nz[:]]).expand()
    fns = {"one": f, "map": f.map(int(horizon))}
    mode = codegen_mode(codegen)
    if mode != "off":
        fns = compiled(fns, mode, f"{plant.name}_nmpc_{n_substeps}_{horizon}")
    return fns, s_eval, nz, v.shape[0], r.shape[0], np.asarray(rows), np.asarray(cols), lay


class IntervalModel:
    """The plant's pulse interval, linearised on demand (module docstring).

    ``x_scale``: decision scaling per state (the OCP's, :func:`state_bounds`); controls are
    the plant's (amplitude ρ for FES plants, unit scale). ``horizon``: the number of intervals
    evaluated in one call. Everything here is in *scaled* states xs = x / x_scale.
    """

    def __init__(self, plant, horizon: int, interval_s: float, x_scale=None,
                 n_substeps: int = 1, codegen: str | None = None):
        if int(horizon) < 1:
            raise InputError("horizon", horizon, "must be >= 1 interval")
        if int(n_substeps) < 1:
            raise InputError("n_substeps", n_substeps, "must be >= 1")
        if not interval_s > 0:
            raise InputError("interval_s", interval_s, "must be > 0 s")
        p = self.plant = plant
        self.N, self.interval_s, self.n_substeps = int(horizon), float(interval_s), int(n_substeps)
        self.x_scale = np.ones(p.nx) if x_scale is None else np.asarray(x_scale, float)
        fns, s_eval, nz, nv, nr, rows, cols, lay = _functions(
            p, self.n_substeps, self.interval_s, tuple(self.x_scale), tuple(np.ones(p.np_)),
            self.N, codegen)
        if nz != p.nu:
            raise InputError("plant", p.name, "interval with extra collocation states")
        self._one, self._map = fns["one"], fns["map"]
        self.s_eval, self.nv, self.nr, self._lay = s_eval, nv, nr, lay
        self._rows, self._cols = rows, cols
        nx, npc, nu = p.nx, p.np_, p.nu
        self._sl = (slice(0, nx), slice(nx, nx + npc), slice(nx + npc, nx + npc + nu),
                    slice(nx + npc + nu, nv))
        self._table = self._data_table(STEADY_PULSES + 1)

    # ----------------------------------------------------------------------- data
    def _data_table(self, K):
        p = self.plant
        D = p.calcium_after_pulses(self.interval_s * np.arange(K)) if p.n_data else \
            np.zeros((K, 0))
        shell = types.SimpleNamespace(interval_data=D, n_intervals=K, plant=p)
        return _data(shell, self._lay, self.s_eval)              # (K, n_local_data)

    def data(self, k0: int, n: int | None = None) -> np.ndarray:
        """(n_local_data, n) interval data of absolute pulses k0, k0+1, … (module docstring)."""
        n = self.N if n is None else int(n)
        idx = np.minimum(np.arange(k0, k0 + n), self._table.shape[0] - 1)
        return self._table[idx].T

    # ----------------------------------------------------------------- evaluation
    def _unpack_jac(self, jnz, n):
        J = np.zeros((n, self.nr, self.nv))
        J[:, self._rows, self._cols] = np.asarray(jnz).reshape(n, -1)
        return J

    def linearise(self, Xs, P, Z, k0: int):
        """Affine interval maps about (Xs (nx, n+1), P (np, n), Z (nu, n)) of pulses k0…:
        (a (n, nx), A (n, nx, nx), B (n, nx, np), cz (n, nu), Czx (n, nu, nx),
        Czp (n, nu, np)) with Δx_{k+1} = a + A Δx_k + B Δp_k and Δz_k = cz + Czx Δx_k +
        Czp Δp_k (scaled states; Δx_{k+1} relative to the given Xs[:, k+1])."""
        n = P.shape[1]
        V = np.vstack([Xs[:, :n], P, Z, Xs[:, 1:n + 1]])
        D = self.data(k0, n)
        if n == self.N:
            r, jnz = self._map(V, D)
        else:
            outs = [self._one(V[:, j], D[:, j]) for j in range(n)]
            r = np.hstack([np.asarray(o[0]) for o in outs])
            jnz = np.hstack([np.asarray(o[1]).ravel() for o in outs])
        r = np.asarray(r).reshape(self.nr, n, order="F").T           # (n, nr)
        J = self._unpack_jac(np.asarray(jnz).reshape(-1, order="F"), n)
        sx, sp, sz, sx1 = self._sl
        M = np.concatenate([J[:, :, sz], J[:, :, sx1]], axis=2)    # (n, nr, nu+nx)
        rhs = np.concatenate([r[:, :, None], J[:, :, sx], J[:, :, sp]], axis=2)
        sol = -np.linalg.solve(M, rhs)
        nu, nx = self.plant.nu, self.plant.nx
        cz, cx = sol[:, :nu], sol[:, nu:nu + nx]
        return (cx[:, :, 0], cx[:, :, 1:1 + nx], cx[:, :, 1 + nx:],
                cz[:, :, 0], cz[:, :, 1:1 + nx], cz[:, :, 1 + nx:])

    def step(self, xs, p, k: int):
        """(xs_next, A, B, z): the scaled state one interval after xs under controls p at
        pulse k, its Jacobians and the pulse's scaled amplitudes (one Newton step on the
        interval's residual from z = 0, x_{k+1} = xs; exact for the affine z-rows and to
        ~1e-12 for the continuity rows after :data:`_REFINE` steps)."""
        X = np.column_stack([xs, xs])
        P = np.asarray(p, float).reshape(-1, 1)
        Z = np.zeros((self.plant.nu, 1))
        for _ in range(_REFINE):
            a, A, B, cz, _, _ = self.linearise(X, P, Z, k)
            X[:, 1] += a[0]
            Z[:, 0] += cz[0]
        return X[:, 1].copy(), A[0], B[0], Z[:, 0].copy()


#: Newton refinements of :meth:`IntervalModel.step` (the continuity rows are linear in
#: x_{k+1}; the amplitude rows are exact after one step; two make x_{k+1} consistent with z)
_REFINE = 2
