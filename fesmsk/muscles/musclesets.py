"""Muscle set descriptions: path points and muscle-tendon parameters loaded from models/muscles/.

A muscle set (e.g. ``gait10dof18musc``) is an immutable description of per-leg muscles in
the frames of the published model it comes from (OpenSim body frames ``pelvis``, ``femur``,
``tibia``, ``calcn``). :mod:`fesmsk.muscles.geometry` attaches it to a scaled Pinocchio body.

Conventions applied by the loader, so that nothing downstream sees OpenSim's signs:

- coordinates are renamed to fesmsk's: OpenSim ``hip_flexion`` -> ``hip_flexion`` (same sign),
  ``knee_angle`` -> ``knee_flexion`` = -knee_angle, ``ankle_angle`` -> ``ankle_dorsiflexion``
  (same sign); conditional ranges and moving-point functions are converted accordingly;
- a MovingPathPoint (OpenSim SimmSpline knots of x and y versus a coordinate) and the moving
  knee (tibia origin in the femur frame, the knee_r translation splines) become degree-5
  least-squares polynomials in the fesmsk coordinate: the knots are interpolated by a cubic
  spline (not-a-knot ends; SIMM's own end conditions differ only in the end intervals),
  sampled on the range used by fesmsk (knee flexion -10..120 deg) and fitted; the largest
  deviation from the spline is kept in ``max_fit_error_m`` (< 0.6 mm for gait10dof18musc);
  a ``knee_flexion_polynomial`` block (``x_m``, ``y_m`` coefficients of knee flexion) gives
  the polynomials themselves (the import of a fesmsk export, fesmsk.io.osim_import);
- muscles are addressed as ``'<muscle>_<side>'`` with side ``r`` or ``l``; the left side is
  the right one mirrored in z. Names are matched exactly, never by substring.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fesmsk.errors import InputError
from fesmsk.params import load_yaml

SIDES = ("r", "l")
BODIES = ("pelvis", "femur", "tibia", "calcn")
#: OpenSim coordinate name -> (fesmsk coordinate name, sign such that fesmsk = sign * OpenSim)
OPENSIM_COORDINATES = {"hip_flexion": ("hip_flexion", 1.0),
                       "knee_angle": ("knee_flexion", -1.0),
                       "ankle_angle": ("ankle_dorsiflexion", 1.0)}
#: Range of the fesmsk coordinate over which moving points are fitted (knee flexion, rad).
MOVING_FIT_RANGE_RAD = (np.deg2rad(-10.0), np.deg2rad(120.0))
MOVING_FIT_DEGREE = 5


@dataclass(frozen=True)
class MovingLocation:
    """A point whose x, y in its body frame are polynomials of one fesmsk coordinate (rad).

    Coefficients are highest power first (``numpy.polyval`` order); z is constant.
    """

    coordinate: str
    x_coeffs: tuple
    y_coeffs: tuple
    z_m: float
    fit_range_rad: tuple
    max_fit_error_m: float


@dataclass(frozen=True)
class PathPointSpec:
    """One path point: fixed ``location_m`` or ``moving``, optionally active only in a range."""

    name: str
    body: str
    location_m: tuple | None = None
    moving: MovingLocation | None = None
    active_coordinate: str | None = None
    active_range_rad: tuple | None = None


@dataclass(frozen=True)
class MTUParams:
    """Hill-type muscle-tendon parameters (units in the names; v_max in l_opt per second)."""

    f_max_N: float
    l_opt_m: float
    l_ts_m: float
    pennation_rad: float
    v_max_lopt_per_s: float


@dataclass(frozen=True)
class MuscleSpec:
    """A muscle of the set (right-side description; the left one is mirrored in z)."""

    name: str
    opensim_name: str
    description: str
    path: tuple
    mtu: MTUParams


@dataclass(frozen=True)
class KneeTranslation:
    """Tibia-origin offset from the fixed knee axis (0, −femur_length) in the femur frame (m).

    ``dx(θ) = polyval(x_coeffs, θ)``, ``dy`` likewise (θ = knee flexion, rad); at θ = 0 the
    OpenSim tibia origin is 4.5 mm behind the femur's long axis (dx = −0.0045).
    """

    coordinate: str
    x_coeffs: tuple
    y_coeffs: tuple
    fit_range_rad: tuple
    max_fit_error_m: float


@dataclass(frozen=True)
class MuscleSet:
    """A published per-leg muscle set with the reference frame data needed for scaling."""

    name: str
    source: str
    subject_height_m: float
    hip_in_pelvis_m: tuple
    femur_length_m: float
    ankle_in_tibia_m: tuple
    calcn_in_talus_m: tuple
    muscles: tuple
    knee_translation: KneeTranslation | None = None

    @property
    def base_names(self) -> list[str]:
        return [m.name for m in self.muscles]

    def names(self, sides=SIDES) -> list[str]:
        """Addressable names ``'<muscle>_<side>'``, right leg first."""
        return [f"{m.name}_{s}" for s in sides for m in self.muscles]

    def default_length_m(self, muscle: str, scales: dict | None = None) -> float:
        """The muscle-tendon length at the default pose (all coordinates 0), from the set's
        own frames: pelvis, femur at ``hip_in_pelvis_m``, tibia origin at (0, −femur_length) +
        the knee translation at 0, calcn at ``ankle_in_tibia`` + ``calcn_in_talus``; moving
        points at their θ = 0 position; conditional points kept when 0 is in their range.
        ``scales`` {'pelvis', 'thigh', 'shank'}: the segment scale factors of a scaled
        subject (as :class:`fesmsk.muscles.geometry.MuscleGeometry` applies them), default 1
        (the generic model). The ratio scaled / generic is OpenSim's Scale-tool factor for
        l_opt and l_ts."""
        spec = next((m for m in self.muscles if m.name == muscle), None)
        if spec is None:
            raise InputError("muscle", muscle, f"unknown; known: {', '.join(self.base_names)}")
        k = {"pelvis": 1.0, "thigh": 1.0, "shank": 1.0, **(scales or {})}
        hip = np.array(self.hip_in_pelvis_m)
        kt = self.knee_translation
        knee = hip + k["thigh"] * (np.array([0.0, -self.femur_length_m, 0.0]) + (
            np.array([kt.x_coeffs[-1], kt.y_coeffs[-1], 0.0]) if kt is not None else np.zeros(3)))
        calcn = knee + k["shank"] * (np.array(self.ankle_in_tibia_m)
                                     + np.array(self.calcn_in_talus_m))
        origin = {"pelvis": hip, "femur": hip, "tibia": knee, "calcn": calcn}
        scale = {"pelvis": k["pelvis"], "femur": k["thigh"], "tibia": k["shank"],
                 "calcn": k["shank"]}
        pts = []
        for pt in spec.path:
            if pt.active_range_rad is not None and not (
                    pt.active_range_rad[0] <= 0.0 <= pt.active_range_rad[1]):
                continue
            loc = (np.array([pt.moving.x_coeffs[-1], pt.moving.y_coeffs[-1], pt.moving.z_m])
                   if pt.moving is not None else np.array(pt.location_m))
            if pt.body == "pelvis":        # pelvis points scale about the hip centre
                loc = loc - hip
            pts.append(origin[pt.body] + scale[pt.body] * loc)
        return float(np.sum(np.linalg.norm(np.diff(np.array(pts), axis=0), axis=1)))

    def lookup(self, name: str) -> tuple[MuscleSpec, str]:
        """``(spec, side)`` of ``'<muscle>_<side>'``; unknown names raise InputError listing all."""
        base, _, side = str(name).rpartition("_")
        for m in self.muscles:
            if side in SIDES and m.name == base:
                return m, side
        raise InputError("muscle", name, "unknown muscle of set "
                         f"{self.name!r}; known: {', '.join(self.names())}")


def _coordinate(coord_os, where):
    if coord_os not in OPENSIM_COORDINATES:
        raise InputError(f"{where}.coordinate", coord_os,
                         f"must be one of {', '.join(OPENSIM_COORDINATES)}")
    return OPENSIM_COORDINATES[coord_os]


def _fit_spline(knots_os, values, sign, where):
    """Degree-5 polynomial in the fesmsk coordinate through a cubic spline of OpenSim knots."""
    from scipy.interpolate import CubicSpline

    knots, vals = sign * np.asarray(knots_os, float), np.asarray(values, float)
    if vals.shape != knots.shape or len(knots) < 2:
        raise InputError(where, len(vals), f"needs {len(knots)} values (one per knot)")
    order = np.argsort(knots)
    spline = CubicSpline(knots[order], vals[order])
    grid = np.linspace(*MOVING_FIT_RANGE_RAD, 261)
    c = np.polyfit(grid, spline(grid), MOVING_FIT_DEGREE)
    return c, float(np.max(np.abs(np.polyval(c, grid) - spline(grid))))


def _given_polynomial(raw: dict, where: str):
    """(x, y coefficients, range) of a ``knee_flexion_polynomial`` block: coefficients of the
    fesmsk coordinate given as they are (highest power first; written by the import of a
    fesmsk export, whose knee-dependent points are not SimmSpline fits)."""
    poly = raw["knee_flexion_polynomial"]
    cx, cy = (tuple(float(v) for v in poly[k]) for k in ("x_m", "y_m"))
    if not cx or not cy:
        raise InputError(f"{where}.knee_flexion_polynomial", poly, "x_m and y_m coefficients")
    rng = tuple(float(v) for v in poly.get("range_rad", MOVING_FIT_RANGE_RAD))
    return cx, cy, rng, float(poly.get("max_fit_error_m", 0.0))


def _fit_moving(raw: dict, where: str) -> MovingLocation:
    coord, sign = _coordinate(raw["coordinate"], where)
    if "knee_flexion_polynomial" in raw:
        cx, cy, rng, err = _given_polynomial(raw, where)
        return MovingLocation(coord, cx, cy, float(raw["z_m"]), rng, err)
    cx, ex = _fit_spline(raw["knots_rad"], raw["x_m"], sign, f"{where}.x_m")
    cy, ey = _fit_spline(raw["knots_rad"], raw["y_m"], sign, f"{where}.y_m")
    return MovingLocation(coord, tuple(map(float, cx)), tuple(map(float, cy)), float(raw["z_m"]),
                          MOVING_FIT_RANGE_RAD, max(ex, ey))


def _knee_translation(raw: dict | None, femur_length_m: float, where: str):
    if raw is None:
        return None
    coord, sign = _coordinate(raw["coordinate"], where)
    if "knee_flexion_polynomial" in raw:          # the offset from (0, -femur_length) itself
        cx, cy, rng, err = _given_polynomial(raw, where)
        return KneeTranslation(coord, cx, cy, rng, err)
    cx, ex = _fit_spline(raw["x_knots_rad"], raw["x_m"], sign, f"{where}.x_m")
    cy, ey = _fit_spline(raw["y_knots_rad"], raw["y_m"], sign, f"{where}.y_m")
    cy[-1] += femur_length_m
    return KneeTranslation(coord, tuple(map(float, cx)), tuple(map(float, cy)),
                           MOVING_FIT_RANGE_RAD, max(ex, ey))


def _point(raw: dict, where: str) -> PathPointSpec:
    body = raw.get("body")
    if body not in BODIES:
        raise InputError(f"{where}.body", body, f"must be one of {', '.join(BODIES)}")
    loc = raw.get("location_m")
    moving = _fit_moving(raw["moving"], f"{where}.moving") if "moving" in raw else None
    if (loc is None) == (moving is None):
        raise InputError(where, raw.get("name"), "needs exactly one of location_m or moving")
    if loc is not None and len(loc) != 3:
        raise InputError(f"{where}.location_m", loc, "must have 3 coordinates (m)")
    coord = rng = None
    if "active" in raw:
        coord, sign = _coordinate(raw["active"]["coordinate"], f"{where}.active")
        a, b = (sign * float(v) for v in raw["active"]["range_rad"])
        rng = (min(a, b), max(a, b))
    return PathPointSpec(str(raw["name"]), body,
                         tuple(float(v) for v in loc) if loc is not None else None,
                         moving, coord, rng)


def _muscle(name: str, raw: dict, where: str) -> MuscleSpec:
    path = tuple(_point(p, f"{where}.path[{i}]") for i, p in enumerate(raw["path"]))
    if len(path) < 2 or path[0].active_coordinate or path[-1].active_coordinate:
        raise InputError(f"{where}.path", len(path),
                         "needs >= 2 points with an unconditional origin and insertion")
    for a, b in zip(path[:-1], path[1:]):
        if a.active_coordinate and b.active_coordinate:
            raise InputError(f"{where}.path", b.name, "adjacent conditional points are not supported")
    mtu = MTUParams(*(float(raw[k]) for k in ("f_max_N", "l_opt_m", "l_ts_m", "pennation_rad",
                                              "v_max_lopt_per_s")))
    for field, v in zip(("f_max_N", "l_opt_m", "l_ts_m", "v_max_lopt_per_s"),
                        (mtu.f_max_N, mtu.l_opt_m, mtu.l_ts_m, mtu.v_max_lopt_per_s)):
        if not v > 0:
            raise InputError(f"{where}.{field}", v, "must be > 0")
    if not 0 <= mtu.pennation_rad < np.pi / 2:
        raise InputError(f"{where}.pennation_rad", mtu.pennation_rad, "must lie in [0, pi/2)")
    return MuscleSpec(name, str(raw.get("opensim_name", name)), str(raw.get("description", "")),
                      path, mtu)


def load_muscles_yaml(name: str, field: str, shipped: str):
    """The mapping in ``models/muscles/<name>.yaml`` (or a path to a YAML file); a missing file
    raises InputError on ``field`` naming the ``shipped`` files."""
    fname = name if str(name).endswith((".yaml", ".yml")) else f"muscles/{name}.yaml"
    try:
        return load_yaml(fname, field)
    except FileNotFoundError:
        raise InputError(field, name, f"no such file under models/muscles/ (shipped: {shipped})"
                         ) from None
    except InputError as exc:       # load_yaml's one-line errors, with the shipped names
        if exc.allowed.startswith("no such file"):
            raise InputError(field, name, f"no such file under models/muscles/ (shipped: "
                             f"{shipped})") from None
        raise


@lru_cache(maxsize=8)
def load_muscle_set(name: str = "gait10dof18musc") -> MuscleSet:
    """Load ``models/muscles/<name>.yaml`` (or a path to such a file) into a :class:`MuscleSet`."""
    raw = load_muscles_yaml(name, "muscle_set", "gait10dof18musc")
    fr = raw["frames"]
    muscles = tuple(_muscle(k, v, f"{raw['name']}.{k}") for k, v in raw["muscles"].items())
    return MuscleSet(str(raw["name"]), str(raw["source"]), float(raw["subject_height_m"]),
                     tuple(fr["hip_in_pelvis_m"]), float(fr["femur_length_m"]),
                     tuple(fr["ankle_in_tibia_m"]), tuple(fr["calcn_in_talus_m"]), muscles,
                     _knee_translation(fr.get("knee_translation"), float(fr["femur_length_m"]),
                                       f"{raw['name']}.frames"))
