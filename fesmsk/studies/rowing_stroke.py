"""The rowing-stroke study around the OCP of :mod:`fesmsk.ocp.predictive.rowing`: the OCP's
plant (softened contact elements), the forward-simulated guesses, the solve with a guess and
the forward replay of the optimum. Plant building and simulation live here, not in ``ocp/``
(which only formulates, transcribes and solves: docs/architecture.md).

The default guess (``tracking``) is a forward simulation of fesmsk's PD tracking law of s_ref
(:class:`fesmsk.control.rowing_laws.SeatTrackingLaw`, every muscle pulsed at every interval as
in the OCP, no arm pull) run for :data:`GUESS_PERIODS` = 3 strokes from s_ref(0) with straight
arms (:func:`_state_at_seat`); its third stroke, sampled at the pulse instants, is the guess.
``fsc`` (:func:`simulation_guess`: the constant-activation FSC paced at the target rate, its
last stroke time-scaled onto the nodes) is the benchmark's baseline (IPOPT starts at a primal
infeasibility of 121 instead of 3.7 and takes 251 iterations instead of 23).
"""

from __future__ import annotations

import math  # noqa: F401

import numpy as np

from fesmsk.errors import InputError
from fesmsk.ocp.predictive.rowing import (MUSCLE_GROUPS, PERIOD_TOLERANCE_REL,  # noqa: F401
                                          ROWING_WEIGHTS, TRAVEL_TOLERANCE_REL, WORK,
                                          StrokeResult, seat_reference, stroke_metrics)
from fesmsk.ocp.predictive.rowing import build_stroke_problem as _formulate
from fesmsk.ocp.predictive.rowing import solve_stroke as _solve

__all__ = ["OCP_SMOOTHING", "ocp_spec_kwargs", "stroke_ocp_plant", "simulation_guess",
           "tracking_guess", "stroke_guess", "build_stroke_problem", "solve_stroke",
           "replay_stroke", "replay_pulses", "GUESS_KINDS"]

#: OCP-only softening of the ergometer's contact elements (fesmsk.ocp.predictive.rowing)
OCP_SMOOTHING = {"stop_stiffness_N_per_m2": 2e6, "clutch_gain_Nms": 0.1,
                 "clutch_smoothing_rad_s": 2.0}
#: constant activations of the FSC guess simulation, tried in order until it completes two
#: strokes
GUESS_ACTIVATIONS = (0.5, 0.75)
#: strokes the tracking guess simulates; the last one is the guess (the second is not yet
#: periodic: 133 instead of 23 iterations)
GUESS_PERIODS = 3
GUESS_KINDS = ("tracking", "fsc")


def ocp_spec_kwargs(smoothing: dict | None = None) -> dict:
    """``RowingPlantSpec`` keyword arguments of the OCP's softened contact elements
    (:data:`OCP_SMOOTHING` updated by ``smoothing``); pass them to
    :func:`fesmsk.studies.rowing.rowing_plant`."""
    from fesmsk.ergometers.rowing_drivetrain import (ArmLink, ChainFlywheel,  # noqa: PLC0415
                                                     RailStops)

    sm = dict(OCP_SMOOTHING)
    for k, v in (smoothing or {}).items():
        if k not in sm:
            raise InputError("smoothing", k, f"keys: {', '.join(sm)}")
        sm[k] = float(v)
    k = sm["stop_stiffness_N_per_m2"]
    return {"stops": RailStops(k), "handle_stops": RailStops(k),
            "arm": ArmLink(stop_stiffness_N_per_m2=k),
            "chain": ChainFlywheel(clutch_gain_Nms=sm["clutch_gain_Nms"],
                                   clutch_smoothing_rad_s=sm["clutch_smoothing_rad_s"])}


def stroke_ocp_plant(subject, preset: str = "ramos2017_rowing", fes_strength: float = 1.0,
                     smoothing: dict | None = None, **spec_kwargs):
    """The compiled rowing plant of the stroke OCP: :func:`fesmsk.studies.rowing.rowing_plant`
    with the softened contact elements of :func:`ocp_spec_kwargs`."""
    from fesmsk.studies.rowing import rowing_plant  # noqa: PLC0415

    return rowing_plant(subject, preset=preset, fes_strength=fes_strength,
                        **{**ocp_spec_kwargs(smoothing), **spec_kwargs})

def simulation_guess(plant, stroke_rate_spm: float, n_intervals: int, activation: float = 0.5,
                     strokes: int = 4):
    """(X (N+1, nx), P (N, n_controls)) from a forward simulation of the paced FSC: its last
    complete stroke (Drive start to Drive start), time-scaled onto N pulse intervals."""
    from fesmsk.studies.rowing import rowing_program, run_rowing  # noqa: PLC0415

    T = 60.0 / stroke_rate_spm
    prog = rowing_program(plant, "constant", activation=activation,
                          stroke_rate_spm=stroke_rate_spm)
    traj = run_rowing(plant, prog, strokes * T + 1.0, output_dt_s=0.005)
    starts = prog.fsm.drive_starts_s
    if len(starts) < 2:
        raise InputError("guess", len(starts), "the forward simulation completed fewer than "
                         "two strokes; raise the activation")
    t0, t1 = starts[-2], starts[-1]
    tn = t0 + (t1 - t0) * np.arange(n_intervals + 1) / n_intervals
    X = np.column_stack([np.interp(tn, traj.t_s, traj.states[n]) for n in plant.state_names])
    for n in WORK:
        i = plant.state_index(n)
        X[:, i] -= X[0, i]
    pl = traj.pulses
    tk = tn[:-1]
    rho = plant.controls_of_widths(pl.width_s)
    P = np.column_stack([np.interp(tk, pl.t_s, rho[:, j]) for j in range(len(plant.muscles))])
    log = prog.log_arrays()
    arm = np.interp(tk, log["t_s"], log["arm_force_N"])
    return X, np.column_stack([P, arm])


def _state_at_seat(plant, seat_m: float) -> np.ndarray:
    """The plant's rest state moved to seat position ``seat_m``, the handle where the arms are
    straight (shoulder–handle distance = arm reach), so that nothing starts in a stop."""
    from scipy.optimize import brentq  # noqa: PLC0415

    x = np.array(plant.rest_state, float)
    x[plant.state_index("seat")] = seat_m
    reach = plant.constants["arm_reach_m"]
    d = plant.functions["shoulder_handle_m"]
    i_h = plant.state_index("handle")
    grid = np.linspace(0.0, 2.5, 251)        # d falls as the handle comes back to the chest
    r = np.array(d.map(grid.size)(np.full(grid.size, seat_m), grid)).ravel() - reach
    if r[0] < 0.0 or not np.any(r < 0.0):   # the arms reach the front stop: keep the rest handle
        return x
    j = int(np.argmax(r < 0.0))
    x[i_h] = brentq(lambda xh: float(d(seat_m, xh)) - reach, grid[j - 1], grid[j], xtol=1e-9)
    return x


def tracking_guess(plant, n_intervals: int, catch_m: float, travel_m: float,
                   frequency_hz: float = 50.0, periods: int = GUESS_PERIODS, **law_kwargs):
    """(X (N+1, nx), P (N, n_controls)) from a forward simulation of the PD seat-tracking law
    (:class:`~fesmsk.control.rowing_laws.SeatTrackingLaw`, ``law_kwargs`` its gains) on
    ``plant``: its last of ``periods`` strokes of N/f seconds, states at the N+1 pulse instants
    and the pulse amplitudes ρ of every muscle at each (the Ding-linear stimulator pulses every
    muscle, width p_d0 for a zero intensity, as the OCP does); no arm pull."""
    from fesmsk.control.rowing_laws import SeatTrackingLaw  # noqa: PLC0415
    from fesmsk.control.rowing_loop import ArmPullProfile, RowingClosedLoop  # noqa: PLC0415
    from fesmsk.control.rowing_stroke import thresholds_of_plant  # noqa: PLC0415
    from fesmsk.control.stimulator import DingLinearStimulator  # noqa: PLC0415
    from fesmsk.studies.rowing import run_rowing  # noqa: PLC0415

    h = 1.0 / frequency_hz
    T = n_intervals * h
    if int(periods) < 1:
        raise InputError("periods", periods, "must be >= 1")
    law = SeatTrackingLaw(T, catch_m, travel_m, ts_s=h, **law_kwargs)
    prog = RowingClosedLoop(plant, law, DingLinearStimulator(frequency_hz=frequency_hz),
                            thresholds_of_plant(plant), arm=ArmPullProfile(peak_force_N=0.0))
    traj = run_rowing(plant, prog, int(periods) * T + 0.5 * h, output_dt_s=h,
                      initial_state=_state_at_seat(plant, catch_m))
    t_start = (int(periods) - 1) * T
    tn = t_start + h * np.arange(n_intervals + 1)
    X = np.column_stack([np.interp(tn, traj.t_s, traj.states[n]) for n in plant.state_names])
    for n in WORK:
        i = plant.state_index(n)
        X[:, i] -= X[0, i]
    pl = traj.pulses
    rho = plant.controls_of_widths(pl.width_s)
    k = np.searchsorted(pl.t_s, tn[:-1] - 1e-9)          # the pulse at each node
    if k.size and k[-1] >= pl.t_s.size:
        raise InputError("guess", pl.t_s.size, "the tracking simulation ended early")
    P = np.column_stack([rho[k], np.zeros(n_intervals)])
    _periodic_fatigue(plant, X, P)
    return X, P


def _periodic_fatigue(plant, X, P) -> None:
    """Set the guess's fatigue states (if any) to the stroke's periodic level: with the mean
    drive ū = mean(A/A_ref) over the stroke, eq. 4.2's balance (1 − f) ū/T_f = f/T_r gives
    f* = ū T_r / (ū T_r + T_f) (three simulated strokes are far from it: T_f = 30 s)."""
    fat = getattr(plant.spec, "fatigue", None)
    if fat is None:
        return
    nm = len(plant.muscles)
    N = P.shape[0]
    A = np.array(plant.input.map(N)(X[:N].T, P.T))[:nm]
    u = (A / np.asarray(plant.input_scale[:nm], float)[:, None]).mean(axis=1)
    for i, m in enumerate(plant.muscles):
        ub = u[i] * fat.t_recovery_s
        X[:, plant.state_index(f"fatigue_{m}")] = ub / (ub + fat.t_fatigue_s)

def replay_stroke(plant, f, sol, strokes: int = 2, max_step_s: float = 5e-4):
    """The optimum replayed by fesmsk's forward simulator (:func:`fesmsk.sim.simulate`, RK4
    ≤ ``max_step_s`` between pulses, calcium from zero): the optimal pulse widths p(ρ) of
    every interval, repeated ``strokes`` times, every muscle pulsed at every interval, the
    arm force held per interval, from the optimum's x(0). Returns the Trajectory sampled at
    the pulse instants."""
    nm = len(plant.muscles)
    return replay_pulses(plant, plant.widths_of_controls(sol.U[:, :nm]), sol.U[:, nm:],
                         sol.X[0], f.interval_s, f.meta["frequency_hz"], strokes, max_step_s)


def replay_pulses(plant, widths_s, arm_N, x0, interval_s: float, frequency_hz: float,
                  strokes: int = 2, max_step_s: float = 5e-4):
    """One stroke's pulse widths ``widths_s`` (N, n_muscles) and arm force ``arm_N`` (N, 1),
    one row per interval of ``interval_s``, repeated ``strokes`` times on ``plant`` from the
    state ``x0`` (:func:`replay_stroke`; the optimum's pulses on drawn subjects,
    :mod:`fesmsk.studies.stroke_uncertainty`). Returns the Trajectory at the pulse instants."""
    from fesmsk.control.stimulation import PulseInputReplay  # noqa: PLC0415
    from fesmsk.sim import SimulationOptions, simulate  # noqa: PLC0415

    n = int(strokes)
    if n < 1:
        raise InputError("strokes", strokes, "must be >= 1")
    widths, arm = np.asarray(widths_s, float), np.asarray(arm_N, float)
    N, h = widths.shape[0], float(interval_s)
    prog = PulseInputReplay(h * np.arange(n * N), np.tile(widths, (n, 1)),
                            np.tile(arm, (n, 1)), ts_s=h)
    opts = SimulationOptions(duration_s=n * N * h, frequency_hz=frequency_hz,
                             initial_q=None, initial_state=tuple(np.asarray(x0, float)),
                             max_step_s=max_step_s, output_dt_s=h)
    return simulate(plant, prog, opts)


def stroke_guess(kind: str = "tracking"):
    """The guess callable of :func:`fesmsk.ocp.predictive.rowing.build_stroke_problem` for
    ``kind`` ('tracking' or 'fsc'); (X, P) arrays pass through."""
    if not isinstance(kind, str):
        return kind
    from fesmsk.errors import check_choice  # noqa: PLC0415
    check_choice("guess", kind, GUESS_KINDS)
    if kind == "tracking":
        return lambda plant, n, s0, travel, f_hz, spm: tracking_guess(plant, n, s0, travel, f_hz)

    def fsc(plant, n, s0, travel, f_hz, spm):
        for k, act in enumerate(GUESS_ACTIVATIONS):   # a heavier subject may stall at 0.5
            try:
                return simulation_guess(plant, spm, n, activation=act)
            except InputError:
                if k == len(GUESS_ACTIVATIONS) - 1:
                    raise
    return fsc


def build_stroke_problem(plant, stroke_rate_spm: float = 20.0, seat_travel_m: float = 0.30, *,
                         guess="tracking", **kwargs):
    """:func:`fesmsk.ocp.predictive.rowing.build_stroke_problem` with a simulated guess
    (``guess``: 'tracking', 'fsc' or (X, P) arrays)."""
    return _formulate(plant, stroke_rate_spm, seat_travel_m, guess=stroke_guess(guess),
                      **kwargs)


def solve_stroke(plant, stroke_rate_spm: float = 24.0, seat_travel_m: float = 0.30, *,
                 guess="tracking", **kwargs) -> StrokeResult:
    """Build (with a simulated guess) and solve the periodic stroke; a failed IPOPT solve
    raises :class:`fesmsk.errors.SolverError` with IPOPT's status."""
    return _solve(plant, stroke_rate_spm, seat_travel_m, guess=stroke_guess(guess), **kwargs)
