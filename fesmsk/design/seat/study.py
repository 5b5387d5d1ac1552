"""The Jafari 2022 seat study for a set of subjects: grid, refinement, windows, RMS, files.

:func:`study_subject` runs one subject (both methods): the vectorised grid
(:func:`~fesmsk.design.seat.grid.evaluate_anderson_grid`), the continuous refinement of each
grid optimum (:func:`~fesmsk.design.seat.refine.refine_optimum`), the normalised muscle
optimisation functions of each method at its own grid optimum on a fine crank grid, their
stimulation windows (δ̂ > 0.5) and the Method-2-vs-Method-1 RMS error per muscle.
:func:`run_seat_study` maps it over subjects (a process pool of ``workers``) and writes, in
``out_dir``: ``optimum.csv``, ``intervals.csv``, ``rms.csv``, ``refined.csv``,
``best_per_crank.csv``, ``postures.csv`` (joint ranges and constraint margins at each
optimum), ``sensitivity.csv`` (ψ lost along d and l_cr), ``functions.csv``, ``summary.json``
and one ``<subject>.png`` per subject (all atomically). Crank angles are the project's φ
(0 = right crank up, pedalling direction positive; Jafari's q_r = φ + π/2); the left leg's
windows are the right's + π.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from fesmsk.design.seat.constraints import constraint_margins
from fesmsk.design.seat.grid import (GridPsi, GridSpec, evaluate_anderson_grid,
                                     evaluate_model_grid)
from fesmsk.design.seat.muscle_models import AndersonSeatModel, SeatConfig
from fesmsk.design.seat.objective import (muscle_functions, normalised, rms_error_pct,
                                          seat_objective, stimulation_intervals)
from fesmsk.design.seat.refine import Refined, refine_optimum
from fesmsk.design.seat.sensitivity import sensitivity_rows
from fesmsk.design.seat.subjects import SeatSubject
from fesmsk.errors import InputError

OPTIMUM_COLUMNS = ("subject", "method", "l_x_cm", "l_y_cm", "l_cr_cm", "q_tr_rad", "d_cm",
                   "alpha_rad", "q_tr_minus_alpha_rad", "psi", "psi_gap_next_geometry_rel")
SENSITIVITY_COLUMNS = ("subject", "method", "axis", "offset_cm", "psi", "loss_pct", "violates")
INTERVAL_COLUMNS = ("subject", "method", "muscle", "on_rad", "off_rad")
RMS_COLUMNS = ("subject", "muscle", "rms_pct", "rms_same_geometry_pct")


@dataclasses.dataclass
class MethodResult:
    """One subject and method: grid optimum, refinement, normalised functions and windows."""

    method: int
    config: SeatConfig
    psi: float
    refined: Refined | None
    phi: np.ndarray
    delta: dict[str, np.ndarray]        # δ_m(φ) in N·m at the grid optimum
    delta_hat: dict[str, np.ndarray]    # δ_m / max δ_m
    intervals: dict[str, list[tuple[float, float]]]
    best_per_crank: list[dict]
    posture_deg: dict[str, float] = dataclasses.field(default_factory=dict)
    #: relative ψ gap to the best grid point of another geometry (near-ties: docs)
    gap_next_geometry: float = math.nan
    #: ψ lost along d and l_cr (:mod:`fesmsk.design.seat.sensitivity`)
    sensitivity: list[dict] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class SubjectResult:
    """Everything the study reports for one subject."""

    subject: str
    n_candidates: int
    n_feasible: int
    n_q_tr: int
    methods: dict[int, MethodResult]
    rms_pct: dict[str, float]                 # each method at its own optimum (the study's)
    seconds: float
    rms_same_geometry_pct: dict[str, float] = dataclasses.field(default_factory=dict)
    #: method -> % of its ψ lost at the other method's optimum geometry
    cross_loss_pct: dict[int, float] = dataclasses.field(default_factory=dict)


def study_subject(subject: SeatSubject, spec: GridSpec, *, methods=(1, 2), refine: bool = True,
                  n_report: int = 720, threshold: float = 0.5, grid: GridPsi | None = None,
                  progress: bool = False, muscle_model: str = "anderson",
                  muscles=None, sensitivity: bool = True) -> SubjectResult:
    """Grid search (+ refinement), the windows/RMS read-outs and the set-up tolerance
    (ψ lost along d and l_cr, ``sensitivity``) for one subject.

    ``muscle_model`` 'anderson' uses the vectorised grid; any other kind of
    :func:`~fesmsk.design.seat.msk.build_muscle_model` (e.g. 'hill') the generic per-geometry
    loop, with the grid's crank resolution also for refinement and read-outs.
    """
    t0 = time.perf_counter()
    methods = tuple(methods)
    if muscle_model == "anderson":
        model = AndersonSeatModel(subject)
        grid = grid or evaluate_anderson_grid(subject, spec, methods=methods, progress=progress)
        n_refine = max(720, spec.n_crank)
    else:
        from fesmsk.design.seat.msk import build_muscle_model
        model = build_muscle_model(muscle_model, subject, muscles)
        grid = grid or evaluate_model_grid(model, subject, spec, methods=methods,
                                           progress=progress)
        n_refine = n_report = spec.n_crank
    out = {}
    for m in methods:
        lx, ly, lcr, q, psi = grid.optimum(m)
        cfg = SeatConfig(lx, ly, lcr, q)
        ref = (refine_optimum(model, subject, cfg, spec, method=m,
                              n_crank=n_refine) if refine else None)
        phi, delta = muscle_functions(model, cfg, method=m, n_crank=n_report,
                                      cadence_rpm=spec.cadence_rpm)
        dhat = {k: normalised(v) for k, v in delta.items()}
        out[m] = MethodResult(m, cfg, psi, ref, phi, delta, dhat,
                              {k: stimulation_intervals(phi, v, threshold) for k, v in dhat.items()},
                              grid.best_per_crank(m), _posture(subject, spec, cfg, phi),
                              grid.next_geometry_gap(m),
                              sensitivity_rows(model, subject, cfg, spec, method=m,
                                               n_crank=n_refine) if sensitivity else [])
    rms, rms_same, cross = {}, {}, {}
    if 1 in out and 2 in out:
        rms = {k: rms_error_pct(out[1].delta_hat[k], out[2].delta_hat[k])
               for k in out[1].delta_hat}
        # the velocity factor alone: Method 2's functions at Method 1's optimum geometry
        _, d2 = muscle_functions(model, out[1].config, method=2, n_crank=n_report,
                                 cadence_rpm=spec.cadence_rpm)
        rms_same = {k: rms_error_pct(out[1].delta_hat[k], normalised(d2[k])) for k in d2}
        # how much of each method's ψ is lost at the other method's optimum (grid resolution)
        for m, other in ((1, 2), (2, 1)):
            psi_x = seat_objective(model, out[other].config, method=m, n_crank=spec.n_crank,
                                   cadence_rpm=spec.cadence_rpm)
            # ≥ 0 up to rounding: the other optimum is a point of the same grid
            cross[m] = max(0.0, 100.0 * (1.0 - psi_x / out[m].psi)) if out[m].psi > 0 else 0.0
    return SubjectResult(subject.name, grid.feasible.n_candidates, len(grid.feasible),
                         grid.q_tr_rad.size, out, rms, time.perf_counter() - t0, rms_same, cross)


def _posture(subject: SeatSubject, spec: GridSpec, cfg: SeatConfig, phi) -> dict[str, float]:
    """Hip and knee flexion ranges (deg) over the cycle at a geometry and its constraint
    margins (cm or deg; > 0 holds), for the clinician."""
    from fesmsk.ergometers.cycle import leg_kinematics
    k = leg_kinematics(phi, subject.thigh_m, subject.leg_m, cfg.l_cr_m, cfg.l_x_m, cfg.l_y_m,
                       cfg.q_tr_rad)
    out = {"knee_flexion_min_deg": float(np.degrees(k.knee_flexion.min())),
           "knee_flexion_max_deg": float(np.degrees(k.knee_flexion.max())),
           "hip_flexion_min_deg": float(np.degrees(k.hip_flexion.min())),
           "hip_flexion_max_deg": float(np.degrees(k.hip_flexion.max()))}
    margins = constraint_margins(subject, *cfg.scalar()[:3], constraints=spec.constraints,
                                 knee_extension_limit_deg=spec.knee_extension_limit_deg,
                                 knee_flexion_max_deg=spec.knee_flexion_max_deg)
    for name, g in margins.items():
        angle = name.startswith(("active_lobe", "knee_flexion"))
        out[f"{name}_margin_{'deg' if angle else 'cm'}"] = float(
            np.degrees(g) if angle else 100.0 * g)
    return out


def _study_task(args):
    subject, spec, methods, refine, muscle_model, muscles, sensitivity = args
    return study_subject(subject, spec, methods=methods, refine=refine,
                         muscle_model=muscle_model, muscles=muscles, sensitivity=sensitivity)


def run_subjects(subjects: dict[str, SeatSubject], spec: GridSpec, *, methods=(1, 2),
                 refine: bool = True, workers: int = 2, progress: bool = True,
                 muscle_model: str = "anderson", muscles=None,
                 sensitivity: bool = True) -> list[SubjectResult]:
    """:func:`study_subject` for every subject, in a process pool of ``workers`` (1: in-process)."""
    if not subjects:
        raise InputError("subjects", {}, "need at least one subject")
    spec.check()
    workers = int(workers)
    if workers < 1:
        raise InputError("workers", workers, "must be >= 1")
    from fesmsk.design.seat.grid import feasible_set
    for s in subjects.values():          # fail fast, in this process, on an empty feasible set
        feasible_set(s, spec)
    tasks = [(s, spec, tuple(methods), refine, muscle_model, muscles, sensitivity)
             for s in subjects.values()]
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(tasks), desc="seat study", unit="subject", file=sys.stderr)
    results = []
    if workers == 1 or len(tasks) == 1:
        for t in tasks:
            results.append(_study_task(t))
            bar and bar.update(1)
    else:
        from concurrent.futures.process import BrokenProcessPool

        from fesmsk.parallel import TaskRunner     # workers ignore Ctrl-C, die with us
        try:
            with TaskRunner(min(workers, len(tasks))) as runner:
                results = runner.map(_study_task, [(t,) for t in tasks],
                                     on_done=(lambda: bar.update(1)) if bar else None)
        except (OSError, BrokenProcessPool) as exc:   # no usable process pool: run here
            print(f"warning: process pool unavailable ({exc}); running in-process",
                  file=sys.stderr)
            for t in tasks[len(results):]:
                results.append(_study_task(t))
                bar and bar.update(1)
    if bar:
        bar.close()
    return results


def tables(results: list[SubjectResult]) -> dict[str, list[dict]]:
    """The study's tables as lists of row dicts (optimum, intervals, rms, refined, ...)."""
    opt, iv, rms, ref, best, fun, post, sens = [], [], [], [], [], [], [], []
    for r in results:
        for m, mr in r.methods.items():
            lx, ly, lcr, q = mr.config.scalar()
            alpha = math.atan2(ly, lx)
            opt.append({"subject": r.subject, "method": m, "l_x_cm": round(100 * lx, 6),
                        "l_y_cm": round(100 * ly, 6), "l_cr_cm": round(100 * lcr, 6),
                        "q_tr_rad": round(q, 6), "d_cm": round(100 * math.hypot(lx, ly), 6),
                        "alpha_rad": round(alpha, 6),
                        "q_tr_minus_alpha_rad": round(q - alpha, 6), "psi": mr.psi,
                        "psi_gap_next_geometry_rel": mr.gap_next_geometry})
            for row in mr.sensitivity:
                sens.append({"subject": r.subject, "method": m, **row})
            for muscle, wins in mr.intervals.items():
                for on, off in wins:
                    iv.append({"subject": r.subject, "method": m, "muscle": muscle,
                               "on_rad": on, "off_rad": off})
            if mr.refined is not None:
                x = mr.refined.config.scalar()
                ref.append({"subject": r.subject, "method": m, "l_x_cm": 100 * x[0],
                            "l_y_cm": 100 * x[1], "l_cr_cm": 100 * x[2], "q_tr_rad": x[3],
                            "psi": mr.refined.psi, "psi_grid_point": mr.refined.psi_grid,
                            "gain_pct": mr.refined.gain_pct,
                            "active_constraints": " ".join(mr.refined.active),
                            "status": mr.refined.status})
            post.append({"subject": r.subject, "method": m,
                         **{k: round(v, 3) for k, v in mr.posture_deg.items()}})
            for row in mr.best_per_crank:
                best.append({"subject": r.subject, "method": m, **row})
            for i, p in enumerate(mr.phi):
                fun.append({"subject": r.subject, "method": m, "crank_rad": p,
                            **{f"{k}_norm": v[i] for k, v in mr.delta_hat.items()}})
        for muscle, v in r.rms_pct.items():
            rms.append({"subject": r.subject, "muscle": muscle, "rms_pct": v,
                        "rms_same_geometry_pct": r.rms_same_geometry_pct.get(muscle, "")})
    return {"optimum": opt, "intervals": iv, "rms": rms, "refined": ref,
            "best_per_crank": best, "postures": post, "functions": fun, "sensitivity": sens}


def write_results(results: list[SubjectResult], out_dir: str | Path, spec: GridSpec, *,
                  figures: bool = True, meta: dict | None = None) -> dict[str, Path]:
    """Write the tables, summary.json and one figure per subject into ``out_dir``."""
    from fesmsk.io.atomic import write_csv, write_json
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = tables(results)
    cols = {"optimum": OPTIMUM_COLUMNS, "intervals": INTERVAL_COLUMNS, "rms": RMS_COLUMNS,
            "refined": ("subject", "method", "l_x_cm", "l_y_cm", "l_cr_cm", "q_tr_rad", "psi",
                        "psi_grid_point", "gain_pct", "active_constraints", "status"),
            "best_per_crank": ("subject", "method", "l_cr_cm", "l_x_cm", "l_y_cm", "q_tr_rad",
                               "psi"),
            "postures": None, "functions": None, "sensitivity": SENSITIVITY_COLUMNS}
    paths = {}
    for name, rows in t.items():
        if name in ("refined", "sensitivity") and not rows:
            continue
        fn = cols[name] or (list(rows[0].keys()) if rows else ["subject"])
        paths[name] = write_csv(out / f"{name}.csv", rows=rows, fieldnames=fn)
    if figures:
        from fesmsk.design.seat.figures import plot_subject
        for r in results:
            paths[f"figure_{r.subject}"] = plot_subject(r, out / f"{r.subject}.png")
    summary = {
        "grid": dataclasses.asdict(spec),
        "subjects": {r.subject: {"n_candidates": r.n_candidates, "n_feasible": r.n_feasible,
                                 "n_q_tr": r.n_q_tr, "seconds": round(r.seconds, 3),
                                 "psi_loss_at_other_methods_optimum_pct": {
                                     str(k): round(v, 4) for k, v in r.cross_loss_pct.items()}}
                     for r in results},
        "psi_unit": "J per crank revolution, one leg (both legs: 2 psi)",
        "crank_angle": "phi, 0 = right crank up, positive in the pedalling direction; "
                       "Jafari q_r = phi + pi/2; left-leg windows = right + pi",
        "normalisation": "delta_m / max over the cycle, per muscle and method; window where > 0.5",
        "constraints": spec.constraints,
        "rotation_invariance": "psi depends on l_cr, d = hypot(l_x, l_y) and q_tr - alpha "
                               "(alpha = atan2(l_y, l_x)) only; l_x, l_y separately are fixed "
                               "by the constraints, the grid and the crank sampling",
        "tie_break": "largest psi on the crank samples; exact ties: first in (l_cr, l_x, l_y, "
                     "q_tr) ascending order",
        **(meta or {}),
    }
    paths["summary"] = write_json(out / "summary.json", summary)
    return paths


def run_seat_study(subjects: dict[str, SeatSubject], spec: GridSpec, out_dir: str | Path, *,
                   methods=(1, 2), refine: bool = True, workers: int = 2, figures: bool = True,
                   progress: bool = True, meta: dict | None = None,
                   muscle_model: str = "anderson", muscles=None, sensitivity: bool = True):
    """Run the study for ``subjects`` and write its files; returns (results, paths, seconds)."""
    t0 = time.perf_counter()
    results = run_subjects(subjects, spec, methods=methods, refine=refine, workers=workers,
                           progress=progress, muscle_model=muscle_model, muscles=muscles,
                           sensitivity=sensitivity)
    meta = {"muscle_model": muscle_model, **({"muscles": list(muscles)} if muscles else {}),
            **(meta or {})}
    wall = time.perf_counter() - t0
    paths = write_results(results, out_dir, spec, figures=figures,
                          meta={"wall_seconds_compute": round(wall, 3), **(meta or {})})
    return results, paths, time.perf_counter() - t0


def format_tables(results: list[SubjectResult]) -> str:
    """Plain-text optimum / refined / intervals / RMS tables for the terminal and docs."""
    lines = ["subject method  l_x_cm  l_y_cm  l_cr_cm  q_tr_rad      psi_J |  refined: l_x_cm  "
             "l_y_cm  l_cr_cm  q_tr_rad      psi_J  gain_%"]
    for r in results:
        for m, mr in r.methods.items():
            lx, ly, lcr, q = mr.config.scalar()
            s = (f"{r.subject:>7} {m:>6} {100 * lx:7.1f} {100 * ly:7.1f} {100 * lcr:8.1f} "
                 f"{q:9.2f} {mr.psi:9.2f} |")
            if mr.refined is not None:
                x = mr.refined.config.scalar()
                s += (f"          {100 * x[0]:7.2f} {100 * x[1]:7.2f} {100 * x[2]:8.2f} "
                      f"{x[3]:9.3f} {mr.refined.psi:10.2f} {mr.refined.gain_pct:7.2f}")
            lines.append(s)
    lines.append("")
    lines.append("subject method muscle  windows (on-off, deg of crank angle phi)")
    for r in results:
        for m, mr in r.methods.items():
            for muscle, wins in mr.intervals.items():
                w = ", ".join(f"{math.degrees(a):.1f}-{math.degrees(b):.1f}" for a, b in wins)
                lines.append(f"{r.subject:>7} {m:>6} {muscle:>6}  {w or '(none)'}")
    if any(r.rms_pct for r in results):
        lines.append("")
        muscles = list(results[0].rms_pct)
        lines.append("subject " + " ".join(f"{m:>8}" for m in muscles)
                     + "   (RMS %, M2 vs M1, each at its optimum | both at M1's optimum)")
        for r in results:
            lines.append(f"{r.subject:>7} " + " ".join(f"{r.rms_pct[m]:8.2f}" for m in muscles)
                         + " | " + " ".join(f"{r.rms_same_geometry_pct.get(m, math.nan):8.2f}"
                                            for m in muscles))
    if any(r.cross_loss_pct for r in results):
        lines.append("")
        lines.append("subject  psi loss (%) of method 1 at M2's optimum, of method 2 at M1's")
        for r in results:
            lines.append(f"{r.subject:>7}  {r.cross_loss_pct.get(1, math.nan):8.3f} "
                         f"{r.cross_loss_pct.get(2, math.nan):8.3f}")
    return "\n".join(lines)
