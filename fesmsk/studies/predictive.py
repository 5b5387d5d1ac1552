"""Predictive FES-cycling study: plant → forward-simulated guess → OCP, direct or receding horizon.

The composition the CLI (``fesmsk optimise``) and the benchmarks run, kept out of both the
simulator and the OCP so that neither imports the other (DESIGN.md):

1. **Guess** (:func:`window_guess`): a pulse-synchronous forward simulation
   (:func:`fesmsk.sim.pulse_rollout`) of the same plant under Rothe 2001's stimulation
   windows (left = right + π, delay compensation) with a PI cadence loop on the target —
   what a clinician would start from — gives states at every node and widths per interval.
2. **Direct** solve of the whole horizon (:func:`fesmsk.ocp.predictive.solve`) from that guess.
3. **Receding horizon** (cocofest's approach for long horizons): windows of ``window_s``
   (default 1 s) advanced by ``shift_s`` (default 0.5 s); each window starts from the state
   its predecessor reached at the shift (forces and calcium continued), keeps its first
   ``shift_s`` (the last window keeps all). Chosen automatically for horizons above
   :data:`DIRECT_MAX_S` (``mode='auto'``), and as a fallback when a direct solve fails. (A
   direct NLP's iterations hardly grow with the horizon — 30 at 1 s, 34 at 3 s, 51 at
   10 s — so one NLP beats 1 s windows up to 10 s: 15 s against 24 s wall on this machine.)

A failed solve raises :class:`fesmsk.errors.SolverError` with IPOPT's status; nothing is
returned that did not converge.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from fesmsk.errors import InputError, SolverError, check_choice, check_range

__all__ = ["PredictiveResult", "optimise_cycling", "window_guess", "window_controller",
           "DIRECT_MAX_S"]

#: longest horizon solved in one NLP by ``mode='auto'`` (s)
DIRECT_MAX_S = 10.0


@dataclass(frozen=True)
class PredictiveResult:
    """An optimal stimulation pattern and how it was obtained."""

    formulation: object          # the whole-horizon Formulation (reports)
    solution: object             # Solution on the whole horizon's nodes
    mode: str                    # 'direct' or 'receding'
    windows: tuple               # per solved window: {t0_s, t1_s, status, iterations, ...}
    guess_s: float
    build_s: float               # NLP construction, summed over windows
    solve_s: float               # IPOPT, summed over windows
    notes: tuple = ()

    @property
    def iterations(self) -> int:
        return int(sum(w["iterations"] for w in self.windows))


def window_controller(plant, target_rad_s: float, frequency_hz: float,
                      max_pulse_width_s: float = 600e-6, delay_s: float = 0.2):
    """Rothe 2001 windows of the plant's channels + Ramos 2017 QHG-PI gains with braking
    (gain 0.59, every channel), sampled at the pulses, u = 1 at ``max_pulse_width_s``."""
    from fesmsk.control.build import closed_loop, rothe_windows  # noqa: PLC0415
    from fesmsk.control.laws import PIDLaw  # noqa: PLC0415
    from fesmsk.control.pid import RAMOS2017_GAINS  # noqa: PLC0415
    from fesmsk.control.stimulator import Stimulator  # noqa: PLC0415

    pw_us = 1e6 * max_pulse_width_s
    law = PIDLaw(RAMOS2017_GAINS["qhg-pi"], 1.0 / frequency_hz, braking=True)
    return closed_loop(plant, law, rothe_windows(plant, delay_s), target_rad_s,
                       braking_gain=0.59,
                       stimulator=Stimulator(pw_us, pw_us / 100.0, frequency_hz))


def initial_state(formulation) -> np.ndarray:
    """x(0) of a formulation: its fixed initial values over the first guessed node."""
    f = formulation
    x0 = f.x_guess[0].copy()
    for name, v in f.initial.items():
        x0[f.plant.state_index(name)] = v
    return x0


def window_guess(formulation, x0=None):
    """(X, P) of a window-controlled pulse rollout on ``formulation``'s grid and data."""
    from fesmsk.sim.pulse_rollout import pulse_rollout  # noqa: PLC0415

    f = formulation
    p = f.plant
    x0 = initial_state(f) if x0 is None else x0
    lo, hi = (1e-6 * v for v in f.meta["pulse_width_bounds_us"])
    ctl = window_controller(p, f.meta["cadence_rad_s"], f.meta["frequency_hz"],
                            max_pulse_width_s=min(600e-6, hi))
    X, W = pulse_rollout(p, ctl, x0, f.n_intervals, f.meta["frequency_hz"], (lo, hi),
                         f.interval_data)
    return X, np.clip(p.controls_of_widths(W), f.u_lower, f.u_upper)


def _solve_window(plant, n, method, max_iter, progress, guess_x0=None, codegen=None,
                  **problem):
    from fesmsk.ocp.predictive import build_problem, solve, with_guess  # noqa: PLC0415

    t0 = time.perf_counter()
    f = build_problem(plant, n, **problem)
    X, P = window_guess(f, guess_x0)
    if problem.get("periodic") is not None:
        X[-1] = X[0]            # a periodic guess needs no more than the right end state
    f = with_guess(f, X, P)
    tg = time.perf_counter() - t0
    sol = solve(f, method, progress=progress, max_iter=max_iter, codegen=codegen)
    return f, sol, tg


def optimise_cycling(plant, duration_s: float, *, cadence_rad_s: float = 4.4,
                     power_W: float = 20.0, frequency_hz: float = 35.0,
                     power_weight: float = 0.0, power_mode: str = "cost",
                     periodic: str | None = None, initial_cadence_rad_s: float | None = None,
                     weights: dict | None = None, method=None, mode: str = "auto",
                     window_s: float = 1.0, shift_s: float = 0.5, max_iter: int = 1000,
                     progress: bool = False, codegen: str | None = None) -> PredictiveResult:
    """Optimal pulse widths of ``plant`` over ``duration_s`` (see module docstring).

    ``periodic`` problems are solved directly (a receding horizon has no periodic
    counterpart). ``mode``: 'auto' | 'direct' | 'receding'. ``codegen``: the
    :mod:`fesmsk.codegen` mode (None = ``auto``).
    """
    from fesmsk.ocp.predictive import DirectCollocation  # noqa: PLC0415

    check_choice("mode", mode, ("auto", "direct", "receding"))
    T = check_range("duration_s", duration_s, 0.01, 120.0, "s")
    f_hz = check_range("frequency_hz", frequency_hz, 1.0, 100.0, "Hz")
    n = max(1, int(round(T * f_hz)))
    method = DirectCollocation() if method is None else method
    problem = dict(cadence_rad_s=cadence_rad_s, power_W=power_W, frequency_hz=f_hz,
                   power_weight=power_weight, power_mode=power_mode, weights=weights,
                   initial_cadence_rad_s=initial_cadence_rad_s)
    if periodic is not None and mode == "receding":
        raise InputError("mode", mode, "a periodic problem is solved directly")
    direct = mode == "direct" or periodic is not None or (mode == "auto" and T <= DIRECT_MAX_S)
    notes = []
    if direct:
        try:
            f, sol, tg = _solve_window(plant, n, method, max_iter, progress, periodic=periodic,
                                       codegen=codegen, **problem)
            return PredictiveResult(f, sol, "direct", (_window_info(0.0, T, sol),), tg,
                                    sol.build_time_s, sol.wall_time_s - sol.build_time_s)
        except SolverError as exc:
            if mode == "direct" or periodic is not None or T <= window_s:
                raise
            notes.append(f"direct solve failed ({exc.status}); receding horizon used")
    return _receding(plant, n, f_hz, method, max_iter, progress, window_s, shift_s, problem,
                     tuple(notes), codegen)


def _window_info(t0, t1, sol):
    return {"t0_s": float(t0), "t1_s": float(t1), "status": sol.status,
            "iterations": int(sol.iterations), "build_s": float(sol.build_time_s),
            "wall_s": float(sol.wall_time_s)}


def _receding(plant, n, f_hz, method, max_iter, progress, window_s, shift_s, problem, notes,
              codegen=None):
    from fesmsk.ocp.predictive import build_problem  # noqa: PLC0415
    from fesmsk.ocp.predictive.solve import Solution, node_outputs  # noqa: PLC0415

    check_range("window_s", window_s, 0.1, 10.0, "s")
    check_range("shift_s", shift_s, 0.05, window_s, "s")
    nw, ns = max(1, int(round(window_s * f_hz))), max(1, int(round(shift_s * f_hz)))
    period = 1.0 / f_hz
    full = build_problem(plant, n, **problem)            # the whole horizon, for reports
    D = full.interval_data
    x = initial_state(full)
    Xs, Ps, infos = [x[None, :]], [], []
    tg_total = tb = ts = 0.0
    k = 0
    while k < n:
        m = min(nw, n - k)
        last = k + m >= n
        keep = m if last else min(ns, m)
        prob = dict(problem, initial_crank_rad=float(x[plant.state_index("crank")]),
                    initial_cadence_rad_s=float(x[plant.state_index("crank_dot")]),
                    initial_forces_N=[float(x[plant.state_index(f"F_{mu}")])
                                      for mu in plant.muscles],
                    calcium_data=D[k:k + m])
        f, sol, tg = _solve_window(plant, m, method, max_iter, progress, guess_x0=x,
                                   codegen=codegen, **prob)
        tg_total += tg
        tb += sol.build_time_s
        ts += sol.wall_time_s - sol.build_time_s
        X = sol.X.copy()
        works = [plant.state_index(w) for w in ("work_J", "viscous_work_J")]
        X[:, works] += Xs[-1][-1, works]
        infos.append(_window_info(k * period, (k + m) * period, sol))
        Xs.append(X[1:keep + 1])
        Ps.append(sol.U[:keep])
        x = X[keep].copy()
        x[works] = 0.0
        k += keep
    X = np.vstack(Xs)
    P = np.vstack(Ps)
    sol = Solution(
        t_s=full.t_nodes, states={nm: X[:, i] for i, nm in enumerate(plant.state_names)},
        controls={nm: P[:, i] for i, nm in enumerate(plant.control_names)},
        outputs=node_outputs(full, X, P), cost_terms={}, objective=math.nan,
        status=_worst_status(infos), iterations=int(sum(i["iterations"] for i in infos)),
        wall_time_s=tb + ts, method=f"receding horizon ({nw} of {n} intervals, shift {ns}): "
        f"{method.label()}", build_time_s=tb, X=X, U=P)
    full = dataclasses.replace(full, x_guess=X, u_guess=P)
    return PredictiveResult(full, sol, "receding", tuple(infos), tg_total, tb, ts,
                            notes + (f"receding horizon: {len(infos)} windows of "
                                     f"{nw * period:g} s advanced by {ns * period:g} s",))


def _worst_status(infos) -> str:
    st = [i["status"] for i in infos]
    return "Solved_To_Acceptable_Level" if "Solved_To_Acceptable_Level" in st else st[0]


@dataclass
class PredictiveStudyResult:
    """A solved :class:`~fesmsk.studies.specs.PredictiveStudy`: spec, plant, result, subject."""

    spec: object
    plant: object
    result: PredictiveResult
    subject: dict
    codegen_used: str = "off"
    uncertainty: dict | None = None      # propagate_pattern's result (draws)
    robust: dict | None = None           # robust_pattern's result (scenario OCP)
    linearised: dict | None = None       # linearised_pattern's block (delta method)

    def summary(self) -> dict:
        from fesmsk.ocp.predictive.report import summary  # noqa: PLC0415
        summ = summary(self.result.formulation, self.result)
        summ["subject"] = self.subject
        summ["codegen"] = {"option": self.spec.codegen, "used": self.codegen_used}
        if self.uncertainty:
            summ["uncertainty"] = self.uncertainty["summary"]
        if self.robust:
            summ["robust"] = self.robust["summary"]
        if self.linearised:
            summ["uncertainty_linearised"] = self.linearised
        return summ

    def write(self, out):
        """controls.csv, trajectory.csv, motion.mot, controls.sto, activations.sto,
        optimal.png, summary.json and spec.json into folder ``out``."""
        from pathlib import Path  # noqa: PLC0415

        import numpy as np  # noqa: PLC0415

        from fesmsk.io.atomic import write_csv, write_json  # noqa: PLC0415
        from fesmsk.io.opensim import muscle_paths, write_mot, write_sto  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.ocp.predictive.report import plot, tables  # noqa: PLC0415

        out, plant = Path(out), self.plant
        f, sol = self.result.formulation, self.result.solution
        controls, traj = tables(f, sol)
        write_csv(out / "controls.csv", columns=controls)
        write_csv(out / "trajectory.csv", columns=traj)
        ang = sol.outputs["joint_angles_rad"]
        cols = {"crank": sol.states["crank"]}
        cols.update({n: ang[:, j] for j, n in enumerate(plant.joint_names)})
        cols.update({n: 0.0 * sol.t_s + v for n, v in plant.locked_joints.items()})
        write_mot(out / "motion.mot", sol.t_s, cols, angular=list(cols), name="fesmsk_optimise")
        write_sto(out / "controls.sto", sol.t_s[:-1],
                  dict(zip(muscle_paths(plant.muscles), sol.U.T)),
                  name="fesmsk_optimise_controls")
        write_sto(out / "activations.sto", sol.t_s,
                  dict(zip(muscle_paths(plant.muscles, "/activation"),
                           np.asarray(sol.outputs["activation"]).T)),
                  name="fesmsk_optimise_activations")
        plot(f, sol, out / "optimal.png")
        if self.robust:
            t, w, _ = self.robust["pattern"]
            write_csv(out / "robust_controls.csv", columns={
                "time_s": t, **{f"{m}_pulse_width_us": 1e6 * w[:, j]
                                for j, m in enumerate(plant.muscles)}})
        if self.uncertainty:
            write_csv(out / "uncertainty_draws.csv",
                      [{"draw": i, **d} for i, d in enumerate(self.uncertainty["draws"])])
        write_json(out / "summary.json", self.summary())
        write_spec(out / SPEC_FILE, self.spec)
        return out


def run_predictive_study(study, progress: bool = False) -> PredictiveStudyResult:
    """Build the plant of ``study`` and solve its OCP (:func:`optimise_cycling`)."""
    from fesmsk.ocp.predictive import MultipleShooting  # noqa: PLC0415
    from fesmsk.studies.cycling_run import build_cycle_plant  # noqa: PLC0415

    plant, subj = build_cycle_plant(study.subject, study.ergometer, study.muscles)
    from fesmsk.ocp.predictive import DirectCollocation  # noqa: PLC0415
    method = DirectCollocation() if study.method == "collocation" else MultipleShooting()
    res = optimise_cycling(plant, study.duration_s, cadence_rad_s=study.cadence_rad_s,
                           power_W=study.power_W, frequency_hz=study.frequency_hz,
                           power_weight=study.power_weight, periodic=study.periodic,
                           initial_cadence_rad_s=study.initial_cadence_rad_s, method=method,
                           mode=study.mode, max_iter=study.max_iter, progress=progress,
                           codegen=study.codegen)
    from fesmsk.codegen import codegen_mode  # noqa: PLC0415
    return PredictiveStudyResult(study, plant, res, subj, codegen_mode(study.codegen))
