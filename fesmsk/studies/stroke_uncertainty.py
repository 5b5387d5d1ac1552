"""The optimal rowing stroke replayed on drawn subjects (``fesmsk optimise --ergometer rowing
--params P --uncertainty N``): "if I apply this stroke's pulses, will the seat still travel
0.30 m at 24 strokes/min?"

The nominal optimum of the periodic stroke OCP (:mod:`fesmsk.studies.rowing_stroke`: pulse
widths and arm force per interval) is repeated :data:`REPLAY_STROKES` times open loop from the
optimum's x(0) by fesmsk's forward simulator (RK4 ≤ 0.5 ms, as the study's own forward
replay), on the OCP's plant of each of N subjects drawn from the identification's covariance
(:func:`fesmsk.studies.uncertainty.draw_subjects`) and on the nominal subject. Per replay
(:func:`stroke_replay_metrics`), for every stroke k (the window [kT, (k+1)T) of the period
T): its seat travel (max − min), the catch (the seat's minimum) and so the stroke rate from
successive catches, the muscle and arm work; a replay meets the target when every stroke's
travel and the catch-to-catch period are within the OCP's own tolerances of the targets
(``TRAVEL_TOLERANCE_REL`` 5 %, ``PERIOD_TOLERANCE_REL`` 2 %: what ``target_met`` of the OCP
judges). The first stroke starts from the nominal optimum's state (its forces and calcium
included), so a drawn subject's later strokes show where its own periodic motion settles.

What is propagated is the same as for cycling (docs/uncertainty.md): τ1, τ2, K_m and a(θ) of
each identified group; not the anthropometry, the ergometer or the arm.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fesmsk.errors import InputError

__all__ = ["REPLAY_STROKES", "propagate_stroke", "replay_stroke_draw", "stroke_replay_metrics"]

#: strokes each replay repeats the optimal pattern for
REPLAY_STROKES = 3
#: per-draw metrics (uncertainty_draws.csv columns, summary intervals)
STROKE_DRAW_METRICS = ("strokes_per_min", "seat_travel_min_m", "seat_travel_max_m",
                       "seat_travel_last_m", "mean_muscle_power_W", "mean_arm_power_W")


def stroke_replay_metrics(t_s, seat_m, work_J, arm_work_J, period_s: float, strokes: int,
                          target_spm: float, target_travel_m: float) -> dict:
    """Metrics of a replay sampled at ``t_s`` (module docstring): per stroke travel and catch
    time, the stroke rate from the catches, the mean muscle and arm power, ``target_met``."""
    from fesmsk.ocp.predictive.rowing import PERIOD_TOLERANCE_REL, TRAVEL_TOLERANCE_REL  # noqa: PLC0415,E501
    t, s = np.asarray(t_s, float), np.asarray(seat_m, float)
    travel, catches = [], []
    for k in range(strokes):
        m = (t >= k * period_s - 1e-9) & (t < (k + 1) * period_s - 1e-9)
        if not np.any(m):
            raise InputError("strokes", strokes, f"a replay sampled over {strokes} periods")
        travel.append(float(s[m].max() - s[m].min()))
        catches.append(float(t[m][np.argmin(s[m])]))
    gaps = np.diff(catches)
    spm = float(60.0 / np.mean(gaps)) if gaps.size else float("nan")
    T = float(t[-1] - t[0])
    e_x = [(x - target_travel_m) / target_travel_m for x in travel]
    e_T = [(g - 60.0 / target_spm) / (60.0 / target_spm) for g in gaps]
    met = bool(all(abs(e) <= TRAVEL_TOLERANCE_REL for e in e_x)
               and all(abs(e) <= PERIOD_TOLERANCE_REL for e in e_T))
    return {"error": "", "travel_m": travel, "catch_s": catches, "target_met": met,
            "metrics": {"strokes_per_min": spm, "seat_travel_min_m": min(travel),
                        "seat_travel_max_m": max(travel), "seat_travel_last_m": travel[-1],
                        "mean_muscle_power_W": float((work_J[-1] - work_J[0]) / T),
                        "mean_arm_power_W": float((arm_work_J[-1] - arm_work_J[0]) / T)}}


def replay_stroke_draw(study, identified, widths_s, arm_N, x0, strokes: int) -> dict:
    """The optimal stroke's pulses ``widths_s`` (N, n_muscles) and arm force ``arm_N``
    (N, 1), repeated ``strokes`` times from the state ``x0``, on the OCP plant of ``study``'s
    subject replaced by ``identified`` (None: the nominal subject). A pool task: the
    metrics (:func:`stroke_replay_metrics`) and the seat trace at the pulse instants."""
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    from fesmsk.studies.rowing_run import rowing_run_plant  # noqa: PLC0415
    from fesmsk.studies.rowing_stroke import replay_pulses  # noqa: PLC0415

    subject = study.subject if identified is None else dataclasses.replace(
        study.subject, identified=identified)
    N = np.asarray(widths_s).shape[0]
    h = 1.0 / study.stim_frequency_hz
    try:
        plant, _, _ = rowing_run_plant(subject, study.ergometer, ocp=True)
        tr = replay_pulses(plant, widths_s, arm_N, x0, h, study.stim_frequency_hz, strokes)
    except FesmskError as exc:
        return {"error": str(exc) or type(exc).__name__}
    out = stroke_replay_metrics(tr.t_s, tr.states["seat"], tr.states["work_J"],
                                tr.states["arm_work_J"], N * h, strokes,
                                study.stroke_rate_spm, study.seat_travel_m)
    out.update(t_s=np.asarray(tr.t_s).tolist(), seat_m=np.asarray(tr.states["seat"]).tolist())
    return out


def propagate_stroke(study, result, n: int, seed: int = 0, workers=None, scheduler=None,
                     progress: bool = False, strokes: int = REPLAY_STROKES) -> dict:
    """The nominal optimal stroke of ``result`` (a StrokeStudyResult) replayed on ``n`` draws
    of the identified subject and on the nominal subject: {'summary': the ``uncertainty``
    block, 't_s', 'seat_band' (3, T), 'nominal', 'draws'}."""
    from fesmsk.studies.uncertainty import (QUANTILES, _map_draws, band,  # noqa: PLC0415
                                            draw_subjects, interval)
    if study.subject.identified is None:
        raise InputError("uncertainty_draws", n, "needs an identified subject (--params)")
    plant, sol = result.plant, result.result.solution
    nm = len(plant.muscles)
    widths = plant.widths_of_controls(sol.U[:, :nm])
    arm = np.asarray(sol.U[:, nm:], float)
    x0 = np.asarray(sol.X[0], float)
    subjects, report = draw_subjects(study.subject.identified, n, seed)
    tasks = [(study, s, widths, arm, x0, strokes) for s in [None, *subjects]]
    outs = _map_draws(replay_stroke_draw, tasks, workers, scheduler, progress,
                      "stroke on draws")
    nominal, draws = outs[0], outs[1:]
    ok = [d for d in draws if not d["error"]]
    block = {**report, "failed": len(draws) - len(ok),
             "errors": sorted({d["error"] for d in draws if d["error"]})[:5],
             "replay": f"open loop, {strokes} strokes of the optimal pulses and arm force from "
                       "the optimum's x(0), forward simulator (RK4 <= 0.5 ms)",
             "targets": {"stroke_rate_spm": study.stroke_rate_spm,
                         "seat_travel_m": study.seat_travel_m},
             "nominal_replay": {k: v for k, v in nominal.items() if k not in ("t_s", "seat_m")},
             "metrics": {k: interval([d["metrics"][k] for d in ok])
                         for k in STROKE_DRAW_METRICS},
             "probability_target_met": (float(np.mean([d["target_met"] for d in ok]))
                                        if ok else None),
             "quantiles": list(QUANTILES)}
    if ok:
        m = min(len(d["t_s"]) for d in ok)
        t, seat_band = np.asarray(ok[0]["t_s"][:m]), band([d["seat_m"][:m] for d in ok])
    else:
        t, seat_band = np.zeros(0), np.zeros((3, 0))
    return {"summary": block, "t_s": t, "seat_band": seat_band, "nominal": nominal,
            "draws": draws}
