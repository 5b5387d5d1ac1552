"""Predicted bands against the truth: does the true subject land inside the 95 % band?

Usage (from the repository root)::

    python pipelines/uncertainty/validate.py [--subjects 20] [--draws 40] [--workers 2]

For each of ``--subjects`` virtual subjects of ``fesmsk data synth`` (seed ``--seed``,
protocol coelho2025+frequency, torque noise ``--noise-nm``; quadriceps and hamstrings, the two
groups an identified cycling plant needs — the independent generator of
``tests/reference_ding2007.py`` writes the quadriceps only, so it cannot make a plant; this
generator shares fesmsk's event-driven Ding simulation but not the identification's
transcription, and its a(θ) is a cosine, outside the fitted polynomial family):

1. identify it (``fesmsk identify``'s batch, default configuration);
2. optimise its stimulation pattern (``fesmsk optimise --params``: ``--duration-s`` at
   ``--cadence-rad-s``, rolling start) and replay the nominal pattern on ``--draws`` draws of
   the identified subject (:func:`fesmsk.studies.uncertainty.propagate_pattern`): the
   predicted 95 % intervals of the mean cadence and mean muscle power;
3. replay the same pattern on the *true* subject (its truth as a params.json:
   :func:`fesmsk.ocp.identification.synthetic.truth_as_identification`; delay and drift are
   not part of a plant) and check whether each true value lies inside its interval.

Prints one row per subject and the fraction inside (issue 20's goal: ≥ 90 %), plus the
nominal pattern's target rate on the truth.

``--robust K``: also the robust pattern of each subject (``fesmsk optimise --robust K``,
:mod:`fesmsk.studies.robust`) replayed on the true subject; prints the rate at which it
meets the target on the truth (issue 20's goal: ≥ 95 %) beside the nominal pattern's, and
each pattern's P(target met) over the draws when ``--draws`` > 0. ``--method``: the nominal
OCP's transcription (shooting by default here).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, default=20)
    ap.add_argument("--draws", type=int, default=40)
    ap.add_argument("--duration-s", type=float, default=1.0)
    ap.add_argument("--cadence-rad-s", type=float, default=2.0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--seed", type=int, default=2027)
    ap.add_argument("--noise-nm", type=float, default=0.05)
    ap.add_argument("--robust", type=int, default=0, metavar="K",
                    help="also the robust pattern over K scenarios, replayed on the truth")
    ap.add_argument("--target-capacity", type=float, default=None, metavar="F",
                    help="each subject's own target: F times the largest mean cadence its "
                         "identified model reaches from the rolling start --cadence-rad-s "
                         "(fesmsk.studies.robust.reachable_mean_cadence); default: the "
                         "target --cadence-rad-s for every subject")
    ap.add_argument("--method", choices=("collocation", "shooting"), default="shooting")
    ap.add_argument("--out", default=None, metavar="DIR",
                    help="keep the synthetic subjects (DIR/data), their identification "
                         "(DIR/out) and the rows (DIR/rows_<case>.jsonl, one per subject as "
                         "it finishes); rerun with the same DIR to resume: nothing finished "
                         "is redone (default: a temporary folder)")
    args = ap.parse_args(argv)

    from fesmsk.ocp.identification.batch import run_batch
    from fesmsk.ocp.identification.synthetic import synthesize, truth_as_identification
    from fesmsk.studies.specs import IdentifiedSubject, PredictiveStudy, SubjectSpec
    from fesmsk.studies.robust import reachable_mean_cadence
    from fesmsk.studies.uncertainty import pattern_of, replay_pattern

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) if args.out is None else Path(args.out)
        if not (root / "data").is_dir():
            synthesize(root / "data", args.subjects, args.seed, noise_Nm=args.noise_nm,
                       protocol="coelho2025+frequency")
        elif len([d for d in (root / "data").iterdir() if d.is_dir()]) < args.subjects:
            raise SystemExit(f"{root / 'data'} has fewer than {args.subjects} subjects")
        dirs = sorted(d for d in (root / "data").iterdir() if d.is_dir())[:args.subjects]
        # identify (a subject identified by an earlier run with the same data is skipped)
        ident_rows = run_batch(dirs, root / "out", workers=args.workers, progress=False,
                               plot=False)
        case = (f"d{args.duration_s:g}_c{args.cadence_rad_s:g}_n{args.draws}_k{args.robust}_"
                f"{args.method}" + ("" if args.target_capacity is None
                                    else f"_f{args.target_capacity:g}"))
        log = root / f"rows_{case}.jsonl"
        done = {}
        if args.out is not None and log.is_file():
            done = {r["subject"]: r for r in map(json.loads, log.read_text().splitlines())}

        def keep(row):
            rows.append(row)
            if args.out is not None:      # one line per finished subject (resumable)
                with log.open("a") as fh:
                    fh.write(json.dumps(row, default=float) + "\n")
        for r in ident_rows:
            sid = r["subject"]
            if sid in done:
                rows.append(done[sid])
                print(f"{sid}: kept from {log.name}", flush=True)
                continue
            if r["status"] == "failed":
                keep({"subject": sid, "error": r["error"] or r["reason"]})
                continue
            path = root / "out" / sid / "params.json"
            doc = json.loads(path.read_text())
            tdoc = json.loads((root / "data" / sid / "truth.json").read_text())
            truth = IdentifiedSubject(truth_as_identification(doc, tdoc), f"{sid} truth")
            study = PredictiveStudy(subject=SubjectSpec(identified=IdentifiedSubject(
                doc, str(path))), duration_s=args.duration_s, cadence_rad_s=args.cadence_rad_s,
                method=args.method, uncertainty_draws=args.draws,
                uncertainty_seed=int(sid[1:]), robust_draws=args.robust)
            reach = math.nan
            try:
                if args.target_capacity is not None:
                    reach = reachable_mean_cadence(study)
                    study = dataclasses.replace(study, initial_cadence_rad_s=args.cadence_rad_s,
                                                cadence_rad_s=args.target_capacity * reach)
                res = study.run(workers=args.workers)
            except Exception as exc:          # noqa: BLE001  (a row, not a lost study)
                keep({"subject": sid, "error": f"{type(exc).__name__}: {exc}"})
                continue
            times, widths, (q0, w0) = pattern_of(res)
            tru = replay_pattern(study, truth, times, widths, q0, w0)
            u = res.uncertainty["summary"] if res.uncertainty else None
            row = {"subject": sid, "error": tru["error"], "target_rad_s": study.cadence_rad_s,
                   "reachable_mean_cadence_rad_s": reach,
                   "target_met_truth": tru.get("target_met"),
                   "p_target_met": u["probability_target_met"] if u else math.nan}
            if res.robust:
                t, w, (q0, w0) = res.robust["pattern"]
                rt = replay_pattern(study, truth, t, w, q0, w0)
                rb = res.robust["summary"]
                fd = rb.get("fresh_draws", {})
                row.update({"robust_target_met_truth": rt.get("target_met"),
                            "robust_mean_cadence_truth": rt.get("mean_cadence_rad_s",
                                                                math.nan),
                            "robust_p_target_met": fd.get("probability_target_met_robust",
                                                          math.nan),
                            "price_of_robustness_rel": rb["price_of_robustness_rel"],
                            "robust_status": rb["status"], "robust_iterations": rb["iterations"],
                            "robust_wall_s": rb["wall_time_s"],
                            "nominal_mean_cadence_identified": rb["nominal_mean_cadence_rad_s"],
                            "nominal_mean_cadence_truth": tru.get("mean_cadence_rad_s",
                                                                  math.nan),
                            "error": row["error"] or rt["error"]})
                print(f"{sid}: robust ({rb['status']}, {rb['iterations']} it., "
                      f"{rb['wall_time_s']:.1f} s): cadence on truth "
                      f"{row['robust_mean_cadence_truth']:.4f}, met "
                      f"{row['robust_target_met_truth']}, P(met) {row['robust_p_target_met']:.2f}"
                      f", price {100 * rb['price_of_robustness_rel']:+.2f} %", flush=True)
            if u is None:
                keep(row)
                print(f"{sid}: nominal cadence on truth {tru.get('mean_cadence_rad_s'):.4f}, "
                      f"met {row['target_met_truth']}", flush=True)
                continue
            for k in ("mean_cadence_rad_s", "mean_muscle_power_W"):
                m = u["metrics"][k]
                v = tru.get(k, math.nan)
                row.update({f"{k}_low": m["low"], f"{k}_high": m["high"], f"{k}_truth": v,
                            f"{k}_inside": bool(m["low"] <= v <= m["high"])})
            keep(row)
            print(f"{sid}: cadence {row['mean_cadence_rad_s_truth']:.4f} in "
                  f"[{row['mean_cadence_rad_s_low']:.4f}, {row['mean_cadence_rad_s_high']:.4f}]"
                  f" {row['mean_cadence_rad_s_inside']}; power "
                  f"{row['mean_muscle_power_W_truth']:.3f} W in [{row['mean_muscle_power_W_low']:.3f}, "
                  f"{row['mean_muscle_power_W_high']:.3f}] {row['mean_muscle_power_W_inside']}; "
                  f"P(met) {row['p_target_met']:.2f}, met on truth {row['target_met_truth']}",
                  flush=True)
    ok = [r for r in rows if not r.get("error")]
    print(f"{len(ok)} of {len(rows)} subjects validated ({args.draws} draws each, "
          f"{args.duration_s:g} s at {args.cadence_rad_s:g} rad/s)")
    for k in ("mean_cadence_rad_s", "mean_muscle_power_W"):
        if not ok or f"{k}_inside" not in ok[0]:
            continue
        n_in = sum(r[f"{k}_inside"] for r in ok)
        print(f"| {k} | truth inside the predicted 95 % interval: {n_in}/{len(ok)} |")
    met = [r["target_met_truth"] for r in ok]
    if met:
        print(f"nominal pattern meets the target on the true subject: {sum(met)}/{len(met)}")
    rmet = [r["robust_target_met_truth"] for r in ok if "robust_target_met_truth" in r]
    if rmet:
        price = [r["price_of_robustness_rel"] for r in ok if "robust_target_met_truth" in r]
        print(f"robust pattern (K = {args.robust}) meets the target on the true subject: "
              f"{sum(rmet)}/{len(rmet)}; price of robustness median "
              f"{100 * float(np.median(price)):+.2f} % (range {100 * min(price):+.2f} to "
              f"{100 * max(price):+.2f} %)")
    for r in rows:
        if r.get("error"):
            print(f"{r['subject']}: {r['error']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
