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

fesmsk's own exports (:mod:`fesmsk.io.osim_export`: joints ``hip_flexion_r``,
``knee_flexion_r``, ``ankle_dorsiflexion_r`` on bodies pelvis → thigh → shank → foot, each body
frame the joint frame, the knee a fixed axis) are read too, so export → import → export gives
the same muscles: the frames are the exported subject's (hip centre in the pelvis, femur and
tibia lengths, ankle in the shank, calcaneus at the ankle, no knee translation), points are
turned from the body frames into the pelvis-aligned axes at all coordinates zero, and the
muscles' l_opt and l_ts are the exported (already scaled) values.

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


def _point(p, where, body_map=BODY_MAP, rotation=None):
    """A path point of the muscle-set YAML; ``rotation[body]`` turns a location in the .osim
    body frame into the muscle set's pelvis-aligned axes (identity for the gait models)."""
    body = p.findtext("socket_parent_frame").rsplit("/", 1)[-1]
    if body not in body_map:
        raise InputError(f"{where} body", body, f"one of {', '.join(body_map)}")
    R = np.eye(3) if rotation is None else rotation[body]
    out = {"name": p.get("name"), "body": body_map[body]}
    if p.tag == "MovingPathPoint":
        coords = {_coordinate(p.findtext(f"socket_{a}_coordinate"), where) for a in "xyz"}
        if coords != {"knee_angle"}:
            raise InputError(f"{where} coordinates", sorted(coords), "the knee angle")
        xs, ys, zs = (_function_knots(p.find(f"{a}_location")[0], f"{where} {a}")
                      for a in "xyz")
        if not np.array_equal(xs[0], ys[0]):
            raise InputError(where, "x/y knots", "x and y splines on the same knots")
        if rotation is not None:                   # every axis sampled on the same knots
            if not (np.array_equal(xs[0], zs[0])):
                raise InputError(where, "x/z knots", "x, y and z splines on the same knots")
            xyz = R @ np.vstack([xs[1], ys[1], zs[1]])
            xs, ys, zs = ((xs[0], xyz[0]), (xs[0], xyz[1]), (xs[0], xyz[2]))
        if np.ptp(zs[1]) > 1e-12:
            raise InputError(f"{where} z_location", "not constant", "a constant z")
        out["moving"] = {"coordinate": "knee_angle", "knots_rad": xs[0].tolist(),
                         "x_m": xs[1].tolist(), "y_m": ys[1].tolist(),
                         "z_m": float(zs[1][0])}
        return out
    out["location_m"] = (R @ np.array(_floats(p.findtext("location")))).tolist()
    if p.tag == "ConditionalPathPoint":
        out["active"] = {"coordinate": _coordinate(p.findtext("socket_coordinate"), where),
                         "range_rad": _floats(p.findtext("range"))}
    elif p.tag != "PathPoint":
        raise InputError(where, p.tag, "PathPoint, ConditionalPathPoint or MovingPathPoint")
    return out


#: fesmsk's own export (fesmsk.io.osim_export): leg joints -> muscle-set body of the child
FESMSK_JOINTS = {"hip_flexion_r": "femur", "knee_flexion_r": "tibia",
                 "ankle_dorsiflexion_r": "calcn"}


def _offsets(joint):
    """(parent body, child body, X_parent_child at the coordinates' zero) of a joint: the
    parent offset frame composed with the inverse of the child offset frame."""
    from scipy.spatial.transform import Rotation  # noqa: PLC0415
    frames = {f.get("name"): f for f in joint.find("frames")}
    out = []
    for sock in ("socket_parent_frame", "socket_child_frame"):
        f = frames.get(joint.findtext(sock))
        if f is None:
            raise InputError(f"joint {joint.get('name')}", joint.findtext(sock),
                             "an offset frame among the joint's frames")
        R = Rotation.from_euler("XYZ", _floats(f.findtext("orientation"))).as_matrix()
        out.append((f.findtext("socket_parent").rsplit("/", 1)[-1], R,
                    np.array(_floats(f.findtext("translation")))))
    (pb, Rp, tp), (cb, Rc, tc) = out
    R = Rp @ Rc.T
    return pb, cb, R, tp - R @ tc


def _fesmsk_frames(model):
    """(frames, body map, rotations) of a fesmsk export: the subject's own frames in the
    pelvis-aligned axes at all coordinates zero."""
    joints = {j.get("name"): j for j in model.find("JointSet").find("objects")}
    pelvis, thigh, R_t, hip = _offsets(joints["hip_flexion_r"])
    _, shank, R_k, knee = _offsets(joints["knee_flexion_r"])
    _, foot, R_a, ankle = _offsets(joints["ankle_dorsiflexion_r"])
    R_thigh = R_t
    R_shank = R_thigh @ R_k
    rot = {pelvis: np.eye(3), thigh: R_thigh, shank: R_shank, foot: R_shank @ R_a}
    frames = {"hip_in_pelvis_m": hip.tolist(), "femur_length_m": float(np.linalg.norm(knee)),
              "ankle_in_tibia_m": (R_shank @ ankle).tolist(), "calcn_in_talus_m": [0.0, 0.0, 0.0]}
    return frames, {pelvis: "pelvis", thigh: "femur", shank: "tibia", foot: "calcn"}, rot


def _knee_polynomials(doc):
    """A fesmsk export's knee-dependent points back to fesmsk's own form (in place).

    fesmsk carries OpenSim's tibia translation Δt(θ) into its fixed-axis shank, so each
    shank and foot point is r(θ) = p(θ) + Rz(θ) Δt(θ) (θ = knee flexion, p and Δt degree-5
    polynomials, :mod:`fesmsk.muscles.geometry`), exported as samples every 1°. One linear
    least-squares fit over every such point recovers the shared Δt and each p: exact up to
    rounding for a fesmsk export, and written as ``knee_flexion_polynomial`` blocks so the
    loader does not refit them."""
    from fesmsk.muscles.musclesets import MOVING_FIT_DEGREE  # noqa: PLC0415
    pts = [p for m in doc["muscles"].values() for p in m["path"] if "moving" in p]
    if not pts:
        return
    knots = np.array(pts[0]["moving"]["knots_rad"])
    if any(not np.array_equal(p["moving"]["knots_rad"], knots) for p in pts):
        raise InputError("moving path points", "different knots", "the same knee-angle "
                         "samples for every moving point (a fesmsk export)")
    th = -knots                                   # knee flexion = -knee_angle
    V = np.vander(th, MOVING_FIT_DEGREE + 1)
    n, k, c, s_ = th.size, MOVING_FIT_DEGREE + 1, np.cos(th)[:, None], np.sin(th)[:, None]
    A = np.zeros((2 * n * len(pts), 2 * k * (len(pts) + 1)))
    b = np.zeros(A.shape[0])
    for i, p in enumerate(pts):
        rx, ry, col = slice(2 * n * i, 2 * n * i + n), slice(2 * n * i + n, 2 * n * (i + 1)), \
            2 * k * (i + 1)
        A[rx, :k], A[rx, k:2 * k], A[rx, col:col + k] = c * V, -s_ * V, V
        A[ry, :k], A[ry, k:2 * k], A[ry, col + k:col + 2 * k] = s_ * V, c * V, V
        b[rx], b[ry] = p["moving"]["x_m"], p["moving"]["y_m"]
    sol = np.linalg.lstsq(A, b, rcond=None)[0]
    err = float(np.max(np.abs(A @ sol - b)))
    rng = [float(th.min()), float(th.max())]
    doc["frames"]["knee_translation"] = {"coordinate": "knee_angle", "knee_flexion_polynomial": {
        "x_m": sol[:k].tolist(), "y_m": sol[k:2 * k].tolist(), "range_rad": rng,
        "max_fit_error_m": err}}
    for i, p in enumerate(pts):
        col = 2 * k * (i + 1)
        p["moving"] = {"coordinate": "knee_angle", "knee_flexion_polynomial": {
            "x_m": sol[col:col + k].tolist(), "y_m": sol[col + k:col + 2 * k].tolist(),
            "range_rad": rng, "max_fit_error_m": err}, "z_m": p["moving"]["z_m"]}


def _gait_frames(model):
    """(frames, body map, rotations) of a gait-model layout (module doc)."""
    bodies = {b.get("name") for b in model.find("BodySet").find("objects")}
    missing = [b for b in BODY_MAP if b not in bodies]
    if missing:
        raise InputError("bodies", missing, "the planar-leg import needs pelvis, femur_r, "
                         "tibia_r and calcn_r (or a fesmsk export: joints "
                         f"{', '.join(FESMSK_JOINTS)})")
    knee = _find_joint(model, "knee_r")
    tx_c, tx = _axis_function(knee, "translation1")
    ty_c, ty = _axis_function(knee, "translation2")
    if {tx_c, ty_c} - {"knee_angle_r"}:
        raise InputError("knee_r translation", sorted({tx_c, ty_c}), "functions of knee_angle_r")
    kx, vx = _function_knots(tx, "knee_r translation1")
    ky, vy = _function_knots(ty, "knee_r translation2")
    from scipy.interpolate import CubicSpline  # noqa: PLC0415
    femur_length = -float(CubicSpline(ky, vy)(0.0)) if ky.size > 2 else -float(vy[0])
    frames = {"hip_in_pelvis_m": _parent_offset(_find_joint(model, "hip_r")).tolist(),
              "femur_length_m": femur_length,
              "knee_translation": {"coordinate": "knee_angle",
                                   "x_knots_rad": kx.tolist(), "x_m": vx.tolist(),
                                   "y_knots_rad": ky.tolist(), "y_m": vy.tolist()},
              "ankle_in_tibia_m": _parent_offset(_find_joint(model, "ankle_r")).tolist(),
              "calcn_in_talus_m": _parent_offset(_find_joint(model, "subtalar_r")).tolist()}
    return frames, BODY_MAP, None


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
    joint_names = {j.get("name") for j in (model.find("JointSet").find("objects")
                                           if model.find("JointSet") is not None else [])}
    fesmsk_export = set(FESMSK_JOINTS) <= joint_names
    frames, body_map, rotation = (_fesmsk_frames(model) if fesmsk_export
                                  else _gait_frames(model))
    notes = []
    coords = [c.get("name") for j in model.find("JointSet").find("objects")
              for cs in j.findall("coordinates") for c in cs]
    other = [c for c in coords if c not in COORDINATE_MAP and not c.endswith("_l")]
    if other:
        notes.append("coordinates not carried (fesmsk's legs are sagittal; their values are "
                     f"taken as 0): {', '.join(other)}")
    doc = {"name": name or model.get("name") or path.stem,
           "source": f"imported from {path.name} (OpenSim model {model.get('name')!r}) by "
                     "fesmsk model import-osim; right-leg values as in the file",
           "subject_height_m": 1.80, "frames": frames, "muscles": {}}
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
            pts = [_point(p, f"{mname} {p.get('name')}", body_map, rotation)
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
    if fesmsk_export:
        _knee_polynomials(doc)
    return doc, notes


def write_muscle_set(doc: dict, path) -> Path:
    """The muscle-set YAML (atomically), readable by ``load_muscle_set(path)``."""
    import yaml  # noqa: PLC0415

    from fesmsk.io.atomic import atomic_write_text  # noqa: PLC0415
    return atomic_write_text(Path(path), yaml.safe_dump(doc, sort_keys=False))
