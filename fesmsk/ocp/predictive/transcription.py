"""Transcriptions of a :class:`~.formulation.Formulation` into a structured NLP (rockit-style).

Both methods share the decision layout "states at the N+1 nodes (interval boundaries, i.e.
the pulse instants), one control per interval, then each method's interval variables", so
goals (:mod:`.goals`) are evaluated identically; they differ in how an interval is
integrated:

- :class:`MultipleShooting` (Coelho 2025's method): x_{k+1} = Φ(x_k, p_k, d_k) by
  ``n_substeps`` classical RK4 substeps (:func:`fesmsk.numerics.rk4_step`) of ``plant.ode``;
  continuity x_{k+1} − Φ = 0.
- :class:`DirectCollocation`: ``n_sub`` sub-intervals per interval with Radau IIA collocation
  of ``degree`` (order 2·degree − 1) on the implicit ``plant.residual`` (inverse-dynamics form
  M θ̈ + h − τ = 0, no mass-matrix inverse, DESIGN.md); the collocation states are decision
  variables.

States the plant declares exact (``plant.exact_states``: the Ding forces, linear between
pulses) are not integrated by either method: at any time s of interval k they are
Φ(s) x_e,k + Ψ(s) u_e,k with (Φ, Ψ) = ``plant.force_transition`` of the interval's calcium
(exact up to the 1e-9 quadrature of the coefficients). The inputs of interval k are
u_k = ``plant.input``(x_k, p_k) (the pulse at the node).

Derivatives are structured (:class:`StructuredNLP`): every interval is one SX Function of
its local variables v_k = (x_k, p_k, z_k, x_{k+1}) and data; its Jacobian and the Hessian of
λᵀ r are SX Functions built once and evaluated over all intervals with ``map``, then
scattered into the global sparse matrices; the goals are one small SX function of all node
states and controls. IPOPT receives these as custom ``jac_g`` / ``hess_lag`` / ``grad_f``
Functions, so building the NLP never differentiates an N-fold expression graph
(docs/predictive.md, "Speed").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from fesmsk.codegen import codegen_mode
from fesmsk.errors import InputError
from fesmsk.numerics import graded_fractions, rk4_step
from fesmsk.ocp.predictive.goals import GoalContext

__all__ = ["MultipleShooting", "DirectCollocation", "StructuredNLP", "rollout",
           "graded_fractions"]


@dataclass
class StructuredNLP:
    """A transcribed problem with its structured derivative Functions (see module docstring)."""

    w0: np.ndarray
    lbw: np.ndarray
    ubw: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    functions: dict          # nlp_f/g inputs: 'x' (w); custom 'grad_f', 'jac_g', 'hess_lag'
    f: ca.MX                 # objective expression in w
    g: ca.MX                 # constraints expression in w
    w: ca.MX
    cost_terms: ca.Function  # w -> weighted goal costs (named outputs)
    unpack: ca.Function      # w -> (X (nx × N+1), P (np × N)) physical units
    method: str
    n_interval_rows: int


# ---------------------------------------------------------------------------------- layout
class _Layout:
    """Index bookkeeping of the plant's exact and integrated states."""

    def __init__(self, plant):
        self.p = plant
        self.ie = [plant.state_index(n) for n in plant.exact_states]
        self.iu = [plant.input_index(n) for n in plant.exact_inputs]
        self.ic = [i for i in range(plant.nx) if i not in self.ie]
        self.ne, self.nc = len(self.ie), len(self.ic)

    def full(self, xc, xk, u, phi, psi, j):
        """Full state at evaluation time j: integrated part xc, exact part from (Φ, Ψ)."""
        parts = [None] * self.p.nx
        for a, i in enumerate(self.ic):
            parts[i] = xc[a]
        for a, (i, iu) in enumerate(zip(self.ie, self.iu)):
            parts[i] = phi[a, j] * xk[i] + psi[a, j] * u[iu]
        return ca.vertcat(*parts)


def _data(f, lay, s_eval):
    """Per-interval local data (N, n_data + 2 ne S): calcium data, then vec(Φ), vec(Ψ)."""
    D = np.asarray(f.interval_data, float).reshape(f.n_intervals, -1)
    if lay.ne == 0:
        return D
    phi, psi = f.plant.force_transition(D, s_eval)        # (N, ne, S)
    N = f.n_intervals
    return np.hstack([D, phi.reshape(N, -1, order="F"), psi.reshape(N, -1, order="F")])


def _sym_local(f, lay, nz, S, sym=ca.SX.sym):
    """Symbols of one interval (scaled) and their physical values.

    The interval's inputs are lifted: z = (u_k, collocation states), with the residual
    u_k − input(x_k, p_k) = 0, so the dynamics are linear in the pulse's amplitude and the
    nonlinear eq. 4 sits in one small constraint (far fewer IPOPT iterations than
    substituting u_k = input(x_k, p_k) into every collocation residual).
    """
    p = f.plant
    xs, ps = sym("xk", p.nx), sym("pk", p.np_)
    zs, x1s = sym("zk", p.nu + nz), sym("xk1", p.nx)
    dl = sym("dk", p.n_data + 2 * lay.ne * S)
    xk, pk, x1 = xs * ca.DM(f.x_scale), ps * ca.DM(f.u_scale), x1s * ca.DM(f.x_scale)
    us = ca.DM(p.input_scale)
    u = zs[:p.nu] * us
    d = dl[:p.n_data]
    # a plant whose input reads the interval's data (the scenario OCP's θ in the data,
    # fesmsk.ocp.predictive.scenario) provides input_with_data
    with_data = getattr(p, "input_with_data", None)
    r_u = zs[:p.nu] - (p.input(xk, pk) if with_data is None else with_data(xk, pk, d)) / us
    phi = ca.reshape(dl[p.n_data:p.n_data + lay.ne * S], lay.ne, S)
    psi = ca.reshape(dl[p.n_data + lay.ne * S:], lay.ne, S)
    v = ca.vertcat(xs, ps, zs, x1s)
    return v, dl, xk, u, d, phi, psi, x1, zs[p.nu:], r_u


# ----------------------------------------------------------------------------- methods
@dataclass(frozen=True)
class MultipleShooting:
    """Multiple shooting per interval, ``n_substeps`` RK4 substeps graded towards the pulse
    (``grading``, :func:`graded_fractions`)."""

    n_substeps: int = 4
    grading: float = 2.0

    def label(self) -> str:
        return f"multiple shooting, RK4 x{self.n_substeps} per interval (grading {self.grading:g})"

    def local(self, f, lay):
        # built from calls of the plant's ode (MX), not inlined: a chain of RK4 stages inlined
        # into one SX expression makes its exact Hessian grow by ~0.5 M instructions per
        # substep; with calls, CasADi keeps one derivative Function per stage
        n = int(self.n_substeps)
        if n < 1:
            raise InputError("n_substeps", self.n_substeps, "must be >= 1")
        h = f.interval_s
        fr = graded_fractions(n, self.grading)
        s_eval = np.unique(np.concatenate([fr * h, 0.5 * (fr[1:] + fr[:-1]) * h]))
        S = s_eval.size
        v, dl, xk, u, d, phi, psi, x1, _, r_u = _sym_local(f, lay, 0, S, ca.MX.sym)
        p = f.plant

        def rhs(s, xc):
            full = lay.full(xc, xk, u, phi, psi, int(np.argmin(np.abs(s_eval - float(s)))))
            return p.ode(full, u, d, s)[lay.ic]

        xc = xk[lay.ic]
        for j in range(n):
            xc = rk4_step(rhs, fr[j] * h, xc, (fr[j + 1] - fr[j]) * h)
        x_end = lay.full(xc, xk, u, phi, psi, S - 1)
        r = ca.vertcat(r_u, (x1 - x_end) / ca.DM(f.x_scale))
        return v, dl, r, s_eval, f.plant.nu

    def guess_z(self, f, lay, X0s):
        return np.zeros((0, f.n_intervals))


@dataclass(frozen=True)
class DirectCollocation:
    """Radau IIA collocation (``degree``) on ``n_sub`` sub-intervals per interval, graded
    towards the pulse (``grading``, :func:`graded_fractions`)."""

    degree: int = 3
    n_sub: int = 1
    grading: float = 1.0

    def label(self) -> str:
        return (f"Radau IIA collocation, degree {self.degree} x {self.n_sub} per interval "
                f"(grading {self.grading:g})")

    def _tau(self):
        d = int(self.degree)
        tau = np.array([0.0] + list(ca.collocation_points(d, "radau")))
        C = np.zeros((d + 1, d + 1))   # C[r, j]: derivative at tau_j of Lagrange basis r
        for r in range(d + 1):
            coeff = np.array([1.0])
            for m in range(d + 1):
                if m != r:
                    coeff = np.convolve(coeff, [1.0, -tau[m]]) / (tau[r] - tau[m])
            C[r] = np.polyval(np.polyder(coeff), tau)
        return tau, C

    def times(self, f):
        tau, _ = self._tau()
        frs = graded_fractions(int(self.n_sub), self.grading)
        return np.concatenate([frs[j] + tau[1:] * (frs[j + 1] - frs[j])
                               for j in range(int(self.n_sub))]) * f.interval_s

    def local(self, f, lay):
        d, ns = int(self.degree), int(self.n_sub)
        if d < 1 or ns < 1:
            raise InputError("DirectCollocation", (self.degree, self.n_sub),
                             "degree and n_sub must be >= 1")
        tau, C = self._tau()
        h = f.interval_s
        frs = graded_fractions(ns, self.grading)
        s_eval = self.times(f)
        S = s_eval.size
        nz = lay.nc * ns * d
        v, dl, xk, u, dd, phi, psi, x1, zc, r_u = _sym_local(f, lay, nz, S)
        p = f.plant
        Z = ca.reshape(zc, lay.nc, ns * d) * ca.DM(f.x_scale[lay.ic])
        sc = ca.DM(f.x_scale[lay.ic]) / h
        res, start = [], xk[lay.ic]
        for j in range(ns):
            hs = (frs[j + 1] - frs[j]) * h
            pts = [start] + [Z[:, j * d + m] for m in range(d)]
            for m in range(1, d + 1):
                k = j * d + m - 1
                xdot_c = sum(C[r, m] * pts[r] for r in range(d + 1)) / hs
                full = lay.full(pts[m], xk, u, phi, psi, k)
                xdot = ca.SX.zeros(p.nx)
                for a, i in enumerate(lay.ic):
                    xdot[i] = xdot_c[a]
                res.append(p.residual(full, xdot, u, dd, s_eval[k])[lay.ic] / sc)
            start = pts[d]
        x_end = lay.full(start, xk, u, phi, psi, S - 1)
        r = ca.vertcat(r_u, *res, (x1 - x_end) / ca.DM(f.x_scale))
        return v, dl, r, s_eval, p.nu + nz

    def guess_z(self, f, lay, X0s):
        """Collocation states linear between the (scaled) node guesses."""
        fr = self.times(f) / f.interval_s
        Xc = X0s[lay.ic]
        return np.vstack([np.concatenate([Xc[:, k] + (Xc[:, k + 1] - Xc[:, k]) * t
                                          for t in fr]) for k in range(f.n_intervals)]).T


# --------------------------------------------------------------------------- assembly
def _bounds(f):
    N, p = f.n_intervals, f.plant
    lbX = np.tile((f.x_lower / f.x_scale)[:, None], (1, N + 1))
    ubX = np.tile((f.x_upper / f.x_scale)[:, None], (1, N + 1))
    for name, val in f.initial.items():
        i = p.state_index(name)
        lbX[i, 0] = ubX[i, 0] = val / f.x_scale[i]
    lbP = np.tile((f.u_lower / f.u_scale)[:, None], (1, N))
    ubP = np.tile((f.u_upper / f.u_scale)[:, None], (1, N))
    X0 = np.clip(f.x_guess.T / f.x_scale[:, None], lbX, ubX)
    P0 = np.clip(f.u_guess.T / f.u_scale[:, None], lbP, ubP)
    return (lbX, ubX, X0), (lbP, ubP, P0)


def _triplet_sparsity(nrow, ncol, rows, cols):
    """(sparsity, assembly matrix A): global nonzeros = A @ local values (duplicates summed)."""
    rows, cols = np.asarray(rows, int), np.asarray(cols, int)
    sp, mapping = ca.Sparsity.triplet(nrow, ncol, rows.tolist(), cols.tolist(), True)
    m = np.asarray(mapping, int)
    A = ca.DM(ca.Sparsity.triplet(sp.nnz(), rows.size, m.tolist(), list(range(rows.size))),
              1.0)
    return sp, A


@lru_cache(maxsize=32)
def _interval_functions(plant, method, interval_s, x_scale, u_scale, codegen="off"):
    """The per-interval Functions (residual, Jacobian and upper Hessian nonzeros) and their
    sparsity, built once per (plant, method, interval, scaling) and cached: receding-horizon
    windows and problems of other lengths on the same plant reuse them (STYLE.md item 3).

    With code generation (:mod:`fesmsk.codegen`) the derivative Functions are compiled C,
    cached on disk under a fingerprint of the residual Function; on a cache hit they are not
    even built symbolically. The residual stays an SX/MX Function, from which IPOPT's
    interface derives what it needs besides our Jacobian and Hessian.
    """
    import json  # noqa: PLC0415

    from fesmsk.codegen import compile_library, library_path, load  # noqa: PLC0415

    shell = _Shell(plant, interval_s, np.array(x_scale), np.array(u_scale))
    lay = _Layout(plant)
    v, dl, r, s_eval, nz = method.local(shell, lay)
    sx = isinstance(r, ca.SX)
    opts = {"cse": True} if sx else {}
    f_r = ca.Function("interval_r", [v, dl], [r], opts)
    base = {"r": f_r, "s_eval": s_eval, "nz": nz, "nv": v.shape[0], "nr": r.shape[0]}
    names = {"jac": "interval_jac", "hess": "interval_hess"}
    so = sp_file = None
    if codegen != "off":
        so = library_path(f_r.serialize() + method.label(), f"{plant.name}_interval")
        sp_file = so.with_suffix(".json")
        if so.exists() and sp_file.exists():
            sp = json.loads(sp_file.read_text())
            return {**base, **load(names, so), "compiled": True,
                    "jac_sp": tuple(sp["jac"]), "hess_sp": tuple(sp["hess"])}
    lam = (ca.SX.sym if sx else ca.MX.sym)("lam", r.shape[0])
    Jl = ca.jacobian(r, v)
    Hl = ca.triu(ca.hessian(ca.dot(lam, r), v)[0])
    fns = {"jac": ca.Function(names["jac"], [v, dl], [Jl.nz[:]], opts),
           "hess": ca.Function(names["hess"], [v, dl, lam], [Hl.nz[:]], opts)}
    jac_sp, hess_sp = Jl.sparsity().get_triplet(), Hl.sparsity().get_triplet()
    compiled_ = False
    if codegen == "on":
        compile_library(fns, so, f"{plant.name}_interval")
        from fesmsk.io.atomic import atomic_write_text  # noqa: PLC0415  (concurrent readers)
        atomic_write_text(sp_file, json.dumps({"jac": [list(jac_sp[0]), list(jac_sp[1])],
                                               "hess": [list(hess_sp[0]), list(hess_sp[1])]}))
        fns, compiled_ = load(names, so), True
    return {**base, **fns, "compiled": compiled_, "jac_sp": jac_sp, "hess_sp": hess_sp}


@dataclass(frozen=True)
class _Shell:
    """What an interval's Functions depend on (a formulation minus its horizon and goals)."""

    plant: object
    interval_s: float
    x_scale: np.ndarray
    u_scale: np.ndarray



def goal_terms(f, ctx):
    """({cost goal name: weight × cost}, [constraint g], [lower bound], [upper bound]) of the
    goals of formulation ``f`` on ``ctx`` (a :class:`GoalContext`); each constraint
    flattened, its bounds broadcast to its length. Shared by the transcriptions and the
    scenario OCP."""
    costs, gs, lbs, ubs = {}, [], [], []
    for goal in f.goals:
        if goal.mode == "cost":
            costs[goal.name] = goal.weight * goal.cost(ctx)
        else:
            gg, lb, ub = goal.constraint(ctx)
            gg = ca.vec(gg)
            gs.append(gg)
            lbs.append(np.broadcast_to(lb, gg.shape[0]))
            ubs.append(np.broadcast_to(ub, gg.shape[0]))
    return costs, gs, lbs, ubs

def transcribe(f, method, codegen: str | None = None) -> StructuredNLP:
    """Transcribe ``f`` by ``method`` into a :class:`StructuredNLP` (``codegen``: see
    :mod:`fesmsk.codegen`; the interval Functions are then compiled C)."""
    p, N = f.plant, f.n_intervals
    lay = _Layout(p)
    fi = _interval_functions(p, method, float(f.interval_s), tuple(f.x_scale), tuple(f.u_scale),
                             codegen_mode(codegen))
    s_eval, nz, nv, nr = fi["s_eval"], fi["nz"], fi["nv"], fi["nr"]
    f_r, f_j, f_h = fi["r"], fi["jac"], fi["hess"]
    jr, jc = fi["jac_sp"]
    hr, hc = fi["hess_sp"]
    (lbX, ubX, X0), (lbP, ubP, P0) = _bounds(f)
    nX, nP = p.nx * (N + 1), p.np_ * N
    nw = nX + nP + nz * N
    # global index of every local variable, (nv, N)
    iX = np.arange(nX).reshape(N + 1, p.nx).T
    iP = nX + np.arange(nP).reshape(N, p.np_).T
    iZ = nX + nP + np.arange(nz * N).reshape(N, nz).T
    IDX = np.vstack([iX[:, :N], iP, iZ, iX[:, 1:]])
    D = _data(f, lay, s_eval).T                         # (n_local_data, N)

    # --- goals: one SX function of all node states and controls (scaled)
    XPs = ca.SX.sym("xp", nX + nP)
    Xg = ca.reshape(XPs[:nX], p.nx, N + 1) * ca.DM(f.x_scale)
    Pg = ca.reshape(XPs[nX:], p.np_, N) * ca.DM(f.u_scale)
    ctx = GoalContext(f, Xg, Pg)
    costs, gcs, lbs, ubs = goal_terms(f, ctx)
    fg = sum(costs.values()) if costs else ca.SX(0.0)
    gg = ca.vertcat(*gcs) if gcs else ca.SX(0, 1)
    ngg = gg.shape[0]
    sig, lam_g = ca.SX.sym("sigma"), ca.SX.sym("lam_goal", ngg)
    Jg = ca.jacobian(gg, XPs)
    Hg = ca.triu(ca.hessian(sig * fg + ca.dot(lam_g, gg), XPs)[0])
    grad = ca.gradient(fg, XPs)
    f_goal = ca.Function("goals", [XPs], [fg, gg, Jg, grad])
    f_goal_h = ca.Function("goals_hess", [XPs, sig, lam_g], [Hg])
    f_costs = ca.Function("cost_terms", [XPs], list(costs.values()) or [ca.SX(0.0)], ["xp"],
                          list(costs) or ["none"])

    # --- global MX assembly
    w = ca.MX.sym("w", nw)
    V = ca.reshape(w[ca.DM(IDX.ravel(order="F"))], nv, N)
    Dm = ca.DM(D) if D.size else ca.DM.zeros(0, N)
    R = f_r.map(N, "serial")(V, Dm)
    fgoal, ggoal, Jgoal, gradgoal = f_goal(w[:nX + nP])
    g_all = ca.vertcat(ca.vec(R), ggoal)
    nrow = nr * N
    ng = nrow + ngg
    # Jacobian
    rows = (np.asarray(jr)[:, None] + nr * np.arange(N)[None, :]).ravel(order="F")
    cols = IDX[np.asarray(jc), :].ravel(order="F")
    spJ, AJ = _triplet_sparsity(nrow, nw, rows, cols)
    Jvals = ca.vec(f_j.map(N, "serial")(V, Dm))
    J_int = ca.MX(spJ, ca.mtimes(AJ, Jvals))
    Jg_full = ca.horzcat(Jgoal, ca.MX(ngg, nw - nX - nP))
    J_all = ca.vertcat(J_int, Jg_full)
    # Hessian of the Lagrangian (upper triangle)
    lam_f, lam_all = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    Lk = ca.reshape(lam_all[:nrow], nr, N)
    gr = IDX[np.asarray(hr), :].ravel(order="F")
    gc = IDX[np.asarray(hc), :].ravel(order="F")
    rr, cc = np.minimum(gr, gc), np.maximum(gr, gc)
    spH, AH = _triplet_sparsity(nw, nw, rr, cc)
    Hvals = ca.vec(f_h.map(N, "serial")(V, Dm, Lk))
    H_int = ca.MX(spH, ca.mtimes(AH, Hvals))
    Hgoal = f_goal_h(w[:nX + nP], lam_f, lam_all[nrow:])
    H_goal = ca.diagcat(Hgoal, ca.MX(nw - nX - nP, nw - nX - nP))
    H_all = ca.triu(H_int + H_goal)
    pp = ca.MX.sym("p", 0)
    functions = {
        # IPOPT reads the gradient as a dense vector: structural zeros must be explicit
        "grad_f": ca.Function("nlp_grad_f", [w, pp], [fgoal, ca.densify(ca.vertcat(
            gradgoal, ca.MX(nw - nX - nP, 1)))], ["x", "p"], ["f", "grad_f_x"]),
        "jac_g": ca.Function("nlp_jac_g", [w, pp], [g_all, J_all], ["x", "p"], ["g", "jac_g_x"]),
        "hess_lag": ca.Function("nlp_hess_l", [w, pp, lam_f, lam_all], [H_all],
                                ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]),
    }
    Ug = np.array(p.input.map(N)(X0[:, :N] * f.x_scale[:, None], P0 * f.u_scale[:, None]))
    Zg = np.vstack([Ug.reshape(p.nu, N) / p.input_scale[:, None], method.guess_z(f, lay, X0)])
    w0 = np.concatenate([X0.ravel(order="F"), P0.ravel(order="F"), Zg.ravel(order="F")])
    nzc = nz - p.nu
    lo = np.concatenate([np.full(p.nu, -np.inf),
                         np.tile((f.x_lower / f.x_scale)[lay.ic], nzc // max(lay.nc, 1))])
    hi = np.concatenate([np.full(p.nu, np.inf),
                         np.tile((f.x_upper / f.x_scale)[lay.ic], nzc // max(lay.nc, 1))])
    lbZ, ubZ = np.tile(lo, N), np.tile(hi, N)
    lbw = np.concatenate([lbX.ravel(order="F"), lbP.ravel(order="F"), lbZ])
    ubw = np.concatenate([ubX.ravel(order="F"), ubP.ravel(order="F"), ubZ])
    lbg = np.concatenate([np.zeros(nrow), *lbs]) if lbs else np.zeros(nrow)
    ubg = np.concatenate([np.zeros(nrow), *ubs]) if ubs else np.zeros(nrow)
    Xw = ca.reshape(w[:nX], p.nx, N + 1) * ca.DM(f.x_scale)
    Pw = ca.reshape(w[nX:nX + nP], p.np_, N) * ca.DM(f.u_scale)
    return StructuredNLP(
        w0=w0, lbw=lbw, ubw=ubw, lbg=lbg, ubg=ubg, functions=functions, f=fgoal, g=g_all,
        w=w, cost_terms=ca.Function("cost_terms_w", [w], f_costs.call([w[:nX + nP]]),
                                    ["w"], f_costs.name_out()),
        unpack=ca.Function("unpack", [w], [Xw, Pw], ["w"], ["X", "P"]),
        method=method.label() + (", compiled C" if fi["compiled"] else ""),
        n_interval_rows=nrow)


def rollout(plant, x0, U, interval_s, data=None, n_substeps: int = 8, grading: float = 2.0):
    """Node states (N+1, nx) of controls U (N, n_controls) from x0: the pulse at each node
    sets u_k = ``plant.input``(x_k, p_k), then RK4 over the interval (numpy, for guesses)."""
    N = U.shape[0]
    D = np.zeros((N, plant.n_data)) if data is None else np.asarray(data, float)
    x = ca.SX.sym("x", plant.nx)
    u, d, h = ca.SX.sym("u", plant.nu), ca.SX.sym("d", plant.n_data), ca.SX.sym("h")
    from fesmsk.numerics import rk4_steps  # noqa: PLC0415
    phi = ca.Function("rollout_step", [x, u, d, h],
                      [rk4_steps(lambda s, y: plant.ode(y, u, d, s), 0.0, x, h, n_substeps,
                                 grading)])
    X = np.zeros((N + 1, plant.nx))
    X[0] = x0
    for k in range(N):
        uk = np.array(plant.input(X[k], U[k])).ravel()
        X[k + 1] = np.array(phi(X[k], uk, D[k], interval_s)).ravel()
    return X
