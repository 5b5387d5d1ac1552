"""Rowing ergometer geometry and the reduced 1-DOF leg kinematics of a sliding-seat stroke.

Model (Ramos 2017 ch. 6, after the Hamner model on an ergometer): the feet are welded to the
foot stretcher, so each ankle joint centre A is fixed (the world origin of the sagittal
plane) and the foot keeps a fixed orientation ρ_f (``foot_angle_rad``: rotation about +Z of
the foot from its standing orientation; > 0 tilts the toes up, the sole facing the
stretcher ahead). The hip rides on the seat carriage along a rail: with s the seat position
(distance along the rail behind the point at ``hip_height_m`` straight above A) and α the rail
slope (> 0: the rail descends toward the back),

    H(s) = (−s cos α, h_hip − s sin α),   P(s) = A − H(s) = (s cos α, s sin α − h_hip).

The thigh (l_th) and shank (l_s, knee → ankle centre) close the loop hip–knee–ankle; this
is the two-link closure of :mod:`fesmsk.ergometers._two_link` on the knee-up branch with
P' = (cos α, sin α), P'' = 0. Joint angles (conventions of docs/architecture.md):
θ_h = q_h + q_tr(s), θ_k = q_h + q_k, θ_a = ρ_f − π/2 + q_k (the shank frame is rotated by
π/2 − q_k from the world, the welded foot by ρ_f; ankle axis +Z). The trunk angle is a
quadratic of the stroke q_tr(s) = q_tr0 + c1 s + c2 s² (constant by default).
"""

from __future__ import annotations

import dataclasses
import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from fesmsk._backend import ops
from fesmsk.errors import InfeasibleError, check_range
from fesmsk.ergometers._two_link import two_link

__all__ = ["RowingGeometry", "RowingKinematics", "rowing_leg_kinematics", "fit_stretcher",
           "RAMOS2017_CATCH_KNEE_DEG",
           "check_rowing_feasible", "hip_position"]

RowingKinematics = namedtuple(
    "RowingKinematics",
    "hip_flexion knee_flexion ankle_dorsiflexion d_hip d_knee d_ankle dd_hip dd_knee dd_ankle "
    "q_h q_k trunk hip_to_ankle_m")
RowingKinematics.__doc__ = """Rowing leg kinematics at a seat position s (rad, m).

d_* = ∂θ/∂s (rad/m), dd_* = ∂²θ/∂s² (rad/m²); q_h, q_k thigh/shank segment angles; trunk the
trunk angle q_tr(s); hip_to_ankle_m the hip–ankle distance."""


@dataclass(frozen=True)
class RowingGeometry:
    """Sliding-seat rowing ergometer (lengths in m, angles in rad).

    hip_height_m: hip centre above the ankle centres where the rail coordinate is 0;
    rail_slope_rad: rail slope α; seat_min_m/seat_max_m: rail stops (catch / finish side);
    foot_angle_rad: fixed orientation of the welded feet; trunk_rad (+ trunk_rad_per_m,
    trunk_rad_per_m2): trunk-to-ground angle as a quadratic of s (π/2 upright, > π/2 leaning
    forward toward the feet); knee_extension_limit_deg: largest interior knee angle;
    handle_height_m: handle rail height above the ankle centres; carriage/handle masses.
    """

    hip_height_m: float = 0.12
    seat_min_m: float = 0.30
    seat_max_m: float = 0.85
    rail_slope_rad: float = 0.0
    foot_angle_rad: float = 0.75
    trunk_rad: float = math.pi / 2
    trunk_rad_per_m: float = 0.0
    trunk_rad_per_m2: float = 0.0
    knee_extension_limit_deg: float = 175.0
    handle_height_m: float = 0.45
    seat_mass_kg: float = 2.0
    handle_mass_kg: float = 0.5
    name: str = "rowing"
    source: str = "user"

    def __post_init__(self):
        check_range("RowingGeometry.hip_height_m", self.hip_height_m, -1.0, 1.5, "m")
        check_range("RowingGeometry.seat_min_m", self.seat_min_m, -1.0, 3.0, "m")
        check_range("RowingGeometry.seat_max_m", self.seat_max_m, self.seat_min_m, 3.0, "m")
        check_range("RowingGeometry.rail_slope_rad", self.rail_slope_rad, -0.5, 0.5, "rad")
        check_range("RowingGeometry.foot_angle_rad", self.foot_angle_rad, -1.6, 1.6, "rad")
        check_range("RowingGeometry.knee_extension_limit_deg", self.knee_extension_limit_deg,
                    90.0, 180.0, "deg")
        check_range("RowingGeometry.handle_height_m", self.handle_height_m, 0.0, 1.5, "m")
        check_range("RowingGeometry.seat_mass_kg", self.seat_mass_kg, 0.0, None, "kg")
        check_range("RowingGeometry.handle_mass_kg", self.handle_mass_kg, 0.0, None, "kg")

    def trunk(self, seat_pos_m):
        """(q_tr, dq_tr/ds, d²q_tr/ds²) at seat position s."""
        s = seat_pos_m
        c0, c1, c2 = self.trunk_rad, self.trunk_rad_per_m, self.trunk_rad_per_m2
        return c0 + (c1 + c2 * s) * s, c1 + 2.0 * c2 * s, 2.0 * c2 + 0.0 * s


def hip_position(seat_pos_m, hip_height_m, rail_slope_rad=0.0):
    """Hip centre relative to the ankle centres, (x forward, y up) in m."""
    xp = ops(seat_pos_m, hip_height_m, rail_slope_rad)
    return (-seat_pos_m * xp.cos(rail_slope_rad),
            hip_height_m - seat_pos_m * xp.sin(rail_slope_rad))


def rowing_leg_kinematics(seat_pos_m, thigh_m, shank_m, geometry: RowingGeometry
                          ) -> RowingKinematics:
    """Hip/knee/ankle angles and their seat-position derivatives (knee-up branch).

    Numpy-broadcasting over ``seat_pos_m``, ``thigh_m``, ``shank_m``; CasADi if any is
    symbolic. NaN (numpy) outside the reachable range; see :func:`check_rowing_feasible`.
    """
    g = geometry
    xp = ops(seat_pos_m, thigh_m, shank_m)
    ca, sa = math.cos(g.rail_slope_rad), math.sin(g.rail_slope_rad)
    px = seat_pos_m * ca
    py = seat_pos_m * sa - g.hip_height_m
    if xp.name == "numpy":
        with np.errstate(invalid="ignore", divide="ignore"):
            out = two_link(px, py, ca, sa, 0.0, 0.0, thigh_m, shank_m, xp)
    else:
        out = two_link(px, py, ca, sa, 0.0, 0.0, thigh_m, shank_m, xp)
    q_h, q_k, theta_line, lb, d_h, d_k, dd_h, dd_k = out
    tr, d_tr, dd_tr = g.trunk(seat_pos_m)
    return RowingKinematics(
        hip_flexion=q_h + tr, knee_flexion=theta_line,
        ankle_dorsiflexion=g.foot_angle_rad - math.pi / 2 + q_k,
        d_hip=d_h + d_tr, d_knee=d_h + d_k, d_ankle=d_k,
        dd_hip=dd_h + dd_tr, dd_knee=dd_h + dd_k, dd_ankle=dd_k,
        q_h=q_h, q_k=q_k, trunk=tr, hip_to_ankle_m=lb)


#: Ramos 2017 Table 6.1: the catch at knee_angle −113.461° (OpenSim sign: flexion 113.461°)
RAMOS2017_CATCH_KNEE_DEG = 113.461


def fit_stretcher(geometry: RowingGeometry, thigh_m: float, shank_m: float,
                  catch_knee_deg: float = RAMOS2017_CATCH_KNEE_DEG) -> RowingGeometry:
    """The ergometer with its foot stretcher moved for this leg: the rail stops shifted (their
    distance kept) so that the knee flexion at the front stop (the catch) is ``catch_knee_deg``.

    The seat coordinate is measured from the ankle centres, so moving the stretcher along the
    rail is a shift of both stops (as on a real ergometer's adjustable stretcher). Solved on
    :func:`rowing_leg_kinematics` (the knee angle falls monotonically with s)."""
    from scipy.optimize import brentq  # noqa: PLC0415

    check_range("catch_knee_deg", catch_knee_deg, 20.0, 160.0, "deg")
    target = math.radians(catch_knee_deg)
    lb_max = thigh_m + shank_m
    lo = geometry.hip_height_m * math.sin(geometry.rail_slope_rad) - 0.05
    hi = lo + 0.05 + math.sqrt(max(lb_max ** 2 - (geometry.hip_height_m
                                                   * math.cos(geometry.rail_slope_rad)) ** 2,
                                   1e-12)) - 1e-6

    def knee(s):
        k = float(rowing_leg_kinematics(s, thigh_m, shank_m, geometry).knee_flexion)
        return k - target

    grid = np.linspace(max(lo, 1e-3), hi, 400)
    vals = np.array([knee(s) for s in grid])
    ok = np.isfinite(vals)
    sign = np.nonzero(ok[:-1] & ok[1:] & (np.sign(vals[:-1]) != np.sign(vals[1:])))[0]
    if sign.size == 0:
        raise InfeasibleError("catch_knee_deg", catch_knee_deg, "no seat position on the rail "
                              "gives this knee flexion", "for this leg and hip height")
    j = int(sign[0])
    s_c = brentq(knee, grid[j], grid[j + 1], xtol=1e-10)
    travel = geometry.seat_max_m - geometry.seat_min_m
    return dataclasses.replace(geometry, seat_min_m=s_c, seat_max_m=s_c + travel,
                               name=f"{geometry.name}_fitted",
                               source=f"{geometry.source}; stretcher moved: catch at knee "
                                      f"{catch_knee_deg:g} deg")


def _where_s(s: float) -> str:
    return f"seat position {s:.4f} m"


def check_rowing_feasible(thigh_m: float, shank_m: float, geometry: RowingGeometry,
                          joint_limits=None, n_samples: int = 401) -> None:
    """Raise InfeasibleError (constraint, value, seat position) if the stroke is not reachable.

    Over the rail range [seat_min_m, seat_max_m]: reach (triangle inequality on the
    hip–ankle distance, which is a convex function of s so its extremes are sampled exactly
    at the stops or the interior minimum), knee extension limit, and hip/knee/ankle joint
    limits if ``joint_limits`` (name → (lower, upper) rad, or ``"body"``) is given.
    """
    from fesmsk.ergometers.cycle import (check_joint_range, check_knee_extension,
                                         resolve_joint_limits)

    joint_limits = resolve_joint_limits(joint_limits)
    g = geometry
    s = np.linspace(g.seat_min_m, g.seat_max_m, int(n_samples))
    s_star = g.hip_height_m * math.sin(g.rail_slope_rad)  # minimiser of |P(s)|
    if g.seat_min_m < s_star < g.seat_max_m:
        s = np.sort(np.append(s, s_star))
    px, py = s * math.cos(g.rail_slope_rad), s * math.sin(g.rail_slope_rad) - g.hip_height_m
    lb = np.hypot(px, py)
    i = int(np.argmax(lb))
    if not lb[i] < thigh_m + shank_m:
        raise InfeasibleError("hip_to_ankle_m (max, reach)", round(float(lb[i]), 6),
                              f"must be < l_th + l_s = {thigh_m + shank_m:.4f} m", _where_s(s[i]))
    i = int(np.argmin(lb))
    if not lb[i] > abs(thigh_m - shank_m):
        raise InfeasibleError("hip_to_ankle_m (min, reach)", round(float(lb[i]), 6),
                              f"must be > |l_th − l_s| = {abs(thigh_m - shank_m):.4f} m",
                              _where_s(s[i]))
    kin = rowing_leg_kinematics(s, thigh_m, shank_m, g)
    check_knee_extension(kin.knee_flexion, g.knee_extension_limit_deg, lambda i: _where_s(s[i]))
    for joint, values in (("hip_flexion", kin.hip_flexion), ("knee_flexion", kin.knee_flexion),
                          ("ankle_dorsiflexion", kin.ankle_dorsiflexion)):
        for side in ("r", "l"):
            name = f"{joint}_{side}"
            if joint_limits and name in joint_limits:
                check_joint_range(name, values, joint_limits[name], lambda j: _where_s(s[j]))
