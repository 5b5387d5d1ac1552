"""``fesmsk identify``: per-subject Ding 2007 + a(θ) + Anderson identification, in batch."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import number, input_path
from fesmsk._commands._cluster import add_tls_args, tls_of

_EPILOG = """examples:
  fesmsk identify models/example_data --out results/identification
  fesmsk identify data/S001 data/S002 --out out --workers 2 --force
  fesmsk identify data --out out --scheduler tcp://127.0.0.1:8786   (pip install "fesmsk[cluster]")
  fesmsk identify data --out out --scheduler tls://HOST:8786 --scheduler-tls-ca ca.pem \
        --scheduler-tls-cert client.pem --scheduler-tls-key client.key
Writes OUT/<subject>/params.json + fit.png (or error.json) and OUT/summary.csv (every subject
folder in OUT: status ok | poor-fit | failed | interrupted, the reason, what this run did).
A subject is redone when its data or the options changed (content hash). One run per OUT at a
time. Ctrl-C: no new subjects, running ones get 7 s to finish (Ctrl-C again stops them at
once), summary.csv is written, exit status 130. Exit status 1 if any subject is not ok."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "identify", help="identify muscle parameters from isometric trials (batch)",
        description="Coelho-Magalhaes 2025 steps 1-2 (tau1, tau2, K_m; a(theta) polynomial) and "
                    "Anderson torque generators for every subject folder, on a local process "
                    "pool or a Dask cluster. Subjects already done are skipped unless --force.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+", metavar="DIR", type=input_path,
                   help="subject folders or folders containing subject folders")
    p.add_argument("--out", required=True, help="output folder")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=number(0, 256, integer=True), default=None,
                   help="local worker processes (default: CPU count; 0 = in this process)")
    g.add_argument("--scheduler", default=None,
                   help="Dask scheduler address tcp://HOST:PORT (runs the same tasks there)")
    add_tls_args(p)
    p.add_argument("--force", action="store_true", help="redo subjects even if unchanged")
    p.add_argument("--no-plot", action="store_true", help="skip the fit PNGs")
    p.add_argument("--no-frequency-series", action="store_true",
                   help="ignore frequency_series trials (Coelho 2025 analysis; by default step 1 "
                        "uses them with the force scale of their knee angle)")
    p.add_argument("--no-delay", action="store_true",
                   help="do not identify an electromechanical delay (Coelho 2025 model)")
    p.add_argument("--no-drift", action="store_true",
                   help="do not identify a force drift over the session")
    p.add_argument("--no-outlier-rejection", action="store_true",
                   help="fit every sample (default: drop samples beyond 5 robust sigma)")
    p.add_argument("--codegen", choices=("off", "on", "cached", "auto"), default=None,
                   help="the fit's step functions as compiled C, cached on disk (default auto: "
                        "FESMSK_CODEGEN if set, else on when a C compiler is found; the first "
                        "run on a machine pays a ~6 s compile)")
    p.add_argument("--hessian", choices=("auto", "gauss-newton", "exact"), default=None,
                   help="IPOPT's Hessian (default auto: Gauss-Newton, the exact one when it "
                        "does not converge)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from fesmsk.studies.specs import IdentificationJob

    job = IdentificationJob(data=tuple(args.dirs),
                            frequency_series=not args.no_frequency_series,
                            delay=not args.no_delay, drift=not args.no_drift,
                            reject_outliers=not args.no_outlier_rejection,
                            plot=not args.no_plot,
                            **{k: getattr(args, k) for k in ("codegen", "hessian")
                               if getattr(args, k) is not None})
    rows = job.run(args.out, progress=not args.no_progress, workers=args.workers,
                   scheduler=args.scheduler, tls=tls_of(args), force=args.force)
    return report_identification(rows, args.out)


def report_identification(rows, out) -> int:
    """Print one line per subject and the count; the exit status (130 on an interrupt, 1 if
    any subject is not ok)."""
    import sys
    for r in rows:
        why = r["error"] or r["reason"]
        print(f"{r['subject']}: {r['status']} ({r['run']})" + (f" - {why}" if why else ""))
    ok = sum(r["status"] == "ok" for r in rows)
    print(f"{ok} of {len(rows)} subjects ok; summary: {out}/summary.csv")
    if rows.interrupted_by is not None:
        import signal
        print(f"interrupted ({signal.Signals(rows.interrupted_by).name})", file=sys.stderr)
        return 128 + rows.interrupted_by
    return 0 if ok == len(rows) else 1
