"""Closed-loop FES-cycling studies of the seeds, rerun on fesmsk's model (docs/control.md).

Run (from the repository root)::

    python pipelines/control_studies/run.py --out results/control_studies --workers 2
    python pipelines/control_studies/run.py --study ramos --quick --out results/cs_quick

Studies (``--study all`` runs the three):

``ramos``  Ramos 2017 ch. 5 protocol (``--reference-profile ramos2017``: 30 s, 200°/s then
           300°/s at 20 s, windows t1 = 14–19 s and t2 = 24–29 s, T_s 0.02 s, ideal sensor,
           QHG channels) for the controllers of :data:`RAMOS_CONTROLLERS` (Ramos's printed
           presets and fesmsk's in models/controllers/fesmsk_cycling.yaml), on subjects of
           1.70 / 1.80 / 1.90 m (mass 75 kg as Ramos's model), each without disturbance, with
           ±5° feedback noise, a 2 N·m·s/rad damping load and Ramos's fatigue (T_f = T_r = 30 s).
           Writes ``ramos.csv`` (one row per run), ``ramos_table1.csv`` (t2 RMSE for PI, PI+OSC
           and FLC vs Ramos's Table 1) and ``ramos_bars.png``.
``abdulla`` Abdulla 2021 quadriceps-only cycling with the Sugeno-clutched flywheel and the
           Table 3 fuzzy controller at 35, 45 and 55 rpm (Table 4): ``abdulla.csv``.
``rothe``  Rothe 2001 staircase [50 30 60 30 40 80 70 30] rpm (10 s each) with the RST law
           designed on the plant's own PRBS/ARX experiment, Rothe's encoder chain at
           T_s = 0.1 s: ``rothe.csv`` (per step: mean, RMSE over its last 5 s) and
           ``rothe_staircase.png``.

Every row is one ``fesmsk simulate`` run, given by its command-line arguments in the
``command`` column (rerun any row with ``fesmsk simulate <command> --out D``). Runs are
spread over ``--workers`` processes (``fesmsk.parallel.TaskRunner``; ``--scheduler`` for
Dask); a failing run is a row with its error, never a lost study.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from pathlib import Path

import numpy as np

#: (label, Ramos's class, controller preset, channels, all heights?) of the Ramos study
RAMOS_CONTROLLERS = (
    ("QH-PI 2", "PI", "qh-pi2", "QH", False),
    ("QHG-PI", "PI", "qhg-pi", "QHG", True),
    ("QHG-PID", "PID", "qhg-pid", "QHG", False),
    ("QHG-PI+OSC", "PI+OSC", "qhg-pi-osc", "QHG", True),
    ("QHG-PI+OSC (crank FSC)", "PI+OSC", "qhg-pi-osc-crank", "QHG", True),
    ("QHG-Fuzzy", "FLC", "qhg-fuzzy", "QHG", True),
    ("QHG-Fuzzy (GA-tuned)", "FLC", "qhg-fuzzy-tuned", "QHG", True),
    ("QHG-Fuzzy-PI (fesmsk)", "FLC", "qhg-fuzzy-pi", "QHG", True),
)
HEIGHTS_M = (1.70, 1.80, 1.90)
#: (label, disturbance item of CyclingRun) of the disturbances (Ramos sec. 5.3.5-5.3.7)
DISTURBANCES = (("none", None), ("noise", "noise=5"), ("load", "load=2"),
                ("fatigue", "fatigue=ramos2017"))
#: Ramos 2017 Table 1 (Portuguese summary): RMSE (rad/s) at 300°/s (t2), PI / PI+OSC / FLC
RAMOS_TABLE_1 = {("none", 1.70): (0.3272, 0.4460, 0.2542),
                 ("none", 1.80): (0.1485, 0.1423, 0.1795),
                 ("none", 1.90): (0.6152, 0.5342, 0.1681),
                 ("noise", 1.70): (0.1971, 0.2049, 0.2041),
                 ("noise", 1.80): (0.1337, 0.2205, 0.1413),
                 ("noise", 1.90): (0.2862, 0.2561, 0.1386)}
#: the controller of each class in the Table 1 comparison (Ramos's QHG controllers)
TABLE_1_ROWS = {"PI": "QHG-PI", "PI+OSC": "QHG-PI+OSC", "FLC": "QHG-Fuzzy"}
def command_of(run) -> str:
    """The ``fesmsk simulate`` command line equivalent to ``run`` (for the tables' readers;
    the pipeline runs the spec itself)."""
    c, sub, ref = run.controller, run.subject, run.reference
    parts = ["fesmsk", "simulate", "--height-m", f"{sub.height_m:.2f}", "--mass-kg",
             f"{sub.mass_kg:g}", "--sex", sub.sex, "--reference-profile", ref.profile]
    parts += (["--controller-preset", c.preset] if c.preset else ["--controller", c.law])
    if c.channels != "QHG":
        parts += ["--channels", c.channels]
    if c.sensor != "ideal":
        parts += ["--sensor", c.sensor]
    for d in run.disturbances:
        parts += ["--disturbance", d]
    return shlex.join(parts)


def ramos_run(height_m: float, preset: str, channels: str = "QHG", disturbance=None):
    """The :class:`~fesmsk.studies.specs.CyclingRun` of one Ramos 2017 case (75 kg male)."""
    from fesmsk.studies.specs import ControllerSpec, CyclingRun, ReferenceSpec, SubjectSpec
    return CyclingRun(subject=SubjectSpec(height_m=height_m, mass_kg=75.0, sex="male"),
                      reference=ReferenceSpec(profile="ramos2017"),
                      controller=ControllerSpec(preset=preset, channels=channels),
                      disturbances=(disturbance,) if disturbance else ())


def run_case(run) -> dict:
    """Metrics of one :class:`~fesmsk.studies.specs.CyclingRun` (in memory, no files)."""
    from fesmsk.errors import FesmskError
    from fesmsk.sim import simulate

    t0 = time.perf_counter()
    try:
        plant, _, program, opts, _ = run.resolved().build()
        tr = simulate(plant, program, opts)
    except FesmskError as exc:
        return {"error": str(exc) or type(exc).__name__, "wall_s": time.perf_counter() - t0}
    m = tr.metrics
    out = {"wall_s": time.perf_counter() - t0, "rise_time_s": m.get("rise_time_s"),
           "overshoot_rad_s": m.get("overshoot_rad_s"), "revolutions": m.get("revolutions"),
           "error": ""}
    for i, w in enumerate(m["windows"], 1):
        for k in ("mean_rpm", "rmse_rad_s", "max_error_rad_s", "rmse_rpm", "max_error_rpm",
                  "efficiency_pct", "mean_intensity"):
            out[f"t{i}_{k}"] = w.get(k)
        for g, v in (w.get("mean_activation") or {}).items():
            out[f"t{i}_mean_activation_{g}"] = v
        for g, v in (w.get("nonzero_mean_activation") or {}).items():
            out[f"t{i}_nonzero_mean_activation_{g}"] = v
    out["_trace"] = {"t_s": tr.t_s[::10].tolist(), "rpm": tr.cadence_rpm[::10].tolist(),
                     "ref_rpm": (np.asarray(tr.reference_rad_s)[::10] * 30 / math.pi).tolist()}
    return out


def _map(cases: list, workers, scheduler, label: str) -> list[dict]:
    from tqdm import tqdm

    from fesmsk.parallel import TaskRunner

    bar = tqdm(total=len(cases), desc=label, unit="run", leave=False)
    with TaskRunner(workers, scheduler) as runner:
        outs = runner.map(run_case, [(run,) for _, run in cases], on_done=lambda: bar.update(1))
    bar.close()
    return [{**meta, "command": command_of(run), **res} for (meta, run), res in zip(cases, outs)]


# ----------------------------------------------------------------------------- Ramos 2017
def ramos_cases(quick: bool = False) -> list[tuple[dict, object]]:
    """(metadata, CyclingRun) of every Ramos 2017 case."""
    ctrls = RAMOS_CONTROLLERS
    heights, dists = HEIGHTS_M, DISTURBANCES
    if quick:
        ctrls = tuple(c for c in ctrls if c[0] in ("QHG-PI", "QHG-Fuzzy"))
        heights, dists = (1.80,), DISTURBANCES[:2]
    cases = []
    for label, cls, preset, channels, every_height in ctrls:
        for h in (heights if every_height else tuple(x for x in heights if x == 1.80)):
            for dname, dist in dists:
                cases.append(({"controller": label, "class": cls, "height_m": h,
                               "disturbance": dname}, ramos_run(h, preset, channels, dist)))
    return cases


def table_1(rows: list[dict]) -> list[dict]:
    """fesmsk's t2 RMSE next to Ramos's Table 1 (same controller class, height, condition)."""
    by = {(r["controller"], r["height_m"], r["disturbance"]): r for r in rows}
    out = []
    for (dist, h), ramos in RAMOS_TABLE_1.items():
        row = {"condition": dist, "height_m": h}
        for (cls, name), v in zip(TABLE_1_ROWS.items(), ramos):
            r = by.get((name, h, dist))
            row[f"{cls}_ramos_rad_s"] = v
            row[f"{cls}_fesmsk_rad_s"] = (r.get("t2_rmse_rad_s") if r and not r["error"]
                                          else None)
        out.append(row)
    return out


def plot_ramos(rows: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ctrls = list(dict.fromkeys(r["controller"] for r in rows))
    dists = list(dict.fromkeys(r["disturbance"] for r in rows))
    heights = sorted({r["height_m"] for r in rows})
    by = {(r["controller"], r["height_m"], r["disturbance"]): r for r in rows}
    fig, axes = plt.subplots(len(heights), 2, figsize=(11, 2.8 * len(heights)), squeeze=False,
                             constrained_layout=True)
    wdt = 0.8 / max(len(ctrls), 1)
    for i, h in enumerate(heights):
        for j, key in enumerate(("t1_rmse_rad_s", "t2_rmse_rad_s")):
            ax = axes[i, j]
            for k, c in enumerate(ctrls):
                vals = [by.get((c, h, d), {}).get(key) for d in dists]
                vals = [v if isinstance(v, (int, float)) and math.isfinite(v) else np.nan
                        for v in vals]
                ax.bar(np.arange(len(dists)) + (k - (len(ctrls) - 1) / 2) * wdt, vals, wdt,
                       label=c)
            ax.axhline(0.10, color="k", ls="--", lw=0.8)
            ax.set_xticks(range(len(dists)), dists)
            ax.set_ylabel("RMSE (rad/s)")
            ax.set_title(f"{h:.2f} m, {'t1 = 14-19 s, 200°/s' if j == 0 else 't2 = 24-29 s, 300°/s'}")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle("Ramos 2017 protocol on fesmsk (dashed: Ramos's QH-PI 2 RMSE 0.10 rad/s)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ----------------------------------------------------------------------------- Abdulla 2021
def abdulla_rows(workers, scheduler) -> list[dict]:
    from fesmsk.design.flywheel_study import StudySetup, evaluate_setting
    from fesmsk.parallel import TaskRunner

    setups = [StudySetup(cadence_rpm=c) for c in (35.0, 45.0, 55.0)]
    with TaskRunner(workers, scheduler) as runner:
        outs = runner.map(evaluate_setting, [(s,) for s in setups])
    return [{"cadence_rpm": s.cadence_rpm, **o} for s, o in zip(setups, outs)]


# ----------------------------------------------------------------------------- Rothe 2001
ROTHE_STEPS_RPM = (50, 30, 60, 30, 40, 80, 70, 30)


def rothe_rows(trace: dict) -> list[dict]:
    t, rpm = np.asarray(trace["t_s"]), np.asarray(trace["rpm"])
    rows = []
    for i, ref in enumerate(ROTHE_STEPS_RPM):
        sel = (t >= 10 * i + 5) & (t < 10 * (i + 1))
        e = rpm[sel] - ref
        rows.append({"step": i + 1, "t0_s": 10 * i + 5, "t1_s": 10 * (i + 1),
                     "reference_rpm": ref, "mean_rpm": float(np.mean(rpm[sel])),
                     "rmse_rpm": float(np.sqrt(np.mean(e ** 2)))})
    return rows


def plot_trace(trace: dict, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 3.2), constrained_layout=True)
    ax.plot(trace["t_s"], trace["ref_rpm"], "k--", lw=1, label="reference")
    ax.plot(trace["t_s"], trace["rpm"], lw=1, label="cadence")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("cadence (rpm)")
    ax.set_title(title)
    ax.legend()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    from fesmsk.io.atomic import write_csv, write_json

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--study", choices=("all", "ramos", "abdulla", "rothe"), default="all")
    p.add_argument("--quick", action="store_true",
                   help="Ramos study on QHG-PI and QHG-Fuzzy, 1.80 m, none and noise only")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--scheduler", default=None)
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summary = {"study": a.study, "quick": a.quick}
    if a.study in ("all", "ramos"):
        rows = _map(ramos_cases(a.quick), a.workers, a.scheduler, "ramos")
        for r in rows:
            r.pop("_trace", None)
        write_csv(out / "ramos.csv", rows)
        write_csv(out / "ramos_table1.csv", table_1(rows))
        plot_ramos(rows, out / "ramos_bars.png")
        summary["ramos"] = {"runs": len(rows), "failed": sum(bool(r["error"]) for r in rows),
                            "mean_run_wall_s": float(np.mean([r["wall_s"] for r in rows]))}
    if a.study in ("all", "abdulla"):
        rows = abdulla_rows(a.workers, a.scheduler)
        write_csv(out / "abdulla.csv", rows)
        summary["abdulla"] = rows
    if a.study in ("all", "rothe"):
        from fesmsk.studies.specs import ControllerSpec, CyclingRun, ReferenceSpec, SubjectSpec
        run_r = CyclingRun(subject=SubjectSpec(height_m=1.80, mass_kg=75.0, sex="male"),
                           reference=ReferenceSpec(profile="rothe2001-staircase"),
                           controller=ControllerSpec(law="rst", sensor="rothe", channels="QHG"))
        res = run_case(run_r)
        if res["error"]:
            summary["rothe"] = {"error": res["error"]}
        else:
            rows = rothe_rows(res["_trace"])
            write_csv(out / "rothe.csv", rows)
            plot_trace(res["_trace"], out / "rothe_staircase.png",
                       "Rothe 2001 staircase, RST on fesmsk's plant (Rothe encoder, T_s 0.1 s)")
            summary["rothe"] = {"command": command_of(run_r), "steps": rows,
                                "wall_s": res["wall_s"]}
    summary["wall_s"] = time.perf_counter() - t0
    write_json(out / "summary.json", summary)
    print(json.dumps({k: v for k, v in summary.items() if k in ("study", "wall_s", "ramos")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
