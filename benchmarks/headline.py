"""Headline figures: one timed run of each case against its documented target.

    python benchmarks/headline.py [--only NAME ...]

Run before every stop. Each case reuses the functions of the benchmark script named below,
is run ONCE (no best-of-3; no warm-up unless its detail says so) in the default
configuration (FESMSK_CODEGEN is not touched; the summary says whether it was set), and
prints

    HEADLINE <name> value=<x><unit> target=<= <t><unit> met|NOT met  (<detail>)

then ``HEADLINE summary <k> of <n> met, total <s> s``. Exit code 0 when every case ran (a
missed target is a finding, not an error); 1 if a case crashed (its line then reads
``FAILED <error>``, and the other cases still run). Targets and their sources:

- identification_one_subject <= 2 s, max(wall, CPU) on one core, example subject S001
  (issue 21; benchmarks/identification.py docstring; docs/identification.md §4 "Speed").
- c25_3s <= 5 s build + solve, Solve_Succeeded (docs/predictive.md, "Targets").
- periodic_rev <= 1 s build + solve (docs/predictive.md, "Targets").
- moco_crank_muscle_driven <= 5 s compile + build + solve (docs/predictive.md, Moco section).
- closed_loop_30s <= 10 s wall for the 30 s Ramos 2017 QHG-PI run (docs/control.md "Speed",
  benchmarks/simulation.py docstring).
- seat_study_reduced_grid <= 12.0 s: the full six-subject study, the only grid
  benchmarks/seat_study.py has; 12.0 s is the figure of docs/seat_study.md "Numerics and
  speed" (8.5-15.2 s depending on load), which states no explicit target.
- rowing_stroke_ocp <= 5 s build + solve, tracking guess (docs/rowing.md, issue 12).
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path

# as benchmarks/identification.py: its "one core" target assumes single-threaded BLAS
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))   # the benchmark scripts

CASES = []      # (name, target, unit, fn); fn() -> (value, ok, detail), ok: extra condition


def case(name, target, unit="s"):
    def register(fn):
        CASES.append((name, target, unit, fn))
        return fn
    return register


def succeeded(status):
    return status == "Solve_Succeeded"


@case("identification_one_subject", 2.0)    # issue 21: "≤ 2 s per subject on one core"
def identification():
    from fesmsk._paths import models_dir
    from fesmsk.io.isometric import load_subject
    from fesmsk.ocp.identification import identify_subject

    t0, c0 = time.perf_counter(), time.process_time()
    res = identify_subject(load_subject(models_dir() / "example_data" / "S001"))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = sum(len(r.grids1) + len(r.grids2) for r in res.values())
    return max(wall, cpu), True, (f"S001, {len(res)} muscles, {n} contractions; wall {wall:.2f} s, "
                                  f"CPU {cpu:.2f} s; no warm-up, includes first-call caches")


_PLANT = {}


def predictive(name):
    import predictive as bench      # benchmarks/predictive.py

    if "p" not in _PLANT:
        t0 = time.perf_counter()
        _PLANT["p"], _PLANT["s"] = bench.plant(), time.perf_counter() - t0
    _, r = bench.run_case(_PLANT["p"], name)
    if r is None:
        return math.nan, False, "SolverError"
    return (r.guess_s + r.build_s + r.solve_s, succeeded(r.solution.status),
            f"{r.solution.status}, {r.iterations} it, build {r.guess_s + r.build_s:.2f} s, "
            f"solve {r.solve_s:.2f} s; plant compile {_PLANT['s']:.2f} s excluded")


@case("c25_3s", 5.0)                        # docs/predictive.md: "c25_3s ≤ 5 s"
def c25_3s():
    value, ok, detail = predictive("c25_3s")
    return value, ok, detail + "; first OCP of the process"


@case("periodic_rev", 1.0)                  # docs/predictive.md: "periodic_rev ≤ 1 s"
def periodic_rev():
    return predictive("periodic_rev")


@case("moco_crank_muscle_driven", 5.0)      # docs/predictive.md: "(target ≤ 5 s; ...)"
def moco_crank():
    import moco_crank as bench      # benchmarks/moco_crank.py
    from fesmsk.errors import SolverError
    from fesmsk.ocp.predictive import DirectCollocation, solve

    t0 = time.perf_counter()
    f = bench.problem("muscle", 50)
    try:        # as moco_crank.main, muscle case only
        s = solve(f, DirectCollocation(3, 1), max_iter=3000)
        status, it = s.status, s.iterations
    except SolverError as exc:
        status, it = exc.status, exc.stats.get("iterations")
    wall = time.perf_counter() - t0
    return wall, succeeded(status), f"{status}, {it} it, 50 intervals, compile+build+solve"


@case("closed_loop_30s", 10.0)              # docs/control.md "Speed": "target ≤ 10 s"
def closed_loop():
    import simulation as bench      # benchmarks/simulation.py
    from fesmsk.sim import simulate

    spec = dict(bench.controller_specs())["qhg-pi"]   # as simulation.controller_runs
    t0 = time.perf_counter()
    plant, _, prog, opts, _ = spec.resolved().build()
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    tr = simulate(plant, prog, opts)
    wall = time.perf_counter() - t0
    rmse = "/".join(f"{w['rmse_rad_s']:.3f}" for w in tr.metrics["windows"])
    return wall, True, (f"qhg-pi, {opts.duration_s:g} s simulated, RMSE {rmse} rad/s, "
                        f"{bench.OPENSIM_RUN_S / wall:.0f}x OpenSim; build {t_build:.2f} s excluded")


@case("seat_study_reduced_grid", 12.0)      # docs/seat_study.md "Numerics and speed": 12.0 s
def seat_study():
    import seat_study as bench      # benchmarks/seat_study.py (its names, its grid)

    spec = bench.GridSpec()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        results, _, _ = bench.run_seat_study(bench.load_subjects(), spec, tmp, workers=2,
                                             progress=False)
        wall = time.perf_counter() - t0
    n = sum(r.n_feasible for r in results) * spec.q_tr_values().size * 2
    return wall, True, (f"{len(results)} subjects x 2 methods, {n} evaluations, workers=2; "
                        "benchmark's only grid (no reduced one); no explicit target in docs")


@case("rowing_stroke_ocp", 5.0)             # docs/rowing.md: "build + solve ... (≤ 5 s met"
def rowing():
    from fesmsk.anthropometry import Subject
    from fesmsk.errors import SolverError
    from fesmsk.studies.rowing_stroke import solve_stroke, stroke_ocp_plant

    t0 = time.perf_counter()    # as benchmarks/rowing.py --ocp --guesses tracking
    plant = stroke_ocp_plant(Subject(1.80, 75.0, "male"))
    compile_s = time.perf_counter() - t0
    try:
        res = solve_stroke(plant, 24.0, 0.30, max_iter=500, guess="tracking")
    except SolverError as exc:
        return math.nan, False, f"{exc.status or 'failed'}"
    sol = res.solution
    return (res.build_s + res.solve_s, succeeded(sol.status),
            f"{sol.status}, {sol.iterations} it, build {res.build_s:.2f} s, solve "
            f"{res.solve_s:.2f} s; compile {compile_s:.2f} s + guess/formulation "
            f"{res.formulation_s:.2f} s excluded")


def main(argv) -> int:
    only = set(argv[argv.index("--only") + 1:]) if "--only" in argv else None
    t_start, n_met, n_run, failed = time.perf_counter(), 0, 0, False
    for name, target, unit, fn in CASES:
        if only and name not in only:
            continue
        n_run += 1
        try:
            value, ok, detail = fn()
        except Exception as exc:     # noqa: BLE001  (report and go on with the others)
            traceback.print_exc(file=sys.stderr)
            print(f"HEADLINE {name} FAILED {type(exc).__name__}: {exc}", flush=True)
            failed = True
            continue
        met = ok and value <= target
        n_met += met
        print(f"HEADLINE {name} value={value:.2f}{unit} target=<= {target:g}{unit} "
              f"{'met' if met else 'NOT met'}  ({detail})", flush=True)
    codegen = os.environ.get("FESMSK_CODEGEN")
    print(f"HEADLINE summary {n_met} of {n_run} met, total {time.perf_counter() - t_start:.1f} s "
          f"(FESMSK_CODEGEN {'=' + codegen if codegen is not None else 'not set'})", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
