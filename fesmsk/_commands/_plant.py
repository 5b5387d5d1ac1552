"""Command-line arguments that describe a cycling plant, shared by ``simulate`` and ``optimise``.

Subject: ``--height-m/--mass-kg/--sex/--table``, or ``--params OUT/S001/params.json`` (an
identification result; its subject is used for any flag not given and its muscles replace
the nominal ones). Ergometer: ``--preset`` or Rothe's standard seat, then seat/load flags
(``fesmsk.ergometers.seats.default_cycle_geometry`` holds the defaults), a
moving trike's reflected inertia (``--vehicle``). Model: ``--passive`` and ``--fes-strength``.
"""

from __future__ import annotations

from fesmsk._commands._args import add_seat_args, input_path, number, spec_default


VEHICLES = ("none", "trainer", "road")


def add_plant_args(parser, default_preset: str | None, preset_help: str,
                   default_vehicle: str = "none") -> None:
    s = parser.add_argument_group("subject (or --params)")
    s.add_argument("--height-m", type=float, default=None, help="stature (m)")
    s.add_argument("--mass-kg", type=float, default=None, help="body mass (kg)")
    s.add_argument("--sex", default=None, help="male or female")
    from fesmsk.studies.specs import CycleSpec, SubjectSpec
    s.add_argument("--table", default=spec_default(SubjectSpec, "table"),
                   help="anthropometric table: winter or deleva")
    s.add_argument("--params", default=None, metavar="PARAMS_JSON", type=input_path,
                   help="identification result (fesmsk identify OUT/<subject>/params.json): "
                        "its quadriceps/hamstrings Ding parameters and a(theta) drive the "
                        "muscles through the identification's torque map; height, mass, sex "
                        "and segment lengths come from its subject unless given")
    e = parser.add_argument_group("ergometer (crank centre = hip + (l_x, -l_y))")
    e.add_argument("--preset", default=default_preset, help=preset_help)
    add_seat_args(e)
    e.add_argument("--coulomb-nm", type=number(0.0, 50.0, "N·m"), default=None,
                   help="Coulomb crank friction mu0 (default 0.2 N m, Coelho 2025)")
    e.add_argument("--viscous-nms-per-rad", type=number(0.0, 100.0, "N·m·s/rad"), default=None,
                   help="viscous crank load B (default 1.0378, Coelho 2025)")
    e.add_argument("--no-flywheel", action="store_true", help="remove the flywheel")
    e.add_argument("--vehicle", choices=VEHICLES, default=default_vehicle,
                   help="inertia of a tricycle (vehicle + rider mass reflected to the crank, "
                        "fesmsk.ergometers.Tricycle): 'trainer' = a smart trainer emulating "
                        "the road (Coelho 2025's KICKR, Rothe 2001's rollers: 'the huge inertia "
                        "of the system'; its load is the crank load), 'road' = "
                        "riding with rolling resistance, 'none' = the preset's "
                        f"(default {default_vehicle})")
    m = parser.add_argument_group("model")
    m.add_argument("--passive", default=spec_default(CycleSpec, "passive"),
                   choices=("silder2007", "riener1999", "hill", "none"),
                   help="passive joint model (default silder2007: conservative fit to "
                        "Silder 2007)")
    m.add_argument("--fes-strength", type=number(hi=1.0, above=0.0), default=None,
                   help="fraction of F_max recruited at the largest pulse (Hill muscles; "
                        "default 0.25, assumed)")
