"""NMPC stimulation program for FES cycling: observer → receding-horizon SQP → pulse widths.

A :class:`~fesmsk.control.stimulation.StimulationController` sampled once per stimulator
pulse (T_s = 1/f). At pulse k (time t_k):

1. the sensor reads the crank; the EKF (:mod:`.observer`) corrects its estimate x̂_k (a
   sensor slower than the pulses, Rothe's encoder chain at 0.1 s, is read on its own clock,
   at the first pulse at or after each of its samples; the EKF only predicts in between);
2. the decision p_k computed at the previous pulse is delivered (computation delay: a
   decision applies from the next pulse);
3. x̂_{k+1|k} = Φ(x̂_k, p_k) is predicted and the horizon problem of pulses k+1 … k+N is
   solved from it (:mod:`.horizon`): ``mode='rti'`` one Gauss–Newton SQP iteration
   warm-started from the shifted previous plan, ``'full'`` iterations to convergence;
   ``solve_every`` > 1 solves only at every n-th pulse and follows the shifted plan between;
4. a solve that takes longer than ``budget_s`` (default one pulse period) is discarded: the
   next pulse comes from the shifted previous plan, and the miss is counted.

Cost of the horizon from node 0 = t_{k+1} (N intervals of h = 1/f; SI, physical states):

    J = w_c/N Σ_{j=1..N} (θ̇_j − r_j)² + w_T (θ̇_N − r_N)²
        + w_e/(N n_d) Σ_j Σ_c g_c ũ_{j,c}² + w_co/(N n_pairs) Σ_j Σ_pairs (ũ_r ũ_l)²
        [+ w_p ((W_N − W_0)/(N h) − P*)²/P*²]

ũ = (p_d(ρ) − p_d0)/(p_max − p_d0) the channel's pulse width normalised to the stimulator's
range (0 for an off pulse, 1 at ``max_pulse_width_us``), g_c a per-group factor (default
quadriceps × 20: the quadriceps carry most of the pedalling power and fatigue first, so the
default shares the work out to the hamstrings and gluteals), r the reference profile read ahead
(the protocol is known in advance; ``preview=False`` holds its current value instead).
The terminal term stands in for the cost beyond the
horizon (the choice, with the measured alternatives, in docs/control.md "NMPC"). Decisions:
one amplitude control ρ per stimulation *channel* (both muscles of a channel share the
electrode's pulse), bounded by the stimulator (0 … ρ(max_pulse_width_us)).

Every muscle receives a pulse at every period (an off pulse has width p_d0 and A = 0, sent as
the minimum width), so the model's calcium schedule is the plant's (:mod:`.model`).

**Offline optimum.** :meth:`NMPCProgram.offline_optimum` solves the same cost over a whole
window (e.g. a 5 s metric window, 175 pulses) from a given state with the reference known,
no observer, no disturbance and no delay; :meth:`NMPCProgram.window_cost` evaluates the cost
of any (states, decisions) — a closed-loop run's — so the two compare on equal terms
(benchmarks/nmpc.py ``ocp_lower_bound``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from fesmsk.control.nmpc.horizon import LeastSquaresCost, RecedingHorizon
from fesmsk.control.nmpc.model import IntervalModel
from fesmsk.control.nmpc.observer import CrankEKF, ObserverTuning
from fesmsk.control.stimulation import (StimulationController, describe_drive,
                                        reference_value)
from fesmsk.errors import InputError, check_choice, check_range
from fesmsk.muscles.channels import split_side, with_side

__all__ = ["NMPCOptions", "NMPCProgram", "NMPC_MODES", "NMPC_PRESETS", "preset_for"]

NMPC_MODES = ("rti", "full")
#: a decision whose normalised width ũ is below this is delivered as no pulse: ũ < 0.08 is a
#: width under p_d0 + 30 µs (161 µs at 500 µs full scale), A < 14 % of a(θ), yet it would
#: count as ≥ 131 µs of charge and γ ≥ 0.26 in Ramos's activation measure; dropping these
#: tails lowered the quadriceps γ 0.42 → 0.32 at equal tracking (docs/control.md "NMPC")
OFF_BELOW = 0.08


def budgeted_solve(horizon, shifted, xs, ref, options, stats: dict, budget_s: float,
                   t_start: float, **solve_kw):
    """The plan an NMPC applies from the next pulse: ``horizon.solve`` from the ``shifted``
    previous plan (one SQP iteration in ``rti`` mode, to ``options.tol`` in ``full``), or
    ``shifted`` itself when the QP fails or the step (timed from ``t_start``) overruns
    ``budget_s``; ``stats`` counts solves, times, iterations, misses and QP failures."""
    try:
        iters = 1 if options.mode == "rti" else options.max_iterations
        new = horizon.solve(shifted, xs, ref, iters, options.tol, **solve_kw)
    except RuntimeError:
        new = None
        stats["qp_failures"] += 1
    dt = time.perf_counter() - t_start
    stats["solves"] += 1
    stats["solve_s"].append(dt)
    if new is not None:
        stats["iterations"].append(new.iterations)
    if new is None or dt > budget_s:
        if new is not None:
            stats["budget_misses"] += 1
        return shifted
    return new


def solve_statistics(stats: dict, budget_s: float) -> dict:
    """The ``nmpc`` block of summary.json from an NMPC program's ``stats`` (per-pulse solve
    times and iterations, counts): median / p95 / max ms, iterations, budget, misses, QP
    failures."""
    s = np.asarray(stats["solve_s"], float) * 1e3
    it = np.asarray(stats["iterations"], float)
    return {"solves": int(stats["solves"]),
            "median_ms": float(np.median(s)) if s.size else math.nan,
            "p95_ms": float(np.percentile(s, 95)) if s.size else math.nan,
            "max_ms": float(np.max(s)) if s.size else math.nan,
            "mean_iterations": float(np.mean(it)) if it.size else math.nan,
            "max_iterations": int(np.max(it)) if it.size else 0,
            "budget_ms": 1e3 * budget_s,
            "budget_misses": int(stats["budget_misses"]),
            "qp_failures": int(stats["qp_failures"])}


@dataclass(frozen=True)
class HorizonSettings:
    """The receding-horizon settings every NMPC shares (cycling :class:`NMPCOptions`, rowing
    :class:`~.rowing.RowingNMPCOptions`; SI): ``horizon_s`` (rounded to whole pulse periods);
    ``mode``: ``rti`` (one SQP iteration per pulse) or ``full`` (to ``tol``, at most
    ``max_iterations``); ``solve_every``: solve at every n-th pulse; ``budget_s``: computation
    budget per pulse (None: one pulse period); ``qp_solver``: a CasADi conic plugin;
    ``n_substeps``: RK4 substeps per interval of the model; ``observer``: use the EKF (False:
    the true state is read, an idealised reference); ``startup_iterations``: SQP iterations of
    the first solve; ``codegen``: :mod:`fesmsk.codegen` mode; ``tuning``: the EKF's."""

    horizon_s: float = 0.5
    mode: str = "rti"
    solve_every: int = 1
    budget_s: float | None = None
    max_iterations: int = 20
    tol: float = 1e-6
    qp_solver: str = "daqp"
    n_substeps: int = 1
    observer: bool = True
    startup_iterations: int = 30
    codegen: str | None = None
    tuning: ObserverTuning | None = field(default=None, compare=False)

    def __post_init__(self):
        check_range("horizon_s", self.horizon_s, 0.02, 5.0, "s")
        check_choice("mode", self.mode, NMPC_MODES)
        check_range("solve_every", self.solve_every, 1, 100)
        if self.budget_s is not None:
            check_range("budget_s", self.budget_s, 0.0, 10.0, "s")
        check_range("max_iterations", self.max_iterations, 1, 1000)
        check_range("n_substeps", self.n_substeps, 1, 16)

    def describe(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "tuning"}


@dataclass(frozen=True)
class NMPCOptions(HorizonSettings):
    """Settings of the cycling NMPC (SI; defaults: the verified configuration,
    docs/control.md): the :class:`HorizonSettings`, and the weights (dimensionless by the
    normalisations of the module docstring): ``cadence_weight`` w_c, ``terminal_weight`` w_T,
    ``effort_weight`` w_e, ``coactivation_weight`` w_co, ``power_weight`` w_p with ``power_W``
    P*; ``group_effort`` ((group, g), …) factors of w_e per channel group; ``off_below``: ũ
    under which a pulse is not sent; ``preview``: read the reference ahead over the horizon
    (False: hold it at its value at the solve's pulse over the whole horizon, as the seed
    controllers, which do not read it ahead, see it); ``preset``: the weighting's name.
    """

    cadence_weight: float = 1e4
    terminal_weight: float = 1e3
    effort_weight: float = 100.0
    group_effort: tuple = (("quadriceps", 20.0),)
    off_below: float = OFF_BELOW
    coactivation_weight: float = 10.0
    power_weight: float = 0.0
    power_W: float = 20.0
    preview: bool = True
    preset: str = ""

    def __post_init__(self):
        super().__post_init__()
        for g, v in self.group_effort:
            check_range(f"group_effort[{g}]", v, 0.0, 1e6)
        for n in ("cadence_weight", "terminal_weight", "effort_weight", "coactivation_weight",
                  "power_weight"):
            check_range(n, getattr(self, n), 0.0, 1e9)
        check_range("power_W", self.power_W, 0.1, 500.0, "W")
        check_range("off_below", self.off_below, 0.0, 1.0)


#: named weightings (measured on the Ramos protocol and on an identified subject's
#: knee-torque plant, docs/control.md "NMPC"): ``quad-sparing`` (the quadriceps effort × 20,
#: the work shared out to hamstrings and gluteals: quadriceps γ 0.22 at RMSE 0.014 / 0.029
#: rad/s) needs all three groups; ``tracking`` (effort 10, no group factor: RMSE 0.001 / 0.004
#: at quadriceps γ 0.42) is what a plant with quadriceps and hamstrings only can use (the
#: identified subject: 0.049 rad/s at 20 rpm against 0.075 with quad-sparing)
NMPC_PRESETS = {
    "quad-sparing": {"effort_weight": 100.0, "group_effort": (("quadriceps", 20.0),)},
    "tracking": {"effort_weight": 10.0, "group_effort": ()},
}


def preset_for(channel_groups) -> str:
    """The default weighting for the stimulated channel groups: ``quad-sparing`` with
    quadriceps, hamstrings and gluteals, ``tracking`` otherwise."""
    return ("quad-sparing" if {"quadriceps", "hamstrings", "gluteals"} <= set(channel_groups)
            else "tracking")


def _channel_map(plant, channels):
    """(decision names, S (n_muscles, n_decisions)) of the stimulated channels."""
    names, cols = [], []
    for ch in channels:
        ms = [i for i, m in enumerate(plant.muscles)
              if with_side(plant.channels[m], split_side(m)[1]) == ch]
        if ms:
            names.append(ch)
            cols.append(ms)
    if not names:
        raise InputError("channels", channels, f"stimulate none of the plant's muscles "
                         f"({', '.join(plant.muscles)})")
    S = np.zeros((len(plant.muscles), len(names)))
    for j, ms in enumerate(cols):
        laws = {(round(plant.ding[i].pd0_s, 12), round(plant.ding[i].pdt_s, 12)) for i in ms}
        if len(laws) > 1:
            raise InputError("channel", names[j], "muscles with different pulse-width laws "
                             "(p_d0, p_dt) cannot share one channel decision")
        S[ms, j] = 1.0
    return tuple(names), S


class NMPCProgram(StimulationController):
    """The NMPC stimulation program (module docstring).

    ``model``: the controller's compiled plant (nominal, identified, or the simulated plant
    itself for a perfect model); ``channels``: stimulated channels ('<group>_<side>');
    ``sensor`` (:mod:`fesmsk.control.sensors`), ``stimulator`` (frequency, maximum width),
    ``reference`` (profile or constant rad/s), ``options``: :class:`NMPCOptions`.
    """

    def __init__(self, model, channels, sensor, stimulator, reference,
                 options: NMPCOptions | None = None):
        from fesmsk.ocp.predictive.cycling import state_bounds  # noqa: PLC0415

        o = self.options = options or NMPCOptions()
        if model.nu != len(model.muscles) or not model.exact_states:
            raise InputError("model", model.name, "an FES cycling plant with Ding forces and "
                             "no controlled clutch (the NMPC's model)")
        self.model_plant, self.sensor, self.stimulator = model, sensor, stimulator
        self.reference = reference
        self.frequency_hz = float(stimulator.frequency_hz)
        h = 1.0 / self.frequency_hz
        self.ts_s = h
        if sensor.ts_s < h - 1e-12:
            raise InputError("sensor.ts_s", sensor.ts_s, f"at least one pulse period {h:g} s "
                             "(the NMPC samples at every pulse)")
        #: pulses between measurements: the EKF predicts at every pulse and updates at the
        #: first pulse at or after each sensor sample (Rothe's 0.1 s at 35 Hz: every 3 or 4)
        self.sensor_every = abs(sensor.ts_s - h) > 1e-12
        self.N = max(1, int(round(o.horizon_s / h)))
        self.budget_s = h if o.budget_s is None else float(o.budget_s)
        self.muscles = tuple(model.muscles)
        self.decisions, self.S = _channel_map(model, channels)
        _, _, sc = state_bounds(model, 1.0, o.power_W)
        self.x_scale = sc
        self.interval = IntervalModel(model, self.N, h, sc, o.n_substeps, o.codegen)
        self.i_th, self.i_w = model.state_index("crank"), model.state_index("crank_dot")
        self.i_work = model.state_index("work_J")
        # decision bounds: off (ρ = 0) … the stimulator's widest pulse
        wmax = float(stimulator.max_pulse_width_us) * 1e-6
        rho_max = model.controls_of_widths(np.full(len(self.muscles), wmax))
        self.d_hi = np.array([float(np.min(rho_max[self.S[:, j] > 0]))
                              for j in range(len(self.decisions))])
        self.d_lo = np.zeros(len(self.decisions))
        first = [model.ding[int(np.argmax(self.S[:, j]))] for j in range(len(self.decisions))]
        self._pd0 = np.array([p.pd0_s for p in first])
        self._pdt = np.array([p.pdt_s for p in first])
        self._wmax = wmax
        self.cost = LeastSquaresCost(self._residual, model.nx, len(self.decisions), self.N, 1,
                                     sc, self.S)
        forces = [model.state_index(f"F_{m}") for m in self.muscles]
        fref = list(model.reference_force_N) or [1000.0] * len(forces)
        self.ekf = CrankEKF(self.interval, self.i_th, self.i_w, forces, fref,
                            o.tuning or ObserverTuning.for_sensor(sensor))
        # the prediction's load disturbance enters as the observer's does (its column E)
        self.horizon = RecedingHorizon(self.interval, self.cost, self.S, self.d_lo, self.d_hi,
                                       o.qp_solver, disturbance_rows=self.ekf.E)
        self.reset()

    # ------------------------------------------------------------------ the cost
    def _u_norm(self, D):
        """ũ of decisions D (nd, N): normalised channel pulse widths (module docstring)."""
        n = D.shape[1]
        pd0, pdt = ca.repmat(ca.DM(self._pd0), 1, n), ca.repmat(ca.DM(self._pdt), 1, n)
        rho = ca.fmin(D, 1.0 - 1e-9)
        width = pd0 - pdt * ca.log(1.0 - rho)
        return (width - pd0) / ca.repmat(ca.DM(self._wmax - self._pd0), 1, n)

    def _residual(self, X, P, D, ref):
        o, N = self.options, D.shape[1]           # the horizon's, or an offline window's
        w = X[self.i_w, :]
        parts = [math.sqrt(o.cadence_weight / N) * (w[:, 1:] - ref[:, 1:]).T,
                 math.sqrt(o.terminal_weight) * (w[:, N] - ref[:, N])]
        u = self._u_norm(D)
        nd = len(self.decisions)
        gw = np.array([dict(o.group_effort).get(split_side(c)[0], 1.0)
                       for c in self.decisions])
        eff = ca.vec(u * ca.repmat(ca.DM(np.sqrt(gw)), 1, N))
        parts.append(math.sqrt(o.effort_weight / (N * nd)) * eff)
        pairs = [(i, self.decisions.index(with_side(split_side(c)[0], "l")))
                 for i, c in enumerate(self.decisions) if split_side(c)[1] == "r"
                 and with_side(split_side(c)[0], "l") in self.decisions]
        if pairs and o.coactivation_weight > 0:
            co = ca.vertcat(*[ca.vec(u[a, :] * u[b, :]) for a, b in pairs])
            parts.append(math.sqrt(o.coactivation_weight / (N * len(pairs))) * co)
        if o.power_weight > 0:
            W = X[self.i_work, :]
            pbar = (W[:, N] - W[:, 0]) / (N * self.ts_s)
            parts.append(math.sqrt(o.power_weight) * (pbar - o.power_W) / o.power_W)
        return ca.vertcat(*parts)

    # ------------------------------------------------------------------ helpers
    def reference_at(self, t_s):
        return reference_value(self.reference, t_s)

    def _ref_nodes(self, k0, n=None, preview=None):
        """(1, n+1) reference at the nodes of pulses k0 … k0+n (n: the horizon). Without
        preview the value at the solving pulse k0 − 1 (the current sample) is held."""
        n = self.N if n is None else int(n)
        preview = self.options.preview if preview is None else preview
        t = (k0 + np.arange(n + 1)) * self.ts_s
        if not preview:
            t = np.full(n + 1, max(0.0, (k0 - 1) * self.ts_s))
        return np.asarray(self.reference_at(t), float).reshape(1, -1)

    # ------------------------------------------------------------ offline optimum
    def window_cost(self, X, d, k0: int, parts: bool = False):
        """The NMPC's cost (module docstring, the same weights and normalisation per node)
        of physical node states X (nx, n+1) and decisions d (nd, n) over pulses k0 … k0+n,
        the reference read at the nodes (what a closed-loop run achieved, or an optimum).
        ``parts``: {cadence, terminal, effort, coactivation, power, total} instead."""
        X, d = np.asarray(X, float), np.asarray(d, float)
        n, nd = d.shape[1], d.shape[0]
        cost = LeastSquaresCost(self._residual, self.model_plant.nx, nd, n, 1,
                                self.x_scale, self.S)
        R, _, _ = cost(X / self.x_scale[:, None], d, self._ref_nodes(k0, n, True))
        total = 0.5 * float(R @ R)
        if not parts:
            return total
        sq = 0.5 * R ** 2                           # rows in _residual's order
        edges = np.cumsum([0, n, 1, n * nd])
        out = {"cadence": float(sq[:edges[1]].sum()),
               "terminal": float(sq[edges[1]:edges[2]].sum()),
               "effort": float(sq[edges[2]:edges[3]].sum())}
        rest = sq[edges[3]:]
        npow = 1 if self.options.power_weight > 0 else 0
        out["coactivation"] = float(rest[:rest.size - npow].sum())
        out["power"] = float(rest[rest.size - npow:].sum()) if npow else 0.0
        out["total"] = total
        return out

    def offline_optimum(self, x0, k0: int, n: int, iterations: int = 60, tol: float = 1e-5,
                        d_guess=None):
        """The OCP of the NMPC's cost over pulses k0 … k0+n from the physical state ``x0``,
        the whole reference known, no disturbance, no observer, no computation delay: the
        same interval model and Gauss–Newton QP on one horizon of n pulses, globalised for a
        long horizon (the full-step SQP of the receding horizon oscillates at n = 175):
        Levenberg–Marquardt damping μ, a step kept only if the cost of its rollout (every
        interval integrated from x0: a feasible trajectory) decreases, μ / 3 then, × 10
        otherwise; stops when an accepted step lowers the cost by less than ``tol`` relative
        or after ``iterations`` QPs. ``d_guess`` (nd, n) starts it (default: mid-bounds).
        Returns the rollout :class:`~.horizon.HorizonPlan` (``cost`` as :meth:`window_cost`,
        ``iterations`` the QPs solved)."""
        o = self.options
        model = IntervalModel(self.model_plant, n, self.ts_s, self.x_scale, o.n_substeps,
                              o.codegen)
        cost = LeastSquaresCost(self._residual, self.model_plant.nx, len(self.decisions), n, 1,
                                self.x_scale, self.S)
        rh = RecedingHorizon(model, cost, self.S, self.d_lo, self.d_hi, o.qp_solver)
        xs0 = np.asarray(x0, float) / self.x_scale
        ref = self._ref_nodes(k0, n, True)
        plan = rh.initial_plan(xs0, k0, 0.5 * (self.d_lo + self.d_hi) if d_guess is None
                               else np.asarray(d_guess, float))
        best = rh.cost_of(plan, ref)
        mu, qps = 1e-4, 0
        while qps < int(iterations):
            qps += 1
            try:
                cand = rh.iterate(plan, xs0, ref, regularisation=mu)
            except RuntimeError:
                mu *= 10.0
                continue
            roll = rh.initial_plan(xs0, k0, cand.d)
            c = rh.cost_of(roll, ref)
            if c < best:
                gain = (best - c) / max(best, 1e-12)
                plan, best, mu = roll, c, max(mu / 3.0, 1e-8)
                if gain < tol:
                    break
            else:
                mu *= 10.0
                if mu > 1e6:
                    break
        plan.cost, plan.iterations = best, qps
        return plan

    def decisions_of_widths(self, widths_s) -> np.ndarray:
        """(nd, n) decisions of delivered muscle pulse widths (n, n_muscles): a channel's
        ρ read from its first muscle (the inverse of :meth:`widths_of`, off pulses → 0)."""
        W = np.atleast_2d(np.asarray(widths_s, float))
        rho = np.array([self.model_plant.controls_of_widths(w) for w in W])      # (n, nm)
        first = [int(np.argmax(self.S[:, j])) for j in range(len(self.decisions))]
        return np.clip(rho[:, first].T, self.d_lo[:, None], self.d_hi[:, None])

    @property
    def channel_muscles(self) -> dict:
        return {c: [self.muscles[i] for i in np.nonzero(self.S[:, j])[0]]
                for j, c in enumerate(self.decisions)}

    def widths_of(self, d) -> np.ndarray:
        """Muscle pulse widths (s) of decisions ``d``: off pulses at the minimum width."""
        d = np.asarray(d, float)
        u = np.asarray(self._u_norm(d[:, None])).ravel()
        rho = self.S @ np.where(u >= self.options.off_below, d, 0.0)
        w = self.model_plant.widths_of_controls(rho)
        return np.where(rho > 0.0, w, 1e-9)

    # ------------------------------------------------------------------ run
    def reset(self, q=0.0, qdot=0.0):
        self.sensor.reset(q, qdot)
        x0 = self.model_plant.initial_state(q, qdot)
        xs0 = x0 / self.x_scale
        self.ekf.reset(xs0)
        plan = self.horizon.initial_plan(xs0, 0)
        self.plan = self.horizon.solve(plan, xs0, self._ref_nodes(0),
                                       self.options.startup_iterations, self.options.tol)
        self.d_now = self.plan.d[:, 0].copy()
        self.intensity = 0.0
        self.measured_velocity_rad_s = float(qdot)
        self.stats = {"solve_s": [], "iterations": [], "budget_misses": 0, "solves": 0,
                      "qp_failures": 0}
        self.predictions = []            # (t_s, node times, predicted cadence) snapshots
        self._next_snapshot = 0.0
        self._next_measurement = 0.0
        self._true = None

    def observe(self, t_s, x):
        """The simulator's full-state hook: kept for ``observer=False`` (ideal state; the
        model's states are read by position, the plant's extra states, e.g. fatigue, last)."""
        self._true = np.asarray(x, float)

    def sample(self, t_s, q, qdot, flywheel_rad_s=math.nan):
        o = self.options
        t_start = time.perf_counter()         # the budget covers observer + solve
        measured = t_s >= self._next_measurement - 1e-9
        if measured:                          # the sensor's own clock (every pulse, or ts_s)
            a, w = self.sensor.sample(t_s, q, qdot)
            self.measured_velocity_rad_s = float(w)
            while self._next_measurement <= t_s + 1e-9:
                self._next_measurement += self.sensor.ts_s if self.sensor_every else self.ts_s
        k = int(round(t_s / self.ts_s))
        if o.observer:
            if k > 0 and measured:
                self.ekf.update(a, w)
        elif self._true is not None:
            self.ekf.reset(self._true[:self.model_plant.nx] / self.x_scale)
        # the decision for this pulse was fixed at the previous one
        self.plan = self.horizon.shift(self.plan, k - self.plan.k0) if k > self.plan.k0 \
            else self.plan
        self.d_now = self.plan.d[:, 0].copy()
        self.intensity = float(np.mean(np.asarray(self._u_norm(self.d_now[:, None])).ravel()))
        self.ekf.predict(self.S @ self.d_now, k)
        nxt = self.horizon.shift(self.plan, 1)
        if (k + 1) % o.solve_every == 0 or k == 0:
            nxt = budgeted_solve(self.horizon, nxt, self.ekf.xs, self._ref_nodes(k + 1), o,
                                 self.stats, self.budget_s, t_start, disturbance=self.ekf.a)
            if t_s >= self._next_snapshot - 1e-9:
                tn = (nxt.k0 + np.arange(self.N + 1)) * self.ts_s
                self.predictions.append((float(t_s), tn, nxt.Xs[self.i_w] * self.x_scale[self.i_w]))
                self._next_snapshot += 5.0
        self.plan = nxt

    def pulse(self, t_s, q, qdot) -> np.ndarray:
        return self.widths_of(self.d_now)

    # ------------------------------------------------------------------ reports
    def solve_statistics(self) -> dict:
        return solve_statistics(self.stats, self.budget_s)

    def describe(self) -> dict:
        o = self.options
        return {"controller": {"kind": "nmpc", "mode": o.mode, "horizon_s": self.N * self.ts_s,
                               "n_intervals": self.N, "decisions": list(self.decisions),
                               "options": o.describe(), "model": self.model_plant.name,
                               "observer": ("EKF (crank angle"
                                            f"{' and velocity' if self.ekf.rows[1] else ' only'}"
                                            f", every {self.sensor.ts_s:g} s; load as an "
                                            "additive crank acceleration)" if o.observer
                                            else "ideal state"),
                               "observer_tuning": self.ekf.t.describe(),
                               "windows_deg": None},
                "sensor": self.sensor.describe(),
                **describe_drive(self.stimulator, self.reference)}
