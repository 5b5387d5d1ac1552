"""The identification residuals as one fixed-layout SX kernel per contraction (single shooting).

Why: the multiple-shooting NLP of :mod:`.transcription` (an MX graph with one force node per
inter-pulse interval and a ``map`` of the flow per sample) needed 0.3 s per exact Hessian and
5–57 IPOPT iterations per fit, 49 of the 56 s of one subject (issue 21's profile). Here every
contraction is one call of the same SX Function, whatever the trial, so the Function is built
once per process and padded size, and its Jacobian is cheap.

Merged grid. The nodes of a contraction are the grid's nodes (pulses and the post-train
nodes of :func:`.transcription.make_grid`; the calcium state (e, c) just after each is exact
and parameter-free, its *anchor*) merged with the torque samples located at t − d (and extra
nodes so that no step is longer than :data:`.transcription.REFERENCE_PERIOD_S`). The force is
chained from node to node by ``n_sub`` RK4 substeps (the flow of
:func:`.transcription.force_flow`: eq. 3 with the exact c(t), Coelho 2025 eq. 1–4), starting
at F = 0 before the first pulse; the torque at a sample node is gain · F + offset (eq. 6's
prediction). No step crosses a pulse, so every step is smooth.

Delay. A sample node sits at t_s − d_ref − δ with δ = d − d_ref: its time since its anchor is
τ0 − δ and the steps into and out of it are h0 ∓ δ. The calcium at a node is the closed form
from its anchor (``calcium_between_pulses``), so d is a smooth decision variable as long as
no sample crosses an anchor — the same fixed point :mod:`.robust` re-grids to as before.

Kernel inputs: ``p`` = (τ1, τ2, K_m, a, offset, δ), the data matrix ``D`` (rows
:data:`ROWS`, one column per step; padded steps have h = 0 and mask 0, so they change nothing)
and the torque gain (N·m/N). Output: the residual at the node each step ends on (0 where that
node is not a sample). tests/test_identification_kernel.py checks it against the
multiple-shooting transcription and a fine ODE reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from fesmsk.codegen import codegen_mode, compiled
from fesmsk.muscles.activation.pulses import calcium_between_pulses
from fesmsk.ocp.identification import transcription as tr
from fesmsk.ocp.ipopt import QUIET_OPTIONS, pending_interrupt

#: data rows of a step (from node n to node n + 1)
ROWS = ("e_anchor", "c_anchor", "tau0_s", "sigma", "h0_s", "dsigma", "g", "mask_next",
        "y_next")
#: padded step counts are multiples of this (few distinct kernels per process)
PAD = 32


@dataclass(frozen=True)
class Layout:
    """Numeric step data of one contraction on its merged grid (see the module doc)."""

    D: np.ndarray            # (len(ROWS), n_steps)
    sample_steps: np.ndarray  # index of the step that ends on each sample, in sample order

    @property
    def n_steps(self) -> int:
        return self.D.shape[1]


def layout(grid: "tr.ContractionGrid") -> Layout:
    """The merged-grid step data of ``grid`` (its samples located at t − ``grid.delay_s``;
    the RK4 substeps of a step are the fold's, not the layout's)."""
    anchors_t = np.asarray(grid.node_t, float)
    s_t = np.asarray(grid.sample_t, float) - grid.delay_s
    # node list: (time, kind) with kind 0 anchor, 1 sample; samples after anchors at ties
    times = np.concatenate([anchors_t, s_t])
    kind = np.concatenate([np.zeros(anchors_t.size, int), np.ones(s_t.size, int)])
    ref = np.concatenate([np.arange(anchors_t.size), np.arange(s_t.size)])
    order = np.lexsort((kind, times))
    times, kind, ref = times[order], kind[order], ref[order]
    # start node: F = 0 at the earliest time (before the first pulse there is no force)
    t_start = min(float(times[0]), float(anchors_t[0]))
    nodes = np.concatenate([[t_start], times])
    kinds = np.concatenate([[2], kind])        # kind 2: the start node
    refs = np.concatenate([[-1], ref])
    # split steps longer than the reference period by equally spaced fixed nodes (kind 3)
    gaps = np.diff(nodes)
    n_extra = np.maximum(np.ceil(gaps / tr.REFERENCE_PERIOD_S - 1e-9).astype(int) - 1, 0)
    gi = np.repeat(np.arange(gaps.size), n_extra)
    k = np.arange(gi.size) - np.repeat(np.cumsum(n_extra) - n_extra, n_extra) + 1
    t_extra = nodes[gi] + gaps[gi] * k / (n_extra[gi] + 1)
    order = np.lexsort((np.concatenate([np.zeros(nodes.size, int), k]),
                        np.concatenate([np.arange(nodes.size), gi])))
    nt = np.concatenate([nodes, t_extra])[order]
    nk = np.concatenate([kinds, np.full(gi.size, 3)])[order]
    nr = np.concatenate([refs, np.full(gi.size, -1)])[order]
    # anchor of each node: the last anchor at or before it (-1: none, before the first pulse)
    anc = np.searchsorted(anchors_t, nt, side="right") - 1
    is_anchor = nk == 0
    anc[is_anchor] = nr[is_anchor]
    sigma = (nk == 1).astype(float)
    e_a = np.where(anc >= 0, grid.e[np.clip(anc, 0, None)], 0.0)
    c_a = np.where(anc >= 0, grid.c[np.clip(anc, 0, None)], 0.0)
    g_a = np.where(anc >= 0, grid.g[np.clip(anc, 0, None)], 0.0)
    tau0 = np.where(anc >= 0, nt - anchors_t[np.clip(anc, 0, None)], 0.0)
    # samples are located at t - d_ref in nt already; the time since the anchor moves by -δ
    y = np.zeros(nt.size)
    mask = np.zeros(nt.size)
    samp = nk == 1
    y[samp] = np.asarray(grid.y, float)[nr[samp]]
    mask[samp] = 1.0
    D = np.vstack([e_a[:-1], c_a[:-1], tau0[:-1], sigma[:-1], np.diff(nt),
                   sigma[1:] - sigma[:-1], g_a[:-1], mask[1:], y[1:]])
    # steps ending on samples, in the samples' order (ref gives the sample index)
    ends = np.nonzero(samp[1:])[0]
    sample_steps = ends[np.argsort(nr[1:][ends])]
    return Layout(D, sample_steps)


def padded(n_steps: int) -> int:
    return int(PAD * math.ceil(max(n_steps, 1) / PAD))


def pad(lay: Layout, n: int) -> np.ndarray:
    """``lay.D`` padded to ``n`` steps with identity steps (h = 0, mask 0)."""
    D = np.zeros((len(ROWS), n))
    D[:, : lay.n_steps] = lay.D
    return D


def _step_expr(n_sub: int, tauc_s: float):
    """SX of one step: z = (F, p) and the step data d -> F at the step's end, and the
    residual pieces (mask m, gain, offset, y)."""
    z = ca.SX.sym("z", 7)                  # F, then p = (τ1, τ2, K_m, a, offset, δ)
    d = ca.SX.sym("d", len(ROWS))
    F, tau1, tau2, km, a, _off, delta = (z[i] for i in range(7))
    ea, cab, tau0, sig, h0, dsig, g, _m, _y = (d[i] for i in range(len(ROWS)))
    e0, c0 = calcium_between_pulses(ea, cab, tau0 - sig * delta, tauc_s)
    F1 = tr.force_flow(int(n_sub), float(tauc_s))(F, e0, c0, g, h0 - dsig * delta,
                                                    tau1, tau2, km, a)
    return z, d, F1


@lru_cache(maxsize=8)
def step_functions(n_sub: int, tauc_s: float) -> dict:
    """The step of the fold at three orders (SX, small; compiled by :func:`folds`).

    * ``r``: (F, p, d, gain) -> (F', r)
    * ``J``: (F, S, p, d, gain) -> (F', S', r, ∂r/∂p) with S = ∂F/∂p (forward sensitivity)
    * ``H``: (F, S, S2, Hacc, p, d, gain) -> (F', S', S2', Hacc', r, ∂r/∂p) with S2 = ∂²F/∂p²
      and Hacc the running ∇²_p Σ r² = Σ 2 (∂r ∂rᵀ + r ∂²r).

    With Z = ∂(F, p)/∂p = [Sᵀ; I]: S' = φ_z Z and S2' = Zᵀ φ_zz Z + φ_F S2 (chain rule).
    The residual r = m (gain F' + offset − y): ∂r = m (gain S' + e_offset), ∂²r = m gain S2'.
    """
    z, d, F1 = _step_expr(n_sub, tauc_s)
    gain = ca.SX.sym("gain")
    m, y = d[7], d[8]
    p = z[1:]
    r = m * (gain * F1 + p[4] - y)
    F, S, S2 = ca.SX.sym("F"), ca.SX.sym("S", 6), ca.SX.sym("S2", 6, 6)
    Hacc = ca.SX.sym("Hacc", 6, 6)
    subs = ca.vertcat(F, p)
    Jz = ca.substitute(ca.jacobian(F1, z), z, subs)          # 1 × 7
    Hz = ca.substitute(ca.hessian(F1, z)[0], z, subs)        # 7 × 7
    F1s = ca.substitute(F1, z, subs)
    rs = ca.substitute(r, z, subs)
    Z = ca.vertcat(S.T, ca.SX.eye(6))                        # 7 × 6
    S1 = ca.mtimes(Jz, Z).T                                  # 6
    S21 = ca.mtimes([Z.T, Hz, Z]) + Jz[0] * S2
    e_off = ca.DM([0, 0, 0, 0, 1, 0])
    dr = m * (gain * S1 + e_off)
    d2r = m * gain * S21
    pp = ca.SX.sym("p", 6)
    rep = lambda e: ca.substitute(e, p, pp)  # noqa: E731  (inputs are F and p, not z)
    return {
        "r": ca.Function("ding_step_r", [F, pp, d, gain], [rep(F1s), rep(rs)]),
        "J": ca.Function("ding_step_J", [F, S, pp, d, gain],
                         [rep(F1s), rep(S1), rep(rs), rep(dr)]),
        "H": ca.Function("ding_step_H", [F, S, S2, Hacc, pp, d, gain],
                         [rep(F1s), rep(S1), rep(S21),
                          Hacc + 2.0 * (ca.mtimes(rep(dr), rep(dr).T) + rep(rs) * rep(d2r)),
                          rep(rs), rep(dr)]),
    }


@lru_cache(maxsize=8)
def compiled_steps(n_sub: int, tauc_s: float, mode: str) -> dict:
    """:func:`step_functions`, compiled and cached on disk in codegen mode on."""
    return compiled(step_functions(n_sub, tauc_s), mode, tag="ding_identification_step")


@lru_cache(maxsize=64)
def folds(n_steps: int, n_sub: int, tauc_s: float, mode: str = "off") -> dict:
    """Per contraction, from F = 0 over ``n_steps`` steps, (p[6], D[9 × n], gain) ->

    * ``r``: r (n × 1), the residual at the end of each step;
    * ``J``: (r, ∂r/∂p [n × 6]);
    * ``H``: (r, ∂r/∂p, ∇²_p ‖r‖² [6 × 6]).
    """
    st = compiled_steps(int(n_sub), float(tauc_s), mode)
    p, D, gain = ca.MX.sym("p", 6), ca.MX.sym("D", len(ROWS), n_steps), ca.MX.sym("gain")
    P, G = ca.repmat(p, 1, n_steps), ca.repmat(gain, 1, n_steps)
    out = {}
    _, r = st["r"].mapaccum("fold_r", n_steps, 1)(0.0, P, D, G)
    out["r"] = ca.Function(f"fold_r_{n_steps}", [p, D, gain], [r.T], ["p", "D", "gain"], ["r"])
    _, _, r, dr = st["J"].mapaccum("fold_J", n_steps, 2)(0.0, ca.DM.zeros(6, 1), P, D, G)
    out["J"] = ca.Function(f"fold_J_{n_steps}", [p, D, gain], [r.T, dr.T],
                           ["p", "D", "gain"], ["r", "J"])
    acc = st["H"].mapaccum("fold_H", n_steps, 4)(0.0, ca.DM.zeros(6, 1), ca.DM.zeros(6, 6),
                                                 ca.DM.zeros(6, 6), P, D, G)
    out["H"] = ca.Function(f"fold_H_{n_steps}", [p, D, gain],
                           [acc[4].T, acc[5].T, acc[3][:, -6:]], ["p", "D", "gain"],
                           ["r", "J", "H"])
    return out


def predict_numeric(grid: "tr.ContractionGrid", tau1, tau2, km, a, offset=0.0,
                    n_sub: int = tr.N_SUB_DEFAULT, tauc_s: float = 0.011,
                    gain_m: float | None = None, codegen: str | None = "off") -> np.ndarray:
    """Torque at ``grid``'s samples (gain · F + offset) for numeric parameters (``gain_m``:
    default the grid's; 1 gives the force)."""
    lay = layout(grid)
    n = padded(lay.n_steps)
    D = pad(lay, n)
    D[8, :] = 0.0                     # y = 0: the residual is the prediction
    g = grid.gain_m if gain_m is None else gain_m
    f = folds(n, int(n_sub), float(tauc_s), codegen_mode(codegen))["r"]
    r = np.asarray(f([tau1, tau2, km, a, offset, 0.0], D, g)).ravel()
    return r[lay.sample_steps]


class ResidualModel:
    """Residuals r(θ) of all contractions, their Jacobian and the exact Hessian of ‖r‖², numeric.

    θ -> p_j (6 per contraction, ``param_of``) is an SX Function with its Jacobian; the kernel
    calls are grouped by padded size, one mapped call per group per evaluation (compiled when
    ``codegen`` resolves to on, :mod:`fesmsk.codegen`). The last evaluation is cached, so
    IPOPT's gradient and Hessian at one iterate share one kernel Jacobian.
    """

    def __init__(self, grids, npar, param_of, n_sub, tauc_s, codegen: str | None = "off"):
        th = ca.SX.sym("theta", npar)
        rows = []
        for j, g in enumerate(grids):
            q = tuple(param_of(j, th))
            d = q[5] if len(q) == 6 else g.delay_s
            rows.append(ca.vertcat(q[0], q[1], q[2], q[3], q[4], d - g.delay_s))
        P = ca.horzcat(*rows)                                   # 6 × nC
        self._P = ca.Function("params_of_theta", [th], [P, ca.jacobian(ca.vec(P), th)])
        lam = ca.SX.sym("lam", 6, len(grids))
        self._P_curv = ca.Function("params_curvature", [th, lam],
                                   [ca.hessian(ca.dot(lam, P), th)[0]])
        self.n_sub, self.tauc_s, self.nC, self.npar = int(n_sub), float(tauc_s), len(grids), npar
        self.mode = codegen_mode(codegen)
        lays = [layout(g) for g in grids]
        groups: dict[int, list[int]] = {}
        for j, lay in enumerate(lays):
            groups.setdefault(padded(lay.n_steps), []).append(j)
        self.groups = [(n, js, np.hstack([pad(lays[j], n) for j in js]),
                        np.array([[grids[j].gain_m for j in js]]),
                        [lays[j].sample_steps for j in js]) for n, js in groups.items()]
        self._last = None
        self._last_h = None

    def _params(self, theta):
        P, JP = self._P(np.asarray(theta, float))
        return np.asarray(P), np.asarray(ca.densify(JP))

    def _evaluate(self, theta, order: str):
        """(r, ∂r/∂θ, ∇²_θ‖r‖²) at ``theta`` from the ``order`` fold (``r``: residuals only,
        ``J``: + Jacobian, ``H``: + the exact Hessian Σ_j JP_jᵀ ∇²_p‖r_j‖² JP_j plus the
        curvature of θ -> p); what is not computed is None."""
        P, JP = self._params(theta)
        rs, Js = [None] * self.nC, [None] * self.nC
        H = np.zeros((self.npar, self.npar)) if order == "H" else None
        lam = np.zeros((6, self.nC))
        for n, js, D, gain, ss in self.groups:
            out = folds(n, self.n_sub, self.tauc_s, self.mode)[order].map(len(js))(
                P[:, js], D, gain)
            out = [np.asarray(v) for v in (out if isinstance(out, (list, tuple)) else [out])]
            for q, j in enumerate(js):
                rs[j] = out[0][ss[q], q]
                if order == "r":
                    continue
                JPj, Jq = JP[6 * j: 6 * j + 6], out[1][:, 6 * q: 6 * q + 6]
                Js[j] = Jq[ss[q]] @ JPj
                if order == "H":
                    H += JPj.T @ out[2][:, 6 * q: 6 * q + 6] @ JPj
                    lam[:, j] = 2.0 * Jq.T @ out[0][:, q]
        if order == "H":
            H = H + np.asarray(self._P_curv(theta, lam))
        return (np.concatenate(rs), None if order == "r" else np.vstack(Js), H)

    def residuals(self, theta) -> np.ndarray:
        if self._last is not None and np.array_equal(self._last[0], theta):
            return self._last[1]
        return self._evaluate(np.asarray(theta, float), "r")[0]

    def residuals_jacobian(self, theta):
        theta = np.array(theta, float)
        if self._last is None or not np.array_equal(self._last[0], theta):
            r, J, _ = self._evaluate(theta, "J")
            self._last = (theta, r, J)
        return self._last[1], self._last[2]

    def jacobian(self, theta) -> np.ndarray:
        return self.residuals_jacobian(theta)[1]

    def hessian(self, theta) -> np.ndarray:
        """Exact ∇²_θ ‖r‖² (the residuals and Jacobian of the same evaluation are cached for
        :meth:`residuals_jacobian`)."""
        theta = np.array(theta, float)
        if self._last_h is None or not np.array_equal(self._last_h[0], theta):
            r, J, H = self._evaluate(theta, "H")
            self._last, self._last_h = (theta, r, J), (theta, H)
        return self._last_h[1]


class _Callback(ca.Callback):
    """A numeric Python function as a CasADi Function (dense inputs, given output sparsity).

    A signal handler's exception (Ctrl-C, the identify command's grace alarm, SIGTERM)
    raised in ``eval`` would be swallowed by CasADi as an evaluation error and IPOPT would go
    on: :func:`fesmsk.ocp.ipopt.call`, through which every solve runs, keeps it and raises
    it when the solver returns, and from then on (:func:`~fesmsk.ocp.ipopt.pending_interrupt`)
    every evaluation returns NaN so that IPOPT stops at once."""

    def __init__(self, name, fn, sp_in, sp_out, grad=None):
        ca.Callback.__init__(self)
        self._fn, self._in, self._out, self._grad = fn, sp_in, sp_out, grad
        self.construct(name, {})

    def eval(self, args):
        if pending_interrupt() is None:
            try:
                return self._eval(args)
            except BaseException:             # noqa: BLE001 - a signal's is kept by call
                if pending_interrupt() is None:
                    raise
        return [ca.DM(sp, np.nan) for sp in self._out]

    def get_n_in(self):
        return len(self._in)

    def get_n_out(self):
        return len(self._out)

    def get_sparsity_in(self, i):
        return self._in[i]

    def get_sparsity_out(self, i):
        return self._out[i]

    def _eval(self, args):
        outs = self._fn(*[np.asarray(a) for a in args])
        return [ca.project(ca.DM(o), sp) for o, sp in zip(outs, self._out)]

    def has_reverse(self, nadj):
        return nadj == 1 and self._grad is not None

    def get_reverse(self, nadj, name, inames, onames, opts):
        """x, f, f̄ -> x̄ = f̄ ∇f (what nlpsol's ``nlp_grad`` asks of the objective)."""
        grad = self._grad

        def rev(x, _f, fbar):
            return [fbar.item() * grad(x)]

        self._rev = _Callback(name, rev, [self._in[0], self._out[0], self._out[0]],
                              [self._in[0]])
        return self._rev


def build_problem(grids, specs, param_of, n_sub: int = tr.N_SUB_DEFAULT,
                  tauc_s: float = 0.011, ipopt_options=None,
                  codegen: str | None = "off", hessian: str = "exact") -> "tr.Problem":
    """The identification NLP of ``grids`` over the parameters only (single shooting).

    Same contract as :func:`.transcription.build_problem` (``param_of(j, theta)`` gives
    (τ1, τ2, K_m, a, offset[, delay]) of contraction j); objective Coelho eq. 6, the mean
    squared torque error over the data's variance, f = w ‖r‖² with w = 1/(N var y). IPOPT
    gets the exact gradient 2 w Jᵀr and the Gauss–Newton Hessian 2 w JᵀJ (``grad_f``,
    ``hess_lag``) from the kernel's Jacobian: positive semi-definite and, the residuals being
    small, about as fast to converge as the exact Hessian at a fraction of its cost. The
    covariance Functions of the Problem are exact (:meth:`ResidualModel.hessian`).
    """
    npar = len(specs)
    scale = np.array([s.scale for s in specs])
    model = ResidualModel(grids, npar, param_of, n_sub, tauc_s, codegen)
    y_all = np.concatenate([g.y for g in grids])
    var_y = float(np.var(y_all)) or 1.0
    w = 1.0 / (y_all.size * var_y)
    dense = ca.Sparsity.dense
    e0 = ca.Sparsity(0, 1)

    def f_of(z):
        r = model.residuals(z.ravel() * scale)
        return [w * float(r @ r)]

    def grad_of(z, _p):
        if hessian == "exact":   # one second-order fold per iterate serves grad and Hessian
            model.hessian(z.ravel() * scale)
        r, J = model.residuals_jacobian(z.ravel() * scale)
        return [w * float(r @ r), 2.0 * w * (J * scale).T @ r]

    def hess_of(z, _p, lam_f, _lg):
        if hessian == "exact":
            H = model.hessian(z.ravel() * scale) * np.outer(scale, scale)
            return [np.triu(lam_f.item() * w * H)]
        _, J = model.residuals_jacobian(z.ravel() * scale)
        Jz = J * scale
        return [np.triu(lam_f.item() * 2.0 * w * (Jz.T @ Jz))]

    cbs = [_Callback("identification_f", f_of, [dense(npar, 1)], [dense(1, 1)],
                     grad=lambda zz: grad_of(zz, None)[1]),
           _Callback("nlp_grad_f", grad_of, [dense(npar, 1), e0],
                     [dense(1, 1), dense(npar, 1)]),
           _Callback("nlp_hess_l", hess_of, [dense(npar, 1), e0, dense(1, 1), e0],
                     [ca.Sparsity.upper(npar)])]
    z = ca.MX.sym("z", npar)
    # adaptive barrier update: same optimum, fewer iterations than the monotone default on
    # these least-squares problems
    opts = {**QUIET_OPTIONS, "ipopt.max_iter": 300, "ipopt.mu_strategy": "adaptive",
            "grad_f": cbs[1], "hess_lag": cbs[2]}
    opts.update(ipopt_options or {})
    solver = ca.nlpsol("identification", "ipopt", {"x": z, "f": cbs[0](z)}, opts)
    solver._fesmsk_keep = (cbs, model)        # the callbacks must outlive the solver
    return tr.Problem(specs, solver, np.array([s.guess / s.scale for s in specs]),
                      np.array([s.lower / s.scale for s in specs]),
                      np.array([s.upper / s.scale for s in specs]), npar,
                      model.residuals, model.jacobian, int(y_all.size), model.hessian)
