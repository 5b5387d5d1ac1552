"""Identification speed: one subject (both steps), and a synthetic batch with 1 and 2 workers.

Usage: python benchmarks/identification.py [--subjects 20] [--seed 1]
Prints the wall time of one example subject (models/example_data/S001: quadriceps and
hamstrings, steps 1 + 2 + a(θ) + Anderson + held-out check, in this process, one core), then
the throughput of an N-subject synthetic batch on the local process pool with 1 and with 2
workers (same tasks, plots off) and their ratio (the baseline is the 1-worker run of the same
invocation). Target (issue 21): one subject in at most 2 s on one core (issue 5's was 10 s).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    from fesmsk._paths import models_dir
    from fesmsk.io.isometric import load_subject
    from fesmsk.ocp.identification import identify_subject, run_batch, synthesize

    data = load_subject(models_dir() / "example_data" / "S001")
    identify_subject(data)                          # warm-up: imports, CasADi caches
    t0, c0 = time.perf_counter(), time.process_time()
    res = identify_subject(data)
    t_one, c_one = time.perf_counter() - t0, time.process_time() - c0
    n_trials = sum(len(r.grids1) + len(r.grids2) for r in res.values())
    print(f"one subject (S001, {len(res)} muscles, {n_trials} fitted contractions, steps 1+2): "
          f"{t_one:.2f} s wall, {c_one:.2f} s CPU (one core)  "
          f"[target <= 2 s: {'met' if max(t_one, c_one) <= 2 else 'NOT met'}]")
    print(f"  load average during the run: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for m, r in res.items():
        print(f"  {m}: step1 {r.timings_s['step1']:.2f} s, step2 {r.timings_s['step2']:.2f} s, "
              f"total {r.timings_s['total']:.2f} s")

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        synthesize(os.path.join(tmp, "data"), args.subjects, args.seed)
        print(f"synthesised {args.subjects} subjects in {time.perf_counter() - t0:.1f} s")
        rates = {}
        for w in (1, 2):
            t0 = time.perf_counter()
            rows = run_batch([os.path.join(tmp, "data")], os.path.join(tmp, f"out{w}"),
                             workers=w, progress=False, plot=False)
            dt = time.perf_counter() - t0
            ok = sum(r["status"] == "ok" for r in rows)
            rates[w] = args.subjects / dt
            print(f"batch of {args.subjects} subjects, {w} worker{'s' if w > 1 else ''}: "
                  f"{dt:.1f} s, {rates[w] * 60:.1f} subjects/min ({ok} ok; load average "
                  f"{os.getloadavg()[0]:.2f})")
        print(f"throughput ratio 2 workers / 1 worker: {rates[2] / rates[1]:.2f} "
              f"(ideal 2.00 on 2 free cores; os.cpu_count() = {os.cpu_count()}; other "
              "processes on a shared machine lower it)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
