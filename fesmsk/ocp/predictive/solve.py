"""Solve a transcribed predictive OCP with IPOPT (exact Hessian) and read the solution.

:func:`solve` builds the NLP of ``method`` (:mod:`.transcription`), runs IPOPT through
CasADi (exact derivatives, ``print_level`` 0, optional tqdm progress from an iteration
callback) and returns a :class:`Solution`; an unsuccessful IPOPT return status raises
:class:`fesmsk.errors.SolverError` carrying IPOPT's status, so no failed optimum is ever
returned or written as a result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from fesmsk.ocp.ipopt import QUIET_OPTIONS, SUCCESS_STATUSES, call, checked_status
from fesmsk.ocp.predictive.transcription import DirectCollocation, transcribe

__all__ = ["Solution", "solve", "node_outputs", "SUCCESS_STATUSES"]


@dataclass(frozen=True)
class Solution:
    """Optimal node states/controls (physical units) and solver statistics."""

    t_s: np.ndarray                 # node times (N+1)
    states: dict                    # name -> (N+1,)
    controls: dict                  # name -> (N,) value on interval k = [t_k, t_k+1)
    outputs: dict                   # name -> (N+1,) or (N+1, n) plant outputs at the nodes
    cost_terms: dict                # goal name -> weighted value
    objective: float
    status: str
    iterations: int
    wall_time_s: float
    method: str
    build_time_s: float = 0.0       # transcription + NLP construction (inside wall_time_s)
    X: np.ndarray = field(repr=False, default=None)      # (N+1, nx)
    U: np.ndarray = field(repr=False, default=None)      # (N, n_controls)
    w: np.ndarray = field(repr=False, default=None)      # decision vector (scaled)
    lam_w: np.ndarray = field(repr=False, default=None)
    lam_g: np.ndarray = field(repr=False, default=None)

    @property
    def time_per_iteration_s(self) -> float:
        return self.wall_time_s / max(self.iterations, 1)


class _Progress(ca.Callback):
    """IPOPT iteration callback that advances a tqdm bar (stderr) with the objective."""

    def __init__(self, nx, ng, bar):
        ca.Callback.__init__(self)
        self.nx, self.ng, self.bar = nx, ng, bar
        self.construct("ocp_progress", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n in ("f",):
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.bar.update(1)
        self.bar.set_postfix_str(f"J={float(arg[1]):.4g}")
        return [0]


def node_outputs(f, X, P):
    """Plant outputs at the N+1 nodes: node k < N at the start of interval k (u_k set by its
    pulse), node N at the end of the last interval."""
    p, N = f.plant, f.n_intervals
    U = np.array(p.input.map(N)(X[:N].T, P.T)).reshape(p.nu, N)
    Uo = np.hstack([U, U[:, -1:]])
    D = np.asarray(f.interval_data, float).reshape(N, -1)
    Do = np.vstack([D, D[-1:]]).T
    s = np.zeros(N + 1)
    s[-1] = f.interval_s
    outs = p.outputs.map(N + 1)(X.T, Uo, Do, s[None, :])
    outs = outs if isinstance(outs, (list, tuple)) else [outs]
    res = {}
    for name, val in zip(p.output_names, outs):
        a = np.array(val)
        res[name] = a.ravel() if a.shape[0] == 1 else a.T
    return res


def solve(formulation, method=None, ipopt_options: dict | None = None,
          progress: bool = False, max_iter: int = 500, warm_start=None,
          codegen: str | None = None) -> Solution:
    """Transcribe ``formulation`` by ``method`` (default :class:`DirectCollocation`) and solve.

    ``warm_start``: an earlier :class:`Solution` of a problem with the same layout whose
    decision vector (incl. interval variables) and multipliers start IPOPT. ``codegen``:
    :mod:`fesmsk.codegen` mode of the interval Functions (None = ``auto``).
    """
    f = formulation
    method = DirectCollocation() if method is None else method
    t0 = time.perf_counter()
    nlp = transcribe(f, method, codegen)
    opts = {**QUIET_OPTIONS, "ipopt.max_iter": int(max_iter), "ipopt.tol": 1e-8,
            # adaptive barrier update: far fewer iterations on the kinked A(p_d) of eq. 4
            # (docs/predictive.md)
            "ipopt.mu_strategy": "adaptive", **nlp.functions,
            # the multipliers of the (empty) parameter vector need the Lagrangian's gradient
            # of the NLP expression, which compiled interval Functions do not provide
            "calc_lam_p": False}
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(desc="IPOPT", unit="it", leave=False)
        cb = _Progress(nlp.w.shape[0], nlp.g.shape[0], bar)
        opts["iteration_callback"] = cb
    x0, lam = nlp.w0, {}
    if warm_start is not None and warm_start.w is not None and warm_start.w.size == x0.size:
        x0 = np.clip(warm_start.w, nlp.lbw, nlp.ubw)
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-4,
                     "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6})
        lam = {"lam_x0": warm_start.lam_w, "lam_g0": warm_start.lam_g}
    opts.update(ipopt_options or {})
    solver = ca.nlpsol("predictive_ocp", "ipopt", {"x": nlp.w, "f": nlp.f, "g": nlp.g}, opts)
    build = time.perf_counter() - t0
    try:
        sol = call(solver, x0=x0, lbx=nlp.lbw, ubx=nlp.ubw, lbg=nlp.lbg, ubg=nlp.ubg, **lam)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    status, iters = checked_status(solver, f"predictive OCP ({nlp.method})", wall_time_s=wall)
    w = np.array(sol["x"]).ravel()
    X, P = (np.array(v) for v in nlp.unpack(w))
    terms = {k: float(v) for k, v in zip(nlp.cost_terms.name_out(), nlp.cost_terms.call([w]))
             if k != "none"}
    X, P = X.T, P.T
    p = f.plant
    return Solution(
        t_s=f.t_nodes, states={n: X[:, i] for i, n in enumerate(p.state_names)},
        controls={n: P[:, i] for i, n in enumerate(p.control_names)},
        outputs=node_outputs(f, X, P), cost_terms=terms, objective=float(sol["f"]),
        status=status, iterations=iters, wall_time_s=wall, build_time_s=build,
        method=nlp.method, X=X, U=P, w=w, lam_w=np.array(sol["lam_x"]).ravel(),
        lam_g=np.array(sol["lam_g"]).ravel())
