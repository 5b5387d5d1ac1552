"""``fesmsk design-study``: Abdulla 2021's NSGA-II design study and crank/gear sweeps."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import number
from fesmsk._commands._cluster import add_parallel_args, checked_tls
from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG

_EPILOG = """examples:
  fesmsk design-study --out out/design                       # NSGA-II + both sweeps
  fesmsk design-study --study sweeps --out out/sweeps        # 25 crank positions, 17 gears
  fesmsk design-study --population 40 --generations 100 --workers 8 --out out/abdulla_full
Set-up (Abdulla 2021): quadriceps-only FES at 33 Hz on the abdulla2021_cycle preset (crank
0.70 m forward, at hip height, 0.14 m arm), fuzzy PD cadence control with Abdulla's output
stage, a clutched solid-disc flywheel switched by a Sugeno FLC, 35 rpm, 10 s runs, a 1.80 m /
70 kg male (Winter tables). NSGA-II (pymoo) over the 11 parameters of Table 3 minimises the
cadence error (eq. 20) and 1/efficiency (eq. 21); Abdulla ran 40 x 100 (defaults here:
16 x 8). Writes DIR/pareto.csv, pareto.png, evaluations.csv, positions.csv, positions.png,
gears.csv, gears.png and summary.json, as a unit (fesmsk.io.outset): a failed or interrupted
run leaves an earlier result there intact and marked stale (STALE.json)."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "design-study", help="Abdulla 2021 design study: NSGA-II over 11 design parameters, "
                             "crank-position and gear-ratio sweeps",
        description="Multi-objective design of quadriceps-only FES cycling with a clutched "
                    "flywheel (Abdulla 2021): maximise efficiency, minimise cadence error.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    from fesmsk._commands._args import spec_default
    from fesmsk.design.flywheel_study import StudySetup
    from fesmsk.studies.specs import DesignStudy
    p.add_argument("--study", choices=("all", "nsga2", "sweeps"), default=spec_default(DesignStudy, "study"))
    p.add_argument("--height-m", type=number(*HEIGHT_RANGE_M, "m"),
                   default=spec_default(StudySetup, "height_m"))
    p.add_argument("--mass-kg", type=number(*MASS_RANGE_KG, "kg"),
                   default=spec_default(StudySetup, "mass_kg"))
    p.add_argument("--sex", choices=("male", "female"), default=spec_default(StudySetup, "sex"))
    p.add_argument("--table", choices=("winter", "deleva"), default=spec_default(StudySetup, "table"))
    p.add_argument("--cadence-rpm", type=number(5.0, 120.0, "rpm"),
                   default=spec_default(StudySetup, "cadence_rpm"))
    p.add_argument("--duration-s", type=number(2.0, 600.0, "s"),
                   default=spec_default(StudySetup, "duration_s"))
    p.add_argument("--population", type=number(4, 1000, integer=True),
                   default=spec_default(DesignStudy, "population"))
    p.add_argument("--generations", type=number(1, 10000, integer=True),
                   default=spec_default(DesignStudy, "generations"))
    p.add_argument("--seed", type=number(0, 2 ** 32 - 1, integer=True),
                   default=spec_default(DesignStudy, "seed"))
    add_parallel_args(p)
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--out", required=True)
    p.set_defaults(func=run)


def run(args) -> int:
    from fesmsk.design.flywheel_study import StudySetup
    from fesmsk.io.outset import OutputSet
    from fesmsk.studies.specs import DesignStudy

    study = DesignStudy(setup=StudySetup(args.height_m, args.mass_kg, args.sex, args.table,
                                         args.duration_s, args.cadence_rpm),
                        study=args.study, population=args.population,
                        generations=args.generations, seed=args.seed)
    tls = checked_tls(args)              # a bad --scheduler/TLS set fails before the runs
    oset = OutputSet(args.out, "design-study").begin()   # checked and locked before the runs
    res = study.run(progress=not args.no_progress, workers=args.workers,
                    scheduler=args.scheduler, tls=tls)
    res.write(oset.tmp)
    out = oset.commit()
    report_design(res, out)
    return 0


def report_design(res, out) -> None:
    if res.results.get("pareto"):
        b = res.results["pareto"][0]
        print(f"Pareto set of {len(res.results['pareto'])}: lowest cadence error "
              f"{b['cadence_error_pct']:.3g} % at {b['efficiency_pct']:.3g} % efficiency")
    print(f"wrote {', '.join(str(out / n) for n in res.summary['files'])}")
