"""``fesmsk seat-study``: the Jafari 2022 seat / crank / trunk / stimulation-window study."""

from __future__ import annotations

import argparse

from fesmsk._commands._args import input_path, number
from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG

_EPILOG = """examples:
  fesmsk seat-study --subjects models/subjects/jafari2022.yaml --out results/seat_study
  fesmsk seat-study --height-m 1.80 --mass-kg 75 --sex male --out results/p01 \\
        --l-cr-cm 15 20 --q-tr-rad 0.8 1.57
  fesmsk seat-study --config pipelines/seat_study/config.yaml
  fesmsk seat-study --subjects models/subjects/jafari2022.yaml --constraints printed --out DIR
  fesmsk seat-study --params results/identification/S001/params.json --out results/seat_S001
Range bounds may be 'paper' (Jafari's l_cr-dependent bounds for l_x, l_y). The default
constraints are the paper's readings (docs/seat_study.md)."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "seat-study", help="optimise seat position, crank length, trunk angle and stimulation "
                           "windows (Jafari 2022)",
        description="Grid search (+ continuous refinement) of the Jafari 2022 objective over "
                    "l_x, l_y, l_cr, q_tr for Method 1 (torque-angle x torque-velocity at the "
                    "cadence) and Method 2 (isometric); writes optimum.csv, intervals.csv, "
                    "rms.csv, refined.csv and one PNG per subject.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_argument_group("subjects (a file, or one person)")
    src.add_argument("--config", type=input_path, help="YAML study config (keys of fesmsk.design.seat.config); "
                                      "flags given here override it")
    src.add_argument("--subjects", type=input_path, help="subject file, e.g. models/subjects/jafari2022.yaml")
    src.add_argument("--subject-names", nargs="+", help="run only these subjects of the file")
    src.add_argument("--height-m", type=number(*HEIGHT_RANGE_M, "m"))
    src.add_argument("--mass-kg", type=number(*MASS_RANGE_KG, "kg"))
    src.add_argument("--sex", choices=("male", "female"))
    src.add_argument("--age-years", type=number(0.0, 120.0, "years"),
                     help="picks the Anderson/Jafari age group of the default muscle parameters")
    src.add_argument("--params", dest="params_file", type=input_path,
                     help="muscle parameter YAML, or an identification params.json (its subject "
                          "gives height, mass, sex and segment lengths not given here)")
    src.add_argument("--thigh-cm", type=number(5.0, 100.0, "cm"), help="measured hip-knee length")
    src.add_argument("--leg-cm", type=number(5.0, 120.0, "cm"),
                     help="measured knee-pedal length (shank + ankle)")
    src.add_argument("--table", choices=("winter", "deleva"),
                     help="anthropometric table for segment lengths (default winter, as Jafari)")
    src.add_argument("--name", help="subject name in the outputs")
    g = p.add_argument_group("grid")
    for flag, unit in (("--l-x-cm", "cm"), ("--l-y-cm", "cm"), ("--l-cr-cm", "cm"),
                       ("--q-tr-rad", "rad")):
        g.add_argument(flag, nargs=2, metavar=("LO", "HI"), help=f"range in {unit}")
    g.add_argument("--seat-step-cm", type=number(hi=50.0, above=0.0, unit="cm"),
                   help="l_x, l_y step (default 1)")
    g.add_argument("--crank-step-cm", type=number(hi=50.0, above=0.0, unit="cm"),
                   help="l_cr step (default 1)")
    g.add_argument("--trunk-step-rad", type=number(hi=1.57, above=0.0, unit="rad"),
                   help="q_tr step (default 0.05)")
    g.add_argument("--knee-limit-deg", dest="knee_extension_limit_deg",
                   type=number(90.0, 180.0, "deg"), help="largest interior knee angle (default 165)")
    g.add_argument("--knee-flexion-max-deg", type=number(0.0, 180.0, "deg"),
                   help="anatomical knee flexion limit (not in Jafari; e.g. 140)")
    g.add_argument("--hip-flexion-max-deg", type=number(0.0, 200.0, "deg"),
                   help="anatomical hip flexion limit (not in Jafari; e.g. 120)")
    g.add_argument("--cadence-rpm", type=number(hi=300.0, above=0.0, unit="rpm"),
                   help="cadence of Method 1 (default 35)")
    g.add_argument("--crank-samples", "--n-crank", dest="n_crank",
                   type=number(8, 3600, integer=True), metavar="N",
                   help="crank samples per revolution (default 90 = 4 deg, as the paper's "
                        "results; near-tied seat positions can swap with N; at most 3600)")
    g.add_argument("--constraints", choices=("paper", "printed"),
                   help="paper (default): triangle inequality, 165 deg extension, the knee "
                        "groups' active lobes and the pedal ahead of the knee "
                        "(docs/seat_study.md); printed: only the first two, as printed")
    r = p.add_argument_group("run")
    r.add_argument("--out", help="output folder")
    r.add_argument("--methods", nargs="+", type=int, choices=(1, 2))
    r.add_argument("--workers", type=number(1, 256, integer=True), help="processes (default 2)")
    r.add_argument("--muscle-model", choices=("anderson", "hill", "anderson-layer"),
                   help="anderson (Jafari, vectorised; default), hill (Hill-type MuscleLayer "
                        "on a scaled body: use small grids) or anderson-layer")
    r.add_argument("--muscles", nargs="+", help="muscles of a layer model, e.g. vasti_r "
                                                "hamstrings_r (default: the FES groups)")
    r.add_argument("--no-refine", action="store_true", help="skip the continuous refinement")
    r.add_argument("--no-sensitivity", action="store_true",
                   help="skip the psi-loss table along d and l_cr (sensitivity.csv)")
    r.add_argument("--no-figures", action="store_true")
    r.add_argument("--quiet", action="store_true", help="no progress bar or tables")
    u = p.add_argument_group("uncertainty (an identified subject, --params params.json)")
    u.add_argument("--uncertainty", dest="uncertainty_draws",
                   type=number(1, 100000, integer=True), metavar="N",
                   help="also run the study on N draws of the identified subject (its "
                        "params.json covariance): intervals of the optimum and of psi, "
                        "uncertainty_draws.csv, uncertainty.png")
    from fesmsk._commands._args import spec_default
    from fesmsk.studies.specs import SeatStudy
    u.add_argument("--uncertainty-seed", type=number(0, 2 ** 32 - 1, integer=True),
                   default=spec_default(SeatStudy, "uncertainty_seed"),
                   help="seed of the draws")
    u.add_argument("--scheduler", help="Dask scheduler address for the draws (default: the "
                                       "local pool of --workers)")
    p.set_defaults(func=run)


def _mapping(args) -> dict:
    from fesmsk.errors import InputError
    from fesmsk.params import load_mapping
    m = load_mapping(args.config, "--config") if args.config else {}
    person = {k: getattr(args, k) for k in ("height_m", "mass_kg", "sex", "age_years",
                                              "params_file", "thigh_cm", "leg_cm", "table", "name")
              if getattr(args, k) is not None}
    if args.subjects:
        m["subjects"] = args.subjects
        m.pop("subject", None)
    if person:
        if args.subjects:
            raise InputError("--subjects", args.subjects, "give a subject file or --height-m/"
                             "--mass-kg/--sex, not both")
        m.pop("subjects", None)
        m["subject"] = {**(m.get("subject") or {}), **person}
    if args.subject_names:
        m["subject_names"] = args.subject_names
    grid = dict(m.get("grid") or {})
    for k in ("l_x_cm", "l_y_cm", "l_cr_cm", "q_tr_rad", "seat_step_cm", "crank_step_cm",
              "trunk_step_rad", "knee_extension_limit_deg", "cadence_rpm",
              "knee_flexion_max_deg", "hip_flexion_max_deg"):
        if getattr(args, k) is not None:
            grid[k] = getattr(args, k)
    if args.n_crank is not None:
        grid.pop("n_crank", None)
        grid["crank_samples"] = args.n_crank
    m["grid"] = grid
    for k in ("out", "methods", "workers", "muscle_model", "muscles", "constraints"):
        if getattr(args, k) is not None:
            m[k] = getattr(args, k)
    if args.no_refine:
        m["refine"] = False
    if args.no_sensitivity:
        m["sensitivity"] = False
    if args.no_figures:
        m["figures"] = False
    if not m.get("subjects") and not m.get("subject"):
        m["subjects"] = "subjects/jafari2022.yaml"
    return m


def seat_study(args):
    """(:class:`~fesmsk.studies.specs.SeatStudy`, workers, out) of the flags and --config."""
    from fesmsk.design.seat.config import options_from_mapping
    from fesmsk.errors import InputError
    from fesmsk.studies.specs import SeatStudy

    opts = options_from_mapping(_mapping(args))
    if opts.out is None:
        raise InputError("--out", None, "an output folder is required")
    unc = {}
    if args.uncertainty_draws:
        from fesmsk.studies.specs import IdentifiedSubject
        p = getattr(args, "params_file", None)
        if not p or not str(p).endswith(".json"):
            raise InputError("--uncertainty", args.uncertainty_draws,
                             "needs --params with an identification params.json")
        unc = {"identified": IdentifiedSubject.from_file(p),
               "uncertainty_draws": args.uncertainty_draws,
               "uncertainty_seed": args.uncertainty_seed}
    study = SeatStudy(subjects=tuple(opts.subjects.values()), grid=opts.spec,
                      methods=tuple(opts.methods), refine=opts.refine, figures=opts.figures,
                      muscle_model=opts.muscle_model,
                      muscles=tuple(opts.muscles) if opts.muscles else None,
                      sensitivity=opts.sensitivity, **unc)
    return study, opts.workers, opts.out


def run(args) -> int:
    from fesmsk.io.outset import OutputSet

    study, workers, out = seat_study(args)
    outs = OutputSet(out, "seat-study").begin()   # checked and locked before the grid
    res = study.run(progress=not args.quiet, workers=workers, scheduler=args.scheduler)
    res.write(outs.tmp)
    out = outs.commit()
    report_seat(res, out, quiet=args.quiet)
    return 0


def report_seat(res, out, quiet: bool = False) -> None:
    from fesmsk.design.seat.study import format_tables
    if not quiet:
        print(format_tables(res.results))
        print()
        for name, path in (res.paths or {}).items():
            print(f"wrote {out / path.name}")
    s = res.spec
    if res.uncertainty is not None:
        u = res.uncertainty["summary"]
        for m, b in u["methods"].items():
            parts = [f"{k} {v['median']:.4g} [{v['low']:.4g}, {v['high']:.4g}]"
                     for k, v in b["metrics"].items() if k in ("l_x_m", "l_y_m", "l_cr_m",
                                                                "q_tr_rad", "psi")]
            print(f"uncertainty, method {m} ({u['draws'] - u['failed']} of {u['draws']} "
                  f"draws): {'; '.join(parts)}; P(same grid optimum) "
                  f"{b['probability_same_optimum']:.2f}")
    print(f"seat study: {len(res.results)} subject(s), methods {list(s.methods)}, "
          f"constraints {s.grid.constraints}, wall {res.wall_s:.1f} s")
