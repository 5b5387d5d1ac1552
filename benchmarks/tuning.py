"""GA controller-tuning benchmark (Ramos 2017 sec. 4.4: population 10 x 10 generations).

Run: ``python benchmarks/tuning.py [--population 10] [--generations 10] [--workers 2]``.

Tunes QHG-PI (K_p, K_i, braking gain and the three right-leg windows) on the Ramos 2017
protocol (``--reference-profile ramos2017``, 30 s runs, 1.80 m, 75 kg) with
:func:`fesmsk.design.tuning.tune` — the code path of ``fesmsk tune`` — on ``--workers``
local processes, then times ``--serial-runs`` evaluations in this process as the serial
baseline of the same run. Prints:

- ``BENCHMARK tuning ga`` wall time of the whole GA against the 10 min target and Ramos's
  "about a day" per GA run (ratio), the mean wall time of one evaluation inside the pool;
- ``BENCHMARK tuning speedup``: (evaluations x serial time per run) / GA wall time — the
  worker speed-up measured against the serial baseline of this run — and the pool's own
  Σ(run wall) / wall figure.
"""

from __future__ import annotations

import argparse
import time

RAMOS_GA_S = 24 * 3600.0        # Ramos 2017: a GA run took "about a day"


def evaluation_run():
    """The evaluation run: Ramos 2017's protocol, 1.80 m / 75 kg, the PI law (a spec)."""
    from fesmsk.studies.specs import CyclingRun, ReferenceSpec, SubjectSpec
    return CyclingRun(subject=SubjectSpec(height_m=1.80, mass_kg=75.0, sex="male"),
                      reference=ReferenceSpec(profile="ramos2017")).resolved()


def main(argv=None) -> int:
    import numpy as np

    from fesmsk.control.build import plant_channels, ramos2017_presets
    from fesmsk.control.stimulator import channel_set
    from fesmsk.design.tuning import evaluate, tune, tuning_space
    from fesmsk.studies.tuning_run import build_candidate
    from fesmsk.studies.tuning_run import preset_x as _preset_x

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--generations", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--serial-runs", type=int, default=3)
    a = ap.parse_args(argv)

    setup = evaluation_run()
    plant, *_ = setup.build()
    chans = tuple(c for c in channel_set("QHG") if c in plant_channels(plant))
    preset = ramos2017_presets()["qhg-pi"]
    space = tuning_space("pi", chans, fixed={"braking_channels": preset["braking_channels"]})
    x0 = _preset_x(space, preset)

    rng = np.random.default_rng(1)
    xs = [x0] + [rng.uniform(space.lower, space.upper) for _ in range(a.serial_runs - 1)]
    evaluate(build_candidate, setup, space, x0)                               # warm the compile cache
    t0 = time.perf_counter()
    for x in xs:
        evaluate(build_candidate, setup, space, x)
    t_serial = (time.perf_counter() - t0) / len(xs)

    res = tune(build_candidate, setup, space, population=a.population, generations=a.generations,
               workers=a.workers, x0=x0, progress=False)
    n = len(res.evaluations)
    per_run = [e["info"]["wall_s"] for e in res.evaluations if "wall_s" in e["info"]]
    print(f"BENCHMARK tuning ga population={a.population} generations={a.generations} "
          f"workers={res.workers} evaluations={n} wall_s={res.wall_s:.1f} "
          f"target_600s={'met' if res.wall_s <= 600 else 'MISSED'} "
          f"vs_ramos_day={RAMOS_GA_S / res.wall_s:.0f}x mean_run_wall_s={np.mean(per_run):.2f} "
          f"best_fitness_rad={res.best_fitness:.4g}")
    print(f"BENCHMARK tuning speedup serial_run_s={t_serial:.2f} "
          f"serial_estimate_s={n * t_serial:.1f} speedup={n * t_serial / res.wall_s:.2f}x "
          f"pool_sum_over_wall={sum(per_run) / res.wall_s:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
