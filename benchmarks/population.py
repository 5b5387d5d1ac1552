"""Population campaign throughput on a Dask LocalCluster (127.0.0.1) with 1 and 2 workers.

Usage: python benchmarks/population.py [--subjects 200] [--stages synth,identify]
       [--seed 1] [--no-synth-once]

Runs fesmsk.studies.population.run_population for N subjects on a LocalCluster of one worker
process, then of two (threads_per_worker=1, bound to 127.0.0.1), each into a fresh folder
(by default the synth stage runs once beforehand, timed on its own line, and both runs start
from copies of its data: they time the later stages), and
prints per run the wall time, per stage the throughput (subjects per minute of wall time) and
the median seconds of one task, the driver's peak RSS, and the ratio of the two runs (the
baseline is the 1-worker run of this invocation). Then the scheduler overhead per task
(1000 no-op tasks through the same submit/wait loop) and, from the measured 1→2 speed-up S2,
Amdahl's serial fraction f = 2/S2 − 1 and the projected throughput for 8 and 64 workers,
1/(f + (1 − f)/n) × the 1-worker rate (an upper bound: it assumes the scheduler, the disk and
the network keep up).
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _noop(i):
    return i


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, default=200)
    ap.add_argument("--stages", default="synth,identify")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--synth-once", action=argparse.BooleanOptionalAction, default=True,
                    help="synthesize the subjects once (2 workers, timed on its own line) and "
                         "time the later stages with 1 and 2 workers on copies of that data "
                         "(default; --no-synth-once times synth in both runs as well)")
    args = ap.parse_args()
    import shutil

    from distributed import LocalCluster

    from fesmsk.parallel import TaskRunner
    from fesmsk.studies.population import run_population

    stages = [s for s in args.stages.split(",") if s]
    rates = {}
    with tempfile.TemporaryDirectory() as tmp:
        shared = args.synth_once and "synth" in stages and len(stages) > 1
        if shared:
            with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                              host="127.0.0.1", dashboard_address=None) as cluster:
                t0 = time.perf_counter()
                rows = run_population(args.subjects, os.path.join(tmp, "synth"),
                                      scheduler=cluster.scheduler_address, seed=args.seed,
                                      stages=["synth"], progress=False)
                wall = time.perf_counter() - t0
            secs = sorted(r["seconds"] for r in rows["synth"])
            print(f"{args.subjects} subjects synthesized once, 2 workers: {wall:.1f} s wall, "
                  f"{60 * args.subjects / wall:.1f} subjects/min, median task "
                  f"{secs[len(secs) // 2]:.2f} s (load average {os.getloadavg()[0]:.2f})")
        timed = [s for s in stages if not (shared and s == "synth")]
        for w in (1, 2):
            folder = os.path.join(tmp, f"w{w}")
            if shared:        # the finished synth rows are read back, not redone
                shutil.copytree(os.path.join(tmp, "synth", "data"), os.path.join(folder, "data"))
                shutil.copytree(os.path.join(tmp, "synth", "rows"), os.path.join(folder, "rows"))
            with LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                              host="127.0.0.1", dashboard_address=None) as cluster:
                t0 = time.perf_counter()
                rows = run_population(args.subjects, folder,
                                      scheduler=cluster.scheduler_address, seed=args.seed,
                                      stages=stages, progress=False)
                wall = time.perf_counter() - t0
                rows = {s: rs for s, rs in rows.items() if s in timed}
                rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
                rates[w] = args.subjects / wall
                print(f"{args.subjects} subjects ({', '.join(timed)}), {w} "
                      f"worker{'s' if w > 1 else ''}: "
                      f"{wall:.1f} s wall, {60 * rates[w]:.1f} subjects/min end to end, "
                      f"driver peak RSS {rss_mb:.0f} MB (load average "
                      f"{os.getloadavg()[0]:.2f})")
                if w == 1:   # the work of all tasks, one core
                    task_s1 = sum(r["seconds"] for rs in rows.values() for r in rs
                                  if r["status"] != "skipped")
                n_tasks = sum(len(rs) for rs in rows.values())
                for s, rs in rows.items():
                    secs = sorted(r["seconds"] for r in rs if r["status"] != "skipped")
                    ok = sum(r["status"] == "ok" for r in rs)
                    med = secs[len(secs) // 2] if secs else float("nan")
                    print(f"  {s:>8}: {ok}/{len(rs)} ok, median task {med:.2f} s, "
                          f"task time {sum(secs):.1f} s in total, "
                          f"{60 * ok / wall:.1f} subjects/min of wall time")
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            with TaskRunner(scheduler=cluster.scheduler_address) as run:
                t0 = time.perf_counter()
                pending = set()
                for i in range(1000):
                    pending.add(run.submit(_noop, i))
                    if len(pending) >= 8:
                        _, pending = run.wait_any(pending)
                while pending:
                    _, pending = run.wait_any(pending)
                total_s = time.perf_counter() - t0
    print(f"scheduler overhead: {total_s * 1e3 / 1000:.2f} ms per no-op task "
          f"(1000 tasks in {total_s:.2f} s, 8 in flight, 2 workers)")
    s2 = rates[2] / rates[1]
    f_ratio = min(max(2.0 / s2 - 1.0, 0.0), 1.0)
    # the driver's share: scheduler round trip per task against the work of a task
    f_sched = min(total_s / 1000 * n_tasks / task_s1, 1.0)
    f = max(f_ratio, f_sched)
    print(f"ratio 2 workers / 1 worker: {s2:.2f} (ideal 2.00 on 2 free cores; "
          f"os.cpu_count() = {os.cpu_count()})")
    print(f"serial fraction: {f_ratio:.4f} from the ratio, {f_sched:.4f} from the scheduler "
          f"overhead per task; the larger, {f:.4f}, is projected")
    for n in (8, 64):
        proj = rates[1] / (f + (1 - f) / n)
        print(f"projected for {n} workers (Amdahl): {60 * proj:.0f} subjects/min")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
