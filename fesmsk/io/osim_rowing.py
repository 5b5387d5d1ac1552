"""An assembled fesmsk model on the rowing ergometer as an OpenSim 4 model (.osim).

The rowing counterpart of :mod:`fesmsk.io.osim_export` (same conventions, same helpers; the
XML is written by fesmsk, never through the ``opensim`` package), body by body from the
Pinocchio model of :func:`fesmsk.ergometers.assembly.build_rowing_model`:

* the seat carriage: a ``Body`` ``seat`` on a ``SliderJoint`` ``seat_slide`` to ground,
  sliding along fesmsk's rail axis (the offset frames turn the slider's X onto that axis, so
  the child body frame is the Pinocchio joint frame). Its coordinate is the .mot column
  ``seatToBase`` = −seat_slide (:data:`fesmsk.io.opensim.OPENSIM_COORDINATES`);
* the pelvis (head–arms–trunk) on a ``CustomJoint`` ``pelvis_tilt`` on the seat;
* the handle: a ``Body`` ``handle`` on a ``SliderJoint`` ``handle_slide`` (``cylinderToBase``)
  to ground; fesmsk's arms are not modelled, so nothing ties it to the body;
* thighs, shanks and feet on ``CustomJoint`` hips, knees and ankles (all free: the rowing
  assembly does not lock the ankles), coordinate names and signs as in the cycle export;
* each foot welded to its stretcher: a ``WeldConstraint`` between the ankle frame on the foot
  and the stretcher frame on ground (fesmsk's ``weld`` loop closures);
* the muscles of :class:`fesmsk.muscles.layer.MuscleLayer` as in the cycle export;
* default coordinates: the loops closed at mid-rail (fesmsk's closed form), handle at 0.

Not carried: fesmsk's FES activation dynamics, the passive joint torques, the flywheel /
drag of the rowing drivetrain and the handle's chain to it, the meshes.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from fesmsk.errors import InputError
from fesmsk.io.osim_export import (_axis, _body, _body_name, _f, _frames, _joint, _muscles,
                                   _offset, _other_axes, _spatial_transform, _sub,
                                   _xyz_body_fixed, coordinate, coordinate_name,
                                   joint_axis, model_document)

#: what the rowing export does not carry (the model's note says so too)
NOT_CARRIED = ("fesmsk rowing export: bodies, joints, ranges, the foot-stretcher welds and the "
               "muscles (DeGrooteFregly2016Muscle, fesmsk's path points). Not carried: "
               "fesmsk's FES activation dynamics, passive joint torques, the drivetrain "
               "(flywheel, drag, the handle's chain). Meshes: Geometry/ beside the model. The "
               "default pose is the closed "
               "loop at mid-rail.")

#: exported body names of the ergometer joints
_ERGOMETER_BODIES = {"seat_slide": "seat", "handle_slide": "handle"}


def _prismatic_axis(joint_model) -> np.ndarray | None:
    return joint_axis(joint_model, "P")


def _slider(jointset, name, parent_path, child_path, placement, axis):
    """A SliderJoint whose translation is ``axis`` (in the Pinocchio joint frame): both offset
    frames turned by R_a (columns axis, b, axis × b), so child body = placement · T(q axis)."""
    b, c = _other_axes(axis)
    R_a = np.column_stack([np.asarray(axis, float) / np.linalg.norm(axis), b, c])
    j = _joint(jointset, "SliderJoint", name)
    fr = _sub(j, "frames")
    _offset(fr, f"{name}_parent_offset", parent_path, placement.translation,
            placement.rotation @ R_a)
    _offset(fr, f"{name}_child_offset", child_path, np.zeros(3), R_a)
    return j


def rowing_osim_xml(assembled, name: str = "fesmsk_rowing", muscles=True,
                    muscle_set: str = "gait10dof18musc", tendon: str = "rigid",
                    visuals: bool = True) -> str:
    """The .osim document (OpenSim 4 XML) of an assembled rowing model (module doc)."""
    return rowing_document(assembled, name, muscles, muscle_set, tendon, visuals)[0]


def rowing_document(assembled, name, muscles, muscle_set, tendon, visuals):
    """(XML, mesh files referenced) of :func:`rowing_osim_xml`: the visuals on their joint's
    body (body frame = Pinocchio joint frame), the universe's on ground
    (:mod:`fesmsk.io.osim_geometry`)."""
    if assembled.kind != "rowing":
        raise InputError("ergometer", assembled.kind, "rowing (cycle: osim_export)")
    m, g = assembled.model, assembled.geometry
    doc, model = model_document(name, m.gravity.linear, "fesmsk.io.osim_rowing", NOT_CARRIED)
    ground = _sub(model, "Ground", name="ground")
    bodyset = _sub(_sub(model, "BodySet", name="bodyset"), "objects")
    jointset = _sub(_sub(model, "JointSet", name="jointset"), "objects")
    if m.inertias[0].mass > 0:
        raise InputError("model", "universe inertia", "no mass on the rowing ground")
    q_def = np.asarray(assembled.q_from_reduced(0.5 * (g.seat_min_m + g.seat_max_m)), float)
    names = {0: None}
    for jid in range(1, m.njoints):
        jm, jname = m.joints[jid], m.names[jid]
        if jm.nq != 1:
            raise InputError("joint", jname, "only 1-DOF joints are exported")
        bname = _ERGOMETER_BODIES.get(jname) or _body_name(m, jid)
        names[jid] = bname
        Y = m.inertias[jid]
        _body(bodyset, bname, Y.mass, Y.lever, Y.inertia)
        parent = "/ground" if m.parents[jid] == 0 else f"/bodyset/{names[m.parents[jid]]}"
        place = m.jointPlacements[jid]
        coord, sign = coordinate_name(jname)
        lo, hi = sorted((sign * float(m.lowerPositionLimit[jm.idx_q]),
                         sign * float(m.upperPositionLimit[jm.idx_q])))
        axis = _prismatic_axis(jm)
        if axis is not None:
            j = _slider(jointset, jname, parent, f"/bodyset/{bname}", place, sign * axis)
        else:
            j = _joint(jointset, "CustomJoint", jname)
        coordinate(j, coord, sign * q_def[jm.idx_q], lo, hi)
        if axis is None:
            _frames(j, jname, parent, f"/bodyset/{bname}", place)
            _spatial_transform(j, coord, sign * _axis(jm))
    cons = _sub(_sub(model, "ConstraintSet", name="constraintset"), "objects")
    for lp in assembled.loops:
        fa, fb = m.frames[m.getFrameId(lp.frame_a)], m.frames[m.getFrameId(lp.frame_b)]
        wc = _sub(cons, "WeldConstraint", name=f"{lp.name}_weld")
        _sub(wc, "socket_frame1", f"{lp.name}_foot")
        _sub(wc, "socket_frame2", f"{lp.name}_stretcher")
        fr = _sub(wc, "frames")
        for tag, f in (("foot", fa), ("stretcher", fb)):
            body = "/ground" if f.parentJoint == 0 else f"/bodyset/{names[f.parentJoint]}"
            _offset(fr, f"{lp.name}_{tag}", body, f.placement.translation, f.placement.rotation)
    meshes = []
    if visuals:
        import pinocchio as pin  # noqa: PLC0415

        from fesmsk.io.osim_geometry import add_visuals  # noqa: PLC0415
        carriers = {b.get("name"): b for b in bodyset.findall("Body")}
        carriers["ground"] = ground
        meshes = add_visuals(carriers, assembled.visual_model,
                             lambda go: (names[go.parentJoint] or "ground", pin.SE3.Identity()),
                             _sub, _f, _xyz_body_fixed)
    if muscles:
        _muscles(model, assembled, None if muscles is True else muscles, muscle_set, tendon)
    ET.indent(doc, "\t")
    return ('<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(doc, encoding="unicode"),
            meshes)
