"""The receding-horizon problem and its Gauss–Newton SQP: condensed QP on a CasADi QP solver.

Problem over N pulse intervals from the state x_0 at the next pulse (scaled states, the
plant's controls p_k = S d_k of decisions d_k, e.g. one pulse width per stimulation channel
shared by its muscles):

    min_d  ½ ‖R(X, d, ref)‖²   s.t.  x_{k+1} = Φ(x_k, S d_k)  (the OCP's interval,
           d_lo ≤ d_k ≤ d_hi                                   :mod:`.model`)

with R a least-squares residual (:class:`LeastSquaresCost`: cadence tracking, effort,
co-activation, a terminal term — any CasADi expression of the node states and decisions).

One SQP iteration (Diehl's real-time iteration when run once per sample): linearise every
interval about the current guess (X̄, d̄, Z̄) in one mapped call, condense the states out
(ΔX = h + G Δd, :func:`condense`), form the Gauss–Newton QP

    min ½ Δdᵀ (JᵀJ + μI) Δd + (Jᵀ r₀)ᵀ Δd,  d_lo − d̄ ≤ Δd ≤ d_hi − d̄,
    J = R_X G + R_d,  r₀ = R̄ + R_X h,

and solve it with a dense QP solver shipped with CasADi (``daqp`` by default; ``qpoases``,
``qrqp``, ``osqp``, ``proxqp`` selectable). ``full`` mode iterates to ‖Δd‖∞ < ``tol``.
Warm start: :meth:`RecedingHorizon.shift` moves the plan one interval on (the last control
repeated, the last state propagated by its own interval map's defect).

**Known inputs.** The plant's controls are p_k = S d_k + p̄_k: ``p_fixed`` (np, N) are
controls the NMPC does not choose but knows over the horizon (the rowing arm pull,
:mod:`.rowing`); they enter the interval maps, not the decisions (None: zero).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from fesmsk.errors import InputError

__all__ = ["LeastSquaresCost", "RecedingHorizon", "HorizonPlan", "condense", "QP_SOLVERS"]

#: CasADi conic plugins usable for the dense box-constrained QP
QP_SOLVERS = ("daqp", "qpoases", "qrqp", "osqp", "proxqp")
#: Levenberg–Marquardt regularisation μ of the Gauss–Newton Hessian (relative to its diagonal
#: mean): keeps the QP strictly convex when a decision has no effect over the horizon
REGULARISATION = 1e-8


class LeastSquaresCost:
    """R(Xs (nx, N+1), d (nd, N), ref (nref, N+1)) and its Jacobians, as one Function.

    ``residual(X, P, D, ref)`` builds the residual vector from *physical* node states X,
    the plant's controls P = S d and decisions D, and the reference rows; scaling is applied
    here (X = Xs ∘ x_scale)."""

    def __init__(self, residual, nx, nd, N, n_ref, x_scale, S):
        Xs = ca.SX.sym("Xs", nx, N + 1)
        Dd = ca.SX.sym("d", nd, N)
        ref = ca.SX.sym("ref", n_ref, N + 1)
        X = Xs * ca.repmat(ca.DM(x_scale), 1, N + 1)
        P = ca.mtimes(ca.DM(S), Dd)
        R = ca.vec(residual(X, P, Dd, ref))
        JX = ca.jacobian(R, ca.vec(Xs))
        JD = ca.jacobian(R, ca.vec(Dd))
        # nonzeros only: converting a dense (n_res × nx (N+1)) DM to numpy costs milliseconds
        self.f = ca.Function("nmpc_cost", [Xs, Dd, ref], [R, JX.nz[:], JD.nz[:]])
        self._ix = JX.sparsity().get_triplet()
        self._id = JD.sparsity().get_triplet()
        self.n_res = R.shape[0]
        self._JX = np.zeros(JX.shape)
        self._JD = np.zeros(JD.shape)

    def __call__(self, Xs, d, ref):
        R, jx, jd = self.f(Xs, d, ref)
        JX, JD = self._JX.copy(), self._JD.copy()
        JX[self._ix] = np.asarray(jx).ravel()
        JD[self._id] = np.asarray(jd).ravel()
        return np.asarray(R).ravel(), JX, JD


def condense(a, A, B, S, dx0):
    """(h, G): the stacked state increments ΔX (nx (N+1)) = h + G Δd of the interval maps
    Δx_{k+1} = a_k + A_k Δx_k + B_k S Δd_k from Δx_0 = ``dx0``."""
    N, nx = a.shape
    nd = S.shape[1]
    h = np.zeros((N + 1, nx))
    G = np.zeros((N + 1, nx, N * nd))
    h[0] = dx0
    for k in range(N):
        h[k + 1] = a[k] + A[k] @ h[k]
        if k:
            G[k + 1, :, :k * nd] = A[k] @ G[k, :, :k * nd]
        G[k + 1, :, k * nd:(k + 1) * nd] = B[k] @ S
    return h.ravel(), G.reshape((N + 1) * nx, N * nd)


@dataclass
class HorizonPlan:
    """The current guess / solution: scaled node states (nx, N+1), decisions (nd, N),
    scaled amplitudes (nu, N); ``k0`` the absolute pulse index of node 0."""

    Xs: np.ndarray
    d: np.ndarray
    Z: np.ndarray
    k0: int
    cost: float = np.nan
    iterations: int = 0
    step_norm: float = np.nan


class RecedingHorizon:
    """Gauss–Newton SQP of the receding-horizon problem (module docstring).

    ``model``: :class:`~.model.IntervalModel` (its ``N`` is the horizon); ``cost``:
    :class:`LeastSquaresCost`; ``S`` (np, nd) the decision → control map; ``d_lo, d_hi``
    bounds per decision; ``disturbance_rows``: the scaled state increment per interval of a
    unit additive disturbance (the observer's offset-free model; None: none).
    """

    def __init__(self, model, cost, S, d_lo, d_hi, qp_solver: str = "daqp",
                 disturbance_rows=None):
        if qp_solver not in QP_SOLVERS:
            raise InputError("qp_solver", qp_solver, f"one of {', '.join(QP_SOLVERS)}")
        self.model, self.cost = model, cost
        self.S = np.asarray(S, float)
        self.N = model.N
        self.nd = self.S.shape[1]
        self.d_lo = np.broadcast_to(np.asarray(d_lo, float), (self.nd,)).copy()
        self.d_hi = np.broadcast_to(np.asarray(d_hi, float), (self.nd,)).copy()
        self.E = (np.zeros(model.plant.nx) if disturbance_rows is None
                  else np.asarray(disturbance_rows, float))
        n = self.N * self.nd
        opts = {"print_problem": False, "print_time": False, "error_on_fail": False}
        if qp_solver == "qpoases":
            opts["printLevel"] = "none"
        elif qp_solver == "osqp":
            opts["osqp"] = {"verbose": False, "eps_abs": 1e-9, "eps_rel": 1e-9,
                            "max_iter": 20000, "polish": True}
        elif qp_solver == "qrqp":
            opts["print_iter"] = False
            opts["print_header"] = False
        self.qp_solver = qp_solver
        self._qp = ca.conic("nmpc_qp", qp_solver, {"h": ca.Sparsity.dense(n, n),
                                                   "a": ca.Sparsity(0, n)}, opts)

    # ------------------------------------------------------------------ plans
    def _controls(self, d, p_fixed):
        """P = S d + p̄ (module docstring, known inputs)."""
        P = self.S @ d
        return P if p_fixed is None else P + np.asarray(p_fixed, float)

    def initial_plan(self, xs0, k0: int, d0=None, p_fixed=None) -> HorizonPlan:
        """A plan of constant decisions ``d0`` (default the lower bounds) rolled out from xs0
        (``d0`` may also be an (nd, N) array of decisions per interval)."""
        d0 = self.d_lo if d0 is None else np.asarray(d0, float)
        d = np.tile(d0[:, None], (1, self.N)) if d0.ndim == 1 else d0.copy()
        P = self._controls(d, p_fixed)
        Xs = np.zeros((self.model.plant.nx, self.N + 1))
        Z = np.zeros((self.model.plant.nu, self.N))
        Xs[:, 0] = xs0
        for k in range(self.N):
            Xs[:, k + 1], _, _, Z[:, k] = self.model.step(Xs[:, k], P[:, k], k0 + k)
        return HorizonPlan(Xs, d, Z, int(k0))

    def shift(self, plan: HorizonPlan, steps: int = 1) -> HorizonPlan:
        """The plan moved ``steps`` intervals on (warm start of the next sample)."""
        s = int(steps)
        if s <= 0:
            return plan
        Xs = np.hstack([plan.Xs[:, s:], np.repeat(plan.Xs[:, -1:], s, axis=1)])
        d = np.hstack([plan.d[:, s:], np.repeat(plan.d[:, -1:], s, axis=1)])
        Z = np.hstack([plan.Z[:, s:], np.repeat(plan.Z[:, -1:], s, axis=1)])
        return HorizonPlan(Xs, d, Z, plan.k0 + s)

    # -------------------------------------------------------------------- SQP
    def iterate(self, plan: HorizonPlan, xs0, ref, disturbance: float = 0.0,
                p_fixed=None, regularisation: float = REGULARISATION) -> HorizonPlan:
        """One Gauss–Newton SQP iteration from ``plan`` with x_0 = xs0 (scaled); ``p_fixed``
        the known controls of the horizon's intervals (module docstring); ``regularisation``
        μ relative to the Hessian's mean diagonal (a Levenberg–Marquardt damping when
        larger)."""
        N, nd, nx = self.N, self.nd, self.model.plant.nx
        P = self._controls(plan.d, p_fixed)
        a, A, B, cz, Czx, Czp = self.model.linearise(plan.Xs, P, plan.Z, plan.k0)
        if disturbance:
            a = a + disturbance * self.E[None, :]
        h, G = condense(a, A, B, self.S, np.asarray(xs0, float) - plan.Xs[:, 0])
        R, JX, JD = self.cost(plan.Xs, plan.d, ref)
        J = JX @ G + JD
        r0 = R + JX @ h
        H = J.T @ J
        H[np.diag_indices_from(H)] += regularisation * max(float(np.mean(np.diag(H))), 1e-12)
        g = J.T @ r0
        lo = (self.d_lo[:, None] - plan.d).ravel(order="F")
        hi = (self.d_hi[:, None] - plan.d).ravel(order="F")
        sol = self._qp(h=H, g=g, lbx=lo, ubx=hi)
        stats = self._qp.stats()
        if not stats.get("success", True):
            raise RuntimeError(f"NMPC QP ({self.qp_solver}): {stats.get('return_status')}")
        dd = np.clip(np.asarray(sol["x"]).ravel(), lo, hi)
        dX = (h + G @ dd).reshape(N + 1, nx)
        Dd = dd.reshape(N, nd)
        dZ = cz + np.einsum("kij,kj->ki", Czx, dX[:N]) + np.einsum(
            "kij,kj->ki", Czp, (self.S @ Dd.T).T)
        r_new = r0 + J @ dd
        return HorizonPlan(plan.Xs + dX.T, plan.d + Dd.T, plan.Z + dZ.T, plan.k0,
                           cost=0.5 * float(r_new @ r_new), iterations=plan.iterations + 1,
                           step_norm=float(np.max(np.abs(dd))) if dd.size else 0.0)

    def solve(self, plan: HorizonPlan, xs0, ref, iterations: int = 1, tol: float = 1e-6,
              disturbance: float = 0.0, p_fixed=None) -> HorizonPlan:
        """``iterations`` SQP iterations (stopping early when ‖Δd‖∞ < ``tol``)."""
        plan = HorizonPlan(plan.Xs, plan.d, plan.Z, plan.k0)
        for _ in range(int(iterations)):
            plan = self.iterate(plan, xs0, ref, disturbance, p_fixed)
            if plan.step_norm < tol:
                break
        return plan

    def cost_of(self, plan: HorizonPlan, ref) -> float:
        R, _, _ = self.cost(plan.Xs, plan.d, ref)
        return 0.5 * float(R @ R)
