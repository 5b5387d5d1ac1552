"""An OpenSim 4 leg model (.osim) as a fesmsk muscle set (the planar-leg subset).

Reads the XML directly (the ``opensim`` wheel cannot be imported next to ``casadi``, see
:mod:`fesmsk.io.osim_export`) and writes the muscle-set YAML that
:func:`fesmsk.muscles.musclesets.load_muscle_set` reads, the format of the shipped
``models/muscles/gait10dof18musc.yaml`` (which was transcribed by hand from the same file;
tests/test_osim_import.py checks that the import reproduces it):

* frames: the hip centre in the pelvis (``hip_r``'s parent offset), the knee's tibia-origin
  translation splines (``knee_r`` CustomJoint translation1/2 SimmSplines of ``knee_angle_r``;
  femur length = −y at knee angle 0, cubic spline of the knots), the ankle in the tibia
  (``ankle_r``), the calcaneus in the talus (``subtalar_r``);
* muscles of the right leg (fesmsk mirrors the left): Millard2012Equilibrium, Thelen2003 and
  DeGrooteFregly2016 muscles → F_max, l_opt, l_ts, pennation, v_max; path points on pelvis,
  femur, tibia and calcn: ``PathPoint``, ``ConditionalPathPoint`` (hip, knee or ankle
  coordinate) and ``MovingPathPoint`` (x, y SimmSplines of the knee angle, z constant).

What is outside that subset is listed, never dropped silently: :func:`import_osim` returns
the notes and the CLI prints them. A coordinate fesmsk's sagittal legs lack (hip adduction
and rotation, subtalar, pelvis, lumbar: their values are taken as 0), a wrapping surface,
a muscle on another body (patella, toes, torso) or with a path fesmsk cannot represent is a
note; a model without the pelvis/femur/tibia/calcn chain is an InputError.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from fesmsk.errors import InputError

MUSCLE_TYPES = ("Millard2012EquilibriumMuscle", "Thelen2003Muscle",
                "DeGrooteFregly2016Muscle")
BODY_MAP = {"pelvis": "pelvis", "femur_r": "femur", "tibia_r": "tibia", "calcn_r": "calcn"}
#: OpenSim coordinate (right leg) -> fesmsk muscle-set coordinate name
COORDINATE_MAP = {"hip_flexion_r": "hip_flexion", "knee_angle_r": "knee_angle",
                  "ankle_angle_r": "ankle_angle"}


def _floats(text) -> list[float]:
    return [float(x) for x in (text or "").split()]


def _find_joint(model, name):
    for j in model.find("JointSet").find("objects"):
        if j.get("name") == name:
            return j
    raise InputError("joint", name, "the planar-leg import needs hip_r, knee_r, ankle_r and "
                     "subtalar_r joints (gait-model names)")


def _parent_offset(joint) -> np.ndarray:
    """Translation of the joint's parent offset frame in its parent body."""
    pname = joint.findtext("socket_parent_frame")
    for f in joint.find("frames"):
        if f.get("name") == pname:
            return np.array(_floats(f.findtext("translation")))
    raise InputError(f"joint {joint.get('name')}", pname, "parent frame not among its frames")


def _function_knots(el, where):
    """(x, y) knots of a SimmSpline / Constant (possibly in a MultiplierFunction)."""
    scale = 1.0
    if el.tag == "MultiplierFunction":
        scale = float(el.findtext("scale") or 1.0)
        inner = el.find("function")
        el = inner[0] if inner is not None and len(inner) else el[0]
    if el.tag == "SimmSpline" or el.tag == "NaturalCubicSpline":
        return np.array(_floats(el.findtext("x"))), scale * np.array(_floats(el.findtext("y")))
    if el.tag == "Constant":
        v = scale * float(el.findtext("value"))
        return np.array([-1.0, 1.0]), np.array([v, v])
    raise InputError(where, el.tag, "SimmSpline, Constant or a MultiplierFunction of them")


def _axis_function(joint, axis_name):
    for ta in joint.find("SpatialTransform"):
        if ta.get("name") == axis_name:
            for ch in ta:
                if ch.tag not in ("coordinates", "axis"):
                    return ta.findtext("coordinates", "").strip(), ch
    raise InputError(f"joint {joint.get('name')}", axis_name, "no such transform axis")


def _coordinate(socket: str, where: str) -> str:
    c = socket.rsplit("/", 1)[-1]
    if c not in COORDINATE_MAP:
        raise InputError(where, c, f"one of {', '.join(COORDINATE_MAP)}")
    return COORDINATE_MAP[c]


def _point(p, where):
    body = p.findtext("socket_parent_frame").rsplit("/", 1)[-1]
    if body not in BODY_MAP:
        raise InputError(f"{where} body", body, f"one of {', '.join(BODY_MAP)}")
    out = {"name": p.get("name"), "body": BODY_MAP[body]}
    if p.tag == "MovingPathPoint":
        coords = {_coordinate(p.findtext(f"socket_{a}_coordinate"), where) for a in "xyz"}
        if coords != {"knee_angle"}:
            raise InputError(f"{where} coordinates", sorted(coords), "the knee angle")
        xs, ys, zs = (_function_knots(p.find(f"{a}_location")[0], f"{where} {a}")
                      for a in "xyz")
        if not np.array_equal(xs[0], ys[0]):
            raise InputError(where, "x/y knots", "x and y splines on the same knots")
        if np.ptp(zs[1]) > 1e-12:
            raise InputError(f"{where} z_location", "not constant", "a constant z")
        out["moving"] = {"coordinate": "knee_angle", "knots_rad": xs[0].tolist(),
                         "x_m": xs[1].tolist(), "y_m": ys[1].tolist(),
                         "z_m": float(zs[1][0])}
        return out
    out["location_m"] = _floats(p.findtext("location"))
    if p.tag == "ConditionalPathPoint":
        out["active"] = {"coordinate": _coordinate(p.findtext("socket_coordinate"), where),
                         "range_rad": _floats(p.findtext("range"))}
    elif p.tag != "PathPoint":
        raise InputError(where, p.tag, "PathPoint, ConditionalPathPoint or MovingPathPoint")
    return out


def import_osim(path, name: str | None = None) -> tuple[dict, list[str]]:
    """(muscle-set document, notes) of the right leg of the OpenSim model at ``path``."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise InputError("osim file", str(path), f"a readable OpenSim XML document ({exc})") \
            from None
    version = int(root.get("Version", "0"))
    if root.tag != "OpenSimDocument" or version < 40000:
        raise InputError("osim file", f"{root.tag} Version={version}",
                         "an OpenSim 4 document (Version >= 40000; open and save older ones "
                         "in OpenSim 4 first)")
    model = root.find("Model")
    bodies = {b.get("name") for b in model.find("BodySet").find("objects")}
    missing = [b for b in BODY_MAP if b not in bodies]
    if missing:
        raise InputError("bodies", missing, "the planar-leg import needs pelvis, femur_r, "
                         "tibia_r and calcn_r")
    notes = []
    coords = [c.get("name") for j in model.find("JointSet").find("objects")
              for cs in j.findall("coordinates") for c in cs]
    other = [c for c in coords if c not in COORDINATE_MAP and not c.endswith("_l")]
    if other:
        notes.append("coordinates not carried (fesmsk's legs are sagittal; their values are "
                     f"taken as 0): {', '.join(other)}")
    knee = _find_joint(model, "knee_r")
    tx_c, tx = _axis_function(knee, "translation1")
    ty_c, ty = _axis_function(knee, "translation2")
    kx, vx = _function_knots(tx, "knee_r translation1")
    ky, vy = _function_knots(ty, "knee_r translation2")
    from scipy.interpolate import CubicSpline  # noqa: PLC0415
    femur_length = -float(CubicSpline(ky, vy)(0.0)) if ky.size > 2 else -float(vy[0])
    doc = {"name": name or model.get("name") or path.stem,
           "source": f"imported from {path.name} (OpenSim model {model.get('name')!r}) by "
                     "fesmsk model import-osim; right-leg values as in the file",
           "subject_height_m": 1.80,
           "frames": {"hip_in_pelvis_m": _parent_offset(_find_joint(model, "hip_r")).tolist(),
                      "femur_length_m": femur_length,
                      "knee_translation": {"coordinate": "knee_angle",
                                           "x_knots_rad": kx.tolist(), "x_m": vx.tolist(),
                                           "y_knots_rad": ky.tolist(), "y_m": vy.tolist()},
                      "ankle_in_tibia_m": _parent_offset(_find_joint(model, "ankle_r")).tolist(),
                      "calcn_in_talus_m":
                          _parent_offset(_find_joint(model, "subtalar_r")).tolist()},
           "muscles": {}}
    if {tx_c, ty_c} - {"knee_angle_r"}:
        raise InputError("knee_r translation", sorted({tx_c, ty_c}), "functions of knee_angle_r")
    forces = model.find("ForceSet")
    for m in (forces.find("objects") if forces is not None else []):
        mname = m.get("name", "")
        if not mname.endswith("_r"):
            continue
        if m.tag not in MUSCLE_TYPES:
            notes.append(f"{mname}: {m.tag} not carried (muscles: {', '.join(MUSCLE_TYPES)})")
            continue
        gp = m.find("GeometryPath")
        wraps = gp.find("PathWrapSet")
        if wraps is not None and wraps.find("objects") is not None and \
                len(wraps.find("objects")):
            notes.append(f"{mname}: wrapping not carried (fesmsk paths are straight segments)")
        try:
            pts = [_point(p, f"{mname} {p.get('name')}")
                   for p in gp.find("PathPointSet").find("objects")]
        except InputError as exc:
            notes.append(f"{mname}: not imported ({exc})")
            continue
        key = mname[:-2]
        doc["muscles"][key] = {
            "opensim_name": mname, "description": f"imported from {path.name}",
            "f_max_N": float(m.findtext("max_isometric_force")),
            "l_opt_m": float(m.findtext("optimal_fiber_length")),
            "l_ts_m": float(m.findtext("tendon_slack_length")),
            "pennation_rad": float(m.findtext("pennation_angle_at_optimal") or 0.0),
            "v_max_lopt_per_s": float(m.findtext("max_contraction_velocity") or 10.0),
            "path": pts}
    if not doc["muscles"]:
        raise InputError("muscles", 0, "at least one right-leg muscle fesmsk can carry")
    return doc, notes


def write_muscle_set(doc: dict, path) -> Path:
    """The muscle-set YAML (atomically), readable by ``load_muscle_set(path)``."""
    import yaml  # noqa: PLC0415

    from fesmsk.io.atomic import atomic_write_text  # noqa: PLC0415
    return atomic_write_text(Path(path), yaml.safe_dump(doc, sort_keys=False))
