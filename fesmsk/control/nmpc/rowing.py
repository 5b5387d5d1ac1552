"""NMPC stimulation program for FES rowing: seat-trajectory tracking of the optimal stroke.

:class:`RowingNMPCProgram` is the rowing counterpart of the cycling
:class:`~fesmsk.control.nmpc.program.NMPCProgram`, on the same machinery: the prediction model
is the stroke OCP's multiple-shooting pulse interval (:class:`~.model.IntervalModel`, one
interval per pulse, exact Ding force transitions) compiled on the OCP's smoothed rowing plant
(:func:`fesmsk.studies.rowing_stroke.stroke_ocp_plant`: softened stops and clutch), the
simulated plant is the real one; Gauss–Newton SQP on a dense QP (:mod:`.horizon`), RTI (one
iteration per pulse) or full; warm start by shifting; an EKF (:class:`~.observer.CoordinateEKF`)
of the forces and the rest of the state; computation delay modelled (the decision computed at
pulse k applies at pulse k + 1; a solve over its budget, one pulse period by default, is
discarded, the shifted previous plan's pulse is sent and the miss counted).

**Reference (the choice).** The periodic stroke OCP's own optimum at the target stroke rate
(:func:`fesmsk.studies.rowing_stroke.solve_stroke`, the same plant family and transcription):
its seat position s*(t) and velocity ṡ*(t) at the pulse instants, repeated with period
T = 60/rate. The NMPC tracks (s*, ṡ*) from the plant's own coordinate (the seat). Tracking a
trajectory rather than a stroke phase: the optimum is a dynamically consistent, low-effort
stroke of the plant itself, so the tracking cost is small where the model is right and the
effort term decides the rest; a phase (stroke angle θ, eq. 6.2) is undefined at rest and its
rate is not monotone in the stimulation (the Catch hold), which a least-squares residual
handles badly. The stroke's geometry is chosen so that the state machine below sees every
phase: the catch ``REFERENCE_MARGIN_M`` (1 cm) behind the state machine's Catch threshold and
the finish as far from the back stop (the straight-arm handle then passes the Handle Pull
threshold): with the ramos2017_rowing preset s* spans 0.43–0.77 m (travel 0.34 m).

**Arm pull (known input data).** The arms stay as in the rowing loop
(:class:`~fesmsk.control.rowing_loop.RowingClosedLoop`): the Catch → Drive → Handle Pull →
Recovery machine on the measured seat and handle, the voluntary half-sine arm force in the
Handle Pull (:class:`~fesmsk.control.rowing_loop.ArmPullProfile`). The FES decisions are the
leg muscles' amplitudes only. The model is given the arm force it will get: over the horizon
the state machine is run forward (a copy) on the predicted seat and handle of the warm start
(the shifted previous plan), so a pull in progress continues on its profile and the next pull
starts where the prediction passes the Handle Pull threshold; that arm force enters the
interval maps as known controls (``p_fixed`` of :class:`~.horizon.RecedingHorizon`).

**Decisions and cost.** One amplitude ρ per muscle (rect_fem, vasti, hamstrings, bifemsh;
``decisions="muscle"``, the stroke OCP's own control structure) or per muscle *group*
(quadriceps, hamstrings; ``"group"``, as the rowing loop's commands), shared by both legs,
bounded 0 … ρ(p_max) of the stimulator's widest pulse. u = ρ/ρ(p_max) is the Ding-linear
stimulator's intensity, i.e. the commanded activation of the rowing metrics
(``mean_activation``: logged per group as the mean over the group's muscles). With one pulse
per group the hamstrings' mean was 0.33 against 0.24 per muscle (docs/control.md). Over nodes
j = 1 … N from t_{k+1}:

    J = w_s/N Σ ((s_j − s*_j)/X)² + w_v/N Σ ((ṡ_j − ṡ*_j)/V)²
        + w_T (((s_N − s*_N)/X)² + ((ṡ_N − ṡ*_N)/V)²) + w_e/(N n_d) Σ_j Σ_g g_g u_{j,g}²

with X the reference's travel and V its peak speed.

**Observer.** The EKF corrects with the measured seat, seat velocity and handle position (the
handle is what the state machine reads; Ramos reads the model's state, as the rowing loop
does here); its offset-free disturbance is an unknown seat acceleration (m/s²) that absorbs the
real plant's stiff stops and clutch against the model's smoothed ones.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from fesmsk.control.nmpc.horizon import LeastSquaresCost, RecedingHorizon
from fesmsk.control.nmpc.model import IntervalModel
from fesmsk.control.nmpc.observer import CoordinateEKF, ObserverTuning
from fesmsk.control.nmpc.program import HorizonSettings, budgeted_solve, solve_statistics
from fesmsk.control.rowing_loop import GROUPS, RowingClosedLoop
from fesmsk.control.rowing_stroke import (HANDLE_PULL, STATES, StrokeStateMachine,
                                          stroke_angle_rad)
from fesmsk.errors import InputError, check_choice, check_range

__all__ = ["RowingNMPCOptions", "RowingNMPCProgram", "StrokeReference", "REFERENCE_MARGIN_M",
           "ROWING_OBSERVER_TUNING"]

#: the reference stroke's catch and finish this far inside the state machine's Catch
#: threshold and the rail's back stop (module docstring)
REFERENCE_MARGIN_M = 0.01

#: EKF noise levels on the rowing plant (SI: m, m/s, m/s² per interval): the seat and handle
#: read to 1 mm and the seat velocity to 5 mm/s; the disturbance random walk 0.2 m/s² per
#: interval (the seat's accelerations are ~1–3 m/s²)
ROWING_OBSERVER_TUNING = ObserverTuning(sigma_crank_rad=1e-3, sigma_velocity_rad_s=5e-3,
                                        q_velocity_rad_s=2e-3, q_force_rel=2e-3,
                                        q_disturbance_rad_s2=0.2, p0_velocity_rad_s=0.1,
                                        p0_force_rel=0.2, p0_disturbance_rad_s2=1.0)
#: what one decision drives (both legs): ``muscle`` one muscle (rect_fem, vasti, hamstrings,
#: bifemsh: the stroke OCP's own control structure), ``group`` a muscle group (one electrode
#: per group, as the rowing loop's commands)
DECISIONS = ("muscle", "group")
#: the handle position's measurement noise (m)
HANDLE_SIGMA_M = 1e-3


@dataclass(frozen=True)
class StrokeReference:
    """A periodic seat reference sampled at the pulse instants: ``seat_m``/``seat_dot_m_s``
    (N_T values, node j at t = j h, period N_T h); ``source`` says where it comes from."""

    interval_s: float
    seat_m: tuple
    seat_dot_m_s: tuple
    source: str = ""

    def __post_init__(self):
        if len(self.seat_m) < 2 or len(self.seat_m) != len(self.seat_dot_m_s):
            raise InputError("reference seat_m", len(self.seat_m), "needs >= 2 nodes and one "
                             "velocity per node")
        check_range("reference interval_s", self.interval_s, 1e-4, 1.0, "s")

    @property
    def period_s(self) -> float:
        return len(self.seat_m) * self.interval_s

    @property
    def stroke_rate_spm(self) -> float:
        return 60.0 / self.period_s

    @property
    def travel_m(self) -> float:
        return float(np.ptp(self.seat_m))

    @property
    def peak_speed_m_s(self) -> float:
        return float(np.max(np.abs(self.seat_dot_m_s)))

    def nodes(self, k0: int, n: int) -> np.ndarray:
        """(2, n) rows s*, ṡ* at pulses k0 … k0 + n − 1."""
        j = np.mod(np.arange(k0, k0 + n), len(self.seat_m))
        return np.vstack([np.asarray(self.seat_m)[j], np.asarray(self.seat_dot_m_s)[j]])

    def describe(self) -> dict:
        return {"period_s": self.period_s, "stroke_rate_spm": self.stroke_rate_spm,
                "travel_m": self.travel_m, "seat_min_m": float(np.min(self.seat_m)),
                "seat_max_m": float(np.max(self.seat_m)),
                "peak_speed_m_s": self.peak_speed_m_s, "source": self.source}


@dataclass(frozen=True)
class RowingNMPCOptions(HorizonSettings):
    """Settings of the rowing NMPC (SI; defaults measured in docs/control.md "NMPC, rowing"):
    the :class:`~.program.HorizonSettings`, the weights of the module docstring's cost
    (``seat_weight`` w_s, ``velocity_weight`` w_v, ``terminal_weight`` w_T, ``effort_weight``
    w_e, ``group_effort`` ((group, g), …)) and ``decisions`` (one pulse per muscle or per
    group)."""

    seat_weight: float = 1e3
    velocity_weight: float = 1e2
    terminal_weight: float = 1e2
    effort_weight: float = 30.0
    group_effort: tuple = ()
    decisions: str = "muscle"

    def __post_init__(self):
        super().__post_init__()
        check_choice("decisions", self.decisions, DECISIONS)
        for n in ("seat_weight", "velocity_weight", "terminal_weight", "effort_weight"):
            check_range(n, getattr(self, n), 0.0, 1e9)
        for g, v in self.group_effort:
            check_choice("group_effort group", g, GROUPS)
            check_range(f"group_effort[{g}]", v, 0.0, 1e6)


class RowingNMPCProgram(RowingClosedLoop):
    """The rowing NMPC (module docstring): a :class:`RowingClosedLoop` whose leg commands come
    from the receding horizon instead of a rowing law (the state machine, arm pull, log,
    metrics and files are the loop's).

    ``plant``: the simulated plant (its muscles and channels); ``model``: the controller's
    compiled plant (the OCP's smoothed plant; same muscles in the same order);
    ``stimulator``: a Ding-linear stimulator (frequency = the NMPC's sample rate, widest pulse
    = the decisions' bound); ``thresholds``, ``arm``: the rowing loop's; ``reference``:
    :class:`StrokeReference` on the stimulator's pulse grid."""

    def __init__(self, plant, model, stimulator, thresholds, reference: StrokeReference,
                 arm=None, options: RowingNMPCOptions | None = None):
        from fesmsk.control.rowing_loop import ArmPullProfile  # noqa: PLC0415
        from fesmsk.ocp.predictive.rowing import _bounds  # noqa: PLC0415

        if getattr(plant, "kind", "") != "rowing" or getattr(model, "kind", "") != "rowing":
            raise InputError("plant.kind", getattr(plant, "kind", None), "plant and model "
                             "must both be rowing plants")
        if tuple(model.muscles) != tuple(plant.muscles):
            raise InputError("model muscles", model.muscles, f"the plant's {plant.muscles}")
        o = self.options = options or RowingNMPCOptions()
        self.stimulator, self.th = stimulator, thresholds
        self.arm = arm if arm is not None else ArmPullProfile()
        self.model_plant, self.reference = model, reference
        self.frequency_hz = float(stimulator.frequency_hz)
        h = self.ts_s = 1.0 / self.frequency_hz
        if abs(reference.interval_s - h) > 1e-9:
            raise InputError("reference interval_s", reference.interval_s,
                             f"one pulse period {h:g} s")
        self.muscles = tuple(plant.muscles)
        self.index = {}
        for i, m in enumerate(self.muscles):
            side = m.rsplit("_", 1)[1]
            self.index.setdefault(f"{plant.channels[m]}_{side}", []).append(i)
        for g in GROUPS:
            if not any(model.channels[m] == g for m in model.muscles):
                raise InputError("plant muscles", self.muscles, f"no '{g}' muscle")
        # decision j drives the muscles cols[j] (both legs): a group, or one muscle
        key = ((lambda m: model.channels[m]) if o.decisions == "group"
               else (lambda m: m.rsplit("_", 1)[0]))
        names = []
        for m in model.muscles:
            if model.channels[m] in GROUPS and key(m) not in names:
                names.append(key(m))
        self.decisions = tuple(names)
        S = np.zeros((model.np_, len(names)))
        for i, m in enumerate(model.muscles):
            if model.channels[m] in GROUPS:
                S[i, names.index(key(m))] = 1.0
        self.S = S
        self.decision_group = tuple(next(model.channels[m] for i, m in enumerate(model.muscles)
                                         if S[i, j] > 0) for j in range(len(names)))
        self._group_rows = {g: [i for i, m in enumerate(model.muscles) if model.channels[m] == g]
                            for g in GROUPS}
        self.i_arm = model.np_ - 1              # the arm force: the last control
        self.N = max(1, int(round(o.horizon_s / h)))
        self.budget_s = h if o.budget_s is None else float(o.budget_s)
        _, _, sc = _bounds(model)
        self.x_scale = sc
        self.interval = IntervalModel(model, self.N, h, sc, o.n_substeps, o.codegen)
        self._i = {n: plant.state_index(n) for n in ("seat", "seat_dot", "handle")}
        self._true_index = np.array([plant.state_index(n) for n in model.state_names])
        self.i_s, self.i_v = model.state_index("seat"), model.state_index("seat_dot")
        self.i_h = model.state_index("handle")
        wmax = float(stimulator.max_pulse_width_us) * 1e-6
        rho_max = model.controls_of_widths(np.full(len(self.muscles), wmax))
        self._rho_max = rho_max
        self.d_hi = np.array([float(np.min(rho_max[S[:len(self.muscles), j] > 0]))
                              for j in range(len(names))])
        self.d_lo = np.zeros(len(names))
        self._X = max(reference.travel_m, 1e-3)
        self._V = max(reference.peak_speed_m_s, 1e-2)
        self.cost = LeastSquaresCost(self._residual, model.nx, len(names), self.N, 2, sc, S)
        forces = [model.state_index(f"F_{m}") for m in self.muscles]
        fref = list(model.reference_force_N) or [1000.0] * len(forces)
        self.ekf = CoordinateEKF(self.interval, self.i_s, self.i_v, forces, fref,
                                 o.tuning or ROWING_OBSERVER_TUNING, period=None,
                                 extra_measured=((self.i_h, HANDLE_SIGMA_M),))
        self.horizon = RecedingHorizon(self.interval, self.cost, S, self.d_lo, self.d_hi,
                                       o.qp_solver, disturbance_rows=self.ekf.E)
        self.fsm = StrokeStateMachine(thresholds, self.arm.duration_s, None)
        self.reset()

    # ------------------------------------------------------------------ the cost
    def _residual(self, X, P, D, ref):
        o, N = self.options, self.N
        s, v = X[self.i_s, :], X[self.i_v, :]
        es, ev = (s - ref[0, :]) / self._X, (v - ref[1, :]) / self._V
        parts = [math.sqrt(o.seat_weight / N) * es[:, 1:].T,
                 math.sqrt(o.velocity_weight / N) * ev[:, 1:].T,
                 math.sqrt(o.terminal_weight) * ca.vertcat(es[:, N], ev[:, N])]
        g = np.array([dict(o.group_effort).get(c, 1.0) for c in self.decision_group])
        u = D / ca.repmat(ca.DM(self.d_hi), 1, N)
        parts.append(math.sqrt(o.effort_weight / (N * len(self.decisions)))
                     * ca.vec(u * ca.repmat(ca.DM(np.sqrt(g)), 1, N)))
        return ca.vertcat(*parts)

    # ------------------------------------------------------------------ helpers
    def _ref_nodes(self, k0):
        return self.reference.nodes(k0, self.N + 1)

    def _arm_now(self, t_s):
        return (self.arm.force_N(self.fsm.time_in_state(t_s)) if self.fsm.state == HANDLE_PULL
                else 0.0)

    def arm_schedule(self, plan, t0_s) -> np.ndarray:
        """The arm force (N) of the plan's N intervals from t0_s: the state machine run forward
        (a copy) on the plan's predicted seat and handle at its nodes (module docstring)."""
        f = copy.copy(self.fsm)
        f.drive_starts_s, f.all_drive_starts_s = list(f.drive_starts_s), []
        X = plan.Xs * self.x_scale[:, None]
        out = np.zeros(self.N)
        for j in range(self.N):
            t = t0_s + j * self.ts_s
            st = f.update(t, float(X[self.i_s, j]), float(X[self.i_h, j]))
            out[j] = self.arm.force_N(f.time_in_state(t)) if st == HANDLE_PULL else 0.0
        return out

    def _p_fixed(self, arm):
        P = np.zeros((self.model_plant.np_, self.N))
        P[self.i_arm] = arm
        return P

    # ------------------------------------------------------------------ run
    def reset(self, q=None, qdot=0.0):
        """Start over from the model's rest state at seat ``q`` (None: the rest seat, the
        catch) moving at ``qdot``."""
        self.fsm.reset()
        self._x = None
        self.u = {g: 0.0 for g in GROUPS}
        self.arm_force_N = 0.0
        self.intensity = 0.0
        self.log = []
        x0 = np.array(self.model_plant.rest_state, float)
        if q is not None:
            x0[self.i_s] = float(q)
        x0[self.i_v] = float(qdot)
        xs0 = x0 / self.x_scale
        self.ekf.reset(xs0)
        plan = self.horizon.initial_plan(xs0, 0, p_fixed=self._p_fixed(np.zeros(self.N)))
        self.plan = self.horizon.solve(plan, xs0, self._ref_nodes(0),
                                       self.options.startup_iterations, self.options.tol,
                                       p_fixed=self._p_fixed(np.zeros(self.N)))
        self.d_now = self.plan.d[:, 0].copy()
        self.stats = {"solve_s": [], "iterations": [], "budget_misses": 0, "solves": 0,
                      "qp_failures": 0}
        self.predictions = []

    def observe(self, t_s, x) -> None:
        self._x = np.asarray(x, float)

    def sample(self, t_s, q, qdot, flywheel_rad_s=math.nan):
        o = self.options
        t_start = time.perf_counter()              # the budget covers observer + solve
        x = self._x
        seat = float(x[self._i["seat"]]) if x is not None else float(q)
        v = float(x[self._i["seat_dot"]]) if x is not None else float(qdot)
        handle = (float(x[self._i["handle"]]) if x is not None
                  else float(self.ekf.state[self.i_h]))
        state = self.fsm.update(t_s, seat, handle)
        self.arm_force_N = self._arm_now(t_s)
        k = int(round(t_s / self.ts_s))
        if o.observer:
            if k > 0:
                self.ekf.update(seat, v, (handle,))
        elif x is not None:                             # the true state, by name
            self.ekf.reset(x[self._true_index] / self.x_scale)
        # the decision for this pulse was fixed at the previous one
        if k > self.plan.k0:
            self.plan = self.horizon.shift(self.plan, k - self.plan.k0)
        self.d_now = self.plan.d[:, 0].copy()
        p_now = self.S @ self.d_now
        p_now[self.i_arm] = self.arm_force_N
        self.ekf.predict(p_now, k)
        nxt = self.horizon.shift(self.plan, 1)
        if (k + 1) % o.solve_every == 0 or k == 0:
            pf = self._p_fixed(self.arm_schedule(nxt, t_s + self.ts_s))
            nxt = budgeted_solve(self.horizon, nxt, self.ekf.xs, self._ref_nodes(k + 1), o,
                                 self.stats, self.budget_s, t_start, disturbance=self.ekf.a,
                                 p_fixed=pf)
        self.plan = nxt
        self.u = self.group_activation(self.d_now)
        uq, uh = self.u["quadriceps"], self.u["hamstrings"]
        self.intensity = uq - uh
        th = float(stroke_angle_rad(seat, v, self.th.catch_m, self.th.handle_pull_m))
        self.log.append((float(t_s), STATES.index(state), th, uq, uh, self.arm_force_N))

    def group_activation(self, d) -> dict:
        """Per group, the mean over its muscles of u = ρ/ρ(p_max) (the Ding-linear
        stimulator's intensity: the rowing metrics' commanded activation) of decisions d."""
        u = np.clip((self.S @ np.asarray(d, float))[:len(self.muscles)] / self._rho_max, 0, 1)
        return {g: float(np.mean(u[r])) for g, r in self._group_rows.items()}

    def pulse(self, t_s, q, qdot) -> np.ndarray:
        """Every muscle pulsed: the group's amplitude as the model's pulse width (an off
        decision is the p_d0 pulse, A = 0, as the model's calcium schedule assumes)."""
        rho = (self.S @ self.d_now)[:len(self.muscles)]
        return np.asarray(self.model_plant.widths_of_controls(rho), float)

    # ------------------------------------------------------------------ reports
    def solve_statistics(self) -> dict:
        return solve_statistics(self.stats, self.budget_s)

    def describe(self) -> dict:
        o, st = self.options, self.stimulator
        return {"controller": {"kind": "nmpc", "mode": o.mode, "horizon_s": self.N * self.ts_s,
                               "n_intervals": self.N, "decisions": list(self.decisions),
                               "options": o.describe(), "model": self.model_plant.name,
                               "reference": self.reference.describe(),
                               "observer": ("EKF (seat, seat velocity, handle; load as an "
                                            "additive seat acceleration)" if o.observer
                                            else "ideal state"),
                               "observer_tuning": self.ekf.t.describe()},
                "thresholds": dict(self.th.__dict__),
                "arm_pull": dict(self.arm.__dict__),
                "stimulator": {"kind": type(st).__name__,
                               "max_pulse_width_us": st.max_pulse_width_us,
                               "frequency_hz": st.frequency_hz, "source": st.source}}
