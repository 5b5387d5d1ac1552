"""Identified subjects into plants: ``params.json`` (format ``fesmsk-identification``) -> spec.

An identification result (``fesmsk identify``, docs/identification.md) holds, per muscle group
(quadriceps, hamstrings), Ding 2007 τ1, τ2, K_m (step 1), the force scale a(θ) as a
5th-degree polynomial of knee flexion over the tested range (step 2), the fixed p_d0, p_dt,
τc, R0, the constant knee moment arm r_m of the torque map, and Anderson 2007 ω1, ω2 when
isokinetic trials were given. :func:`identified_muscles` turns them into
:class:`~fesmsk.plants.spec.MuscleDrive` objects (one per group and side; the left leg takes
the identified leg's parameters, a symmetry assumption stated in docs/plants.md) for the
``knee_torque`` actuation, which is the identification's own torque map; at a locked crank
such a plant reproduces the identification's predicted isometric torques
(tests/test_plants.py). :func:`identified_subject` returns the identified person and, for
reproducing the identification, its locked-crank ergometer.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Mapping

from fesmsk.errors import InputError
from fesmsk.muscles.activation.ding2007 import Ding2007Params
from fesmsk.plants.spec import MuscleDrive

__all__ = ["load_identification", "check_identification", "identified_muscles", "identified_subject", "GROUP_CHANNELS"]

RESULT_FORMAT = "fesmsk-identification"
#: identified muscle group -> stimulation channel
GROUP_CHANNELS = {"quadriceps": "quadriceps", "rectus_femoris": "quadriceps",
                  "vastus_lateralis": "quadriceps", "vastus_medialis": "quadriceps",
                  "vasti": "quadriceps", "hamstrings": "hamstrings",
                  "biceps_femoris": "hamstrings"}
_KNEE_SIGN = {"quadriceps": -1, "hamstrings": +1}


def load_identification(path) -> dict:
    """Read and check an identification ``params.json`` (InputError naming file and field)."""
    p = Path(path)
    if not p.is_file():
        raise InputError("--params", str(p), "no such file (an identification params.json)")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError("--params", str(p), f"is not readable JSON ({exc})") from None
    check_identification(data, str(p))
    data = dict(data)
    data["_path"] = str(p)
    return data


def check_identification(data, where: str = "params.json") -> None:
    """The checks every reader of an identification result applies (InputError naming
    ``where`` and the field): format, muscle groups."""
    if not isinstance(data, Mapping) or data.get("format") != RESULT_FORMAT:
        raise InputError(f"{where}:format", data.get("format") if isinstance(data, Mapping)
                         else None, f"must be '{RESULT_FORMAT}' (the params.json of fesmsk "
                                    "identify)")
    if not isinstance(data.get("muscles"), Mapping) or not data["muscles"]:
        raise InputError(f"{where}:muscles", data.get("muscles"), "needs identified muscle "
                         "groups")


def _num(rec, *keys, where):
    v = rec
    for k in keys:
        if not isinstance(v, Mapping) or k not in v:
            raise InputError(f"{where}.{'.'.join(keys)}", None, "missing in params.json")
        v = v[k]
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise InputError(f"{where}.{'.'.join(keys)}", v, "must be a number") from None
    if not math.isfinite(x):
        raise InputError(f"{where}.{'.'.join(keys)}", v, "must be finite")
    return x


def identified_muscles(data: Mapping, sides=("r", "l"), torque_velocity: bool = True) -> tuple:
    """One :class:`MuscleDrive` per identified group and side (knee-torque actuation)."""
    where = data.get("_path", "params.json")
    out = []
    for group, rec in data["muscles"].items():
        channel = GROUP_CHANNELS.get(str(group).lower())
        if channel is None:
            raise InputError(f"{where}:muscles", group,
                             f"unknown muscle group; known: {', '.join(GROUP_CHANNELS)}")
        w = f"{where}:muscles.{group}"
        fixed = rec.get("fixed", {})
        poly = tuple(float(c) for c in rec.get("a_theta", {}).get("poly_N_per_s", ()))
        knee_deg = [float(k) for k in rec.get("a_theta", {}).get("knee_deg", ())]
        if len(poly) < 1 or len(knee_deg) < 2:
            raise InputError(f"{w}.a_theta", rec.get("a_theta"), "needs poly_N_per_s and the "
                             "knee_deg it was fitted on")
        ding = Ding2007Params(
            a_scale_N_per_s=max(poly[0], 1.0), pd0_s=_num(fixed, "pd0_s", where=w),
            pdt_s=_num(fixed, "pdt_s", where=w),
            tau1_s=_num(rec, "parameters", "tau1_s", "estimate", where=w),
            tau2_s=_num(rec, "parameters", "tau2_s", "estimate", where=w),
            km=_num(rec, "parameters", "km", "estimate", where=w),
            tauc_s=_num(fixed, "tauc_s", where=w), r0=_num(fixed, "r0", where=w),
            r0_tracks_km=False, a_theta_poly=poly,
            a_theta_range_rad=(math.radians(min(knee_deg)), math.radians(max(knee_deg))),
            source=f"identified: {where} ({data.get('subject_id', '?')} {group})")
        arm = _num(fixed, "knee_moment_arm_m", where=w)
        sign = _KNEE_SIGN.get(channel)
        if sign is None:
            raise InputError(w, group, "has no knee action in the identification torque map")
        om1 = om2 = math.nan
        anderson = rec.get("anderson") or {}
        if torque_velocity and "omega1_rad_per_s" in anderson and "omega2_rad_per_s" in anderson:
            om1 = _num(anderson, "omega1_rad_per_s", "estimate", where=w)
            om2 = _num(anderson, "omega2_rad_per_s", "estimate", where=w)
        for side in sides:
            out.append(MuscleDrive(f"{group}_{side}", channel, ding, sign, arm, om1, om2,
                                   source=ding.source))
    return tuple(out)


def identified_subject(data: Mapping):
    """(Subject, identification CycleGeometry or None) of an identification result.

    Read from params.json's ``subject`` block; older results without it fall back to the
    ``subject.json`` of the identified data folder (``source``) when that still exists.
    """
    from fesmsk.anthropometry import Subject  # noqa: PLC0415
    from fesmsk.ergometers.cycle import CycleGeometry  # noqa: PLC0415

    where = data.get("_path", "params.json")
    sub = data.get("subject") or {}
    if not sub:
        src = Path(str(data.get("source", ""))) / "subject.json"
        if not src.is_file():
            raise InputError(f"{where}:subject", None, "missing, and the identified data "
                             f"folder's subject.json ({src}) is not there: give --height-m, "
                             "--mass-kg and --sex")
        raw = json.loads(src.read_text(encoding="utf-8"))
        sub = {k: raw.get(k) for k in ("height_m", "mass_kg", "sex", "segment_lengths_m",
                                       "ergometer")}
    lengths = dict(sub.get("segment_lengths_m") or {})
    overrides = {}
    if "thigh" in lengths:
        overrides["thigh"] = float(lengths["thigh"])
    subject = Subject(height_m=float(sub["height_m"]), mass_kg=float(sub["mass_kg"]),
                      sex=str(sub["sex"]), name=str(data.get("subject_id", "subject")),
                      segment_lengths_m=overrides)
    if "leg" in lengths:     # Jafari's l_l = knee -> pedal = shank + ankle height
        from fesmsk.anthropometry import segment_table  # noqa: PLC0415

        ankle = float(segment_table(subject).ankle_height_m)
        subject = Subject(height_m=subject.height_m, mass_kg=subject.mass_kg, sex=subject.sex,
                          name=subject.name,
                          segment_lengths_m={**overrides, "shank": float(lengths["leg"]) - ankle})
    e = sub.get("ergometer") or {}
    geometry = None
    if e:
        geometry = CycleGeometry(float(e["seat_x_m"]), float(e["seat_y_m"]),
                                 float(e["crank_length_m"]), float(e["trunk_rad"]),
                                 name="identification", source=f"{where}: locked-crank setup")
    return subject, geometry
