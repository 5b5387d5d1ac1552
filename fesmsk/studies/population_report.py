"""The population campaign's report: one table per stage, summary.json, and four figures.

Written by :func:`fesmsk.studies.population.run_population` into its folder:

* ``tables/<stage>.csv``: one row per subject (status, reason, seconds, the stage's values);
* ``summary.json``: per stage the counts by status, the failures with their reasons, the
  median / total seconds and the throughput (subjects per minute of the campaign's wall
  time); per identified parameter the distribution of the error against the truth
  (median, 5th and 95th percentile, largest |error|); the quality-status counts;
* ``identification_errors.png``: histograms of the relative error of τ1, τ2, K_m (both
  muscles) against the synthetic truth;
* ``quality_status.png``: counts of ok / poor-fit / failed;
* ``seat_vs_height.png``: the seat-study optimum (l_x, l_y, l_cr) against height;
* ``pulse_widths.png``: the mean optimal pulse width per muscle.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import numpy as np

PARAMS = [(m, n) for m in ("quadriceps", "hamstrings") for n in ("tau1_s", "tau2_s", "km")]


def _num(v):
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) \
        and math.isfinite(float(v)) else None


def stage_summary(rows: list[dict], wall_s: float) -> dict:
    status = Counter(r["status"] for r in rows)
    secs = [r["seconds"] for r in rows if _num(r.get("seconds")) is not None
            and r["status"] != "skipped"]
    return {"counts": dict(status),
            "failures": [{"subject": r["subject"], "reason": r.get("reason", "")}
                         for r in rows if r["status"] == "failed"],
            "median_seconds": float(np.median(secs)) if secs else None,
            "total_seconds": float(np.sum(secs)) if secs else 0.0,
            "subjects_per_min": (60.0 * status.get("ok", 0) / wall_s) if wall_s > 0 else None}


def error_distribution(rows: list[dict]) -> dict:
    out = {}
    for m, n in PARAMS:
        e = np.array([v for r in rows if (v := _num(r.get(f"{m}_{n}_error_rel"))) is not None])
        if e.size:
            out[f"{m}_{n}"] = {"n": int(e.size), "median": float(np.median(e)),
                               "p05": float(np.percentile(e, 5)),
                               "p95": float(np.percentile(e, 95)),
                               "max_abs": float(np.max(np.abs(e)))}
    return out


def write_report(root: Path, rows: dict, *, wall_s: float, n: int, seed: int, model: dict,
                 workers, scheduler) -> dict:
    from fesmsk.io.atomic import write_csv, write_json  # noqa: PLC0415
    root = Path(root)
    (root / "tables").mkdir(parents=True, exist_ok=True)
    for stage, rs in rows.items():
        write_csv(root / "tables" / f"{stage}.csv", rs)
    ident = rows.get("identify", [])
    summary = {"format": "fesmsk-population", "format_version": 1, "subjects": n,
               "seed": seed, "population_model": model, "workers": workers,
               "scheduler": scheduler, "wall_seconds": round(wall_s, 3),
               "stages": {s: stage_summary(rs, wall_s) for s, rs in rows.items()},
               "quality_status": dict(Counter(r.get("quality") or r["status"]
                                              for r in ident)),
               "identification_error": error_distribution(ident)}
    write_json(root / "summary.json", summary)
    _figures(root, rows)
    return summary


def _figures(root: Path, rows: dict) -> None:
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    from fesmsk.io.atomic import write_png  # noqa: PLC0415
    ident = rows.get("identify", [])
    if ident:
        fig, axes = plt.subplots(2, 3, figsize=(11, 6))
        for ax, (m, n) in zip(axes.ravel(), PARAMS):
            e = [100 * v for r in ident if (v := _num(r.get(f"{m}_{n}_error_rel"))) is not None]
            if e:
                ax.hist(e, bins=min(30, max(5, len(e) // 3)), color="tab:blue")
            ax.axvline(0, color="k", lw=0.8)
            ax.set(title=f"{m} {n}", xlabel="identified − truth (%)", ylabel="subjects")
        fig.suptitle(f"identification error against the synthetic truth, {len(ident)} subjects")
        fig.tight_layout()
        write_png(fig, root / "identification_errors.png", dpi=110)
        fig, ax = plt.subplots(figsize=(5, 3.5))
        c = Counter(r.get("quality") or r["status"] for r in ident)
        keys = [k for k in ("ok", "poor-fit", "failed", "skipped") if k in c] + \
            sorted(k for k in c if k not in ("ok", "poor-fit", "failed", "skipped"))
        ax.bar(keys, [c[k] for k in keys], color="tab:green")
        ax.set(ylabel="subjects", title="identification quality")
        fig.tight_layout()
        write_png(fig, root / "quality_status.png", dpi=110)
    seat = [r for r in rows.get("seat", []) if r["status"] == "ok"]
    if seat:
        h = [r["height_m"] for r in seat]
        fig, ax = plt.subplots(figsize=(6, 4))
        for key, lab in (("l_x_m", "l_x (hip → crank, forward)"),
                         ("l_y_m", "l_y (hip → crank, down)"), ("l_cr_m", "crank length")):
            ax.plot(h, [100 * r[key] for r in seat], "o", ms=4, label=lab)
        ax.set(xlabel="height (m)", ylabel="cm", title="seat-study optimum (method 1)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        write_png(fig, root / "seat_vs_height.png", dpi=110)
    pat = [r for r in rows.get("pattern", []) if r["status"] == "ok"]
    if pat:
        cols = sorted({k for r in pat for k in r if k.startswith("mean_pulse_width_us_")})
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.boxplot([[r[c] for r in pat if _num(r.get(c)) is not None] for c in cols])
        ax.set_xticks(range(1, len(cols) + 1),
                      [c.replace("mean_pulse_width_us_", "") for c in cols], rotation=30)
        ax.set(ylabel="mean pulse width (µs)",
               title=f"optimal pattern (Coelho 2025, 3 s), {len(pat)} subjects")
        fig.tight_layout()
        write_png(fig, root / "pulse_widths.png", dpi=110)
