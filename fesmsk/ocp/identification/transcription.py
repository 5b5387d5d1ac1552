"""Pulse-aligned multiple-shooting transcription of Ding 2007 isometric contractions (CasADi).

Model (Coelho-Magalhães 2025 eq. 1–4 = Ding 2007), built only from the functions of
:mod:`fesmsk.muscles.activation.ding2007` (no second copy of the equations):

* calcium (e, c_N): jumps e += R_i at each pulse (``r_jump``, eq. 2) and is propagated
  *exactly* between pulses (``calcium_between_pulses``, eq. 1). With τc and R0 fixed (Coelho:
  R0 = 5, τc = 11 ms) the calcium trajectory depends on no identified parameter, so it is
  computed once per contraction in numpy;
* force F: dF/dt = ``force_rhs``(F, c, A_k, τ1, τ2, K_m) (eq. 3) with
  A_k = a · ``pulse_amplitude``(p_d,k, a_scale=1) (eq. 4, width of the last pulse k),
  advanced over an interval by ``interval_step`` (RK4 substeps, exact c(t) at every stage).

Grid: one shooting interval per inter-pulse period — nodes at the pulse times and, after the
train, continuing at the train period until the last torque sample. On each interval the
force is integrated by ``n_sub`` classical RK4 substeps (per 35 Hz period; longer intervals get
proportionally more, :func:`substeps`) with the exact c(t) evaluated at every stage. Note on
stiffness: the force's own time constant is τ1 + τ2 s ≥ τ1 (≈ 60 ms), so eq. 3
is not stiff even with τ2 = 1 ms; what RK4 must resolve is the 11 ms rise of c(t) after each
pulse inside the 28.6 ms (35 Hz) interval — tests/test_identification_transcription.py
measures the error against a fine reference. Torque samples (50 Hz, not aligned with pulses)
are predicted by integrating from the start of the interval that contains them.

Electromechanical delay d: the torque at sample time t is the force at t − d (pulses act d
later). A grid is made for a reference delay d_ref (the samples located at t − d_ref); in the
NLP a sample's time into its interval is dt = (t − d_ref − t_k) − (d − d_ref), so d is a
smooth decision variable as long as no sample crosses a node, and the caller re-grids at the
new d until the interval assignment no longer changes (:mod:`.robust`): at that fixed point
every prediction is exact. Samples can also be dropped from a grid (outliers, ``keep``).

NLP: decision vector = scaled parameters and scaled force nodes of every contraction;
equality constraints = shooting gaps; objective = Coelho eq. 6, the mean squared torque error
(normalised by the variance of the data). Solved by IPOPT with CasADi's exact Hessian.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.muscles.activation.pulses import calcium_after_pulses
from fesmsk.ocp.ipopt import QUIET_OPTIONS

#: RK4 substeps per 35 Hz interval (28.6 ms / 6 = 4.8 ms; max force error ≈ 0.1 % of the
#: peak against a 20 µs reference, tests/test_identification_transcription.py).
N_SUB_DEFAULT = 6


@dataclass(frozen=True)
class ContractionGrid:
    """Parameter-free numeric data of one contraction on its pulse-aligned grid."""

    trial_id: str
    node_t: np.ndarray        # node times (s), starting at the first pulse
    e: np.ndarray             # calcium drive e just after each node (jump applied)
    c: np.ndarray             # calcium c_N at each node
    g: np.ndarray             # normalised amplitude factor of the last pulse at each node
    sample_t: np.ndarray      # torque sample times (s)
    sample_k: np.ndarray      # interval index of each sample (-1: before the first pulse)
    sample_dt: np.ndarray     # time from the interval start to the sample (s)
    y: np.ndarray             # measured torque samples (N·m)
    gain_m: float             # torque per newton of force (N·m/N)
    knee_rad: float
    pulse_width_s: float      # median pulse width of the train (for reporting)
    delay_s: float = 0.0      # reference electromechanical delay the samples are located for
    session_s: float = math.nan   # trial start on the session clock (drift), NaN if unknown
    sample_index: np.ndarray | None = None   # indices of the kept samples in the trial

    @property
    def n_intervals(self) -> int:
        return self.node_t.size - 1


def amplitude_factor(pulse_width_s, params: "d7.Ding2007Params"):
    """A/a = max(1 − exp(−(p_d − p_d0)/p_dt), 0) of eq. 4 (``pulse_amplitude`` with a = 1)."""
    return d7.pulse_amplitude(pulse_width_s, params, a_scale=1.0)


def locate(node_t: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(interval index, time since its start) of each time ``t`` on the nodes ``node_t``.

    Index −1 (and time 0) before the first node; times after the last node belong to the
    last interval.
    """
    kk = np.searchsorted(node_t, t, side="right") - 1
    kk = np.where(kk >= node_t.size - 1, node_t.size - 2, kk)
    return kk.astype(int), np.where(kk >= 0, t - node_t[np.clip(kk, 0, None)], 0.0)


def make_grid(trial, gain_m: float, knee_rad: float, params: "d7.Ding2007Params",
              delay_s: float = 0.0, keep=None) -> ContractionGrid:
    """Pulse-aligned grid of ``trial`` with its exact calcium trajectory (τc, R0 of ``params``).

    ``delay_s``: the electromechanical delay the samples are located for (sample t uses the
    force at t − d); ``keep``: boolean mask of the trial's samples to use (default all)."""
    tp = np.asarray(trial.pulse_times_s, float)
    period = float(np.median(np.diff(tp))) if tp.size > 1 else 1.0 / 35.0
    t_last = float(trial.time_s[-1])
    n_after = max(1, int(math.ceil((t_last - tp[-1]) / period - 1e-9)))
    node_t = np.concatenate([tp, tp[-1] + period * np.arange(1, n_after + 1)])
    fac = np.asarray(amplitude_factor(np.asarray(trial.pulse_widths_s, float), params), float)
    e_p, c_p = calcium_after_pulses(tp, params.r0, params.tauc_s)
    # nodes after the last pulse: free decay from it (exact), amplitude held
    e_a, c_a = d7.calcium_between_pulses(e_p[-1], c_p[-1], node_t[tp.size:] - tp[-1],
                                         params.tauc_s)
    e = np.concatenate([e_p, e_a])
    c = np.concatenate([c_p, c_a])
    g = np.concatenate([fac, np.full(node_t.size - tp.size, fac[-1])])
    idx = np.arange(np.asarray(trial.time_s).size)
    if keep is not None:
        idx = idx[np.asarray(keep, bool)]
    ts = np.asarray(trial.time_s, float)[idx]
    kk, dt = locate(node_t, ts - float(delay_s))
    return ContractionGrid(trial.trial_id, node_t, e, c, g, ts, kk, dt,
                           np.asarray(trial.torque_Nm, float)[idx], float(gain_m),
                           float(knee_rad), float(np.median(trial.pulse_widths_s)),
                           float(delay_s), float(getattr(trial, "session_time_s", math.nan)),
                           idx)


#: ``n_sub`` is the number of RK4 substeps per 35 Hz period (28.6 ms); longer intervals (e.g.
#: the 50 ms of a 20 Hz train) get proportionally more, so the substep never exceeds 28.6/n_sub
REFERENCE_PERIOD_S = 1.0 / 35.0


def substeps(grid: "ContractionGrid", n_sub: int) -> int:
    """RK4 substeps per interval of ``grid``: ``n_sub`` at ≤ 35 Hz spacing, more for longer ones.

    Without this the 20 Hz trains of the coelho2025+frequency protocol biased K_m by ≈ −1.5 %
    (quadriceps, σ = 0.05 N·m, 4 subjects, CI ±1.5 %); with it the bias is within the CI.
    """
    h = float(np.median(np.diff(grid.node_t))) if grid.node_t.size > 1 else REFERENCE_PERIOD_S
    return max(int(n_sub), int(math.ceil(n_sub * h / REFERENCE_PERIOD_S - 1e-6)))


@lru_cache(maxsize=16)
def force_flow(n_sub: int, tauc_s: float) -> ca.Function:
    """CasADi Function F(h) of eq. 3 from (F0, e0, c0, g, h, τ1, τ2, K_m, a): RK4, exact c(t)."""
    F0, e0, c0, g, h, tau1, tau2, km, a = (ca.SX.sym(s) for s in
                                           ("F0", "e0", "c0", "g", "h", "tau1", "tau2", "km", "a"))
    F, _, _ = d7.interval_step(F0, e0, c0, h, a * g, tau1, tau2, km, tauc_s, n_substeps=n_sub)
    return ca.Function("ding2007_force_flow", [F0, e0, c0, g, h, tau1, tau2, km, a], [F],
                       ["F0", "e0", "c0", "g", "h", "tau1", "tau2", "km", "a"], ["F"])


def simulate_grid(grid: ContractionGrid, tau1, tau2, km, a, n_sub=N_SUB_DEFAULT,
                  tauc_s=0.011, t_eval=None):
    """Numeric force at the nodes and at ``t_eval`` (default: the grid's samples), single shooting.

    ``a`` is a scalar or one value per interval (a time-varying force scale, e.g. a(θ(t)) of
    an isokinetic trial, held constant over each interval).
    """
    flow = force_flow(substeps(grid, n_sub), float(tauc_s))
    nI = grid.n_intervals
    a_k = np.broadcast_to(np.asarray(a, float), (nI,))
    F = np.zeros(grid.node_t.size)
    for k in range(nI):  # sequential: each node depends on the previous one
        F[k + 1] = float(flow(F[k], grid.e[k], grid.c[k], grid.g[k],
                              grid.node_t[k + 1] - grid.node_t[k], tau1, tau2, km, a_k[k]))
    if t_eval is None:
        kk, dt = grid.sample_k, grid.sample_dt
    else:
        kk, dt = locate(grid.node_t, np.asarray(t_eval, float) - grid.delay_s)
    kc = np.clip(kk, 0, None)
    out = np.asarray(flow.map(kk.size)(F[kc], grid.e[kc], grid.c[kc], grid.g[kc], dt,
                                       tau1, tau2, km, a_k[kc])).ravel()
    return F, np.where(kk >= 0, out, 0.0)


def simulate_grid_batch(grid: ContractionGrid, tau1, tau2, km, a, n_sub=N_SUB_DEFAULT,
                        tauc_s=0.011) -> np.ndarray:
    """:func:`simulate_grid`'s force at the grid's samples for K parameter sets at once:
    ``tau1``, ``tau2``, ``km`` (K,) and ``a`` (K, n_intervals); returns (K, n_samples). One
    mapped Function call per interval, whatever K (the sensitivities of the isokinetic fit,
    :func:`fesmsk.ocp.identification.anderson.omega_sensitivity`)."""
    flow = force_flow(substeps(grid, n_sub), float(tauc_s))
    nI = grid.n_intervals
    t1, t2, k_m = (np.asarray(v, float).ravel() for v in (tau1, tau2, km))
    K = t1.size
    A = np.broadcast_to(np.asarray(a, float), (K, nI))
    fk = flow.map(K)
    F = np.zeros((grid.node_t.size, K))
    for k in range(nI):
        F[k + 1] = np.asarray(fk(F[k][None, :], grid.e[k], grid.c[k], grid.g[k],
                                 grid.node_t[k + 1] - grid.node_t[k], t1[None, :],
                                 t2[None, :], k_m[None, :], A[:, k][None, :])).ravel()
    kk, dt = grid.sample_k, grid.sample_dt
    kc = np.clip(kk, 0, None)
    n = kk.size
    rep = lambda v: np.tile(np.asarray(v, float), K)[None, :]       # noqa: E731
    out = np.asarray(flow.map(n * K)(F[kc].T.ravel()[None, :], rep(grid.e[kc]),
                                     rep(grid.c[kc]), rep(grid.g[kc]), rep(dt),
                                     np.repeat(t1, n)[None, :], np.repeat(t2, n)[None, :],
                                     np.repeat(k_m, n)[None, :],
                                     A[:, kc].ravel()[None, :])).reshape(K, n)
    return np.where(kk[None, :] >= 0, out, 0.0)


@dataclass(frozen=True)
class ParamSpec:
    """An unknown parameter: physical value = scale * z, bounds in physical units."""

    name: str
    unit: str
    guess: float
    lower: float
    upper: float
    scale: float


@dataclass
class Problem:
    """A built identification NLP and what is needed to read its solution."""

    specs: list[ParamSpec]
    solver: ca.Function
    x0: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    n_params: int
    residuals: ca.Function     # theta (physical) -> residual vector (single shooting)
    jacobian: ca.Function      # theta (physical) -> d residuals / d theta (exact)
    n_samples: int
    hessian: ca.Function | None = None   # theta -> Hessian of the sum of squared residuals


def build_problem(grids, specs: list[ParamSpec], param_of, n_sub=N_SUB_DEFAULT,
                  tauc_s=0.011, f_scale=100.0, ipopt_options=None,
                  method: str = "multiple_shooting") -> Problem:
    """The identification NLP for ``grids``: multiple shooting (default) or single shooting.

    ``param_of(j, theta)`` returns (τ1, τ2, K_m, a, offset[, delay]) of contraction j as
    expressions of the physical parameter vector ``theta`` (so the same builder serves step 1,
    step 2 and fixed-parameter variants); without a delay the grid's own is used. ``method="single_shooting"`` solves the same problem over the
    parameters only (the force is chained through the intervals): the tests use it as the
    independent second transcription whose optimum must coincide.
    """
    if method not in ("multiple_shooting", "single_shooting"):
        raise ValueError(f"unknown transcription method {method!r}")
    npar = len(specs)
    z = ca.MX.sym("z", npar)
    scale = np.array([s.scale for s in specs])
    theta = z * ca.DM(scale)
    xs, lbx, ubx, x0 = [z], [s.lower / s.scale for s in specs], [s.upper / s.scale for s in specs], \
        [s.guess / s.scale for s in specs]
    gaps, res_ms, res_ss = [], [], []
    y_all = np.concatenate([gr.y for gr in grids])
    theta_ss = ca.MX.sym("theta", npar)
    def params6(j, th):
        p = tuple(param_of(j, th))
        return p if len(p) == 6 else p + (gr_delay[j],)

    gr_delay = [gr.delay_s for gr in grids]
    for j, gr in enumerate(grids):
        tau1, tau2, km, a, off, dly = params6(j, theta)
        flow = force_flow(substeps(gr, n_sub), float(tauc_s))
        nI = gr.n_intervals
        Fn = ca.MX.sym(f"F{j}", nI + 1)
        xs.append(Fn)
        # force node guesses: single shooting at the parameter guesses
        p0 = [float(v) for v in params6(j, np.array([s.guess for s in specs]))]
        F0, _ = simulate_grid(gr, *p0[:4], n_sub=n_sub, tauc_s=tauc_s)
        x0.extend(F0 / f_scale)
        lbx.extend([0.0] + [0.0] * nI)
        ubx.extend([0.0] + [np.inf] * nI)
        F = Fn * f_scale
        h = np.diff(gr.node_t)
        Fend = flow.map(nI)(F[:-1].T, gr.e[:-1], gr.c[:-1], gr.g[:-1], h, tau1, tau2, km, a)
        gaps.append((F[1:] - Fend.T) / f_scale)
        kc = np.clip(gr.sample_k, 0, None)
        dts = (ca.DM(gr.sample_dt) - (dly - gr.delay_s)).T
        Fs = flow.map(kc.size)(F[kc].T, gr.e[kc], gr.c[kc], gr.g[kc], dts,
                               tau1, tau2, km, a).T
        Fs = Fs * ca.DM((gr.sample_k >= 0).astype(float))
        res_ms.append(gr.gain_m * Fs + off - gr.y)
        # single-shooting residuals (for the Gauss-Newton covariance at the optimum)
        t1s, t2s, kms, as_, offs, dlys = params6(j, theta_ss)
        Fk = [ca.MX(0.0)]
        for k in range(nI):
            Fk.append(flow(Fk[-1], gr.e[k], gr.c[k], gr.g[k], h[k], t1s, t2s, kms, as_))
        Fk = ca.vertcat(*Fk)
        dtss = (ca.DM(gr.sample_dt) - (dlys - gr.delay_s)).T
        Fss = flow.map(kc.size)(Fk[kc].T, gr.e[kc], gr.c[kc], gr.g[kc], dtss,
                                t1s, t2s, kms, as_).T * ca.DM((gr.sample_k >= 0).astype(float))
        res_ss.append(gr.gain_m * Fss + offs - gr.y)
    r = ca.vertcat(*res_ms)
    var_y = float(np.var(y_all)) or 1.0
    f = ca.sumsqr(r) / (y_all.size * var_y)
    # adaptive barrier update: same optimum, 2–3× fewer iterations than the monotone default
    # on these least-squares problems (step 1 of S001 hamstrings, coelho2025+frequency data:
    # 4.2 s → 1.6 s, K_m moved by 0.005 se)
    opts = {**QUIET_OPTIONS, "ipopt.max_iter": 300, "ipopt.mu_strategy": "adaptive"}
    opts.update(ipopt_options or {})
    rss = ca.vertcat(*res_ss)
    if method == "multiple_shooting":
        solver = ca.nlpsol("identification", "ipopt",
                           {"x": ca.vertcat(*xs), "f": f, "g": ca.vertcat(*gaps)}, opts)
    else:
        f_ss = ca.sumsqr(ca.substitute(rss, theta_ss, theta)) / (y_all.size * var_y)
        solver = ca.nlpsol("identification_ss", "ipopt", {"x": z, "f": f_ss}, opts)
        x0, lbx, ubx = x0[:npar], lbx[:npar], ubx[:npar]
    residuals = ca.Function("residuals", [theta_ss], [rss])
    jacobian = ca.Function("residual_jacobian", [theta_ss], [ca.jacobian(rss, theta_ss)])
    hessian = ca.Function("ssr_hessian", [theta_ss], [ca.hessian(ca.sumsqr(rss), theta_ss)[0]])
    return Problem(specs, solver, np.array(x0), np.array(lbx), np.array(ubx), npar,
                   residuals, jacobian, int(y_all.size), hessian)
