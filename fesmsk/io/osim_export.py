"""An assembled fesmsk model (subject on the cycle ergometer) as an OpenSim 4 model (.osim).

Written as OpenSim 4 XML by fesmsk itself: the ``opensim`` package of PyPI cannot be imported
in a process that has imported ``casadi`` (its bundled CasADi for Moco clashes with CasADi
3.8's symbols: an ImportError either way round), so fesmsk never imports it. The tests check
the file with OpenSim 4.6 in a separate process (tests/osim_probe.py). The mapping is exact,
body by body, from the Pinocchio model of :func:`fesmsk.ergometers.assembly.build_cycle_model`:

* every moving Pinocchio body becomes an OpenSim ``Body``. Its frame is the Pinocchio joint
  frame, and mass, centre of mass and the inertia about the centre of mass are in that frame.
  The feet, which the ergometer locks (the ankle at ``ankle_dorsiflexion_rad``; fesmsk's
  reduced model merges them into the shanks), are bodies on ``ankle_angle_*`` coordinates
  locked at that angle, so the .mot's ankle columns play too;
* the pelvis is a ``Body`` welded to ground at the seat placement (trunk angle, seat x/y),
  carrying the head–arms–trunk inertia that fesmsk's fixed root holds;
* every 1-DOF revolute joint becomes a ``CustomJoint``. Its parent offset frame is the
  Pinocchio joint placement (rotation as body-fixed X-Y-Z angles) and its first rotation axis
  is the Pinocchio axis, so the child body frame *is* the Pinocchio joint frame. The
  coordinate names are the columns of fesmsk's ``.mot`` files
  (:data:`fesmsk.io.opensim.OPENSIM_COORDINATES`): ``hip_flexion_r`` with fesmsk's sign;
  ``knee_angle_r`` = −knee flexion, OpenSim's gait-model convention, so its axis is the
  negated fesmsk axis; ``crank``. Ranges are fesmsk's joint limits;
* each pedal–foot loop becomes a ``PointOnLineConstraint``: the foot's pedal point on the line
  through the crank's pedal point along the crank axis (the same points as fesmsk's loop
  closures; the two in-plane rows only, so OpenSim's assembler converges);
* the muscles of :class:`fesmsk.muscles.layer.MuscleLayer` (gait10dof18musc, both legs)
  become ``DeGrooteFregly2016Muscle`` with a rigid tendon, fesmsk's F_max, scaled l_opt and
  l_ts, pennation and v_max, and fesmsk's path points (fixed, conditional and, where the
  tibia translates, MovingPathPoints sampled every 1° as SimmSplines of the knee coordinate);
* gravity (0, −9.81, 0), fesmsk's world frame (x forward, y up, z to the right);
* default coordinate values: the loops closed at crank angle 0, so the model opens assembled.

Not carried (:data:`NOT_CARRIED`, also written into the model's ``publications`` note and
docs/opensim.md): the flywheel's separate body (its reflected inertia is in the crank's
I_zz, as in fesmsk), the crank load and passive joint torques (fesmsk force models, not
OpenSim components) and fesmsk's FES activation dynamics. The visuals (the human meshes,
copied into ``Geometry/`` beside the .osim, and the ergometer's boxes and cylinders) are
carried by :mod:`fesmsk.io.osim_geometry`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from fesmsk.errors import InputError
from fesmsk.io.opensim import OPENSIM_COORDINATES

#: what the export does not carry (the model's note says so too)
NOT_CARRIED = ("fesmsk export: bodies, joints, ranges, the pedal closures and the muscles "
               "(DeGrooteFregly2016Muscle, rigid tendon, fesmsk's path points). Not carried: "
               "fesmsk's FES activation dynamics (OpenSim sees excitations), passive joint "
               "torques, the crank load and the flywheel as a body (its reflected inertia is "
               "in the crank body). Meshes: Geometry/ beside the model. The ankles are locked at "
               "the ergometer's foot "
               "angle; the default pose is the closed loop at crank angle 0.")


def coordinate_name(joint: str) -> tuple[str, float]:
    """(OpenSim coordinate name, sign) of a fesmsk joint (the .mot column mapping)."""
    return OPENSIM_COORDINATES.get(joint, (joint, 1.0))


def _f(v) -> str:
    return " ".join(repr(float(x)) for x in np.atleast_1d(v))


def _xyz_body_fixed(R) -> np.ndarray:
    """Body-fixed X-Y-Z angles (OpenSim's frame orientation) of rotation matrix ``R``."""
    from scipy.spatial.transform import Rotation  # noqa: PLC0415
    return Rotation.from_matrix(np.asarray(R, float)).as_euler("XYZ")


def _body_name(model, jid: int) -> str:
    import pinocchio as pin  # noqa: PLC0415
    for f in model.frames:
        if f.parentJoint == jid and f.type == pin.FrameType.BODY:
            return f.name
    return model.names[jid]


def joint_axis(joint_model, kind: str = "R") -> np.ndarray | None:
    """The axis of a 1-DOF Pinocchio joint of ``kind`` R (revolute) or P (prismatic) — its
    axis-aligned or unaligned model — or None for another joint."""
    short = joint_model.shortname()
    fixed = {f"JointModel{kind}{a}": v for a, v in zip("XYZ", ((1, 0, 0), (0, 1, 0), (0, 0, 1)))}
    if short in fixed:
        return np.array(fixed[short], float)
    unaligned = {"R": "JointModelRevoluteUnaligned", "P": "JointModelPrismaticUnaligned"}[kind]
    if short == unaligned:
        return np.array(joint_model.extract().axis, float)
    return None


def _axis(joint_model) -> np.ndarray:
    a = joint_axis(joint_model, "R")
    if a is None:
        raise InputError("joint", joint_model.shortname(), "only 1-DOF revolute joints are "
                         "exported to OpenSim")
    return a


def _other_axes(axis):
    """Two unit axes completing ``axis`` to an independent set (CustomJoint needs three)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    e = np.eye(3)[int(np.argmin(np.abs(a)))]
    b = np.cross(a, e)
    b /= np.linalg.norm(b)
    return b, np.cross(a, b)


def _sub(parent, tag, text=None, **attrib):
    el = ET.SubElement(parent, tag, attrib)
    if text is not None:
        el.text = text
    return el


def _body(bodies, name, mass, com, I3):
    b = _sub(bodies, "Body", name=name)
    _sub(b, "mass", _f(mass))
    _sub(b, "mass_center", _f(com))
    I3 = np.asarray(I3, float)
    _sub(b, "inertia", _f([I3[0, 0], I3[1, 1], I3[2, 2], I3[0, 1], I3[0, 2], I3[1, 2]]))


def _offset(frames, name, parent_path, translation, rotation):
    f = _sub(frames, "PhysicalOffsetFrame", name=name)
    _sub(f, "socket_parent", parent_path)
    _sub(f, "translation", _f(translation))
    _sub(f, "orientation", _f(_xyz_body_fixed(rotation)))


def _joint(joints, kind, name):
    j = _sub(joints, kind, name=name)
    _sub(j, "socket_parent_frame", f"{name}_parent_offset")
    _sub(j, "socket_child_frame", f"{name}_child_offset")
    return j


def _frames(j, name, parent_path, child_path, placement):
    fr = _sub(j, "frames")
    _offset(fr, f"{name}_parent_offset", parent_path, placement.translation,
            placement.rotation)
    _offset(fr, f"{name}_child_offset", child_path, np.zeros(3), np.eye(3))


def _spatial_transform(j, coord, axis):
    st = _sub(j, "SpatialTransform")
    b, c = _other_axes(axis)
    for i, (nm, ax) in enumerate((("rotation1", axis), ("rotation2", b), ("rotation3", c),
                                  ("translation1", (1, 0, 0)), ("translation2", (0, 1, 0)),
                                  ("translation3", (0, 0, 1)))):
        ta = _sub(st, "TransformAxis", name=nm)
        _sub(ta, "coordinates", coord if i == 0 else "")
        _sub(ta, "axis", _f(ax))
        if i == 0:
            lf = _sub(ta, "LinearFunction", name="function")
            _sub(lf, "coefficients", "1 0")
        else:
            cf = _sub(ta, "Constant", name="function")
            _sub(cf, "value", "0")


def coordinate(joint_el, name: str, default, lo: float, hi: float, locked: bool = False):
    """The joint's ``Coordinate`` ``name``: range [lo, hi], default clipped into it."""
    c = _sub(_sub(joint_el, "coordinates"), "Coordinate", name=name)
    _sub(c, "default_value", _f(min(max(float(default), lo), hi)))
    _sub(c, "range", _f([lo, hi]))
    _sub(c, "clamped", "false")
    _sub(c, "locked", "true" if locked else "false")
    return c


def _locked_joint(bodyset, jointset, bm, jname, parent, value):
    """Body and joint ``jname`` of the unreduced body model ``bm``, its coordinate locked at
    ``value`` (fesmsk's sign)."""
    jid = bm.getJointId(jname)
    Y = bm.inertias[jid]
    bname = _body_name(bm, jid)
    _body(bodyset, bname, Y.mass, Y.lever, Y.inertia)
    coord, sign = coordinate_name(jname)
    jm = bm.joints[jid]
    lo, hi = sorted((sign * float(bm.lowerPositionLimit[jm.idx_q]),
                     sign * float(bm.upperPositionLimit[jm.idx_q])))
    j = _joint(jointset, "CustomJoint", jname)
    c = _sub(_sub(j, "coordinates"), "Coordinate", name=coord)
    _sub(c, "default_value", _f(sign * value))
    _sub(c, "range", _f([lo, hi]))
    _sub(c, "clamped", "false")
    _sub(c, "locked", "true")
    _frames(j, jname, parent, f"/bodyset/{bname}", bm.jointPlacements[jid])
    _spatial_transform(j, coord, sign * _axis(jm))


#: knee-dependent path points are sampled for OpenSim's SimmSpline every this many radians
#: (1°: a cubic spline through the samples is within ~1e-9 m of fesmsk's point, and its
#: derivative, which enters the moment arms, within ~1e-7 m)
SPLINE_STEP_RAD = math.radians(1.0)


def _frame_body(bm, frame: str):
    """(exported body name, placement of ``frame`` in that body's frame) in body model bm."""
    f = bm.frames[bm.getFrameId(frame)]
    return ("pelvis" if f.parentJoint == 0 else _body_name(bm, f.parentJoint)), f.placement


def _coordinate_path(bm, joint: str) -> tuple[str, float]:
    coord, sign = coordinate_name(joint)
    return f"/jointset/{joint}/{coord}", sign


def _muscles(model, bm_body, muscles=None, muscle_set="gait10dof18musc", tendon="rigid"):
    """The muscles of :class:`fesmsk.muscles.layer.MuscleLayer` on the unreduced body, as
    ``DeGrooteFregly2016Muscle`` with rigid tendons (fesmsk's default), fesmsk's scaled
    l_opt and l_ts, F_max, pennation and v_max, and its path points: fixed, conditional
    (active in a coordinate range) and knee-dependent (OpenSim's tibia translation and
    moving points, carried by fesmsk into the shank frame) as MovingPathPoints with
    SimmSplines of the knee coordinate."""
    from fesmsk.muscles.layer import MuscleLayer  # noqa: PLC0415
    bm = bm_body.model
    layer = MuscleLayer(bm_body, muscle_set, muscles=muscles)
    geo = layer.geometry
    q0 = np.array(geo.q0, float)
    forces = _sub(_sub(model, "ForceSet", name="forceset"), "objects")
    idx_joint = {bm.joints[j].idx_q: bm.names[j] for j in range(1, bm.njoints)}
    for i, path in enumerate(geo.paths):
        mu = _sub(forces, "DeGrooteFregly2016Muscle", name=path.name)
        _sub(mu, "max_isometric_force", _f(layer.f_max[i]))
        _sub(mu, "optimal_fiber_length", _f(layer.l_opt[i]))
        _sub(mu, "tendon_slack_length", _f(layer.l_ts[i]))
        _sub(mu, "pennation_angle_at_optimal", _f(layer.alpha0[i]))
        _sub(mu, "max_contraction_velocity", _f(layer.v_max[i]))
        _sub(mu, "ignore_tendon_compliance", "true" if tendon == "rigid" else "false")
        if tendon == "compliant":
            _sub(mu, "tendon_strain_at_one_norm_force", _f(layer.curve_constants.tendon_strain))
        gp = _sub(mu, "GeometryPath", name="path")
        pts = _sub(_sub(gp, "PathPointSet", name="pathpointset"), "objects")
        for k, pt in enumerate(path.points):
            body, place = _frame_body(bm, pt.frame)
            pname = f"{path.name}-P{k + 1}"
            if pt.knee is not None:
                joint = idx_joint[pt.knee[0]]
                cpath, sign = _coordinate_path(bm, joint)
                jm = bm.joints[bm.getJointId(joint)]
                lo, hi = (float(bm.lowerPositionLimit[jm.idx_q]),
                          float(bm.upperPositionLimit[jm.idx_q]))
                margin = math.radians(10.0)
                th_os = np.arange(min(sign * lo, sign * hi) - margin,
                                  max(sign * lo, sign * hi) + margin + 1e-12, SPLINE_STEP_RAD)
                xyz = []
                for t in th_os:
                    q = q0.copy()
                    q[pt.knee[0]] = sign * t
                    xyz.append(place.act(np.array(pt.local_position(q), float)))
                xyz = np.array(xyz)
                el = _sub(pts, "MovingPathPoint", name=pname)
                _sub(el, "socket_parent_frame", f"/bodyset/{body}")
                for ax in "xyz":
                    _sub(el, f"socket_{ax}_coordinate", cpath)
                for a, ax in enumerate("xyz"):
                    sp = _sub(_sub(el, f"{ax}_location"), "SimmSpline", name="function")
                    _sub(sp, "x", _f(th_os))
                    _sub(sp, "y", _f(xyz[:, a]))
                continue
            loc = place.act(np.array(pt.local, float))
            if pt.active is not None:
                cpath, sign = _coordinate_path(bm, idx_joint[pt.active[0]])
                el = _sub(pts, "ConditionalPathPoint", name=pname)
                _sub(el, "socket_parent_frame", f"/bodyset/{body}")
                _sub(el, "location", _f(loc))
                _sub(el, "socket_coordinate", cpath)
                _sub(el, "range", _f(sorted((sign * pt.active[1], sign * pt.active[2]))))
            else:
                el = _sub(pts, "PathPoint", name=pname)
                _sub(el, "socket_parent_frame", f"/bodyset/{body}")
                _sub(el, "location", _f(loc))
    return layer


def _cycle_visuals(bodyset, assembled, bm, names, oMp) -> list[str]:
    """The visuals (:mod:`fesmsk.io.osim_geometry`): on their joint's body; the universe's on
    the pelvis (welded at ``oMp``); a foot's on the foot body, through the locked ankle. The
    mesh files referenced."""
    import pinocchio as pin  # noqa: PLC0415

    from fesmsk.io.osim_geometry import add_visuals  # noqa: PLC0415
    m = assembled.model
    feet = {}                     # knee joint id (reduced model) -> (foot body, knee in foot)
    if bm is not None:
        for jname, value in dict(assembled.locked_joints).items():
            ja = bm.getJointId(jname)
            q = pin.neutral(bm)
            q[bm.joints[ja].idx_q] = value
            data = bm.createData()
            pin.forwardKinematics(bm, data, q)
            kMa = data.oMi[bm.parents[ja]].actInv(data.oMi[ja])
            feet[m.getJointId(jname.replace("ankle_dorsiflexion", "knee_flexion"))] = (
                _body_name(bm, ja), kMa.inverse())

    def carrier(g):
        if g.parentJoint == 0:
            return "pelvis", oMp.inverse()
        if g.parentJoint in feet and g.name.startswith("foot"):
            return feet[g.parentJoint]
        return names[g.parentJoint], pin.SE3.Identity()

    return add_visuals({b.get("name"): b for b in bodyset.findall("Body")},
                       assembled.visual_model, carrier, _sub, _f, _xyz_body_fixed)


def cycle_osim_xml(assembled, name: str = "fesmsk_cycle", muscles=True,
                   muscle_set: str = "gait10dof18musc", tendon: str = "rigid",
                   visuals: bool = True) -> str:
    """The .osim document (OpenSim 4 XML) of an assembled cycle model (see the module doc)."""
    return _cycle_document(assembled, name, muscles, muscle_set, tendon, visuals)[0]


def model_document(name, gravity, writer: str, note: str):
    """(OpenSimDocument, its Model element): name, gravity, credits naming the ``writer``
    module, the ``note`` of what is not carried, SI units."""
    doc = ET.Element("OpenSimDocument", Version="40600")
    model = _sub(doc, "Model", name=name)
    _sub(model, "gravity", _f(gravity))
    _sub(model, "credits", f"fesmsk (https://pypi.org/project/fesmsk), {writer}")
    _sub(model, "publications", note)
    _sub(model, "length_units", "meters")
    _sub(model, "force_units", "N")
    return doc, model


def _cycle_document(assembled, name, muscles, muscle_set, tendon, visuals):
    """(XML, mesh files referenced) of :func:`cycle_osim_xml`."""
    if assembled.kind != "cycle":
        raise InputError("ergometer", assembled.kind, "cycle (the rowing export: not yet)")
    m = assembled.model
    doc, model = model_document(name, m.gravity.linear, "fesmsk.io.osim_export", NOT_CARRIED)
    bodyset = _sub(_sub(model, "BodySet", name="bodyset"), "objects")
    jointset = _sub(_sub(model, "JointSet", name="jointset"), "objects")
    # pelvis: welded at the seat, with the universe inertia (fesmsk's fixed HAT) in its frame
    oMp = m.frames[m.getFrameId("pelvis")].placement
    I0 = m.inertias[0]
    _body(bodyset, "pelvis", I0.mass, oMp.actInv(I0.lever),
          oMp.rotation.T @ I0.inertia @ oMp.rotation)
    w = _joint(jointset, "WeldJoint", "seat_weld")
    _frames(w, "seat_weld", "/ground", "/bodyset/pelvis", oMp)
    names = {0: None}
    locked = dict(assembled.locked_joints)
    # default pose: the loops closed at crank 0 (fesmsk's closed form), so the model opens
    # assembled (at all-zero coordinates the pedal loops cannot close)
    q_def = np.asarray(assembled.q_from_reduced(0.0), float)
    bm = None
    if locked:                       # the feet: bodies on locked ankles (the .mot columns)
        from fesmsk.ergometers.assembly import cycle_body  # noqa: PLC0415
        bm = cycle_body(assembled.table, assembled.geometry.pedal_offset_m)[0].model
    for jid in range(1, m.njoints):
        jm = m.joints[jid]
        if jm.nq != 1:
            raise InputError("joint", m.names[jid], "only 1-DOF joints are exported")
        Y = m.inertias[jid]
        bname = _body_name(m, jid)
        names[jid] = bname
        jname = m.names[jid]
        ankle = jname.replace("knee_flexion", "ankle_dorsiflexion")
        if bm is not None and jname.startswith("knee_flexion") and ankle in locked:
            Y = bm.inertias[bm.getJointId(jname)]          # the shank without its foot
        _body(bodyset, bname, Y.mass, Y.lever, Y.inertia)
        place = m.jointPlacements[jid]
        if m.parents[jid] == 0:
            if jname == "crank":
                parent = "/ground"
            else:
                parent, place = "/bodyset/pelvis", oMp.inverse() * place
        else:
            parent = f"/bodyset/{names[m.parents[jid]]}"
        coord, sign = coordinate_name(jname)
        lo, hi = float(m.lowerPositionLimit[jm.idx_q]), float(m.upperPositionLimit[jm.idx_q])
        if jname == "crank":
            lo, hi = -100.0 * math.pi, 100.0 * math.pi
        lo, hi = sorted((sign * lo, sign * hi))
        j = _joint(jointset, "CustomJoint", jname)
        coordinate(j, coord, sign * q_def[jm.idx_q], lo, hi)
        _frames(j, jname, parent, f"/bodyset/{bname}", place)
        _spatial_transform(j, coord, sign * _axis(jm))
        if bm is not None and jname.startswith("knee_flexion") and ankle in locked:
            _locked_joint(bodyset, jointset, bm, ankle, f"/bodyset/{bname}", locked[ankle])
    cons = _sub(_sub(model, "ConstraintSet", name="constraintset"), "objects")
    for lp in assembled.loops:
        fb = m.frames[m.getFrameId(lp.frame_b)]
        if bm is not None:           # the pedal point on the foot body
            fa = bm.frames[bm.getFrameId(lp.frame_a)]
            body_a = _body_name(bm, fa.parentJoint)
        else:
            fa = m.frames[m.getFrameId(lp.frame_a)]
            body_a = names[fa.parentJoint]
        # planar closure: the foot's pedal point on the line through the crank's pedal point
        # along the crank axis (the normal of the plane of motion): the two in-plane rows of
        # the loop only (a PointConstraint's third, out-of-plane row is redundant in the
        # planar model and stops OpenSim's assembler about 1 mm off the loop)
        crank_axis = _axis(m.joints[fb.parentJoint])
        pc = _sub(cons, "PointOnLineConstraint", name=f"{lp.name}_closure")
        _sub(pc, "socket_line_body", f"/bodyset/{names[fb.parentJoint]}")
        _sub(pc, "socket_follower_body", f"/bodyset/{body_a}")
        _sub(pc, "line_direction_vec", _f(crank_axis))
        _sub(pc, "point_on_line", _f(fb.placement.translation))
        _sub(pc, "point_on_follower", _f(fa.placement.translation))
    meshes = _cycle_visuals(bodyset, assembled, bm, names, oMp) if visuals else []
    if muscles:
        if bm is None:
            raise InputError("muscles", True, "the muscle export needs the feet as bodies "
                             "(an assembly with locked ankles)")
        from fesmsk.ergometers.assembly import cycle_body  # noqa: PLC0415
        _muscles(model, cycle_body(assembled.table, assembled.geometry.pedal_offset_m)[0],
                 None if muscles is True else muscles, muscle_set, tendon)
    ET.indent(doc, "\t")
    return ('<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(doc, encoding="unicode"),
            meshes)


def write_osim(assembled, path, name: str = "fesmsk_cycle", muscles=True,
               muscle_set: str = "gait10dof18musc", tendon: str = "rigid",
               visuals: bool = True) -> Path:
    """Write :func:`cycle_osim_xml` (or, for a rowing assembly,
    :func:`fesmsk.io.osim_rowing.rowing_osim_xml`) to ``path`` atomically; the path written.
    ``muscles``:
    True (every muscle of both legs), a list of ``'<muscle>_<side>'`` names, or False;
    ``muscle_set``: a shipped set's name or a muscle-set YAML path (e.g. one written by
    ``fesmsk model import-osim``); ``tendon``: ``'rigid'`` (``ignore_tendon_compliance``) or
    ``'compliant'`` (OpenSim's explicit normalised-tendon-force state, as fesmsk's
    ``MuscleLayer(tendon='compliant')``); ``visuals``: the meshes and ergometer primitives
    (cycle; the STL files are copied into ``Geometry/`` beside ``path``)."""
    from fesmsk.errors import check_choice  # noqa: PLC0415
    from fesmsk.io.atomic import atomic_write_text  # noqa: PLC0415
    check_choice("tendon", tendon, ("rigid", "compliant"))
    if assembled.kind == "rowing":
        from fesmsk.io.osim_rowing import rowing_document  # noqa: PLC0415
        xml, meshes = rowing_document(assembled, name, muscles, muscle_set, tendon, visuals)
    else:
        xml, meshes = _cycle_document(assembled, name, muscles, muscle_set, tendon, visuals)
    from fesmsk.io.osim_geometry import copy_meshes  # noqa: PLC0415
    copy_meshes(meshes, path)
    return atomic_write_text(Path(path), xml + "\n")


def q_opensim(assembled, q) -> dict:
    """{OpenSim coordinate: value} of fesmsk's q (signs of the .mot mapping)."""
    m = assembled.model
    out = {}
    for jid in range(1, m.njoints):
        coord, sign = coordinate_name(m.names[jid])
        out[coord] = sign * float(q[m.joints[jid].idx_q])
    return out
