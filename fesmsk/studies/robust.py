"""A robust stimulation pattern: one pattern optimised over K drawn subjects at once.

``fesmsk optimise --params P --robust K`` (``PredictiveStudy.robust_draws``): the nominal
OCP is solved first (:mod:`fesmsk.studies.predictive`); then K subjects are drawn from the
identification's covariance (:func:`fesmsk.studies.uncertainty.draw_subjects`, seed
``uncertainty_seed``), each built from the subject's one compiled template
(:func:`fesmsk.plants.cycling.plant_at`) and formulated as the nominal problem (same grid,
goals and bounds, the nominal optimum as guess), and one pattern is optimised for all of them
(:func:`fesmsk.ocp.predictive.scenario.solve_scenarios`: one set of compiled interval
Functions with θ as data, mapped over the K scenarios; multiple shooting whatever the
nominal's method; exact Hessian; the nominal optimum's primal and dual values — by shooting
— as the start): the mean of their costs, with every scenario's mean
cadence over the horizon held within ±``ROBUST_TOLERANCE_REL`` of the target — a margin
inside the ±5 % of "target met", so that fresh draws meet it too.

Reported (``summary.json`` → ``robust``): the price of robustness — the effort of the robust
pattern against the nominal optimum's by the same transcription (mean squared normalised
width, Coelho 2025 eq. 7's effort term, the same number for both; ``effort_nominal_pattern``:
the study's nominal pattern's, e.g. by collocation) — and, when ``uncertainty_draws`` N > 0, both
patterns replayed on the same N *fresh* draws (seed ``uncertainty_seed``; the scenarios use
seed + :data:`ROBUST_SEED_OFFSET`): P(target met) nominal and robust.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from fesmsk.errors import InputError, SolverError

__all__ = ["ROBUST_SEED_OFFSET", "ROBUST_TOLERANCE_REL", "effort_of", "reachable_mean_cadence",
           "robust_pattern"]

#: the scenarios' mean cadence bound, inside PATTERN_TOLERANCE_REL (5 %)
ROBUST_TOLERANCE_REL = 0.03
#: the scenarios are drawn with uncertainty_seed + this, so that the fresh draws (seed
#: uncertainty_seed) that judge both patterns are not the scenarios
ROBUST_SEED_OFFSET = 1_000_003


def effort_of(widths_s, bounds_us) -> float:
    """Mean squared pulse width normalised to ``bounds_us`` (the OCP's effort term)."""
    lo, hi = (1e-6 * b for b in bounds_us)
    u = (np.asarray(widths_s, float) - lo) / (hi - lo)
    return float(np.mean(u ** 2))


def reachable_mean_cadence(study, plant=None) -> float:
    """The largest mean cadence over the horizon (rad/s) the subject of ``study`` reaches:
    the study's OCP (its grid, rolling start, pulse-width bounds) with the effort and
    co-activation weights zero, solved by multiple shooting — the cadence goal alone drives
    the crank as fast as the muscles can. ``plant``: the study's plant, if built."""
    from fesmsk.ocp.predictive import MultipleShooting, solve  # noqa: PLC0415
    from fesmsk.ocp.predictive.cycling import build_problem  # noqa: PLC0415
    from fesmsk.studies.cycling_run import build_cycle_plant  # noqa: PLC0415
    if plant is None:
        plant, _ = build_cycle_plant(study.subject, study.ergometer, study.muscles)
    n = max(1, round(study.duration_s * study.frequency_hz))
    target = 3.0 * max(study.cadence_rad_s, 1.0)       # beyond reach: the goal never rests
    f = build_problem(plant, n, cadence_rad_s=min(target, 20.0),
                      frequency_hz=study.frequency_hz,
                      initial_cadence_rad_s=(study.cadence_rad_s
                                             if study.initial_cadence_rad_s is None
                                             else study.initial_cadence_rad_s),
                      weights={"effort": 0.0, "coactivation": 0.0})
    sol = solve(f, MultipleShooting(), max_iter=study.max_iter, codegen=study.codegen)
    q = sol.states["crank"]
    return float((q[-1] - q[0]) / (n / study.frequency_hz))


def robust_pattern(study, nominal, k: int, seed: int = 0, progress: bool = False) -> dict:
    """The robust pattern of ``study`` over ``k`` drawn subjects (module docstring), with
    ``nominal`` the solved PredictiveStudyResult. Returns {'pattern': (times, widths, x0),
    'summary': the ``robust`` block}."""
    from fesmsk.ocp.predictive import MultipleShooting  # noqa: PLC0415
    from fesmsk.ocp.predictive.cycling import build_problem  # noqa: PLC0415
    from fesmsk.ocp.predictive.scenario import solve_scenarios  # noqa: PLC0415
    from fesmsk.plants import SHARED_DING_TEMPLATES  # noqa: PLC0415
    from fesmsk.studies.cycling_run import build_cycle_plant  # noqa: PLC0415
    from fesmsk.studies.predictive import DIRECT_MAX_S  # noqa: PLC0415
    from fesmsk.studies.uncertainty import draw_subjects, pattern_of  # noqa: PLC0415

    if study.subject.identified is None:
        raise InputError("robust_draws", k, "needs an identified subject (--params)")
    if study.periodic is not None:
        raise InputError("robust_draws", k, "not with a periodic problem (a rolling start only)")
    f0, sol0 = nominal.result.formulation, nominal.result.solution
    if nominal.result.mode != "direct":
        raise InputError("robust_draws", k, "needs a nominal problem solved in one NLP "
                         f"(duration ≤ {DIRECT_MAX_S:g} s, mode direct or auto)")
    N = f0.n_intervals
    t0 = time.perf_counter()
    subjects, report = draw_subjects(study.subject.identified, k, seed)
    m = f0.meta

    def formulation(subject):
        plant, _ = build_cycle_plant(dataclasses.replace(study.subject, identified=subject),
                                     study.ergometer, study.muscles)
        return build_problem(plant, N, cadence_rad_s=m["cadence_rad_s"], power_W=m["power_W"],
                             frequency_hz=m["frequency_hz"], power_weight=m["power_weight"],
                             power_mode=m["power_mode"], weights=m["weights"],
                             initial_cadence_rad_s=m["initial_cadence_rad_s"],
                             pulse_width_bounds_us=m["pulse_width_bounds_us"],
                             guess=(sol0.X, sol0.U))

    token = SHARED_DING_TEMPLATES.set(True)        # every draw from the subject's template
    try:
        fs = [formulation(s) for s in subjects]
    finally:
        SHARED_DING_TEMPLATES.reset(token)
    plants_s = time.perf_counter() - t0
    # the scenarios by multiple shooting whatever the nominal's method: K·N collocation
    # states make the KKT system the bottleneck (K = 20 on the 3 s problem: MUMPS
    # reallocates and stalls, SPRAL ~11 s per iteration; docs/uncertainty.md); a collocation
    # nominal is re-solved by shooting from its optimum for the scenarios' primal-dual start
    method = MultipleShooting()
    warm, tw = sol0, time.perf_counter()
    if study.method != "shooting":
        from fesmsk.ocp.predictive import solve, with_guess  # noqa: PLC0415
        warm = solve(with_guess(f0, sol0.X, sol0.U), method, max_iter=study.max_iter,
                     codegen=study.codegen)
    warm_s = time.perf_counter() - tw
    c = study.cadence_rad_s
    bounds_c = (c * (1 - ROBUST_TOLERANCE_REL), c * (1 + ROBUST_TOLERANCE_REL))
    q = warm.states["crank"]
    nominal_mean = float((q[-1] - q[0]) / f0.duration_s)
    start, start_scale, bounded = warm, nominal.plant.input_scale, None
    if not bounds_c[0] <= nominal_mean <= bounds_c[1]:
        # the nominal optimum is outside the scenarios' cadence bound (its effort weight
        # settles it below the target): K scenarios started there are far from feasible,
        # and IPOPT warm-started with the nominal's duals crawled (S004 of the truth
        # validation: 0.49 rad/s below the bound, steps of 1e-3 for minutes). First the
        # nominal subject alone with the bound (one scenario: small), from the nominal's
        # primal values with cold duals (warm duals, the bound's at 0, stalled IPOPT in
        # restoration too); its primal-dual optimum starts the K scenarios
        tb = time.perf_counter()
        token = SHARED_DING_TEMPLATES.set(True)    # the nominal subject from the template too
        try:
            f_nom = formulation(study.subject.identified)
        finally:
            SHARED_DING_TEMPLATES.reset(token)
        try:
            rs0 = solve_scenarios([f_nom], method, bounds_c, max_iter=study.max_iter,
                                  codegen=study.codegen, warm_start=warm, hessian="exact",
                                  warm_multipliers=False)
        except SolverError as exc:
            if exc.status != "Infeasible_Problem_Detected":
                raise
            reach = reachable_mean_cadence(study, nominal.plant)
            raise InputError("cadence_rad_s", c, f"a robust pattern needs every scenario's "
                             f"mean cadence within ±{100 * ROBUST_TOLERANCE_REL:g} % of the "
                             f"target; the identified subject reaches at most "
                             f"{reach:.3f} rad/s mean over the {f0.duration_s:g} s horizon "
                             f"from this start (pulse widths within their bounds), so the "
                             f"target must be ≤ {reach / (1 - ROBUST_TOLERANCE_REL):.3f} rad/s "
                             f"(IPOPT: {exc.status})") from exc
        start, start_scale = rs0.as_warm_start(), None
        bounded = {"status": rs0.status, "iterations": rs0.iterations,
                   "wall_time_s": time.perf_counter() - tb}
    rs = solve_scenarios(fs, method, bounds_c, max_iter=study.max_iter,
                         codegen=study.codegen, warm_start=start, hessian="exact",
                         warm_input_scale=start_scale)
    times, w_nom, x0 = pattern_of(nominal)
    w_rob = nominal.plant.widths_of_controls(rs.U)
    bounds = f0.meta["pulse_width_bounds_us"]
    # the price against the nominal optimum of the scenarios' own transcription (shooting),
    # so that it is robustness's and not the transcriptions' difference (~0.5 %)
    e_nom = effort_of(nominal.plant.widths_of_controls(warm.U), bounds)
    e_rob = effort_of(w_rob, bounds)
    x0r = (x0[0], float(rs.X[0][0, nominal.plant.state_index("crank_dot")]))
    summary = {**report, "scenarios": k, "status": rs.status, "iterations": rs.iterations,
               "scenario_method": method.label(), "plants_s": plants_s,
               "warm_start_s": warm_s, "nominal_mean_cadence_rad_s": nominal_mean,
               "bounded_nominal": bounded, "build_time_s": rs.build_time_s,
               "solve_time_s": rs.wall_time_s - rs.build_time_s,
               "wall_time_s": plants_s + warm_s + (bounded or {}).get("wall_time_s", 0.0)
               + rs.wall_time_s, "codegen": rs.codegen,
               "scenario_mean_cadence_bounds_rad_s": list(bounds_c),
               "scenario_mean_cadence_rad_s": [min(rs.mean_cadence_rad_s),
                                               max(rs.mean_cadence_rad_s)],
               "effort_nominal": e_nom, "effort_robust": e_rob,
               "effort_nominal_pattern": effort_of(w_nom, bounds),
               "price_of_robustness_rel": (e_rob / e_nom - 1.0) if e_nom > 0 else None}
    return {"pattern": (times, w_rob, x0r), "summary": summary, "controls": rs.U}
