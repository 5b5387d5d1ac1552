"""Uncertainty-propagation benchmark: wall time of N draws of a closed-loop run and of an
optimal pattern's replay, one line per case.

Run: ``python benchmarks/uncertainty.py [--draws 200] [--workers 2]`` (from the repository
root). The subject: one virtual subject of ``fesmsk data synth`` (seed 3, σ = 0.3 N·m,
coelho2025+frequency) identified by ``fesmsk identify`` (not timed). Cases::

    BENCHMARK uncertainty closed_loop draws= workers= wall_s= per_draw_s= nominal_s= ratio=
        cpu_s= load1=
        (the 10 s ``fesmsk simulate --params P --controller pi --cadence-rpm 20`` run on N
         draws; ratio = wall of the draws / N × the nominal run's wall, in the same run)
    BENCHMARK uncertainty pattern_replay draws= workers= wall_s= per_draw_s=
        (a 1 s optimal pattern at 2 rad/s replayed on N draws)
    BENCHMARK uncertainty linearised wall_s= <metric>_sd_lin= <metric>_sd_sampled= ratio=
        (the same pattern's delta-method band, fesmsk.studies.linearised, against the
         sampled draws' standard deviations; goal: ≤ 2 s)

    BENCHMARK uncertainty robust scenarios=20 duration_s=3 plants_s= warm_start_s= bounded_nominal_s= build_s=
        solve_s= wall_s= iterations= status= target_60s=
        (``fesmsk optimise --params P --duration-s 3 --robust 20``: the default 3 s Coelho 2025
         problem, rolling start at 4.4 rad/s; the scenario OCP after the nominal solve, which
         is not timed; goal: ≤ 60 s)

Issue 20's goal for the first: 200 draws ≤ 60 s on 2 workers. The closed-loop line also
prints ``cpu_s`` (CPU seconds of the draws, this process and its pool workers) and the
machine's 1-minute load: on a shared machine, cpu_s / workers is the wall time on idle
cores. ``compile_s``: one plant's full compile (a draw is built from the subject's compiled
template instead, ``fesmsk.plants.cycling.plant_at``).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--draws", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-closed-loop", action="store_true",
                    help="only the pattern cases (the closed-loop draws take minutes)")
    ap.add_argument("--robust-only", action="store_true",
                    help="only the robust case (--robust 20 on the 3 s problem)")
    ap.add_argument("--scenarios", type=int, default=20)
    a = ap.parse_args(argv)
    from fesmsk.cli import main as cli
    from fesmsk.sim import simulate
    from fesmsk.studies.cycling_run import build_cycle_plant
    from fesmsk.studies.specs import (ControllerSpec, CyclingRun, IdentifiedSubject,
                                      ReferenceSpec, SubjectSpec)

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cli(["data", "synth", "--subjects", "1", "--seed", "3", "--noise-nm", "0.3",
             "--protocol", "coelho2025+frequency", "--out", str(tmp / "d")])
        cli(["identify", str(tmp / "d"), "--out", str(tmp / "i"), "--workers", "0",
             "--no-plot", "--no-progress"])
        p = tmp / "i" / "S001" / "params.json"
        ident = IdentifiedSubject(json.loads(p.read_text()), str(p))
    run = CyclingRun(subject=SubjectSpec(identified=ident),
                     reference=ReferenceSpec(profile="constant", cadence_rpm=20.0),
                     controller=ControllerSpec(law="pi"), duration_s=10.0)
    if not a.robust_only:
        if not a.skip_closed_loop:
            closed_loop(run, a, build_cycle_plant, simulate)
        _pattern_cases(ident, a)
    robust_case(ident, a)
    return 0


def robust_case(ident, a) -> None:
    """``--robust K`` on the default 3 s problem: the scenario OCP's build and solve."""
    from fesmsk.errors import SolverError
    from fesmsk.studies.predictive import run_predictive_study
    from fesmsk.studies.robust import ROBUST_SEED_OFFSET, robust_pattern
    from fesmsk.studies.specs import PredictiveStudy, SubjectSpec
    study = PredictiveStudy(subject=SubjectSpec(identified=ident), duration_s=3.0)
    nominal = run_predictive_study(study)
    t0 = time.perf_counter()
    try:
        r = robust_pattern(study, nominal, a.scenarios, ROBUST_SEED_OFFSET)["summary"]
    except SolverError as exc:
        wall = time.perf_counter() - t0
        print(f"BENCHMARK uncertainty robust scenarios={a.scenarios} duration_s=3 "
              f"wall_s={wall:.1f} status={exc.status} target_60s=missed", flush=True)
        return
    wall = time.perf_counter() - t0
    print(f"BENCHMARK uncertainty robust scenarios={a.scenarios} duration_s=3 "
          f"plants_s={r['plants_s']:.1f} warm_start_s={r['warm_start_s']:.1f} "
          f"bounded_nominal_s={(r['bounded_nominal'] or {}).get('wall_time_s', 0.0):.1f} "
          f"build_s={r['build_time_s']:.1f} solve_s={r['solve_time_s']:.1f} "
          f"wall_s={wall:.1f} iterations={r['iterations']} status={r['status']} "
          f"codegen={r['codegen'].split()[0]} "
          f"price_of_robustness_rel={r['price_of_robustness_rel']:+.4f} "
          f"target_60s={'met' if wall <= 60 else 'missed'}", flush=True)


def closed_loop(run, a, build_cycle_plant, simulate) -> None:
    from fesmsk.studies.specs import CyclingRun
    t0 = time.perf_counter()
    plant, _ = build_cycle_plant(run.subject, run.ergometer, run.muscles)
    compile_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    plant, _, prog, opts, _ = run.build()
    tr = simulate(plant, prog, opts)
    nominal = time.perf_counter() - t0
    c0 = _cpu_s()
    t0 = time.perf_counter()
    res = CyclingRun(**{**run.__dict__, "uncertainty_draws": a.draws}).run(workers=a.workers)
    wall = time.perf_counter() - t0 - nominal
    cpu = _cpu_s() - c0 - nominal
    fails = res.uncertainty["summary"]["failed"]
    print(f"BENCHMARK uncertainty closed_loop draws={a.draws} workers={a.workers} "
          f"wall_s={wall:.1f} per_draw_s={wall / a.draws:.3f} nominal_s={nominal:.2f} "
          f"compile_s={compile_s:.2f} ratio={wall / (a.draws * nominal):.2f} failed={fails} "
          f"cpu_s={cpu:.1f} load1={os.getloadavg()[0]:.2f} "
          f"target_60s={'met' if wall <= 60 else 'missed'}", flush=True)
    del tr


def _cpu_s() -> float:
    """CPU seconds of this process and its finished children (the pool's workers, once the
    pool is shut down): with other jobs on the machine, cpu_s / workers is the wall time the
    draws would take on idle cores (the wall includes the waits for a core)."""
    import resource
    return sum(getattr(resource.getrusage(w), f) for w in (resource.RUSAGE_SELF,
                                                           resource.RUSAGE_CHILDREN)
               for f in ("ru_utime", "ru_stime"))


def _pattern_cases(ident, a) -> None:
    from fesmsk.studies.specs import PredictiveStudy, SubjectSpec
    from fesmsk.studies.uncertainty import propagate_pattern
    study = PredictiveStudy(subject=SubjectSpec(identified=ident), duration_s=1.0,
                            cadence_rad_s=2.0, method="shooting")
    sres = study.run()
    t0 = time.perf_counter()
    samp = propagate_pattern(study, sres, a.draws, 0, a.workers)
    wall = time.perf_counter() - t0
    print(f"BENCHMARK uncertainty pattern_replay draws={a.draws} workers={a.workers} "
          f"wall_s={wall:.1f} per_draw_s={wall / a.draws:.3f}", flush=True)
    # the linearised band of the same pattern, against the sampled one (same run)
    import numpy as np
    from fesmsk.studies.linearised import linearised_pattern
    from fesmsk.studies.uncertainty import pattern_of
    t0 = time.perf_counter()
    lin = linearised_pattern(study, pattern_of(sres))
    lwall = time.perf_counter() - t0
    ok = [d for d in samp["draws"] if not d["error"]]
    parts = []
    for k in ("mean_cadence_rad_s", "mean_muscle_power_W"):
        sd_s = float(np.std([d[k] for d in ok], ddof=1))
        sd_l = lin["metrics"][k]["sd"]
        parts.append(f"{k}_sd_lin={sd_l:.3g} {k}_sd_sampled={sd_s:.3g} "
                     f"{k}_ratio={sd_l / sd_s:.2f}")
    print(f"BENCHMARK uncertainty linearised wall_s={lwall:.2f} {' '.join(parts)} "
          f"p_met_lin={lin['probability_target_met']:.3f} "
          f"p_met_sampled={samp['summary']['probability_target_met']:.3f} "
          f"target_2s={'met' if lwall <= 2 else 'missed'}", flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
