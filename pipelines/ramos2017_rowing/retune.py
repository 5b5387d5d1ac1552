"""Re-tune Ramos 2017's attractor controllers (Table 6.3) by GA on fesmsk's rowing plant.

Run: ``python pipelines/ramos2017_rowing/retune.py --variant att_osc --out out/retune_att_osc``
(``--population 10 --generations 10`` is the size Ramos used, sec. 4.4; ~5 min on 2 workers).

Ramos tuned a, b, ω_ref and q (attractors) or a_c1 (attractors + oscillators) by GA on his
OpenSim model (sec. 6.2.2, 6.2.3). Table 6.3's values do not carry over to fesmsk's plant
(docs/rowing.md: ATT+OSC stalls). The thesis gives no rowing fitness function, so this one is
ASSUMED, in the spirit of his cycling GA (error + activation terms, sec. 5.3):

    J = |spm − spm_target| / spm_target + stalls + 0.5 (mean_Q + mean_H)

on one 10 s run from rest (T_s = 0.02 s, the 1.80 m / 75 kg subject, the ramos2017_rowing
preset): a missing stroke rate (fewer than two strokes) counts as an error of 1. Writes
``evaluations.csv`` (every candidate, its metrics and J), ``best.json`` (the best parameters
and their metrics, with Table 6.3's for comparison) and ``best.png`` (the best run, Fig. 6.10
layout).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

#: the tuned parameters and their GA bounds per variant family (Ramos: a, b, ω_ref, q / a_c1)
BOUNDS = {"att": {"a": (1.0, 20.0), "b": (0.2, 5.0), "omega_ref_rad_s": (1.0, 4.0),
                  "q_per_m": (0.0, 8.0)},
          "att_osc": {"a": (1.0, 20.0), "b": (0.2, 5.0), "omega_ref_rad_s": (1.0, 4.0),
                      "a_c1_rad_s": (0.0, 6.0)}}
SPM_TARGET = 24.0          # the lower end of real FES rowing, 24-28 strokes/min (Davoodi 2002)


def fitness(m: dict, spm_target: float = SPM_TARGET) -> float:
    """J of a run's metrics (module docstring)."""
    spm = m.get("strokes_per_min", math.nan)
    err = 1.0 if not math.isfinite(spm) else abs(spm - spm_target) / spm_target
    act = m["mean_activation"]
    return float(err + m.get("stalls", 0) + 0.5 * (act["quadriceps"] + act["hamstrings"]))


def _simulate(variant: str, values: dict, duration_s: float):
    """(program, trajectory) of one 10 s run with Table 6.3 updated by ``values``."""
    from fesmsk.anthropometry import Subject
    from fesmsk.control.rowing_attractor import RAMOS2017_TABLE_6_3
    from fesmsk.studies.rowing import rowing_plant, rowing_program, run_rowing

    plant = rowing_plant(Subject(1.80, 75.0, "male"))          # compiled once per process
    params = dataclasses.replace(RAMOS2017_TABLE_6_3[variant], **values)
    prog = rowing_program(plant, variant, params=params)
    return prog, run_rowing(plant, prog, duration_s)


def _metrics(traj) -> dict:
    m = traj.metrics
    keep = ("strokes", "stalls", "strokes_per_min", "max_seat_velocity_m_s", "seat_travel_m",
            "efficiency_pct")
    out = {k: m[k] for k in keep}
    out["mean_activation"] = dict(m["mean_activation"])
    out["nonzero_mean_activation"] = dict(m["nonzero_mean_activation"])
    return out


def _run(variant: str, values: dict, duration_s: float) -> dict:
    return _metrics(_simulate(variant, values, duration_s)[1])


def _evaluate(task):
    variant, values, duration_s = task
    try:
        m = _run(variant, values, duration_s)
        return values, m, fitness(m)
    except Exception as exc:  # noqa: BLE001 - a candidate that breaks the run scores worst
        return values, {"error": f"{type(exc).__name__}: {exc}"}, 10.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", choices=("att", "att_amp", "att_osc", "att_osc_amp"),
                    default="att_osc")
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--generations", type=int, default=10)
    ap.add_argument("--seed", type=int, default=2017)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--duration-s", type=float, default=10.0)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    if args.population < 2 or args.generations < 1 or args.workers < 1:
        raise SystemExit("error: --population >= 2, --generations >= 1, --workers >= 1")

    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize
    from tqdm import tqdm

    from fesmsk.control.rowing_attractor import RAMOS2017_TABLE_6_3
    from fesmsk.io.atomic import atomic_write_text, write_csv

    fam = "att_osc" if "osc" in args.variant else "att"
    names = list(BOUNDS[fam])
    lo = np.array([BOUNDS[fam][n][0] for n in names])
    hi = np.array([BOUNDS[fam][n][1] for n in names])
    table = RAMOS2017_TABLE_6_3[args.variant]
    rows = []
    pool = ProcessPoolExecutor(max_workers=args.workers) if args.workers > 1 else None
    run_all = pool.map if pool is not None else map
    bar = tqdm(total=args.population * args.generations, desc="GA", unit="run")

    class Retune(Problem):
        def __init__(self):
            super().__init__(n_var=len(names), n_obj=1, xl=lo, xu=hi)

        def _evaluate(self, X, out, *a, **k):
            tasks = [(args.variant, dict(zip(names, map(float, x))), args.duration_s)
                     for x in X]
            res = list(run_all(_evaluate, tasks))
            for values, m, J in res:
                rows.append({"evaluation": len(rows), **values, "J": J,
                             **{k: v for k, v in m.items() if not isinstance(v, dict)},
                             **{f"mean_{g}": v for g, v in m.get("mean_activation",
                                                                  {}).items()}})
                bar.update(1)
            out["F"] = np.array([[J] for _, _, J in res])

    t0 = time.perf_counter()
    try:
        seed_x = np.clip([getattr(table, n) for n in names], lo, hi)
        sampling = np.vstack([seed_x, lo + (hi - lo) * np.random.default_rng(args.seed)
                              .random((args.population - 1, len(names)))])
        res = minimize(Retune(), GA(pop_size=args.population, sampling=sampling,
                                    eliminate_duplicates=True),
                       ("n_gen", args.generations), seed=args.seed, verbose=False)
    finally:
        bar.close()
        if pool is not None:
            pool.shutdown()
    wall = time.perf_counter() - t0
    best = dict(zip(names, map(float, res.X)))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "evaluations.csv", rows=rows)
    base = _run(args.variant, {}, args.duration_s)
    prog, traj = _simulate(args.variant, best, args.duration_s)
    tuned = _metrics(traj)
    summary = {"variant": args.variant, "fitness": "J = |spm - 24|/24 + stalls + 0.5 (mean_Q + "
               "mean_H) (ASSUMED; the thesis gives no rowing fitness)",
               "population": args.population, "generations": args.generations,
               "seed": args.seed, "evaluations": len(rows), "wall_s": wall,
               "table_6_3": {"params": {n: getattr(table, n) for n in names},
                             "metrics": base, "J": fitness(base)},
               "retuned": {"params": best, "metrics": tuned, "J": fitness(tuned)}}
    atomic_write_text(out / "best.json", json.dumps(summary, indent=2, default=float))
    from fesmsk.studies.rowing import rowing_columns
    from fesmsk.viz.rowing_plots import plot_rowing

    plot_rowing(rowing_columns(traj, prog), traj.metrics, out / "best.png",
                title=f"FES rowing, {args.variant} re-tuned")
    print(f"{args.variant}: J {fitness(base):.3f} (Table 6.3) -> {fitness(tuned):.3f} "
          f"(re-tuned {best}); {len(rows)} runs in {wall:.0f} s -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
