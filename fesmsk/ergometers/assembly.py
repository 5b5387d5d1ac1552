"""Assembly of a subject's body with an ergometer into one Pinocchio model with loop closures.

Cycle (:func:`build_cycle_model`). World origin at the crank centre C. The body URDF
(:mod:`fesmsk.body`) is mounted with its pelvis fixed to the seat: pelvis rotated by
ρ = π/2 − q_tr about +Z and placed so that the hip centres project to H = C + (−l_x, l_y).
Both ankles are **locked** at the orthosis angle (``pin.buildReducedModel``; the foot becomes
part of the shank body): the model has q = [crank, hip/knee of each leg] (5 DOF, order by
``joint_q_index``). The crank is a revolute joint about −Z at C (φ = 0: right crank up)
carrying crank arms + the flywheel's reflected inertia (:class:`Flywheel`). Frames
``crank_pedal_r``/``_l`` are the pedal spindle points C + l_cr (sin φ, cos φ) (left at φ + π),
at the z of the feet's ``pedal_*`` frames. Loops: ``pedal_<side>`` ↔ ``crank_pedal_<side>``
(point loops; pin CONTACT_3D); with a non-zero ``pedal_offset_m`` the foot end is a frame
``pedal_contact_<side>`` that far forward of ``pedal_<side>`` along the sole. The pedals'
lateral positions follow the feet: the sagittal legs have no hip ab/adduction, so the
pedal spacing equals the hip width.

Rowing (:func:`build_rowing_model`). World origin at the ankle centres (sagittal). Joints:
``seat_slide`` (prismatic along the rail, positive backward), ``pelvis_tilt`` (revolute +Z at
the hip centre, value π/2 − q_tr(s), prescribed by the trunk), the body (hip, knee, **free**
ankle per side), and ``handle_slide`` (prismatic along −X at the handle height, an input; the
sagittal body has no arms, so the handle is not looped to it). Loops: feet welded to the
stretcher, ``ankle_<side>`` ↔ ``stretcher_<side>`` (planar welds; pin CONTACT_6D).

``AssembledModel.q_from_reduced(x)`` maps the reduced coordinate (crank angle φ, or seat
position s) to a full q on the loops, from the analytic kinematics of :mod:`.cycle` /
:mod:`.rowing`; ``dq_dx``/``d2q_dx2`` give its derivatives (so v = q' ẋ, a = q' ẍ + q'' ẋ²).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from fesmsk.ergometers.kind import Ergometer
from fesmsk._backend import is_symbolic
from fesmsk.errors import InputError
from fesmsk.ergometers import _visuals as vis
from fesmsk.ergometers.cycle import CycleGeometry, check_cycle_feasible, leg_kinematics
from fesmsk.ergometers.loops import LoopClosure, stacked_residual
from fesmsk.ergometers.rowing import RowingGeometry, check_rowing_feasible, rowing_leg_kinematics

__all__ = ["AssembledModel", "build_cycle_model", "build_rowing_model"]

SIDES = ("r", "l")


@dataclass(frozen=True)
class LegGeometry:
    """Sagittal leg dimensions read from the Pinocchio body (pelvis frame, q = 0)."""

    thigh_m: float          # |hip → knee|
    leg_m: float            # |knee → end point| (pedal point, or ankle centre for rowing)
    thigh_angle0: float     # direction angle of hip → knee at q = 0 (−π/2 for a hanging leg)
    leg_angle0: float       # direction angle of knee → end point at q = 0
    hip_xyz: tuple          # right hip centre in the pelvis frame
    end_z: dict             # z of the end point per side (pelvis frame)


@dataclass(frozen=True, eq=False)
class AssembledModel:
    """Body + ergometer: open-tree model, visuals, loops and the reduced-coordinate map."""

    kind: Ergometer
    model: pin.Model
    visual_model: pin.GeometryModel
    loops: tuple
    constraint_models: list
    geometry: object
    table: object
    leg: LegGeometry
    locked_joints: dict = field(default_factory=dict)
    reduced_coordinate: str = "crank"
    # the crank body carries crank-set + reflected flywheel inertia (CycleGeometry.
    # crank_inertia_total_kgm2); reduced dynamics must not add the flywheel again
    flywheel_in_model: bool = True

    # ------------------------------------------------------------------ look-ups
    def joint_q_index(self, name: str) -> int:
        """Index in q of the 1-DOF joint ``name``."""
        if not self.model.existJointName(name):
            raise InputError("joint", name, "unknown; joints: " + ", ".join(list(self.model.names)[1:])
                             + (f"; locked: {', '.join(self.locked_joints)}" if self.locked_joints else ""))
        return self.model.joints[self.model.getJointId(name)].idx_q

    def frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise InputError("frame", name, "unknown frame of the assembled model")
        return self.model.getFrameId(name)

    def constraint_datas(self):
        return [cm.createData() for cm in self.constraint_models]

    def loop_residual(self, q) -> np.ndarray:
        """Stacked independent loop residuals at q (Pinocchio forward kinematics)."""
        return stacked_residual(list(self.loops), q)

    def body_angles(self, q) -> dict:
        """Body joint angles (rad) by name at q, the locked ankles included."""
        out = dict(self.locked_joints)
        for side in SIDES:
            for j in ("hip_flexion", "knee_flexion", "ankle_dorsiflexion"):
                n = f"{j}_{side}"
                if self.model.existJointName(n):
                    out[n] = float(q[self.joint_q_index(n)])
        return out

    # ------------------------------------------------------------------ reduced map
    def _angles(self, x):
        """{joint: (value, d/dx, d²/dx²)} for reduced coordinate x."""
        g, L = self.geometry, self.leg
        out = {}
        if self.kind == "cycle":
            out["crank"] = (x, 1.0, 0.0)
            rho = math.pi / 2 - g.trunk_rad
            for side, shift in (("r", 0.0), ("l", math.pi)):
                k = leg_kinematics(x + shift, L.thigh_m, L.leg_m, g.crank_length_m, g.seat_x_m,
                                   g.seat_y_m, -rho - L.thigh_angle0,
                                   L.leg_angle0 - L.thigh_angle0)
                out[f"hip_flexion_{side}"] = (k.hip_flexion, k.d_hip, k.dd_hip)
                out[f"knee_flexion_{side}"] = (k.knee_flexion, k.d_knee, k.dd_knee)
        else:
            k = rowing_leg_kinematics(x, L.thigh_m, L.leg_m, g)
            tr, dtr, ddtr = g.trunk(x)
            out["seat_slide"] = (x, 1.0, 0.0)
            out["pelvis_tilt"] = (math.pi / 2 - tr, -dtr, -ddtr)
            for side in SIDES:
                out[f"hip_flexion_{side}"] = (k.hip_flexion, k.d_hip, k.dd_hip)
                out[f"knee_flexion_{side}"] = (k.knee_flexion, k.d_knee, k.dd_knee)
                out[f"ankle_dorsiflexion_{side}"] = (k.ankle_dorsiflexion, k.d_ankle, k.dd_ankle)
        return out

    def _fill(self, x, which, handle_m=0.0):
        if is_symbolic(x, handle_m):
            import casadi as ca

            entries = [ca.SX(0.0)] * self.model.nq
            for name, vals in self._angles(x).items():
                entries[self.joint_q_index(name)] = vals[which] + ca.SX(0.0)
            if self.kind == "rowing" and which == 0:
                entries[self.joint_q_index("handle_slide")] = handle_m + ca.SX(0.0)
            return ca.vertcat(*entries)
        x = float(x)
        vec = np.zeros(self.model.nq)
        for name, vals in self._angles(x).items():
            vec[self.joint_q_index(name)] = float(vals[which])
        if self.kind == "rowing" and which == 0:
            vec[self.joint_q_index("handle_slide")] = float(handle_m)
        if not np.all(np.isfinite(vec)):
            raise InputError(self.reduced_coordinate, x, "outside the reachable range of the "
                             "ergometer geometry (see check_*_feasible)")
        return vec

    def q_from_reduced(self, x, handle_m: float = 0.0) -> np.ndarray:
        """Full q on the loops for crank angle φ (cycle) or seat position s (rowing).

        Numpy vector for a float; CasADi SX column for a symbolic x (same equations), which
        is what :mod:`fesmsk.ergometers.dynamics` differentiates for J and J'."""
        return self._fill(x, 0, handle_m)

    def dq_dx(self, x) -> np.ndarray:
        """∂q/∂x (all joints revolute/prismatic, so nq = nv)."""
        return self._fill(x, 1)

    def d2q_dx2(self, x) -> np.ndarray:
        """∂²q/∂x²."""
        return self._fill(x, 2)

    def v_from_reduced(self, x, xdot) -> np.ndarray:
        return self.dq_dx(x) * float(xdot)

    def a_from_reduced(self, x, xdot, xddot) -> np.ndarray:
        return self.dq_dx(x) * float(xddot) + self.d2q_dx2(x) * float(xdot) ** 2

    def constraint_models_baumgarte(self, kp: float, kd: float):
        """Copies of the constraint models with Baumgarte gains (Kp, Kd) for simulation."""
        out = pin.StdVec_RigidConstraintModel()
        for cm in self.constraint_models:
            c = pin.RigidConstraintModel(cm)
            bp = c.m_baumgarte_parameters
            bp.Kp, bp.Kd = float(kp), float(kd)
            c.m_baumgarte_parameters = bp
            out.append(c)
        return out

    def constraint_dynamics(self, q, v, tau, mu: float = 1e-8, accuracy: float = 1e-12,
                            max_iter: int = 50, baumgarte: tuple | None = None):
        """pin.constraintDynamics with the loops (proximal mu > 0: redundant planar rows).

        ``baumgarte=(Kp, Kd)`` adds Baumgarte stabilisation of the loop drift (simulation)."""
        cms = (self.constraint_models if baumgarte is None
               else self.constraint_models_baumgarte(*baumgarte))
        data = self.model.createData()
        cdatas = [cm.createData() for cm in cms]
        pin.initConstraintDynamics(self.model, data, cms, cdatas)
        prox = pin.ProximalSettings(accuracy, mu, max_iter)
        a = pin.constraintDynamics(self.model, data, np.asarray(q, float), np.asarray(v, float),
                                   np.asarray(tau, float), cms, cdatas, prox)
        return np.array(a)


# ---------------------------------------------------------------------- helpers

def _load_body(table):
    from fesmsk.body import build_urdf, load_body

    if isinstance(table, str):
        return load_body(table)
    return load_body(build_urdf(table))


def _joint_limits(model) -> dict:
    out = {}
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq == 1:
            out[model.names[jid]] = (float(model.lowerPositionLimit[j.idx_q]),
                                     float(model.upperPositionLimit[j.idx_q]))
    return out


def _leg_geometry(model, end_frame: str) -> LegGeometry:
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    p = {n: data.oMf[model.getFrameId(n)].translation.copy()
         for n in ("hip_r", "knee_r", f"{end_frame}_r", f"{end_frame}_l")}
    t = p["knee_r"] - p["hip_r"]
    u = p[f"{end_frame}_r"] - p["knee_r"]
    return LegGeometry(thigh_m=float(np.hypot(t[0], t[1])), leg_m=float(np.hypot(u[0], u[1])),
                       thigh_angle0=float(math.atan2(t[1], t[0])),
                       leg_angle0=float(math.atan2(u[1], u[0])),
                       hip_xyz=tuple(float(v) for v in p["hip_r"]),
                       end_z={s: float(p[f"{end_frame}_{s}"][2]) for s in SIDES})


def _pelvis_joint_on_universe(model_a, geom_a, body_model, body_visual, placement, frame_name):
    fid = model_a.addFrame(pin.Frame(frame_name, 0, 0, placement, pin.FrameType.OP_FRAME))
    model, geom = pin.appendModel(model_a, body_model, geom_a, body_visual, fid, pin.SE3.Identity())
    return model, geom


# ---------------------------------------------------------------------- cycle

def build_cycle_model(table, geometry: CycleGeometry, check: bool = True) -> AssembledModel:
    """Assemble ``table``'s body (SegmentTable, or URDF text/path) on a cycle ergometer."""
    g = geometry
    body, contact = cycle_body(table, g.pedal_offset_m)
    limits = _joint_limits(body.model)
    ankle_ids = [body.model.getJointId(f"ankle_dorsiflexion_{s}") for s in SIDES]
    q_ref = pin.neutral(body.model)
    for jid in ankle_ids:
        q_ref[body.model.joints[jid].idx_q] = g.ankle_dorsiflexion_rad
    bmodel, bvisual = pin.buildReducedModel(body.model, body.visual_model, ankle_ids, q_ref)
    leg = _leg_geometry(bmodel, contact)
    if check:
        _check_cycle({"thigh_m": leg.thigh_m, "leg_m": leg.leg_m}, g,
                     leg.leg_angle0 - leg.thigh_angle0, limits)

    m = pin.Model()
    m.name = f"cycle_{getattr(getattr(table, 'subject', None), 'name', 'subject')}"
    crank_jid = m.addJoint(0, pin.JointModelRevoluteUnaligned(0.0, 0.0, -1.0),
                           pin.SE3(np.eye(3), np.array([0.0, 0.0, g.crank_z_m])), "crank")
    i_zz = g.crank_inertia_total_kgm2
    m.appendBodyToJoint(crank_jid, pin.Inertia(1.0, np.zeros(3),
                                               np.diag([0.5 * i_zz, 0.5 * i_zz, i_zz]) + 1e-9 * np.eye(3)),
                        pin.SE3.Identity())
    m.lowerPositionLimit[0], m.upperPositionLimit[0] = -1e3, 1e3
    m.addJointFrame(crank_jid)
    cfid = m.addFrame(pin.Frame("crank_center", crank_jid, 0, pin.SE3.Identity(),
                                pin.FrameType.OP_FRAME))
    rho = math.pi / 2 - g.trunk_rad
    R = vis.rot_z(rho)
    hip = np.array(leg.hip_xyz)
    hip_w = np.array([-g.seat_x_m, g.seat_y_m, 0.0])
    p_pelvis = hip_w - R @ np.array([hip[0], hip[1], 0.0])
    z = {s: leg.end_z[s] - g.crank_z_m for s in SIDES}
    for side, sign in (("r", 1.0), ("l", -1.0)):
        m.addFrame(pin.Frame(f"crank_pedal_{side}", crank_jid, cfid,
                             pin.SE3(np.eye(3), np.array([0.0, sign * g.crank_length_m, z[side]])),
                             pin.FrameType.OP_FRAME))
    geom = pin.GeometryModel()
    vis.crank_visuals(geom, crank_jid, cfid, g.crank_length_m, z["r"], z["l"], g.flywheel)
    _seat_visuals_cycle(geom, hip_w, g)
    model, visual = _pelvis_joint_on_universe(m, geom, bmodel, bvisual, pin.SE3(R, p_pelvis), "seat")
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    loops = tuple(LoopClosure(f"pedal_{s}", model, f"{contact}_{s}", f"crank_pedal_{s}", "point")
                  for s in SIDES)
    return AssembledModel(kind=Ergometer.CYCLE, model=model, visual_model=visual, loops=loops,
                          constraint_models=[lp.rigid_constraint_model() for lp in loops],
                          geometry=g, table=table, leg=leg,
                          locked_joints={f"ankle_dorsiflexion_{s}": g.ankle_dorsiflexion_rad
                                         for s in SIDES},
                          reduced_coordinate="crank")


def cycle_body(table, pedal_offset_m: float = 0.0):
    """(body, contact frame prefix): ``table``'s body with its pedal contact frames, before
    the ergometer locks its ankles (what :func:`build_cycle_model` starts from; the OpenSim
    export keeps the feet as bodies on locked ankle coordinates)."""
    body = _load_body(table)
    return body, _pedal_contact_frames(body.model, pedal_offset_m)


def _pedal_contact_frames(body_model, offset_m: float) -> str:
    """Name of the foot frames the pedal loops use: ``pedal`` (the body's frame on the sole
    below the ankle), or new ``pedal_contact_<side>`` frames ``offset_m`` forward of it along
    the sole (CycleGeometry.pedal_offset_m). Added to the freshly loaded body before locking."""
    if offset_m == 0.0:
        return "pedal"
    for s in SIDES:
        f = body_model.frames[body_model.getFrameId(f"pedal_{s}")]
        placement = f.placement * pin.SE3(np.eye(3), np.array([offset_m, 0.0, 0.0]))
        body_model.addFrame(pin.Frame(f"pedal_contact_{s}", f.parentJoint,
                                      body_model.getFrameId(f"pedal_{s}"), placement,
                                      pin.FrameType.OP_FRAME))
    return "pedal_contact"


def _check_cycle(lengths, g, delta, limits):
    """check_cycle_feasible on the model's own leg dimensions (δ from the locked foot)."""
    check_cycle_feasible({**lengths, "leg_offset_rad": delta}, g, joint_limits=limits)


def _seat_visuals_cycle(geom, hip_w, g):
    trunk = np.array([-math.cos(g.trunk_rad), math.sin(g.trunk_rad), 0.0])
    back = np.array([-math.sin(g.trunk_rad), -math.cos(g.trunk_rad), 0.0])
    down = np.array([0.0, -0.10, 0.0])
    vis.beam(geom, "seat_pan", hip_w + down + np.array([-0.15, 0, 0]),
             hip_w + down + np.array([0.15, 0, 0]), 0.04, rgba=vis.SEAT_RGBA)
    base = hip_w + 0.12 * back + 0.5 * down
    vis.beam(geom, "seat_back", base, base + 0.55 * trunk, 0.04, rgba=vis.SEAT_RGBA)
    vis.beam(geom, "frame_beam", hip_w + 1.5 * down, np.array([0.0, -0.05, 0.0]), 0.04)


# ---------------------------------------------------------------------- rowing

def body_joint_limits(table) -> dict:
    """{joint name: (lower, upper)} (rad) of ``table``'s body, the limits the assemblies check
    (``hip_flexion_r``, ``knee_flexion_r``, ...; the URDF's, :mod:`fesmsk.body`)."""
    return _joint_limits(_load_body(table).model)


def rowing_leg_lengths(table) -> tuple[float, float]:
    """(hip–knee, knee–ankle) lengths (m) of ``table``'s body as the rowing assembly uses them."""
    leg = _leg_geometry(_load_body(table).model, "ankle")
    return float(leg.thigh_m), float(leg.leg_m)


def build_rowing_model(table, geometry: RowingGeometry, check: bool = True) -> AssembledModel:
    """Assemble ``table``'s body (SegmentTable, or URDF text/path) on a rowing ergometer."""
    g = geometry
    body = _load_body(table)
    limits = _joint_limits(body.model)
    leg = _leg_geometry(body.model, "ankle")
    if abs(leg.thigh_angle0 + math.pi / 2) > 1e-9 or abs(leg.leg_angle0 + math.pi / 2) > 1e-9:
        raise InputError("body", "segment axes", "rowing assembly needs thigh and shank along "
                         "−Y of the pelvis at q = 0 (fesmsk.body convention)")
    if check:
        check_rowing_feasible(leg.thigh_m, leg.leg_m, g, joint_limits=limits)
    m = pin.Model()
    axis = np.array([-math.cos(g.rail_slope_rad), -math.sin(g.rail_slope_rad), 0.0])
    sj = m.addJoint(0, pin.JointModelPrismaticUnaligned(axis),
                    pin.SE3(np.eye(3), np.array([0.0, g.hip_height_m, 0.0])), "seat_slide")
    m.appendBodyToJoint(sj, pin.Inertia(g.seat_mass_kg, np.zeros(3), 1e-3 * np.eye(3)),
                        pin.SE3.Identity())
    tj = m.addJoint(sj, pin.JointModelRZ(), pin.SE3.Identity(), "pelvis_tilt")
    hj = m.addJoint(0, pin.JointModelPrismaticUnaligned(np.array([-1.0, 0.0, 0.0])),
                    pin.SE3(np.eye(3), np.array([0.0, g.handle_height_m, 0.0])), "handle_slide")
    m.appendBodyToJoint(hj, pin.Inertia(g.handle_mass_kg, np.zeros(3), 1e-3 * np.eye(3)),
                        pin.SE3.Identity())
    for jid in (sj, tj, hj):
        m.addJointFrame(jid)
    for jid in (sj, hj):
        m.lowerPositionLimit[m.joints[jid].idx_q] = -3.0
        m.upperPositionLimit[m.joints[jid].idx_q] = 3.0
    R_f = vis.rot_z(g.foot_angle_rad)
    for s in SIDES:
        m.addFrame(pin.Frame(f"stretcher_{s}", 0, 0,
                             pin.SE3(R_f, np.array([0.0, 0.0, leg.end_z[s]])), pin.FrameType.OP_FRAME))
    geom = pin.GeometryModel()
    _rowing_visuals(geom, m, sj, hj, g, leg)
    hip = np.array(leg.hip_xyz)
    fid = m.addFrame(pin.Frame("seat", tj, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    model, visual = pin.appendModel(m, body.model, geom, body.visual_model, fid,
                                    pin.SE3(np.eye(3), -np.array([hip[0], hip[1], 0.0])))
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    loops = tuple(LoopClosure(f"foot_{s}", model, f"ankle_{s}", f"stretcher_{s}", "weld")
                  for s in SIDES)
    return AssembledModel(kind=Ergometer.ROWING, model=model, visual_model=visual, loops=loops,
                          constraint_models=[lp.rigid_constraint_model() for lp in loops],
                          geometry=g, table=table, leg=leg, reduced_coordinate="seat_slide")


def _rowing_visuals(geom, m, sj, hj, g, leg):
    import coal

    fid_s = 0
    vis.add(geom, "seat_carriage", sj, fid_s, pin.SE3(np.eye(3), np.array([0.0, -0.08, 0.0])),
            coal.Box(0.30, 0.05, 0.30), vis.SEAT_RGBA)
    d = np.array([-math.cos(g.rail_slope_rad), -math.sin(g.rail_slope_rad), 0.0])
    y0 = np.array([0.0, g.hip_height_m - 0.13, 0.0])
    vis.beam(geom, "rail", y0 + g.seat_min_m * d - 0.2 * d, y0 + (g.seat_max_m + 0.2) * d, 0.05)
    vis.add(geom, "handle_bar", hj, 0, pin.SE3.Identity(), coal.Cylinder(0.015, 0.5), vis.CRANK_RGBA)
    R_f = vis.rot_z(g.foot_angle_rad)
    for s in SIDES:
        vis.add(geom, f"stretcher_plate_{s}", 0, 0,
                pin.SE3(R_f, np.array([0.0, 0.0, leg.end_z[s]]) + R_f @ np.array([0.05, -0.09, 0.0])),
                coal.Box(0.28, 0.015, 0.12), vis.PEDAL_RGBA)
