"""A virtual-population campaign: synthesize, identify, seat study and optimal pattern per subject.

Usage (from the repository root):

    python pipelines/population/run.py --subjects N [--workers W | --scheduler ADDR]
        --out DIR [--seed S] [--stages synth,identify,seat,pattern] [--no-progress]

The population model, the stages and what each writes are in fesmsk/studies/population.py
and docs/population.md. Resumable: kill it and rerun the same command; finished stages are
read back from DIR/rows/, only the rest is computed. Results: DIR/tables/<stage>.csv,
DIR/summary.json and four PNG figures (identification errors, quality status, seat optimum
against height, optimal pulse widths). --workers 0 runs in this process; the default is one
process per CPU; --scheduler tcp://127.0.0.1:8786 (or tls:// with --tls-ca/--tls-cert/--tls-key)
runs on a Dask cluster.
"""

from __future__ import annotations

import argparse
import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--stages", default="synth,identify,seat,pattern")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--tls-ca")
    ap.add_argument("--tls-cert")
    ap.add_argument("--tls-key")
    args = ap.parse_args(argv)
    from fesmsk.errors import FesmskError
    from fesmsk.studies.population import run_population
    tls = ({"ca": args.tls_ca, "cert": args.tls_cert, "key": args.tls_key}
           if args.tls_ca else None)
    try:
        rows = run_population(args.subjects, args.out, workers=args.workers,
                              scheduler=args.scheduler, seed=args.seed,
                              stages=[s.strip() for s in args.stages.split(",") if s.strip()],
                              progress=not args.no_progress, tls=tls)
    except FesmskError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for stage, rs in rows.items():
        ok = sum(r["status"] == "ok" for r in rs)
        print(f"{stage}: {ok}/{len(rs)} ok")
    print(f"wrote {args.out}/summary.json, {args.out}/tables/, figures")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
