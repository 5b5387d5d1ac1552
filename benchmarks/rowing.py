"""FES-rowing benchmark: a 30 s forward simulation under the constant-activation FSC.

Run: ``python benchmarks/rowing.py [--seconds 30]``. Subject 1.80 m, 75 kg male on the
``ramos2017_rowing`` preset, 8 stimulated muscles (Ding 2007 force on Hill paths, Ramos's
quadriceps and hamstrings of both legs), Silder 2007 passive joints, chain + drag-factor
flywheel, arm pull; constant activation 0.75 at T_s = 0.02 s, pulses at 50 Hz, RK4 substeps
≤ 0.5 ms. Prints one line per measurement in the format of benchmarks/predictive.py:

    BENCHMARK rowing <case> ... wall_s=<x>

``compile``: plant compile (Pinocchio → CasADi, once per spec); ``simulate``: the run
(best of ``--repeats``), with the real-time factor (wall / simulated seconds; target of issue
12: ≤ 10 s wall for 30 s) and the stroke metrics so that speed-ups can be checked not to
change the result. ``--ocp``: the periodic-stroke OCP (24 strokes/min, 0.30 m; the OCP's
softened plant, fesmsk.ocp.predictive.rowing): ``ocp_compile_s`` its plant compile,
``formulation_s`` the forward-simulation guess + formulation, ``build_s`` transcription + NLP,
``solve_s`` IPOPT (issue 12's target: build + solve ≤ 5 s), once from the default
seat-tracking guess and once from the paced constant-activation guess (the baseline), with
the speed-up ratio.
"""

from __future__ import annotations

import argparse
import math
import time

from _timing import best_of  # benchmarks/ is on sys.path when run as a script


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--activation", type=float, default=0.75)
    ap.add_argument("--ocp", action="store_true",
                    help="also build and solve the periodic-stroke OCP (24 strokes/min, "
                         "0.30 m, docs/rowing.md)")
    ap.add_argument("--ocp-max-iter", type=int, default=500)
    ap.add_argument("--guesses", nargs="+", default=["tracking", "fsc"],
                    choices=["tracking", "fsc"],
                    help="OCP guesses to time: 'tracking' (the default guess) and 'fsc' (the "
                         "paced constant-activation guess, the baseline)")
    args = ap.parse_args(argv)

    from fesmsk.anthropometry import Subject
    from fesmsk.studies.rowing import rowing_plant, rowing_program, run_rowing

    t0 = time.perf_counter()
    plant = rowing_plant(Subject(1.80, 75.0, "male"))
    print(f"BENCHMARK rowing compile states={plant.nx} muscles={len(plant.muscles)} "
          f"ode_instructions={plant.ode.n_instructions()} wall_s={time.perf_counter() - t0:.2f}",
          flush=True)

    def run():
        prog = rowing_program(plant, "constant", activation=args.activation)
        return run_rowing(plant, prog, args.seconds)

    wall, traj = best_of(run, args.repeats)
    m = traj.metrics
    print(f"BENCHMARK rowing simulate_{args.seconds:g}s status=ok strokes={m['strokes']} "
          f"strokes_per_min={m['strokes_per_min']:.2f} "
          f"max_seat_velocity_m_s={m['max_seat_velocity_m_s']:.3f} "
          f"realtime_factor={wall / args.seconds:.3f} wall_s={wall:.2f}", flush=True)
    if args.ocp:
        from fesmsk.errors import SolverError
        from fesmsk.studies.rowing_stroke import solve_stroke, stroke_ocp_plant

        t0 = time.perf_counter()
        ocp_plant = stroke_ocp_plant(Subject(1.80, 75.0, "male"))
        compile_s = time.perf_counter() - t0
        totals = {}
        for guess in args.guesses:
            try:
                res = solve_stroke(ocp_plant, 24.0, 0.30, max_iter=args.ocp_max_iter,
                                   guess=guess)
            except SolverError as exc:
                st = getattr(exc, "stats", None) or {}
                print(f"BENCHMARK rowing stroke_ocp guess={guess} "
                      f"status={exc.status or 'failed'} "
                      f"iterations={st.get('iterations', -1)} "
                      f"wall_s={st.get('wall_time_s', math.nan):.2f}", flush=True)
                continue
            sol, m = res.solution, res.metrics
            a = m["mean_activation"]
            totals[guess] = res.build_s + res.solve_s
            print(f"BENCHMARK rowing stroke_ocp guess={guess} status={sol.status} "
                  f"iterations={sol.iterations} "
                  f"ocp_compile_s={compile_s:.2f} formulation_s={res.formulation_s:.2f} "
                  f"build_s={res.build_s:.2f} solve_s={res.solve_s:.2f} "
                  f"build_plus_solve_s={totals[guess]:.2f} "
                  f"s_per_iteration={res.solve_s / max(sol.iterations, 1):.3f} "
                  f"seat_travel_m={m['achieved']['seat_travel_m']:.4f} "
                  f"mean_activation_Q={a['quadriceps']:.3f} mean_activation_H="
                  f"{a['hamstrings']:.3f} objective={sol.objective:.6f}", flush=True)
        if "tracking" in totals and "fsc" in totals:
            print(f"BENCHMARK rowing stroke_ocp_speedup tracking_vs_fsc_guess="
                  f"{totals['fsc'] / totals['tracking']:.1f}x", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
