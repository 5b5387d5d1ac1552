"""Identification uncertainty carried into the seat study (``seat-study --params P --uncertainty N``).

The seat study reads, per identified group, the Anderson block of params.json: T_MAX, θ0, Δθ
(and ω1, ω2 when isokinetic trials identified them). A draw of the subject
(:func:`fesmsk.studies.uncertainty.draw_subjects`: τ1, τ2, K_m and the a(θ) polynomial from
their joint covariance) changes those blocks, so each drawn block is recomputed as the
identification computes it (:func:`fesmsk.ocp.identification.steps.identify_muscle`):

* (a_max, θ0, Δθ): the weighted least squares of a_θ = a_max cos(π(θ − θ0)/Δθ)
  (:func:`fesmsk.ocp.identification.anderson.fit_anderson`) on the drawn a(θ) at the
  step-2 knee angles, weights 1/se of params.json's ``a_theta.se_N_per_s``;
* T_MAX = r_m a_max F₁(τ1, τ2, K_m), F₁ the peak force per unit a under the protocol train
  (:func:`~fesmsk.ocp.identification.anderson.peak_force_per_a`), r_m the knee moment arm
  the identification used;
* ω1, ω2: the isokinetic fit's estimates are conditional on the rest and params.json keeps
  their standard errors only, so they are drawn independently, N(ω̂, se²) truncated to the
  fit's bounds (their dependence on τ1, τ2, K_m and a(θ) is not carried).

Recomputing the undrawn subject reproduces its stored block (``tests/test_uncertainty.py``).
Each drawn subject's seat study (same grid, methods, refinement; no figures, no sensitivity
table) runs on the pool or Dask like the other draws. Summarised per method: the 95 %
interval of the optimum (l_x, l_y, l_cr, q_tr; refined where refined) and of ψ there, of each
group's first stimulation window (on / off crank angle, unwrapped about the nominal one), and
``probability_same_optimum``: the fraction of draws whose grid optimum is the nominal grid
point — does the identification's uncertainty change the seat a clinician would set?
"""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np

from fesmsk.errors import InputError

__all__ = ["anderson_block", "draw_seat_subjects", "propagate_seat", "OMEGA_BOUNDS"]

#: ω1, ω2 bounds of the isokinetic fit (:func:`fesmsk.ocp.identification.anderson.fit_isokinetic`)
OMEGA_BOUNDS = {"omega1_rad_per_s": (0.2, 10.0), "omega2_rad_per_s": (0.3, 20.0)}
#: the optimum's quantities carried per draw
CONFIG_KEYS = ("l_x_m", "l_y_m", "l_cr_m", "q_tr_rad")


def anderson_block(muscle: str, rec: dict) -> dict:
    """{a_max_N_per_s, theta0_rad, delta_theta_rad, T_MAX_Nm} of one group's params.json
    record ``rec`` (its τ1, τ2, K_m and a_theta), computed as the identification does."""
    from fesmsk.ocp.identification.anderson import fit_anderson, peak_force_per_a  # noqa: PLC0415
    from fesmsk.ocp.identification.steps import IdentificationConfig  # noqa: PLC0415
    from fesmsk.ocp.identification.torque_map import KNEE_MOMENT_ARMS_M  # noqa: PLC0415

    at = rec["a_theta"]
    knee = np.radians(np.asarray(at["knee_deg"], float))
    a = np.asarray(at["estimate_N_per_s"], float)
    se = np.asarray(at.get("se_N_per_s") or np.ones_like(a), float)
    if knee.size < 4:
        raise InputError(f"muscles.{muscle}.a_theta.knee_deg", knee.size,
                         "at least 4 knee angles for the Anderson fit")
    fit, _ = fit_anderson(knee, a, np.diag(se ** 2), 0.95)
    p = rec["parameters"]
    cfg = IdentificationConfig()
    f1 = peak_force_per_a(*(float(p[n]["estimate"]) for n in ("tau1_s", "tau2_s", "km")), cfg)
    a_max = fit.value_of("a_max_N_per_s")
    return {"a_max_N_per_s": a_max, "theta0_rad": fit.value_of("theta0_rad"),
            "delta_theta_rad": fit.value_of("delta_theta_rad"),
            "T_MAX_Nm": KNEE_MOMENT_ARMS_M[muscle][1] * a_max * f1}


def _drawn_document(doc: dict, rng: np.random.Generator) -> dict:
    """``doc`` (a drawn params.json) with each group's Anderson block recomputed."""
    doc = copy.deepcopy(doc)
    for muscle, rec in doc["muscles"].items():
        blk = rec.get("anderson")
        if not blk:
            continue
        new = anderson_block(muscle, rec)
        blk["T_MAX_Nm"] = {**blk["T_MAX_Nm"], "estimate": new["T_MAX_Nm"]}
        blk["a_max_N_per_s"] = {**blk["a_max_N_per_s"], "estimate": new["a_max_N_per_s"]}
        for k, v in (("theta0_deg", new["theta0_rad"]), ("delta_theta_deg",
                                                         new["delta_theta_rad"])):
            blk[k] = {**blk[k], "estimate": math.degrees(v)}
        for k, (lo, hi) in OMEGA_BOUNDS.items():
            if isinstance(blk.get(k), dict):
                est, se = float(blk[k]["estimate"]), float(blk[k].get("se") or 0.0)
                for _ in range(1000):
                    v = est + se * rng.standard_normal()
                    if lo <= v <= hi:
                        break
                else:
                    v = est
                blk[k] = {**blk[k], "estimate": float(v)}
    return doc


def draw_seat_subjects(subject, identified, n: int, seed: int = 0) -> tuple[list, dict]:
    """(n drawn :class:`~fesmsk.design.seat.subjects.SeatSubject`, the draws' report):
    ``subject`` (the nominal seat subject of ``identified``) with its groups rebuilt from
    each drawn identification (module docstring)."""
    from fesmsk.design.seat.subjects import groups_from_identification  # noqa: PLC0415
    from fesmsk.studies.uncertainty import draw_subjects  # noqa: PLC0415

    drawn, report = draw_subjects(identified, n, seed)
    rng = np.random.default_rng([int(seed), 7])          # ω1, ω2 (not in the covariance)
    out = []
    for i, d in enumerate(drawn):
        doc = _drawn_document(d.document, rng)
        groups = groups_from_identification(doc, f"{identified.where}#draw{i}", subject.groups)
        by_name = {g.name: g for g in groups}
        out.append(dataclasses.replace(
            subject, groups=tuple(by_name.get(g.name, g) for g in subject.groups)))
    return out, {**report, "omega": "drawn independently, N(estimate, se^2) truncated "
                                    "to the isokinetic fit's bounds"}


def seat_draw(subject, grid, methods, refine: bool) -> dict:
    """The optimum of one drawn subject's seat study (a pool task)."""
    from fesmsk.design.seat.study import study_subject  # noqa: PLC0415
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    try:
        r = study_subject(subject, grid, methods=methods, refine=refine, sensitivity=False)
    except FesmskError as exc:
        return {"error": str(exc) or type(exc).__name__}
    return {"error": "", "methods": {m: _method_row(mr) for m, mr in r.methods.items()}}


def _method_row(mr) -> dict:
    cfg = (mr.refined.config if mr.refined is not None else mr.config).scalar()
    row = {"grid": list(mr.config.scalar()), **dict(zip(CONFIG_KEYS, cfg)),
           "psi": float(mr.refined.psi if mr.refined is not None else mr.psi)}
    for g, iv in mr.intervals.items():
        if iv:
            row[f"{g}_on_rad"], row[f"{g}_off_rad"] = float(iv[0][0]), float(iv[0][1])
    return row


def _unwrap(values, about: float) -> list:
    """Angles moved by whole turns to within π of ``about``."""
    return [about + (v - about + math.pi) % (2 * math.pi) - math.pi for v in values]


def propagate_seat(study, nominal, n: int, seed: int = 0, workers=None, scheduler=None,
                   progress: bool = False) -> dict:
    """The seat study of ``n`` draws of its one identified subject, summarised against the
    nominal :class:`~fesmsk.design.seat.study.SubjectResult` ``nominal``: {'summary': the
    ``uncertainty`` block, 'draws': one row per draw and method}. ``study`` is a checked
    SeatStudy (one identified subject, the Anderson model: its ``__post_init__``)."""
    from fesmsk.studies.uncertainty import _map_draws, interval  # noqa: PLC0415

    subjects, report = draw_seat_subjects(study.subjects[0], study.identified, n, seed)
    outs = _map_draws(seat_draw, [(s, study.grid, study.methods, study.refine)
                                  for s in subjects], workers, scheduler, progress,
                      "seat study on draws")
    ok = [o for o in outs if not o["error"]]
    block = {**report, "failed": len(outs) - len(ok),
             "errors": sorted({o["error"] for o in outs if o["error"]})[:5], "methods": {}}
    rows = []
    for i, o in enumerate(outs):
        for m, r in (o.get("methods") or {}).items():
            rows.append({"draw": i, "method": m, **{k: v for k, v in r.items()
                                                     if k != "grid"}})
    for m in study.methods:
        nom = _method_row(nominal.methods[m])
        got = [o["methods"][m] for o in ok if m in o["methods"]]
        metrics = {k: interval([r[k] for r in got]) for k in (*CONFIG_KEYS, "psi")}
        for k in nom:
            if k.endswith(("_on_rad", "_off_rad")):
                metrics[k] = interval(_unwrap([r[k] for r in got if k in r], nom[k]))
        same = [np.allclose(r["grid"], nom["grid"], atol=1e-9) for r in got]
        block["methods"][str(m)] = {
            "nominal": {k: v for k, v in nom.items() if k != "grid"},
            "metrics": metrics,
            "probability_same_optimum": float(np.mean(same)) if same else None}
    return {"summary": block, "draws": rows}
