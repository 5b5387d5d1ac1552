"""Scenario OCP: one stimulation pattern for K plants at once (a robust pattern).

The K formulations (:class:`~.formulation.Formulation`, same grid, bounds, goals and control
layout) are K drawn subjects of one identification: their plants differ only in the
identified Ding values θ = (τ1, τ2, K_m, a(θ) coefficients, F_ref, A_ref per muscle). The
problem

    min_P,X,Z  (1/K) Σ_k J_k(X_k, P, Z_k)
    s.t.       each scenario's dynamics, bounds and goal constraints,
               c_lo ≤ (θ_crank,N − θ_crank,0)/T of scenario k ≤ c_hi   (optional, every k)

shares the control block P; the mean cadence bound is the exact mean over the horizon (the
crank angle's increment), the quantity "target met" judges.

Transcription (what makes K = 20 cheap): the plants are the one compiled template of the
subject (:func:`fesmsk.plants.cycling.plant_at`, ``ode_theta`` / ``residual_theta`` /
``input_theta``) with θ appended to every interval's data, so ONE set of interval Functions
(residual, Jacobian, Hessian of λᵀr; compiled C with :mod:`fesmsk.codegen`, cached on disk
and shared by every draw, every subject of the same body and every later run) is mapped over
all K·N intervals, exactly like :func:`~.transcription.transcribe` maps it over N; each
scenario's exact force transition (Φ, Ψ of its own τ1, τ2, K_m) is data too. The goals are
one SX Function of a scenario's node states and the shared controls, mapped over the K
scenarios. IPOPT gets the assembled gradient, Jacobian and exact Hessian (or a limited-memory
Hessian, ``hessian='limited-memory'``). With K = 1 and no cadence bounds it is the nominal
OCP (tests/test_uncertainty.py). A failed solve raises :class:`fesmsk.errors.SolverError`
with IPOPT's status.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from fesmsk.codegen import codegen_mode
from fesmsk.errors import InputError
from fesmsk.ocp.ipopt import QUIET_OPTIONS, call, checked_status
from fesmsk.ocp.predictive.goals import GoalContext
from fesmsk.ocp.predictive.transcription import (
    _bounds,
    _interval_functions,
    _Layout,
    _triplet_sparsity,
    goal_terms,
)

__all__ = ["ScenarioSolution", "WarmStart", "solve_scenarios", "template_of"]


@dataclass(frozen=True)
class ScenarioSolution:
    """The shared controls (N, n_controls), each scenario's node states (N+1, nx), the
    objective, IPOPT's status and iterations, the wall time (build + solve) and the build
    time, each scenario's mean cadence over the horizon (rad/s)."""

    U: np.ndarray
    X: tuple
    objective: float
    status: str
    iterations: int
    wall_time_s: float
    build_time_s: float
    mean_cadence_rad_s: tuple = ()
    codegen: str = "off"
    w: np.ndarray | None = None            # IPOPT's primal and dual solution, (P, X_1, Z_1, ...)
    lam_g: np.ndarray | None = None
    lam_x: np.ndarray | None = None

    def as_warm_start(self) -> "WarmStart":
        """This single-scenario solution in the nominal transcription's layout (X, P, Z):
        a ``warm_start`` for :func:`solve_scenarios` (its input rows are the template's
        scale: pass ``warm_input_scale=None``)."""
        if len(self.X) != 1 or self.w is None:
            raise InputError("warm_start", len(self.X), "a solved single-scenario problem")
        nX, nP = self.X[0].size, self.U.size
        perm = lambda v: np.concatenate([v[nP:nP + nX], v[:nP], v[nP + nX:]])  # noqa: E731
        return WarmStart(U=self.U, w=perm(self.w), lam_w=perm(self.lam_x), lam_g=self.lam_g)


@dataclass(frozen=True)
class WarmStart:
    """A primal-dual start for :func:`solve_scenarios` in the nominal layout (X, P, Z), like
    :class:`~.solve.Solution`'s ``w``, ``lam_w``, ``lam_g``; ``U`` the physical controls."""

    U: np.ndarray
    w: np.ndarray
    lam_w: np.ndarray
    lam_g: np.ndarray


class _ThetaPlant:
    """The compiled template plant of a subject with the Ding values θ read from the end of
    the interval data: d = (calcium, θ). What :func:`~.transcription._interval_functions`
    needs of a plant (layout, scales, ``ode``, ``residual``, ``input_with_data``)."""

    def __init__(self, template, input_scale):
        fn = template.functions
        if "ode_theta" not in fn:
            raise InputError("plant", template.name, "a template compiled with "
                             "ding_parameters=True")
        self.template = template
        self._ode, self._res, self._inp = fn["ode_theta"], fn["residual_theta"], \
            fn["input_theta"]
        self.n_theta = int(self._ode.size1_in(4))
        self._nd = int(template.n_data)
        self.name = f"{template.name}_theta"
        self.nx, self.nu, self.np_ = template.nx, template.nu, template.np_
        self.n_data = self._nd + self.n_theta
        self.exact_states, self.exact_inputs = template.exact_states, template.exact_inputs
        self.input_scale = np.asarray(input_scale, float)
        self.state_index, self.input_index = template.state_index, template.input_index

    def ode(self, x, u, d, s):
        return self._ode(x, u, d[:self._nd], s, d[self._nd:])

    def residual(self, x, xdot, u, d, s):
        return self._res(x, xdot, u, d[:self._nd], s, d[self._nd:])

    def input_with_data(self, x, p, d):
        return self._inp(x, p, d[self._nd:])


@lru_cache(maxsize=16)
def _theta_plant(template, input_scale: tuple) -> _ThetaPlant:
    """One :class:`_ThetaPlant` per (template, scaling): the interval Functions' cache key."""
    return _ThetaPlant(template, input_scale)


def template_of(plant) -> tuple:
    """(compiled template, θ) of an identified knee-torque cycling plant: its own when it was
    built from one (``plant_at``), else its spec's (equal plants, tests/test_uncertainty.py)."""
    if plant.template is not None:
        return plant.template, np.asarray(plant.theta, float)
    from fesmsk.plants.cycling import plant_at, shares_template  # noqa: PLC0415
    if not shares_template(plant.spec):
        raise InputError("plant", plant.name, "an identified knee-torque cycling plant with "
                         "a(θ) (the scenarios share its compiled template)")
    pa = plant_at(plant.spec)
    return pa.template, np.asarray(pa.theta, float)


def _goal_functions(f, coordinate, with_mean):
    """The goals of ``f`` as SX Functions of one scenario's (X, P) (scaled, X node-major):
    (objective, constraints g, nz of ∂g, dense ∇f) and the upper-Hessian nonzeros of
    σ f + λᵀ g, with their sparsity triplets; g ends with the mean cadence over the horizon
    when ``with_mean``."""
    p, N = f.plant, f.n_intervals
    nX, nP = p.nx * (N + 1), p.np_ * N
    XP = ca.SX.sym("xp", nX + nP)
    Xg = ca.reshape(XP[:nX], p.nx, N + 1) * ca.DM(f.x_scale)
    Pg = ca.reshape(XP[nX:], p.np_, N) * ca.DM(f.u_scale)
    ctx = GoalContext(f, Xg, Pg)
    costs, gs, lbs, ubs = goal_terms(f, ctx)
    cost = ca.SX(0.0)
    for c in costs.values():
        cost = cost + c
    if with_mean:
        q = ctx.state(coordinate)
        gs.append((q[:, -1] - q[:, 0]) / f.duration_s)
    g = ca.vertcat(*gs) if gs else ca.SX(0, 1)
    sig, lam = ca.SX.sym("sigma"), ca.SX.sym("lam", g.shape[0])
    Jg = ca.jacobian(g, XP)
    Hg = ca.triu(ca.hessian(sig * cost + ca.dot(lam, g), XP)[0])
    opts = {"cse": True}
    fun = ca.Function("scenario_goals", [XP], [cost, g, Jg.nz[:], ca.gradient(cost, XP)], opts)
    hes = ca.Function("scenario_goals_hess", [XP, sig, lam], [Hg.nz[:]], opts)
    return fun, hes, Jg.sparsity().get_triplet(), Hg.sparsity().get_triplet(), lbs, ubs


def solve_scenarios(formulations, method, mean_cadence_bounds=None, coordinate: str = "crank",
                    max_iter: int = 500, codegen: str | None = None, warm_start=None,
                    hessian: str = "exact", ipopt_options: dict | None = None,
                    warm_input_scale=None, warm_multipliers: bool = True,
                    _return_nlp: bool = False) -> ScenarioSolution:
    """Solve the scenario OCP of ``formulations`` (module docstring).

    ``mean_cadence_bounds`` (lo, hi) rad/s on every scenario's mean cadence over the horizon
    (the increment of ``coordinate`` over the duration); ``codegen``: :mod:`fesmsk.codegen`
    mode of the shared interval Functions (None = ``auto``); ``warm_start``: a
    :class:`~.solve.Solution` of the nominal problem (same method and grid) whose
    collocation states start every scenario (the formulations' guesses give the node states
    and controls) and whose multipliers (1/K each, ``warm_multipliers``; the input rows
    rescaled from ``warm_input_scale``, the nominal plant's) start IPOPT; ``hessian``:
    ``exact`` or ``limited-memory``. (``_return_nlp``: the assembled NLP — expressions,
    IPOPT options with the structured derivative Functions, start and bounds — unsolved,
    for tests.)"""
    fs = list(formulations)
    if not fs:
        raise InputError("formulations", 0, "at least one scenario")
    if hessian not in ("exact", "limited-memory"):
        raise InputError("hessian", hessian, "exact or limited-memory")
    t0 = time.perf_counter()
    f0 = fs[0]
    N, p0, K = f0.n_intervals, f0.plant, len(fs)
    tmpl, _ = template_of(p0)
    thetas = []
    for f in fs:
        t, th = template_of(f.plant)
        if t is not tmpl:
            raise InputError("formulations", f.plant.name, "drawn subjects of one "
                             "identification (one compiled template for every scenario)")
        same = (f.n_intervals == N and f.interval_s == f0.interval_s
                and all(np.array_equal(getattr(f, a), getattr(f0, a))
                        for a in ("x_scale", "u_scale", "u_lower", "u_upper", "x_lower",
                                  "x_upper", "interval_data"))
                and f.initial == f0.initial and len(f.goals) == len(f0.goals))
        if not same:
            raise InputError("formulations", f.plant.name, "the same grid, bounds, scales, "
                             "calcium data, initial values and goals in every scenario")
        thetas.append(th)
    mode = codegen_mode(codegen)
    # the template's own input scale (its placeholder A_ref): the same interval Functions,
    # and compiled library, for every subject of the body
    tp = _theta_plant(tmpl, tuple(float(v) for v in tmpl.input_scale))
    lay = _Layout(tp)
    fi = _interval_functions(tp, method, float(f0.interval_s), tuple(f0.x_scale),
                             tuple(f0.u_scale), mode)
    s_eval, nz, nv, nr = fi["s_eval"], fi["nz"], fi["nv"], fi["nr"]
    nx, npu, nu = p0.nx, p0.np_, p0.nu
    nX, nP, nZ = nx * (N + 1), npu * N, nz * N
    nw = nP + K * (nX + nZ)
    KN = K * N

    # --- layout: w = (P, X_1, Z_1, ..., X_K, Z_K); X node-major, Z interval-major
    iP = np.arange(nP).reshape(N, npu).T
    IDX, IDXG, base = [], [], []
    for k in range(K):
        b = nP + k * (nX + nZ)
        iX = b + np.arange(nX).reshape(N + 1, nx).T
        iZ = b + nX + np.arange(nZ).reshape(N, nz).T
        IDX.append(np.vstack([iX[:, :N], iP, iZ, iX[:, 1:]]))
        IDXG.append(np.concatenate([b + np.arange(nX), np.arange(nP)]))
        base.append(b)
    IDX, IDXG = np.hstack(IDX), np.column_stack(IDXG)

    # --- data: per interval (calcium, θ_k, vec Φ_k, vec Ψ_k)
    Ds = []
    for f, th in zip(fs, thetas):
        D = np.asarray(f.interval_data, float).reshape(N, -1)
        parts = [D, np.tile(th, (N, 1))]
        if lay.ne:
            phi, psi = f.plant.force_transition(D, s_eval)
            parts += [phi.reshape(N, -1, order="F"), psi.reshape(N, -1, order="F")]
        Ds.append(np.hstack(parts))
    Dm = ca.DM(np.vstack(Ds).T)

    # --- goals (+ the mean cadence), one Function mapped over the scenarios
    with_mean = mean_cadence_bounds is not None
    fgoal, fgoal_h, (gjr, gjc), (ghr, ghc), glb, gub = _goal_functions(f0, coordinate,
                                                                       with_mean)
    ng1 = fgoal.size1_out(1)
    if with_mean:
        glb.append(np.array([float(mean_cadence_bounds[0])]))
        gub.append(np.array([float(mean_cadence_bounds[1])]))

    w = ca.MX.sym("w", nw)
    V = ca.reshape(w[ca.DM(IDX.ravel(order="F"))], nv, KN)
    XPm = ca.reshape(w[ca.DM(IDXG.ravel(order="F"))], nX + nP, K)
    R = fi["r"].map(KN, "serial")(V, Dm)
    Fk, Gk, JGk, GRk = fgoal.map(K, "serial")(XPm)
    sw = 1.0 / K                         # each scenario's weight in the objective (mean)
    J = ca.sum2(Fk) * sw
    nrow = nr * KN
    g_all = ca.vertcat(ca.vec(R), ca.vec(Gk))
    ng = nrow + ng1 * K
    # Jacobian: intervals, then the goals of each scenario
    jr, jc = (np.asarray(a, int) for a in fi["jac_sp"])
    gjr, gjc = np.asarray(gjr, int), np.asarray(gjc, int)
    rows = np.concatenate([(jr[:, None] + nr * np.arange(KN)[None, :]).ravel(order="F"),
                           nrow + (gjr[:, None] + ng1 * np.arange(K)[None, :]).ravel(order="F")])
    cols = np.concatenate([IDX[jc, :].ravel(order="F"), IDXG[gjc, :].ravel(order="F")])
    spJ, AJ = _triplet_sparsity(ng, nw, rows, cols)
    Jvals = ca.vertcat(ca.vec(fi["jac"].map(KN, "serial")(V, Dm)), ca.vec(JGk))
    J_all = ca.MX(spJ, ca.mtimes(AJ, Jvals))
    # gradient: the scenarios' goal gradients, the shared controls' entries summed
    spG, AG = _triplet_sparsity(nw, 1, IDXG.ravel(order="F"), np.zeros(IDXG.size, int))
    grad = ca.densify(ca.MX(spG, ca.mtimes(AG, ca.vec(GRk) * sw)))
    pp = ca.MX.sym("p", 0)
    opts = {**QUIET_OPTIONS, "ipopt.max_iter": int(max_iter), "ipopt.tol": 1e-8,
            "ipopt.mu_strategy": "adaptive", "calc_lam_p": False,
            "grad_f": ca.Function("scenario_grad_f", [w, pp], [J, grad], ["x", "p"],
                                  ["f", "grad_f_x"]),
            "jac_g": ca.Function("scenario_jac_g", [w, pp], [g_all, J_all], ["x", "p"],
                                 ["g", "jac_g_x"])}
    if hessian == "exact":
        lam_f, lam_all = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
        Lk = ca.reshape(lam_all[:nrow], nr, KN)
        Lg = ca.reshape(lam_all[nrow:], ng1, K)
        hr, hc = (np.asarray(a, int) for a in fi["hess_sp"])
        ghr, ghc = np.asarray(ghr, int), np.asarray(ghc, int)
        gr = np.concatenate([IDX[hr, :].ravel(order="F"), IDXG[ghr, :].ravel(order="F")])
        gc = np.concatenate([IDX[hc, :].ravel(order="F"), IDXG[ghc, :].ravel(order="F")])
        spH, AH = _triplet_sparsity(nw, nw, np.minimum(gr, gc), np.maximum(gr, gc))
        Hvals = ca.vertcat(ca.vec(fi["hess"].map(KN, "serial")(V, Dm, Lk)),
                           ca.vec(fgoal_h.map(K, "serial")(XPm, ca.repmat(lam_f * sw, 1, K),
                                                           Lg)))
        opts["hess_lag"] = ca.Function("scenario_hess_l", [w, pp, lam_f, lam_all],
                                       [ca.MX(spH, ca.mtimes(AH, Hvals))],
                                       ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    else:
        opts["ipopt.hessian_approximation"] = "limited-memory"
    opts.update(ipopt_options or {})

    # --- bounds and the start: the formulations' guesses, the inputs at each θ_k
    w0, lbw, ubw = np.zeros(nw), np.zeros(nw), np.zeros(nw)
    (_, _, _), (lbP, ubP, P0) = _bounds(f0)
    sl = slice(0, nP)
    lbw[sl], ubw[sl], w0[sl] = lbP.ravel(order="F"), ubP.ravel(order="F"), P0.ravel(order="F")
    nzc = nz - nu
    lo_z = np.concatenate([np.full(nu, -np.inf),
                           np.tile((f0.x_lower / f0.x_scale)[lay.ic], nzc // max(lay.nc, 1))])
    hi_z = np.concatenate([np.full(nu, np.inf),
                           np.tile((f0.x_upper / f0.x_scale)[lay.ic], nzc // max(lay.nc, 1))])
    Zc_warm = None
    if warm_start is not None and getattr(warm_start, "w", None) is not None \
            and warm_start.w.size == nX + nP + nZ:
        Zc_warm = warm_start.w[nX + nP:].reshape(N, nz).T[nu:]
    inp = tmpl.functions["input_theta"].map(N)
    for k, (f, th) in enumerate(zip(fs, thetas)):
        (lbX, ubX, X0), _ = _bounds(f)
        b = base[k]
        lbw[b:b + nX], ubw[b:b + nX] = lbX.ravel(order="F"), ubX.ravel(order="F")
        w0[b:b + nX] = X0.ravel(order="F")
        Ug = np.array(inp(X0[:, :N] * f.x_scale[:, None], P0 * f.u_scale[:, None],
                          ca.repmat(ca.DM(th), 1, N))).reshape(nu, N)
        Zc = method.guess_z(f, lay, X0) if Zc_warm is None else Zc_warm
        Zg = np.vstack([Ug / tp.input_scale[:, None], Zc])
        w0[b + nX:b + nX + nZ] = Zg.ravel(order="F")
        lbw[b + nX:b + nX + nZ], ubw[b + nX:b + nX + nZ] = np.tile(lo_z, N), np.tile(hi_z, N)
    lbg = np.concatenate([np.zeros(nrow), np.tile(np.concatenate(glb) if glb else [], K)])
    ubg = np.concatenate([np.zeros(nrow), np.tile(np.concatenate(gub) if gub else [], K)])

    lam = {}
    if warm_multipliers and warm_start is not None and Zc_warm is not None \
            and getattr(warm_start, "lam_g", None) is not None \
            and warm_start.lam_g.size >= nrow // K:
        # the nominal optimum's multipliers, 1/K of them per scenario (the objective is the
        # scenarios' mean); the input rows rescaled from the nominal plant's input scale
        lg = warm_start.lam_g[:nrow // K].reshape(N, nr).copy()
        if warm_input_scale is not None:
            lg[:, :nu] *= tp.input_scale[None, :nu] / np.asarray(warm_input_scale)[None, :nu]
        lx_nom = warm_start.lam_w
        lx = np.zeros(nw)
        lx[:nP] = lx_nom[nX:nX + nP] * (sw * K)
        for b in base:
            lx[b:b + nX] = lx_nom[:nX] * sw
            lx[b + nX:b + nX + nZ] = lx_nom[nX + nP:] * sw
        lam = {"lam_g0": np.concatenate([np.tile(lg.ravel() * sw, K), np.zeros(ng - nrow)]),
               "lam_x0": lx}
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-4,
                     "ipopt.warm_start_bound_push": 1e-6,
                     "ipopt.warm_start_mult_bound_push": 1e-6})
        opts.update(ipopt_options or {})
    nlp = {"x": w, "f": J, "g": g_all, "options": opts, "x0": w0, "lbx": lbw, "ubx": ubw,
           "lbg": lbg, "ubg": ubg, "multipliers": lam}
    if _return_nlp:
        return nlp
    solver = ca.nlpsol("scenario_ocp", "ipopt", {"x": w, "f": J, "g": g_all}, opts)
    build = time.perf_counter() - t0
    sol = call(solver, x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, **lam)
    wall = time.perf_counter() - t0
    status, iters = checked_status(solver, f"scenario OCP ({K} scenarios)", wall_time_s=wall)
    x = np.asarray(sol["x"]).ravel()
    U = x[:nP].reshape(N, npu) * f0.u_scale
    Xs = tuple(x[b:b + nX].reshape(N + 1, nx) * f0.x_scale for b in base)
    iq = p0.state_index(coordinate)
    means = tuple(float((X[-1, iq] - X[0, iq]) / f0.duration_s) for X in Xs)
    return ScenarioSolution(U, Xs, float(sol["f"]), status, iters, wall, build, means,
                            mode + (" (compiled C)" if fi["compiled"] else ""), x,
                            np.asarray(sol["lam_g"]).ravel(), np.asarray(sol["lam_x"]).ravel())
