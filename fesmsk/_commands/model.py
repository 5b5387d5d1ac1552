"""``fesmsk model build`` (subject URDF + model.json + stick figure) and ``fesmsk view`` (meshcat)."""

from __future__ import annotations

import argparse
from fesmsk._commands._args import add_subject_args, input_path, number

_BUILD_EPILOG = """examples:
  fesmsk model build --height-m 1.75 --mass-kg 70 --sex male --ergometer cycle \\
        --seat-x-m 0.65 --seat-y-m 0.05 --crank-length-m 0.15 --trunk-rad 1.0 --out out/p01
  fesmsk model build --height-m 1.62 --mass-kg 58 --sex female --table winter \\
        --ergometer rowing --hip-height-m 0.12 --seat-min-m 0.3 --seat-max-m 0.8 --out out/p02
  fesmsk view out/p01 --html out/p01/view.html
Writes DIR/subject.urdf, DIR/model.json (SI units, units in key names) and DIR/stick.png, as
a unit (fesmsk.io.outset)."""

def _cycle_default(name):
    from fesmsk._commands._args import spec_default
    from fesmsk.ergometers.cycle import CycleGeometry
    return spec_default(CycleGeometry, name)


#: the seat of a built model when no flag is given (model build's own; CycleGeometry has none)
CYCLE_FLAGS = (("--seat-x-m", "seat_x_m", 0.65, "hip -> crank centre, forward (Jafari l_x)"),
               ("--seat-y-m", "seat_y_m", 0.05, "hip -> crank centre, downward (Jafari l_y)"),
               ("--crank-length-m", "crank_length_m", 0.15, "crank arm length l_cr"),
               ("--ankle-dorsiflexion-rad", "ankle_dorsiflexion_rad",
                _cycle_default("ankle_dorsiflexion_rad"),
                "fixed ankle angle (0 = foot at 90 deg to the shank)"),
               ("--knee-limit-deg", "knee_extension_limit_deg",
                _cycle_default("knee_extension_limit_deg"),
                "largest interior knee angle"))
ROWING_FLAGS = (("--hip-height-m", "hip_height_m", None, "hip above the ankle centres at s = 0"),
                ("--seat-min-m", "seat_min_m", None, "rail stop at the catch"),
                ("--seat-max-m", "seat_max_m", None, "rail stop at the finish"),
                ("--rail-slope-rad", "rail_slope_rad", None, "rail slope (> 0 descends backward)"),
                ("--foot-angle-rad", "foot_angle_rad", None, "stretcher/foot angle"),
                ("--handle-height-m", "handle_height_m", None, "handle rail height"))
LENGTH_FLAGS = (("--thigh-m", "thigh"), ("--shank-m", "shank"), ("--foot-m", "foot"),
                ("--trunk-m", "trunk"), ("--ankle-height-m", "ankle_height"))


def register(subparsers) -> None:
    p = subparsers.add_parser("model", help="build a subject's body + ergometer model")
    sub = p.add_subparsers(dest="model_command", metavar="ACTION", required=True)
    b = sub.add_parser("build", help="subject URDF, model.json and stick figure",
                       description="Scale the sagittal body to a subject (Winter 2009 or de "
                                   "Leva 1996 tables), check the ergometer geometry and write "
                                   "the model files.",
                       epilog=_BUILD_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    s = b.add_argument_group("subject")
    add_subject_args(s)
    from fesmsk._commands._args import spec_default
    from fesmsk.studies.specs import SubjectSpec
    s.add_argument("--name", default=spec_default(SubjectSpec, "name"))
    for flag, _key in LENGTH_FLAGS:
        s.add_argument(flag, type=float, help="measured length overriding the table")
    e = b.add_argument_group("ergometer")
    e.add_argument("--ergometer", required=True, choices=("cycle", "rowing"))
    e.add_argument("--trunk-rad", type=float, default=None,
                   help="trunk-to-ground angle (pi/2 upright; cycle default 1.2, rowing pi/2)")
    c = b.add_argument_group("cycle (recumbent; crank centre = hip + (l_x, -l_y))")
    for flag, dest, default, text in CYCLE_FLAGS:
        c.add_argument(flag, dest=dest, type=float, default=default, help=f"{text} "
                       f"(default {default:g})")
    r = b.add_argument_group("rowing (sliding seat; names = RowingGeometry fields)")
    for flag, dest, _default, text in ROWING_FLAGS:
        r.add_argument(flag, dest=dest, type=float, default=None,
                       help=f"{text} (default: RowingGeometry's)")
    b.add_argument("--osim", action="store_true",
                   help="also write subject.osim, the OpenSim 4 model (cycle or rowing; "
                        "docs/opensim.md)")
    b.add_argument("--out", required=True, help="output folder")
    b.set_defaults(func=run_build)
    x = sub.add_parser("export-osim", parents=[], help="the subject on the ergometer as "
                       "an OpenSim 4 model (subject.osim + the model build files)",
                       description="`fesmsk model build --osim`: the same subject and "
                                   "ergometer flags; writes DIR/subject.osim (bodies with "
                                   "fesmsk's masses and inertias, hip and knee joints with "
                                   "their ranges, the crank and the pedal closures as "
                                   "PointOnLineConstraints, or the rowing seat and handle "
                                   "sliders and the foot welds; the muscles as "
                                   "DeGrooteFregly2016Muscle "
                                   "with fesmsk's path points; coordinate names = the .mot "
                                   "columns) besides the model build files (docs/opensim.md).",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    for action in b._actions:               # the build command's flags, shared
        if action.dest in ("help", "osim"):
            continue
        x._add_action(action)
    x.set_defaults(func=run_build, osim=True)
    im = sub.add_parser("import-osim", help="an OpenSim leg model as a fesmsk muscle set and "
                        "subject body (planar-leg subset)",
                        description="Read FILE.osim (OpenSim 4; fesmsk's own exports, or "
                                    "gait-model body and joint names: pelvis, femur_r, "
                                    "tibia_r, calcn_r; hip_r, knee_r, "
                                    "ankle_r, subtalar_r) and write DIR/muscles.yaml (a fesmsk "
                                    "muscle set: Millard, Thelen and DeGrooteFregly muscles "
                                    "with path, conditional and moving points), "
                                    "DIR/subject.urdf (the sagittal body with the model's "
                                    "femur and tibia lengths) and DIR/import.json (what was "
                                    "carried and what not). What is not carried is printed "
                                    "(docs/opensim.md).")
    im.add_argument("file", type=input_path, help="the .osim file")
    im.add_argument("--name", default=None, help="muscle-set name (default: the model's)")
    im.add_argument("--height-m", type=float, default=None,
                    help="stature of the body (default 1.80 m, the generic OpenSim subject)")
    im.add_argument("--mass-kg", type=float, default=None, help="body mass (default 75 kg)")
    im.add_argument("--sex", default=None, help="male or female (segment masses; default male)")
    im.add_argument("--out", required=True, help="output folder")
    im.set_defaults(func=run_import)

    v = subparsers.add_parser("view", help="meshcat view of a built model or of a simulate / "
                                           "optimise result (127.0.0.1 only)",
                              description="Serve a meshcat scene of DIR on 127.0.0.1, or write a "
                                          "static HTML file. DIR from `fesmsk model build`: the "
                                          "model (--animate: one revolution/stroke). DIR from "
                                          "`fesmsk simulate` or `fesmsk optimise`: the computed "
                                          "motion with every muscle path coloured by its "
                                          "activation (grey-blue 0 -> red = the run's largest).")
    v.add_argument("dir", type=input_path, help="folder written by `fesmsk model build`, `simulate` or `optimise`")
    v.add_argument("--html", help="write a self-contained HTML snapshot to this file and exit")
    v.add_argument("--animate", action="store_true",
                   help="one crank revolution (cycle) or rowing stroke")
    from fesmsk._commands._args import spec_default
    from fesmsk.studies.specs import ModelView, SubjectSpec
    v.add_argument("--frames", type=number(2, 2000, integer=True),
                   default=spec_default(ModelView, "frames"),
                   help="animation frames of a model (default 60; a result is shown at its "
                        "own time step, at most 300 frames)")
    v.add_argument("--crank-angle-rad", type=number(-100.0, 100.0, "rad"),
                   default=spec_default(ModelView, "crank_angle_rad"),
                   help="pose of the snapshot: crank angle (cycle)")
    v.add_argument("--seconds", type=number(0.0, 1e7, "s"), default=None,
                   help="serve for this long then exit (default: until Ctrl-C)")
    v.set_defaults(func=run_view)


def _geometry(args):
    from fesmsk.ergometers.cycle import CycleGeometry
    from fesmsk.ergometers.rowing import RowingGeometry

    if args.ergometer == "cycle":
        kw = {dest: getattr(args, dest) for _f, dest, _d, _t in CYCLE_FLAGS}
        kw["trunk_rad"] = 1.2 if args.trunk_rad is None else args.trunk_rad
        return CycleGeometry(**kw)
    kw = {dest: getattr(args, dest) for _f, dest, _d, _t in ROWING_FLAGS
          if getattr(args, dest) is not None}
    if args.trunk_rad is not None:
        kw["trunk_rad"] = args.trunk_rad
    return RowingGeometry(**kw)


def model_build(args):
    """The :class:`~fesmsk.studies.specs.ModelBuild` of ``fesmsk model build``'s flags."""
    from fesmsk.studies.specs import ModelBuild, SubjectSpec

    lengths = {key: getattr(args, flag[2:].replace("-", "_")) for flag, key in LENGTH_FLAGS
               if getattr(args, flag[2:].replace("-", "_")) is not None}
    subject = SubjectSpec(height_m=args.height_m, mass_kg=args.mass_kg, sex=args.sex,
                          table=args.table, segment_lengths_m=lengths,
                          **({"name": args.name} if args.name else {}))
    geometry = _geometry(args)
    return ModelBuild(subject=subject, osim=bool(getattr(args, "osim", False)),
                      **{args.ergometer: geometry})


def run_build(args) -> int:
    from fesmsk.io.outset import OutputSet

    outs = OutputSet(args.out, "model build")     # the path is checked before anything else
    res = model_build(args).run()                 # InfeasibleError -> exit 2
    outs.begin()
    res.write(outs.tmp)
    out = outs.commit()
    report_model(res, out)
    return 0


def run_import(args) -> int:
    """``fesmsk model import-osim``: muscles.yaml, subject.urdf, import.json, spec.json."""
    from fesmsk.io.outset import OutputSet
    from fesmsk.studies.specs import OsimImport

    outs = OutputSet(args.out, "model import-osim")
    spec = OsimImport(file=args.file, name=args.name,
                      **{k: getattr(args, k) for k in ("height_m", "mass_kg", "sex")
                         if getattr(args, k) is not None})
    res = spec.run()
    outs.begin()
    res.write(outs.tmp)
    report_import(res, outs.commit())
    return 0


def report_import(res, out) -> None:
    print(f"imported {len(res.doc['muscles'])} muscles ({', '.join(res.doc['muscles'])}); "
          f"femur {res.lengths['thigh']:.4f} m, tibia {res.lengths['shank']:.4f} m")
    for n in res.notes:
        print(f"not carried: {n}")
    for p in res.paths:
        print(out / p.name)


def report_model(res, out) -> None:
    t = res.table
    print(f"thigh {t.thigh_m:.4f} m, leg (knee->pedal) {t.leg_m:.4f} m, "
          f"mass {t.total_mass_kg:.2f} kg")
    for p in res.paths:
        print(out / p.name)


def run_view(args) -> int:
    import sys
    import time

    from fesmsk.errors import InputError
    from fesmsk.io.outset import check_output_file
    from fesmsk.studies.specs import ModelView
    from fesmsk.viz import serve

    if args.html is not None and not args.html.strip():
        raise InputError("--html", args.html, "must name a file (omit --html to serve the "
                         "viewer instead)")
    spec = ModelView(source=args.dir, animate=args.animate, frames=args.frames,
                     crank_angle_rad=args.crank_angle_rad)
    if args.html:
        check_output_file(args.html, "--html")
    res = spec.run()
    if res.stale:
        print(f"warning: {args.dir} is marked stale: {res.stale}", file=sys.stderr)
    if args.html:
        print(res.write_file(args.html))
        return 0
    model, visual, q, qs, lines, fps = res.scene
    server, _scene = serve(model, visual, q=q, qs=qs, fps=fps, lines=lines)
    print(f"meshcat viewer (127.0.0.1 only): {server.web_url}", flush=True)
    try:
        if args.seconds is not None:
            time.sleep(args.seconds)
        else:  # pragma: no cover - interactive
            while True:
                time.sleep(3600)
    except KeyboardInterrupt:  # pragma: no cover
        pass
    finally:       # also on SIGTERM / SIGHUP (fesmsk.cli raises Terminated)
        server.stop()
    return 0
