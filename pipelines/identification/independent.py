"""Identification of subjects from the independent generator: estimate vs truth, CI coverage.

Usage: python pipelines/identification/independent.py [--subjects 8] [--delay-s 0.020]
       [--drift 0.10] [--spikes 0.01] [--workers 0]
Writes ``--subjects`` quadriceps subjects with ``tests/reference_ding2007.py`` (seeds 100,
101, ...; a generator that shares no code with fesmsk: scipy DOP853 on Ding 2007 with the
whole pulse history, a skewed-Gaussian a(θ), a delay, a drift of the force scale over the
session and spikes), identifies them with ``fesmsk.ocp.identification.run_batch`` and prints,
per parameter, how often the 95 % CI holds the truth and the mean / largest relative error,
plus the largest relative error of a(θ) over 70-120°. Run from the repository root.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

KEYS = ("tau1_s", "tau2_s", "km", "delay_s", "drift_per_s", "omega1_rad_per_s",
        "omega2_rad_per_s")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, default=8)
    ap.add_argument("--delay-s", type=float, default=0.020)
    ap.add_argument("--drift", type=float, default=0.10, help="total drift over the session")
    ap.add_argument("--spikes", type=float, default=0.01, help="fraction of samples")
    ap.add_argument("--workers", type=int, default=0)
    args = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))
    from reference_ding2007 import draw_truth, make_subject

    from fesmsk.ocp.identification.batch import run_batch

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        truths = {}
        for i in range(args.subjects):
            rng = np.random.default_rng(100 + i)
            t = draw_truth(rng)
            make_subject(root / "data" / f"G{i:03d}", rng, t, delay_s=args.delay_s,
                         drift_total=args.drift, spike_fraction=args.spikes)
            truths[f"G{i:03d}"] = t
        rows = run_batch([root / "data"], root / "out", workers=args.workers, progress=False,
                         plot=False)
        cover = {k: 0 for k in KEYS}
        cover_gn = {k: [0, 0] for k in KEYS}     # (hits, n) with the Gauss-Newton se
        fixed = {k: 0 for k in KEYS}
        errs = {k: [] for k in KEYS}
        a_err, n = [], 0
        for r in rows:
            print(f"{r['subject']}: {r['status']} {r['reason'] or r['error'] or ''}")
            if r["status"] == "failed":
                continue
            n += 1
            tr = truths[r["subject"]]
            m = json.loads((root / "out" / r["subject"] / "params.json").read_text())
            m = m["muscles"]["quadriceps"]
            est = {**m["parameters"], **{k: m["anderson"][k] for k in KEYS[5:]}}
            for k in KEYS:
                if "ci95" not in est[k]:        # not identified (e.g. a delay that is not
                    fixed[k] += 1               # significant): fixed, no interval
                    continue
                lo, hi = est[k]["ci95"]
                cover[k] += lo <= tr[k] <= hi
                se_gn = est[k].get("se_gauss_newton")
                if se_gn is not None and np.isfinite(se_gn) and est[k].get("se"):
                    # the interval with the Gauss-Newton standard error (for ω1, ω2 the
                    # isokinetic fit's own, conditional on its fixed inputs); many samples:
                    # the normal quantile
                    half = 1.959964 * se_gn
                    c = est[k]["estimate"]
                    cover_gn[k][0] += c - half <= tr[k] <= c + half
                    cover_gn[k][1] += 1
                d = est[k]["estimate"] - tr[k]
                errs[k].append(d / tr[k] if tr[k] else d)   # absolute when the truth is 0
            th = np.radians(np.linspace(70.0, 120.0, 41))
            a = np.polynomial.polynomial.polyval(th, np.array(m["a_theta"]["poly_N_per_s"]))
            a_err.append(float(np.max(np.abs(a / tr["a_theta"](th) - 1.0))))
    print(f"{n} of {len(rows)} subjects identified "
          f"(delay {args.delay_s * 1e3:g} ms, drift {args.drift * 100:g} %, spikes "
          f"{args.spikes * 100:g} %)")
    print("| parameter | truth in 95 % CI | with the Gauss-Newton se (ω: conditional) | "
          "mean error | largest error |")
    print("| --- | --- | --- | --- | --- |")
    for k in KEYS:
        v = np.array(errs[k])
        if fixed[k]:
            print(f"| {k} | not identified (fixed) in {fixed[k]}/{n} | | |")
        if not v.size:
            continue
        h, m = cover_gn[k]
        gn = f"{h}/{m}" if m else "—"
        if truths["G000"][k]:
            v = 100 * v
            print(f"| {k} | {cover[k]}/{v.size} | {gn} | {v.mean():+.2f} % | "
                  f"{np.abs(v).max():.2f} % |")
        else:
            print(f"| {k} (truth 0) | {cover[k]}/{v.size} | {gn} | {v.mean():+.3g} | "
                  f"{np.abs(v).max():.3g} |")
    if a_err:
        print(f"a(theta) largest relative error over 70-120 deg: {100 * max(a_err):.2f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
