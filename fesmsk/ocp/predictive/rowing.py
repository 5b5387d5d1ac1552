"""The periodic FES-rowing stroke OCP on a compiled rowing plant (fesmsk.plants.rowing).

Find, for one stroke of period T = 60 / (strokes per minute), the pulse amplitudes ρ_m of
every stimulated muscle at each pulse interval (1/f) and the voluntary arm force F_arm of
each interval that make the seat move through the target seat travel X at the target stroke
rate with the least effort, the stroke repeating itself (a limit cycle):

    minimise   w_track J_track + w_effort J_effort + w_arm J_arm [+ w_fatigue J_fatigue]
    J_track  = (1/N) Σ_k ((s_k − s_ref(t_k)) / X)²,  s_ref(t) = s_0 + X (1 − cos(2π t/T)) / 2
    J_effort = mean squared ρ_m normalised to its bounds (Coelho 2025's effort term)
    J_arm    = mean squared F_arm / F_arm,max
    J_fatigue = mean over the muscles of the mean squared fatigue f_m (with ``spec.fatigue``:
               Ramos 2017 eq. 4.2-4.3; the fatigue states are periodic too, i.e. the level
               at which the stroke repeated forever balances fatigue and recovery)
    s.t.       plant dynamics (the same Plant the simulator integrates), x(T) = x(0) for every
               mechanical and force state (periodicity, Moco-style explicit pairs; the work
               states start at 0 and are free), bounds by state name,

with s_0 = ``seat_min_m`` + ``catch_offset_m`` (the catch just off the front stop). Every
muscle is pulsed at every interval (a zero amplitude is a sub-threshold pulse), so the
calcium is the train's periodic steady state (60-pulse pre-roll). The reference is a target,
not a constraint: the optimum reports the achieved travel and rate. The guess is given by
the caller (arrays, or a callable of the problem's sizes): the forward-simulated guesses, the
OCP's softened plant and the replay of the optimum are in :mod:`fesmsk.studies.rowing_stroke`,
since this module only formulates and solves (docs/architecture.md).

**What the OCP smooths (OCP-only, documented choice).** The OCP runs on the same compiled
plant family (:func:`fesmsk.plants.compile_plant` of a :class:`RowingPlantSpec`), with the
ergometer's contact elements softened through the spec's own parameters
(``OCP_SMOOTHING``, ``stroke_ocp_plant`` of fesmsk.studies.rowing_stroke): rail, handle and
straight-arm stops
k = 2e6 N/m² instead of 2e7 (k z²: 200 N instead of 2000 N at z = 1 cm), and the one-way
clutch's slip gain 0.1 N·m·s/rad with ε = 2 rad/s instead of 1.0 and 0.5 rad/s (handle time
constant m_h r_s²/k_c ≈ 15 ms instead of 1.5 ms). Why: with the simulator's values the handle
is a stiff subsystem (k_c/(m_h r_s²) ≈ 660 s⁻¹ and the stiff arm stop) on 20 ms pulse
intervals; IPOPT then fell into restoration (shooting) or stalled (Radau 2, 300 iterations,
objective 2.2). With the softened spec, Radau IIA degree 3 (one sub-interval per pulse
interval) converges (Solve_Succeeded, docs/rowing.md). The seat is bounded to the rail
± ``seat_margin_m`` (5 mm), so that the optimum cannot bounce off the softer stops (with
± 5 cm it used them as a spring: 0.358 m of travel for 0.30). The voluntary arm pull is
weighted out (w_arm = 10), so the stimulated legs row. Nothing else changes: muscles, Ding
force, passive joints, seat dynamics, arm link and flywheel are the simulator's, and the
forward simulator integrates the same softened plant when the optimum is replayed
(:func:`fesmsk.studies.rowing_stroke.replay_stroke`, the independent check). The stroke
period is fixed (T = N/f,
N = round(f · 60/spm)), not a free final time; left and right legs have their own controls.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from fesmsk.errors import InputError, check_range
from fesmsk.ocp.predictive import goals as G
from fesmsk.ocp.predictive.formulation import Formulation

__all__ = ["build_stroke_problem", "ROWING_WEIGHTS", "seat_reference", "StrokeResult",
           "solve_stroke", "stroke_metrics", "MUSCLE_GROUPS", "TRAVEL_TOLERANCE_REL",
           "PERIOD_TOLERANCE_REL", "WORK", "PREROLL_PULSES"]

#: w_arm = 10 penalises the voluntary arm pull out of the optimum (mean |F_arm| ≈ 0.1 N), so the
#: stimulated legs row; with 0.1 the arms did ~70 J of the stroke's work (docs/rowing.md)
#: w_fatigue (ASSUMED) weighs the mean squared fatigue of the muscles (plants with
#: ``spec.fatigue`` only): 1 converges in 46 iterations on the nominal subject; with 10 IPOPT
#: did not converge in 500 (docs/rowing.md)
ROWING_WEIGHTS = {"track": 1e2, "effort": 1.0, "arm": 10.0, "fatigue": 1.0}
PREROLL_PULSES = 60
WORK = ("work_J", "arm_work_J", "drag_work_J", "clutch_loss_J")
#: Ramos 2017's stimulated groups: quadriceps = rect_fem + vasti, hamstrings = hamstrings +
#: bifemsh (both legs)
from fesmsk.muscles.channels import muscles_of  # noqa: E402

MUSCLE_GROUPS = {g: muscles_of(g) for g in ("quadriceps", "hamstrings")}
#: achieved seat travel within 5 % of the target, stroke period within 2 % (the horizon is a
#: whole number of pulse intervals)
TRAVEL_TOLERANCE_REL = 0.05
PERIOD_TOLERANCE_REL = 0.02


def seat_reference(t_s, period_s: float, s0_m: float, travel_m: float):
    """s_ref(t) = s_0 + X (1 − cos(2π t / T)) / 2."""
    return s0_m + 0.5 * travel_m * (1.0 - np.cos(2.0 * math.pi * np.asarray(t_s) / period_s))


def _bounds(plant, seat_margin_m: float = 0.005):
    lo, hi, sc = (np.zeros(plant.nx) for _ in range(3))
    g = plant.spec.geometry
    table = {"seat": (g.seat_min_m - seat_margin_m, g.seat_max_m + seat_margin_m, 0.1),
             "seat_dot": (-3.0, 3.0, 0.5), "handle": (-0.3, 2.5, 0.3),
             "handle_dot": (-6.0, 6.0, 1.0), "flywheel_dot": (-1.0, 400.0, 20.0)}
    for i, n in enumerate(plant.state_names):
        if n in table:
            lo[i], hi[i], sc[i] = table[n]
        elif n.startswith("F_"):
            lo[i], hi[i], sc[i] = 0.0, 5e3, 100.0
        elif n in WORK:
            lo[i], hi[i], sc[i] = -1e5, 1e5, 100.0
        elif n.startswith("fatigue_"):
            lo[i], hi[i], sc[i] = 0.0, 1.0, 0.1
        else:
            raise InputError("plant state", n, "has no bounds in the rowing OCP")
    return lo, hi, sc


def build_stroke_problem(plant, stroke_rate_spm: float = 20.0, seat_travel_m: float = 0.30, *,
                         frequency_hz: float = 50.0, catch_offset_m: float = 0.02,
                         weights: dict | None = None, guess=None,
                         seat_margin_m: float = 0.005) -> Formulation:
    """Formulation of the periodic stroke (module docstring). ``guess``: (X, P) arrays, or a
    callable ``guess(plant, n, catch_m, travel_m, frequency_hz, stroke_rate_spm) -> (X, P)``
    (the forward-simulated guesses of :mod:`fesmsk.studies.rowing_stroke`)."""
    if getattr(plant, "kind", "") != "rowing":
        raise InputError("plant.kind", getattr(plant, "kind", None), "must be 'rowing'")
    spm = check_range("stroke_rate_spm", stroke_rate_spm, 5.0, 40.0, "strokes/min")
    g = plant.spec.geometry
    X_t = check_range("seat_travel_m", seat_travel_m, 0.05,
                      g.seat_max_m - g.seat_min_m - catch_offset_m, "m")
    f_hz = check_range("frequency_hz", frequency_hz, 10.0, 100.0, "Hz")
    w = dict(ROWING_WEIGHTS)
    for k, v in (weights or {}).items():
        if k not in w:
            raise InputError("weights", k, f"keys: {', '.join(w)}")
        w[k] = check_range(f"weights[{k}]", v, 0.0, None)
    period = 1.0 / f_hz
    n = int(round(60.0 / spm / period))
    T = n * period
    data = plant.calcium_after_pulses(period * np.arange(PREROLL_PULSES + n))[PREROLL_PULSES:]
    s0 = g.seat_min_m + catch_offset_m
    t = np.arange(n + 1) * period
    ref = seat_reference(t, T, s0, X_t)
    nm = len(plant.muscles)
    amps = plant.control_names[:nm]
    fatigue_states = [n for n in plant.state_names if n.startswith("fatigue_")]
    goals = (G.StateTrackingGoal("seat_tracking", w["track"], state="seat",
                                 reference=tuple(ref), scale=X_t),
             G.EffortGoal("effort", w["effort"], controls=amps),
             G.EffortGoal("arm_effort", w["arm"], controls=("arm_force_N",)),
             *[G.StateTrackingGoal(n, w["fatigue"] / nm, state=n,
                                   reference=tuple(np.zeros(len(ref))), scale=1.0)
               for n in fatigue_states],      # mean squared fatigue (Ramos eq. 4.2 states)
             G.PeriodicityGoal("periodicity", 1.0, "constraint",
                               pairs=tuple((s, s, 0.0) for s in plant.state_names
                                           if s not in WORK)))
    lo, hi, sc = _bounds(plant, check_range("seat_margin_m", seat_margin_m, 0.0, 0.05, "m"))
    if isinstance(guess, str) or guess is None:
        raise InputError("guess", guess, "(X, P) arrays or a callable guess(plant, n, catch_m, "
                         "travel_m, frequency_hz, stroke_rate_spm) -> (X, P); the simulated "
                         "guesses are built by fesmsk.studies.rowing_stroke")
    if callable(guess):
        guess = guess(plant, n, s0, X_t, f_hz, spm)
    Xg, Pg = (np.asarray(a, float) for a in guess)
    if Xg.shape != (n + 1, plant.nx) or Pg.shape != (n, plant.np_):
        raise InputError("guess", (Xg.shape, Pg.shape),
                         f"needs X ({n + 1}, {plant.nx}) and P ({n}, {plant.np_})")
    c_lo, c_hi = plant.control_lower, plant.control_upper
    u_sc = np.r_[np.ones(nm), 100.0]
    meta = {"stroke_rate_spm": spm, "seat_travel_m": X_t, "period_s": T, "frequency_hz": f_hz,
            "weights": w, "catch_m": s0, "seat_reference_m": ref.tolist()}
    return Formulation(plant, n, period, data, lo, hi, sc, c_lo, c_hi, u_sc,
                       {k: 0.0 for k in WORK}, goals, np.clip(Xg, lo, hi),
                       np.clip(Pg, c_lo, c_hi), meta)


# ------------------------------------------------------------------------------ solve & check
@dataclass(frozen=True)
class StrokeResult:
    """A solved stroke: formulation, IPOPT solution, metrics (:func:`stroke_metrics`) and
    timings (``formulation_s``: guess simulation + formulation; build/solve from IPOPT)."""

    formulation: Formulation
    solution: object
    metrics: dict
    formulation_s: float
    build_s: float
    solve_s: float


def solve_stroke(plant, stroke_rate_spm: float = 24.0, seat_travel_m: float = 0.30, *,
                 method=None, max_iter: int = 500, progress: bool = False,
                 codegen: str | None = None, **problem_kwargs) -> StrokeResult:
    """Build and solve the periodic stroke (Radau IIA degree 3 by default). A failed IPOPT
    solve raises :class:`fesmsk.errors.SolverError` with IPOPT's status."""
    from fesmsk.ocp.predictive.solve import solve  # noqa: PLC0415
    from fesmsk.ocp.predictive.transcription import DirectCollocation  # noqa: PLC0415

    t0 = time.perf_counter()
    f = build_stroke_problem(plant, stroke_rate_spm, seat_travel_m, **problem_kwargs)
    t_f = time.perf_counter() - t0
    sol = solve(f, DirectCollocation(degree=3) if method is None else method,
                max_iter=max_iter, progress=progress, codegen=codegen)
    return StrokeResult(f, sol, stroke_metrics(f, sol), t_f, sol.build_time_s,
                        sol.wall_time_s - sol.build_time_s)


def group_activation(plant, activation) -> dict:
    """{group: (T, n_group_muscles) activations} of an (T, n_muscles) array; a muscle's group
    is its stimulation channel (Ramos's quadriceps = rect_fem + vasti, hamstrings = hamstrings
    + bifemsh, :data:`MUSCLE_GROUPS`; an identified group is its own channel)."""
    act = np.asarray(activation, float).reshape(-1, len(plant.muscles))
    return {g: act[:, [i for i, m in enumerate(plant.muscles) if plant.channels[m] == g]]
            for g in MUSCLE_GROUPS}


def stroke_metrics(f, sol) -> dict:
    """Achieved vs target (travel: max − min of the seat over the nodes; period: the horizon,
    one stroke by periodicity) and the effort of the optimum: mean activation per group
    (mean over the stroke's N intervals and the group's muscles, both legs; ``nonzero``: mean
    over the samples above 0.01, Ramos 2017's "nonzero mean")."""
    m, p = f.meta, f.plant
    s = sol.states["seat"]
    travel = float(s.max() - s.min())
    period = float(f.duration_s)
    target_T = 60.0 / m["stroke_rate_spm"]
    e_x = (travel - m["seat_travel_m"]) / m["seat_travel_m"]
    e_T = (period - target_T) / target_T
    acts = group_activation(p, np.asarray(sol.outputs["activation"])[:f.n_intervals])
    mean = {g: float(a.mean()) for g, a in acts.items()}
    nonzero = {g: float(a[a > 0.01].mean()) if np.any(a > 0.01) else 0.0
               for g, a in acts.items()}
    W = {n: float(sol.states[n][-1] - sol.states[n][0]) for n in WORK}
    return {
        "targets": {"stroke_rate_spm": m["stroke_rate_spm"], "period_s": target_T,
                    "seat_travel_m": m["seat_travel_m"]},
        "achieved": {"stroke_rate_spm": 60.0 / period, "period_s": period,
                     "seat_travel_m": travel, "seat_min_m": float(s.min()),
                     "seat_max_m": float(s.max())},
        "errors_rel": {"period": e_T, "seat_travel": e_x},
        "tolerances_rel": {"period": PERIOD_TOLERANCE_REL, "seat_travel": TRAVEL_TOLERANCE_REL},
        "target_met": bool(abs(e_T) <= PERIOD_TOLERANCE_REL
                           and abs(e_x) <= TRAVEL_TOLERANCE_REL),
        "mean_activation": mean, "nonzero_mean_activation": nonzero,
        "mean_fatigue": {g: float(np.mean([sol.states[f"fatigue_{m}"][:f.n_intervals]
                                            for m in p.muscles if p.channels[m] == g]))
                         for g in MUSCLE_GROUPS} if f"fatigue_{p.muscles[0]}" in sol.states
        else {},
        "mean_activation_all": float(np.mean([a.mean() for a in acts.values()])),
        "max_seat_velocity_m_s": float(np.max(np.abs(sol.states["seat_dot"]))),
        "mean_arm_force_N": float(np.mean(sol.controls["arm_force_N"])),
        "work_per_stroke_J": W,
        "mean_muscle_power_W": W["work_J"] / period,
        "mean_flywheel_drag_power_W": W["drag_work_J"] / period,
    }
