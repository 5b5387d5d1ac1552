"""Identification uncertainty carried into a prediction: draws of an identified subject.

An identified subject (``params.json``) carries, per muscle group, the joint covariance Σ of
τ1, τ2, K_m and the a(θ) polynomial coefficients (``muscles.<g>.covariance``,
:func:`fesmsk.ocp.identification.steps.joint_covariance`). :func:`draw_subjects` draws N
subjects from N(θ̂, Σ) — each an :class:`~fesmsk.studies.specs.IdentifiedSubject` whose
estimates are replaced, so a draw of a study is the study's spec with its subject replaced
(``dataclasses.replace``) and runs on the process pool or a Dask cluster like any spec.

Sampling: with D = diag(√Σ_ii) and the correlation matrix D⁻¹ Σ D⁻¹ = U diag(λ) Uᵀ (λ clipped
at 0: positive semi-definite up to the round-off of the polynomial's large coefficients),
θ = θ̂ + D U √λ z, z ~ N(0, I), from the seed; τ1, τ2,
K_m are redrawn until inside the ranges params.json accepts (τ ≥ 0.1 ms, K_m ≥ 1e-6: a
truncated normal; the number redrawn is reported). A
subject whose Σ is zero draws itself exactly (``tests/test_uncertainty.py``).

:func:`propagate_cycling` runs the draws of a :class:`~fesmsk.studies.specs.CyclingRun` and
summarises them (:func:`band`, :func:`interval`): the 2.5 / 50 / 97.5 % band of the cadence
trace, and per metric the median and 95 % interval and the probability that the run meets
its target (the fraction of draws whose every metric window is within the run's tolerance).
What is *not* propagated: anthropometry, moment arms, the passive model, the fixed Ding
constants (R0, τc, p_d0, p_dt), delay and drift (docs/uncertainty.md).
"""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np

from fesmsk.errors import InputError, check_range

__all__ = ["draw_subjects", "propagate_cycling", "propagate_rowing", "band", "interval",
           "QUANTILES", "POSITIVE"]

#: the band's quantiles (2.5, 50, 97.5 %)
QUANTILES = (0.025, 0.5, 0.975)
#: parameters drawn from the normal truncated to the ranges params.json accepts
#: (:func:`fesmsk.plants.identified.check_identification`)
POSITIVE = {"tau1_s": (1e-4, 1.0), "tau2_s": (1e-4, 1.0), "km": (1e-6, 10.0)}
#: redraws allowed per draw before a non-positive τ or K_m is an error
MAX_REDRAWS = 1000


def _parameters(rec) -> tuple[list, np.ndarray, np.ndarray]:
    cov = rec.get("covariance")
    if not cov:
        raise InputError("covariance", None, "params.json has no joint covariance: "
                         "identify the subject again with this fesmsk version")
    names = list(cov["names"])
    S = np.asarray(cov["matrix"], float)
    if S.shape != (len(names), len(names)) or not np.all(np.isfinite(S)):
        raise InputError("covariance.matrix", S.shape, f"a finite {len(names)} x {len(names)} "
                         "matrix")
    poly = rec["a_theta"]["poly_N_per_s"]
    mean = []
    for n in names:
        if n.startswith("a_theta_poly_"):
            mean.append(float(poly[int(n.rsplit("_", 1)[1])]))
        else:
            mean.append(float(rec["parameters"][n]["estimate"]))
    return names, np.asarray(mean), 0.5 * (S + S.T)


def draw_subjects(identified, n: int, seed: int = 0) -> tuple[list, dict]:
    """(N drawn :class:`IdentifiedSubject`, report) of ``identified`` (module docstring).

    The report says how many draws were redrawn for a non-positive τ1, τ2 or K_m."""
    from fesmsk.studies.specs import IdentifiedSubject  # noqa: PLC0415

    n = int(check_range("uncertainty draws", n, 1, 100000))
    rng = np.random.default_rng(int(seed))
    doc0 = identified.document
    plans = {}
    for g, rec in doc0["muscles"].items():
        names, mean, S = _parameters(rec)
        # factor the correlation matrix, not Σ: the polynomial's variances (~1e12) and τ's
        # (~1e-8) in one eigen-decomposition leave round-off of the size of τ's variance
        d = np.sqrt(np.clip(np.diag(S), 0.0, None))
        inv = np.where(d > 0, 1.0 / np.where(d > 0, d, 1.0), 0.0)
        Rm = S * np.outer(inv, inv)
        lam, U = np.linalg.eigh(0.5 * (Rm + Rm.T))
        plans[g] = (names, mean, d[:, None] * (U * np.sqrt(np.clip(lam, 0.0, None))))
    redrawn = 0
    out = []
    for i in range(n):
        doc = copy.deepcopy(doc0)
        for g, (names, mean, L) in plans.items():
            pos = [k for k, nm in enumerate(names) if nm in POSITIVE]
            lo = np.array([POSITIVE[names[k]][0] for k in pos])
            hi = np.array([POSITIVE[names[k]][1] for k in pos])
            for _ in range(MAX_REDRAWS):
                theta = mean + L @ rng.standard_normal(mean.size)
                if np.all((theta[pos] >= lo) & (theta[pos] <= hi)):
                    break
                redrawn += 1
            else:
                raise InputError(f"muscles.{g}.covariance", "draws", "τ1, τ2 or K_m stays "
                                 f"non-positive after {MAX_REDRAWS} draws: the interval "
                                 "reaches far below 0")
            _apply(doc["muscles"][g], names, theta)
        doc["provenance"] = {**(doc.get("provenance") or {}),
                             "uncertainty_draw": i, "uncertainty_seed": int(seed)}
        out.append(IdentifiedSubject(doc, f"{identified.source}#draw{i}"))
    return out, {"draws": n, "seed": int(seed), "redrawn_nonpositive": redrawn,
                 "parameters": {g: list(p[0]) for g, p in plans.items()}}


def _apply(rec, names, theta) -> None:
    poly = list(rec["a_theta"]["poly_N_per_s"])
    for nm, v in zip(names, theta):
        if nm.startswith("a_theta_poly_"):
            poly[int(nm.rsplit("_", 1)[1])] = float(v)
        else:
            rec["parameters"][nm] = {**rec["parameters"][nm], "estimate": float(v)}
    at = rec["a_theta"]
    knees = np.radians(np.asarray(at["knee_deg"], float))
    vals = np.polynomial.polynomial.polyval(knees, poly)
    at.update(poly_N_per_s=poly, poly_at_knee_deg_N_per_s=vals.tolist(),
              estimate_N_per_s=vals.tolist())


def band(samples, axis: int = 0) -> np.ndarray:
    """(3, ...) the 2.5 / 50 / 97.5 % quantiles of ``samples`` along ``axis``."""
    return np.quantile(np.asarray(samples, float), QUANTILES, axis=axis)


def interval(values) -> dict:
    """{'median', 'low', 'high'} of finite ``values`` (the 95 % interval), n used."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"median": math.nan, "low": math.nan, "high": math.nan, "n": 0}
    lo, med, hi = band(v)
    return {"median": float(med), "low": float(lo), "high": float(hi), "n": int(v.size)}


# ------------------------------------------------------------------- cycling runs
TRACE_DT_S = 0.05
#: the muscle power trace of a draw is its mean over the previous POWER_WINDOW_S (from the
#: muscle work state: Δwork / Δt, exact), undefined (NaN) before; the instantaneous power
#: swings within each revolution
POWER_WINDOW_S = 0.5


def run_draw(run) -> dict:
    """Metrics and the cadence trace of one drawn :class:`CyclingRun` (a pool task)."""
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    from fesmsk.studies.cycling_run import run_cycling  # noqa: PLC0415

    from fesmsk.plants import SHARED_DING_TEMPLATES  # noqa: PLC0415
    token = SHARED_DING_TEMPLATES.set(True)        # one compiled plant for every draw
    try:
        res = run_cycling(run)
    except FesmskError as exc:
        return {"error": str(exc) or type(exc).__name__}
    finally:
        SHARED_DING_TEMPLATES.reset(token)
    tr = res.trajectory
    t = np.arange(0.0, float(tr.t_s[-1]) + 1e-9, TRACE_DT_S)
    tg = res.targets()
    return {"error": "", "t_s": t.tolist(),
            "cadence_rad_s": np.interp(t, tr.t_s, tr.crank_velocity_rad_s).tolist(),
            "muscle_power_W": windowed_power(tr, t).tolist(),
            "pulse_width_us": applied_widths_us(tr, t),
            "windows": [{"mean_rpm": w["mean_rpm"], "rmse_rad_s": w["rmse_rad_s"],
                         "mean_muscle_power_W": w["mean_muscle_power_W"],
                         "mean_pulse_width_us": w["mean_pulse_width_us"]}
                        for w in tr.metrics["windows"]],
            "target_met": bool(tg["target_met"]) if tg["windows"] else None}


def windowed_power(tr, t) -> np.ndarray:
    """Mean muscle power (W) over [t − POWER_WINDOW_S, t] of a trajectory (NaN for
    t < POWER_WINDOW_S), from its muscle work state."""
    work = tr.states["work_J"]
    t = np.asarray(t, float)
    w1 = np.interp(t, tr.t_s, work)
    w0 = np.interp(t - POWER_WINDOW_S, tr.t_s, work)
    return np.where(t >= POWER_WINDOW_S - 1e-12, (w1 - w0) / POWER_WINDOW_S, np.nan)


def applied_widths_us(tr, t) -> dict:
    """{muscle: the width (µs) of the stimulator's latest pulse at each ``t``, 0 where the
    muscle got none} of a trajectory's pulse log."""
    p = tr.pulses
    i = np.searchsorted(p.t_s, np.asarray(t, float) + 1e-9, side="right") - 1
    out = {}
    for j, m in enumerate(p.muscles):
        w = 1e6 * np.asarray(p.width_s[:, j], float)
        out[m] = np.where(i >= 0, w[np.clip(i, 0, len(w) - 1)], 0.0).tolist()
    return out


def propagate_cycling(run, n: int, seed: int = 0, workers=None, scheduler=None,
                      progress: bool = False) -> dict:
    """Run ``n`` draws of ``run`` (its subject must be identified) and summarise them."""
    outs, report = _run_draws(run_draw, run, n, seed, workers, scheduler, progress)
    return summarise(outs, report)


def _run_draws(task, run, n, seed, workers, scheduler, progress) -> tuple[list, dict]:
    """(``task`` of each of ``n`` draws of ``run``'s identified subject, the draws' report):
    the run with its subject replaced, on the pool or Dask."""
    if run.subject.identified is None:
        raise InputError("--uncertainty", n, "needs an identified subject (--params)")
    subjects, report = draw_subjects(run.subject.identified, n, seed)
    specs = [dataclasses.replace(run, subject=dataclasses.replace(run.subject, identified=s))
             for s in subjects]
    return _map_draws(task, [(s,) for s in specs], workers, scheduler, progress,
                      "uncertainty draws"), report


#: draws per pool task at most (a chunk's subjects share one batched reference train)
MAX_CHUNK = 16


def _map_draws(fn, tasks, workers, scheduler, progress: bool, desc: str) -> list:
    """[fn(*t) for t in tasks] on the pool or Dask, with a tqdm bar when ``progress``.

    The draws go in chunks (:func:`run_chunk`: at most :data:`MAX_CHUNK` draws, at least 4
    chunks per worker and a multiple of the workers): a chunk computes its subjects'
    reference trains together, in the worker (:func:`reference_table`)."""
    from fesmsk.parallel import TaskRunner  # noqa: PLC0415

    bar = None
    if progress:
        from tqdm import tqdm  # noqa: PLC0415
        bar = tqdm(total=len(tasks), desc=desc, unit="draw", leave=False)
    try:
        with TaskRunner(workers, scheduler) as runner:
            n_par = runner.n_parallel
            per_worker = max(4, math.ceil(len(tasks) / (MAX_CHUNK * n_par)))
            chunks = [c.tolist() for c in np.array_split(np.arange(len(tasks)),
                                                         min(len(tasks), n_par * per_worker))
                      if c.size]
            sizes = sorted((len(c) for c in chunks), reverse=True)   # differ by 1 at most
            outs = runner.map(run_chunk, [(fn, [tasks[i] for i in c]) for c in chunks],
                              on_done=(lambda: bar.update(sizes.pop()))
                              if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    return [o for chunk in outs for o in chunk]


def run_chunk(fn, tasks) -> list:
    """[fn(*t) for t in tasks] (a pool task), the reference trains of the tasks' subjects
    first computed in one batched integration (:func:`reference_table`)."""
    reference_table(tasks)
    return [fn(*t) for t in tasks]


def reference_table(tasks) -> tuple[list, dict]:
    """([reference-cache keys of each task], {key: (F_ref, A_ref)}): the reference trains of
    every identified subject among the tasks' arguments, at its plant spec's default train,
    computed together into the plants' cache (:func:`fesmsk.plants.cycling.prime_references`:
    one batched integration, equal bitwise to one at a time; ~0.1 s per muscle group one at
    a time, ~0.2 s for a chunk of 16 draws)."""
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    from fesmsk.plants.cycling import prime_references, reference_entry  # noqa: PLC0415
    from fesmsk.plants.identified import identified_muscles  # noqa: PLC0415
    from fesmsk.plants.rowing_spec import RowingPlantSpec  # noqa: PLC0415
    from fesmsk.plants.spec import CyclingPlantSpec  # noqa: PLC0415
    from fesmsk.studies.specs import IdentifiedSubject  # noqa: PLC0415

    keys, by_train = [], {}
    for t in tasks:
        mine = []
        # a rowing task (a RowingRun or a StrokeStudy among its arguments) builds rowing plants
        kind = RowingPlantSpec if any(type(a).__name__.startswith(("Rowing", "Stroke"))
                                      for a in t) else CyclingPlantSpec
        for a in t:
            ident = a if isinstance(a, IdentifiedSubject) else getattr(
                getattr(a, "subject", None), "identified", None)
            if not isinstance(ident, IdentifiedSubject):
                continue
            train = (float(kind.reference_frequency_hz), float(kind.reference_pulse_width_s))
            try:
                ms = identified_muscles(ident)
            except FesmskError:               # the draw's own run reports it
                continue
            by_train.setdefault(train, []).extend(m.ding for m in ms)
            mine.extend((m.ding, *train) for m in ms)
        keys.append(list(dict.fromkeys(mine)))
    for (f, pw), ds in by_train.items():
        try:
            prime_references(ds, f, pw)
        except FesmskError:                   # a draw's width below p_d0: one at a time
            pass
    table = {}
    for ks in keys:
        for k in ks:
            v = reference_entry(k)
            if v is not None:
                table[k] = v
    keys = [[k for k in ks if k in table] for ks in keys]
    return keys, table


def summarise(outs: list, report: dict) -> dict:
    """The ``uncertainty`` block and the band arrays of the draws' results."""
    ok = [o for o in outs if not o["error"]]
    failed = [o["error"] for o in outs if o["error"]]
    block = {**report, "failed": len(failed), "errors": sorted(set(failed))[:5]}
    if not ok:
        return {"summary": block, "t_s": np.zeros(0), "cadence_band": np.zeros((3, 0)),
                "power_band": np.zeros((3, 0)), "pulse_width_band_us": {}, "draws": outs}
    t = np.asarray(ok[0]["t_s"])
    m = min(len(o["t_s"]) for o in ok)
    C = np.array([o["cadence_rad_s"][:m] for o in ok])
    P = np.array([o["muscle_power_W"][:m] for o in ok])
    widths = {k: band(np.array([o["pulse_width_us"][k][:m] for o in ok]))
              for k in ok[0]["pulse_width_us"]}
    metrics = {}
    for i in range(len(ok[0]["windows"])):
        for key in ("mean_rpm", "rmse_rad_s", "mean_muscle_power_W"):
            metrics[f"window{i + 1}_{key}"] = interval([o["windows"][i][key] for o in ok])
    met = [o["target_met"] for o in ok if o["target_met"] is not None]
    block.update(metrics=metrics,
                 probability_target_met=float(np.mean(met)) if met else None,
                 quantiles=list(QUANTILES))
    return {"summary": block, "t_s": t[:m], "cadence_band": band(C),
            "power_band": band(P), "pulse_width_band_us": widths, "draws": outs}


# ----------------------------------------------------------------- rowing runs' draws
#: the rowing metrics carried per draw (fesmsk.studies.rowing's trajectory metrics)
ROWING_DRAW_METRICS = ("strokes", "stalls", "strokes_per_min", "seat_travel_m",
                       "max_seat_velocity_m_s", "mean_flywheel_power_W",
                       "mean_muscle_power_W", "mean_activation_quadriceps",
                       "mean_activation_hamstrings")
#: a rowing run with a stroke-rate target meets it when it rows within this fraction of the
#: rate without a stall
ROWING_TOLERANCE_REL = 0.05


def run_rowing_draw(run) -> dict:
    """Metrics and the seat trace of one drawn :class:`RowingRun` (a pool task)."""
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    try:
        res = run.run()
    except FesmskError as exc:
        return {"error": str(exc) or type(exc).__name__}
    tr, m = res.trajectory, res.metrics
    t = np.arange(0.0, float(tr.t_s[-1]) + 1e-9, TRACE_DT_S)
    flat = {k: m[k] for k in ROWING_DRAW_METRICS if k in m}
    for g, v in (m.get("mean_activation") or {}).items():
        flat[f"mean_activation_{g}"] = v
    target = run.controller.stroke_rate_spm
    if target is None and run.controller.law == "nmpc":
        from fesmsk.studies.rowing_run import NMPC_STROKE_RATE_SPM  # noqa: PLC0415
        target = NMPC_STROKE_RATE_SPM
    met = None                     # no stroke-rate target: nothing to meet
    if target is not None:
        spm = m["strokes_per_min"]
        met = bool(np.isfinite(spm) and not m["stalls"]
                   and abs(spm - target) <= ROWING_TOLERANCE_REL * target)
    return {"error": "", "t_s": t.tolist(),
            "seat_m": np.interp(t, tr.t_s, tr.states["seat"]).tolist(),
            "metrics": {k: (float(v) if v is not None else None) for k, v in flat.items()},
            "target_met": met}


def propagate_rowing(run, n: int, seed: int = 0, workers=None, scheduler=None,
                     progress: bool = False) -> dict:
    """Run ``n`` draws of a :class:`RowingRun` (identified subject) and summarise them: the
    seat trace's band, per metric the median and 95 % interval of the draws where it is
    finite (``strokes_per_min`` is NaN without two catches: counted as ``undefined``), and
    P(target met) for a run with a stroke-rate target."""
    outs, report = _run_draws(run_rowing_draw, run, n, seed, workers, scheduler, progress)
    ok = [o for o in outs if not o["error"]]
    failed = [o["error"] for o in outs if o["error"]]
    block = {**report, "failed": len(failed), "errors": sorted(set(failed))[:5],
             "quantiles": list(QUANTILES)}
    if not ok:
        return {"summary": block, "t_s": np.zeros(0), "seat_band": np.zeros((3, 0)),
                "draws": outs}
    metrics = {}
    for k in ok[0]["metrics"]:
        vals = [o["metrics"].get(k) for o in ok]
        fin = [v for v in vals if v is not None and np.isfinite(v)]
        metrics[k] = {**(interval(fin) if fin else {}), "undefined": len(vals) - len(fin)}
    met = [o["target_met"] for o in ok if o["target_met"] is not None]
    m = min(len(o["t_s"]) for o in ok)
    block.update(metrics=metrics,
                 probability_target_met=float(np.mean(met)) if met else None)
    return {"summary": block, "t_s": np.asarray(ok[0]["t_s"][:m]),
            "seat_band": band(np.array([o["seat_m"][:m] for o in ok])), "draws": outs}


# --------------------------------------------------------- an optimal pattern's draws
#: the optimal pattern meets its target on a subject when the replayed mean cadence over the
#: horizon is within this fraction of the target (the OCP itself tracks to ~1 %)
PATTERN_TOLERANCE_REL = 0.05


def replay_pattern(study, identified, times_s, widths_s, x0_crank_rad: float,
                   x0_cadence_rad_s: float) -> dict:
    """Mean cadence and mean muscle power of the pulse pattern ``widths_s`` (N, n_muscles at
    ``times_s``) replayed open loop on ``study``'s subject replaced by ``identified`` (the
    event simulator, 0.5 ms RK4: not the OCP's transcription). A pool task."""
    from fesmsk.control.stimulation import PulseReplay  # noqa: PLC0415
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    from fesmsk.sim import SimulationOptions, simulate  # noqa: PLC0415
    from fesmsk.studies.cycling_run import build_cycle_plant  # noqa: PLC0415

    subject = study.subject if identified is None else dataclasses.replace(
        study.subject, identified=identified)
    from fesmsk.plants import SHARED_DING_TEMPLATES  # noqa: PLC0415
    token = SHARED_DING_TEMPLATES.set(True)        # one compiled plant for every draw
    try:
        plant, _ = build_cycle_plant(subject, study.ergometer, study.muscles)
        T = float(len(times_s)) / study.frequency_hz
        tr = simulate(plant, PulseReplay(times_s, widths_s),
                      SimulationOptions(duration_s=T, frequency_hz=study.frequency_hz,
                                        initial_q=x0_crank_rad,
                                        initial_qdot=x0_cadence_rad_s,
                                        metric_windows_s=((0.0, T),)))
    except FesmskError as exc:
        return {"error": str(exc) or type(exc).__name__}
    finally:
        SHARED_DING_TEMPLATES.reset(token)
    w = tr.metrics["windows"][0]
    mean_w = float(np.trapezoid(tr.crank_velocity_rad_s, tr.t_s) / (tr.t_s[-1] - tr.t_s[0]))
    ok = abs(mean_w - study.cadence_rad_s) <= PATTERN_TOLERANCE_REL * study.cadence_rad_s
    return {"error": "", "mean_cadence_rad_s": mean_w,
            "mean_muscle_power_W": float(w["mean_muscle_power_W"]), "target_met": bool(ok)}


def pattern_of(result):
    """(times (N,), widths (N, n_muscles), (crank, cadence) at t = 0) of a solved
    PredictiveStudyResult's optimal pattern."""
    sol, plant = result.result.solution, result.plant
    N = sol.U.shape[0]
    hz = result.spec.frequency_hz
    return (np.arange(N) / hz, plant.widths_of_controls(sol.U),
            (float(sol.states["crank"][0]), float(sol.states["crank_dot"][0])))


def propagate_pattern(study, result, n: int, seed: int = 0, workers=None, scheduler=None,
                      progress: bool = False, pattern=None) -> dict:
    """The nominal optimal pattern of ``result`` (a PredictiveStudyResult; or ``pattern`` =
    (times, widths, x0) of another pattern) replayed on ``n`` draws of the identified subject,
    and on the nominal subject itself: the ``uncertainty`` block (mean cadence and power,
    their 95 % intervals, P(target met))."""
    if study.subject.identified is None:
        raise InputError("uncertainty_draws", n, "needs an identified subject (--params)")
    times, widths, x0 = pattern_of(result) if pattern is None else pattern
    subjects, report = draw_subjects(study.subject.identified, n, seed)
    tasks = [(study, None, times, widths, *x0)] + [(study, s, times, widths, *x0)
                                                   for s in subjects]
    outs = _map_draws(replay_pattern, tasks, workers, scheduler, progress, "pattern on draws")
    nominal, draws = outs[0], outs[1:]
    ok = [d for d in draws if not d["error"]]
    block = {**report, "failed": len(draws) - len(ok),
             "errors": sorted({d["error"] for d in draws if d["error"]})[:5],
             "replay": "open loop, event simulator (0.5 ms RK4), every muscle pulsed at "
                       "every period with the optimal widths",
             "target_rad_s": study.cadence_rad_s, "tolerance_rel": PATTERN_TOLERANCE_REL,
             "nominal_replay": nominal,
             "metrics": {k: interval([d[k] for d in ok])
                         for k in ("mean_cadence_rad_s", "mean_muscle_power_W")},
             "probability_target_met": (float(np.mean([d["target_met"] for d in ok]))
                                        if ok else None),
             "quantiles": list(QUANTILES)}
    return {"summary": block, "draws": draws}
