"""Scenario OCP: one stimulation pattern for K plants at once (a robust pattern).

The K formulations (:class:`~.formulation.Formulation`, same grid and the same control
layout, e.g. K drawn subjects of one identification) are transcribed as usual
(:func:`~.transcription.transcribe`); their decision vectors w_k = (X_k, P_k, Z_k) share one
control block P:

    min_P,X,Z  (1/K) Σ_k J_k(X_k, P, Z_k)
    s.t.       each scenario's dynamics, bounds and goal constraints,
               c_lo ≤ mean node cadence of scenario k ≤ c_hi    (optional, every k)

solved by IPOPT with CasADi's exact derivatives of the merged graph (the scenarios' own
structured Jacobian/Hessian Functions are per-scenario and not reused here). With K = 1 and no
cadence bounds it is the nominal OCP (tests/test_uncertainty.py). A failed solve raises
:class:`fesmsk.errors.SolverError` with IPOPT's status.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from fesmsk.errors import InputError
from fesmsk.ocp.ipopt import QUIET_OPTIONS, call, checked_status
from fesmsk.ocp.predictive.transcription import transcribe

__all__ = ["ScenarioSolution", "solve_scenarios"]


@dataclass(frozen=True)
class ScenarioSolution:
    """The shared controls (N, n_controls), each scenario's node states (N+1, nx), the
    objective, IPOPT's status and iterations, and the wall time (build + solve)."""

    U: np.ndarray
    X: tuple
    objective: float
    status: str
    iterations: int
    wall_time_s: float
    build_time_s: float


def solve_scenarios(formulations, method, mean_cadence_bounds=None, state: str = "crank_dot",
                    max_iter: int = 500, codegen: str | None = "off",
                    warm_controls=None, hessian: str = "exact") -> ScenarioSolution:
    """Solve the scenario OCP of ``formulations`` (module docstring); ``mean_cadence_bounds``
    (lo, hi) rad/s on every scenario's mean node cadence (``state``); ``warm_controls`` (N,
    n_controls) physical, e.g. the nominal optimum."""
    fs = list(formulations)
    if not fs:
        raise InputError("formulations", 0, "at least one scenario")
    f0 = fs[0]
    N, p0 = f0.n_intervals, f0.plant
    for f in fs[1:]:
        if f.n_intervals != N or f.plant.np_ != p0.np_ or f.plant.nx != p0.nx:
            raise InputError("formulations", f.plant.name, "the same grid, states and "
                             "controls in every scenario")
    t0 = time.perf_counter()
    nlps = [transcribe(f, method, codegen) for f in fs]
    nX, nP = p0.nx * (N + 1), p0.np_ * N
    P = ca.MX.sym("P", nP)
    ws, w0, lbw, ubw = [P], [nlps[0].w0[nX:nX + nP]], [nlps[0].lbw[nX:nX + nP]], \
        [nlps[0].ubw[nX:nX + nP]]
    if warm_controls is not None:
        w0[0] = np.clip((np.asarray(warm_controls, float) / f0.u_scale).ravel(order="C"),
                        lbw[0], ubw[0])
    J, gs, lbg, ubg = 0, [], [], []
    grads, jacs = [], []
    i_w = p0.state_index(state)
    nglob = nP + sum(nX + (nlp.w.shape[0] - nX - nP) for nlp in nlps)
    pp = ca.MX.sym("p", 0)
    off = nP
    for k, (f, nlp) in enumerate(zip(fs, nlps)):
        nz = nlp.w.shape[0] - nX - nP
        Xk, Zk = ca.MX.sym(f"X{k}", nX), ca.MX.sym(f"Z{k}", nz)
        wk = ca.vertcat(Xk, P, Zk)
        fk, gk = ca.Function(f"scenario{k}", [nlp.w], [nlp.f, nlp.g])(wk)
        J = J + fk / len(fs)
        gs.append(gk)
        lbg.append(nlp.lbg)
        ubg.append(nlp.ubg)
        # the scenario's structured derivatives, columns moved to the merged layout
        loc = np.concatenate([off + np.arange(nX), np.arange(nP), off + nX + np.arange(nz)])
        Sel = ca.DM(ca.Sparsity.triplet(loc.size, nglob, list(range(loc.size)),
                                        loc.tolist()), 1.0)
        _, gr = nlp.functions["grad_f"](wk, pp)
        _, jg = nlp.functions["jac_g"](wk, pp)
        grads.append(ca.mtimes(Sel.T, gr) / len(fs))
        jacs.append(ca.mtimes(jg, Sel))
        if mean_cadence_bounds is not None:
            Xs = ca.reshape(Xk, p0.nx, N + 1)
            mean = ca.sum2(Xs[i_w, :N]) * float(f.x_scale[i_w]) / N
            gs.append(mean)
            row = np.zeros((1, nglob))
            row[0, off + i_w + p0.nx * np.arange(N)] = float(f.x_scale[i_w]) / N
            jacs.append(ca.sparsify(ca.DM(row)))
            lbg.append(np.array([float(mean_cadence_bounds[0])]))
            ubg.append(np.array([float(mean_cadence_bounds[1])]))
        ws += [Xk, Zk]
        w0 += [nlp.w0[:nX], nlp.w0[nX + nP:]]
        lbw += [nlp.lbw[:nX], nlp.lbw[nX + nP:]]
        ubw += [nlp.ubw[:nX], nlp.ubw[nX + nP:]]
        off += nX + nz
    w = ca.vertcat(*ws)
    g = ca.vertcat(*gs)
    opts = {**QUIET_OPTIONS, "ipopt.max_iter": int(max_iter), "ipopt.tol": 1e-8,
            "ipopt.mu_strategy": "adaptive"}
    if hessian == "limited-memory":
        # the scenarios' own structured gradient and Jacobian (compiled C when their
        # interval Functions are), a quasi-Newton Hessian: no derivative of the merged graph
        opts.update({"ipopt.hessian_approximation": "limited-memory", "calc_lam_p": False,
                     "grad_f": ca.Function("scenario_grad_f", [w, pp],
                                           [J, ca.densify(sum(grads[1:], grads[0]))],
                                           ["x", "p"], ["f", "grad_f_x"]),
                     "jac_g": ca.Function("scenario_jac_g", [w, pp], [g, ca.vertcat(*jacs)],
                                          ["x", "p"], ["g", "jac_g_x"])})
    elif hessian != "exact":
        raise InputError("hessian", hessian, "exact or limited-memory")
    solver = ca.nlpsol("scenario_ocp", "ipopt", {"x": w, "f": J, "g": g}, opts)
    build = time.perf_counter() - t0
    sol = call(solver, x0=np.concatenate(w0), lbx=np.concatenate(lbw), ubx=np.concatenate(ubw),
                 lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
    wall = time.perf_counter() - t0
    status, iters = checked_status(solver, f"scenario OCP ({len(fs)} scenarios)",
                                   wall_time_s=wall)
    x = np.asarray(sol["x"]).ravel()
    U = (x[:nP].reshape(N, p0.np_)) * f0.u_scale
    Xs, off = [], nP
    for nlp in nlps:
        nz = nlp.w.shape[0] - nX - nP
        Xs.append(x[off:off + nX].reshape(N + 1, p0.nx) * f0.x_scale)
        off += nX + nz
    return ScenarioSolution(U, tuple(Xs), float(sol["f"]), status, iters, wall, build)
