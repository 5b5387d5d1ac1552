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
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from fesmsk.errors import InputError
from fesmsk.muscles.activation.ding2007 import Ding2007Params
from fesmsk.plants.spec import MuscleDrive

__all__ = ["load_identification", "check_identification", "IdentifiedMuscle",
           "IdentifiedAnderson", "anderson_blocks",
           "IdentifiedSubject", "as_identified", "identified_muscles", "identified_subject",
           "GROUP_CHANNELS"]

RESULT_FORMAT = "fesmsk-identification"
#: identified muscle group -> stimulation channel
#: (models/muscles/channels.yaml through fesmsk.muscles.channels)
from fesmsk.muscles.channels import channel_map as _channel_map  # noqa: E402

GROUP_CHANNELS = dict(_channel_map()["identified"])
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


#: params.json versions this reader understands (fesmsk.ocp.identification.report.RESULT_VERSION)
SUPPORTED_VERSIONS = (1, 2)
#: a(θ) above this is refused as implausible: 30x Ding 2003's able-bodied quadriceps
#: A = 3.009 N/ms (3009 N/s); the shipped SCI-like subjects peak near 5 kN/s
A_THETA_MAX_N_PER_S = 9.0e4
#: channels an identification must hold (the protocol stimulates both groups)
REQUIRED_CHANNELS = ("quadriceps", "hamstrings")


def _finite_list(v, field, where, *, n=None, lo=None, hi=None, positive=False):
    if not isinstance(v, list) or not v:
        raise InputError(f"{where}:{field}", v, "must be a non-empty list of numbers")
    out = []
    for i, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise InputError(f"{where}:{field}[{i}]", x, "must be a finite number")
        if (lo is not None and x < lo) or (hi is not None and x > hi) or (positive and x <= 0):
            rng = "> 0" if positive else f"in [{lo:g}, {hi:g}]"
            raise InputError(f"{where}:{field}[{i}]", x, f"must be {rng}")
        out.append(float(x))
    if n is not None and len(out) != n:
        raise InputError(f"{where}:{field}", f"{len(out)} values", f"must have {n} values (one "
                         "per knee_deg)")
    return out


def check_identification(data, where: str = "params.json", require_ding: bool = True) -> None:
    """The checks every reader of an identification result applies (InputError naming
    ``where`` and the field): format and version; quality not ``failed``; the subject block
    (height 1.0-2.3 m, mass 20-250 kg, sex, knee range in degrees); the quadriceps and
    hamstrings groups; per group τ1, τ2 in (0, 1] s, K_m in (0, 10], delay in [0, 0.5] s; the
    a(θ) knee angles in degrees inside the subject's tested range (a list in radians fails
    here), lists of equal length, estimates > 0 and below :data:`A_THETA_MAX_N_PER_S`, the
    polynomial consistent with the estimates it was fitted to (within 20 % of the largest or
    5 standard errors). ``require_ding=False`` (the seat study, which reads only the Anderson
    block): the Ding blocks and both groups are checked where present, not required."""
    if not isinstance(data, Mapping) or data.get("format") != RESULT_FORMAT:
        raise InputError(f"{where}:format", data.get("format") if isinstance(data, Mapping)
                         else None, f"must be '{RESULT_FORMAT}' (the params.json of fesmsk "
                                    "identify)")
    v = data.get("format_version", 1)
    if isinstance(v, bool) or v not in SUPPORTED_VERSIONS:
        raise InputError(f"{where}:format_version", v, "one of "
                         f"{', '.join(map(str, SUPPORTED_VERSIONS))} (written by this fesmsk)")
    q = data.get("quality")
    if isinstance(q, Mapping) and q.get("status") == "failed":
        raise InputError(f"{where}:quality.status", "failed", "the identification failed; "
                         "its parameters are not usable")
    if not isinstance(data.get("muscles"), Mapping) or not data["muscles"]:
        raise InputError(f"{where}:muscles", data.get("muscles"), "needs identified muscle "
                         "groups")
    sub = data.get("subject")
    if sub is not None:          # version-1 files may lack it (fallback: subject.json)
        if not isinstance(sub, Mapping):
            raise InputError(f"{where}:subject", sub, "must be an object")
        from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG  # noqa: PLC0415
        from fesmsk.errors import check_range  # noqa: PLC0415
        check_range(f"{where}:subject.height_m", sub.get("height_m"), *HEIGHT_RANGE_M, "m")
        check_range(f"{where}:subject.mass_kg", sub.get("mass_kg"), *MASS_RANGE_KG, "kg")
        if sub.get("sex") not in ("male", "female"):
            raise InputError(f"{where}:subject.sex", sub.get("sex"), "male or female")
    elif data.get("format_version", 1) >= 2:
        raise InputError(f"{where}:subject", None, "missing (required from format_version 2)")
    knee_range = (sub or {}).get("knee_range_deg") or [0.0, 180.0]
    knee_range = _finite_list(list(knee_range), "subject.knee_range_deg", where, n=2,
                              lo=0.0, hi=180.0)
    channels = set()
    for group, rec in data["muscles"].items():
        w = f"muscles.{group}"
        ch = GROUP_CHANNELS.get(str(group).lower())
        if ch is None:
            raise InputError(f"{where}:muscles", group,
                             f"unknown muscle group; known: {', '.join(GROUP_CHANNELS)}")
        channels.add(ch)
        if not isinstance(rec, Mapping):
            raise InputError(f"{where}:{w}", rec, "must be an object")
        for name, lo, hi in (("tau1_s", 1e-4, 1.0), ("tau2_s", 1e-4, 1.0), ("km", 1e-6, 10.0)):
            if not require_ding and name not in (rec.get("parameters") or {}):
                continue
            x = _num(rec, "parameters", name, "estimate", where=f"{where}:{w}")
            if not lo <= x <= hi:
                raise InputError(f"{where}:{w}.parameters.{name}.estimate", x,
                                 f"must be in [{lo:g}, {hi:g}]")
        delay = (rec.get("parameters") or {}).get("delay_s")
        if isinstance(delay, Mapping) and "estimate" in delay:
            x = _num(rec, "parameters", "delay_s", "estimate", where=f"{where}:{w}")
            if not 0.0 <= x <= 0.5:
                raise InputError(f"{where}:{w}.parameters.delay_s.estimate", x,
                                 "must be in [0, 0.5] s")
        an = rec.get("anderson")
        if isinstance(an, Mapping):
            for name, lo, hi in (("T_MAX_Nm", 1e-3, 500.0), ("theta0_deg", -180.0, 360.0),
                                 ("delta_theta_deg", 1e-3, 720.0)):
                if name in an:
                    x = _num(an, name, "estimate", where=f"{where}:{w}.anderson")
                    if not lo <= x <= hi:
                        raise InputError(f"{where}:{w}.anderson.{name}.estimate", x,
                                         f"must be in [{lo:g}, {hi:g}]")
        at = rec.get("a_theta")
        if at is None and not require_ding:
            continue
        if not isinstance(at, Mapping):
            raise InputError(f"{where}:{w}.a_theta", at, "must be an object")
        lo_k, hi_k = knee_range[0] - 1.0, knee_range[1] + 1.0
        knee = _finite_list(at.get("knee_deg"), f"{w}.a_theta.knee_deg", where, lo=lo_k,
                            hi=hi_k)
        if len(knee) < 2:
            raise InputError(f"{where}:{w}.a_theta.knee_deg", knee, "needs >= 2 angles")
        poly = _finite_list(at.get("poly_N_per_s"), f"{w}.a_theta.poly_N_per_s", where)
        if len(poly) > 12:
            raise InputError(f"{where}:{w}.a_theta.poly_N_per_s", f"{len(poly)} coefficients",
                             "at most 12")
        fitted = [sum(c * math.radians(k) ** i for i, c in enumerate(poly)) for k in knee]
        if "estimate_N_per_s" in at:
            est = _finite_list(at["estimate_N_per_s"], f"{w}.a_theta.estimate_N_per_s", where,
                               n=len(knee), positive=True)
            if max(est) > A_THETA_MAX_N_PER_S:
                raise InputError(f"{where}:{w}.a_theta.estimate_N_per_s", max(est),
                                 f"implausibly strong: at most {A_THETA_MAX_N_PER_S:g} N/s "
                                 "(30x Ding 2003's able-bodied quadriceps)")
            se = at.get("se_N_per_s")
            se = _finite_list(se, f"{w}.a_theta.se_N_per_s", where, n=len(knee)) \
                if se is not None else [0.0] * len(knee)
            tol = max(0.2 * max(est), 5.0 * max(abs(x) for x in se))
            worst = max(range(len(knee)), key=lambda i: abs(fitted[i] - est[i]))
            if abs(fitted[worst] - est[worst]) > tol:
                raise InputError(f"{where}:{w}.a_theta", f"poly {fitted[worst]:.4g} vs estimate "
                                 f"{est[worst]:.4g} N/s at {knee[worst]:g} deg",
                                 "poly_N_per_s must fit estimate_N_per_s (within 20 % of the "
                                 "largest or 5 standard errors); the file was edited")
        if "poly_at_knee_deg_N_per_s" in at:
            _finite_list(at["poly_at_knee_deg_N_per_s"], f"{w}.a_theta.poly_at_knee_deg_N_per_s",
                         where, n=len(knee))
        if max(fitted) > A_THETA_MAX_N_PER_S or max(fitted) <= 0.0:
            raise InputError(f"{where}:{w}.a_theta.poly_N_per_s", max(fitted),
                             f"a(theta) must peak in (0, {A_THETA_MAX_N_PER_S:g}] N/s on "
                             "the tested knee range")
    missing = [c for c in REQUIRED_CHANNELS if c not in channels]
    if missing and require_ding:
        raise InputError(f"{where}:muscles", sorted(data["muscles"]), "needs the "
                         f"{' and '.join(missing)} group (the protocol identifies both)")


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


@dataclass(frozen=True)
class IdentifiedMuscle:
    """The identified parameters of one muscle group, typed (a view of params.json, built only
    by :attr:`IdentifiedSubject.muscles` after the document's checks): Ding 2007 τ1, τ2, K_m
    (step 1), the electromechanical delay and the session drift (0 when not identified), a(θ)
    as the step-2 polynomial of knee flexion in rad (ascending powers, N/s) fitted on
    ``a_theta_knee_deg``, its estimates there, the fixed p_d0, p_dt, τc, R0 and torque-map
    knee moment arm, Anderson 2007 ω1, ω2 (NaN when no isokinetic trials were given), and the
    95 % intervals of τ1, τ2, K_m (those written)."""

    group: str
    channel: str
    tau1_s: float
    tau2_s: float
    km: float
    delay_s: float
    drift_per_s: float
    a_theta_poly_N_per_s: tuple[float, ...]
    a_theta_knee_deg: tuple[float, ...]
    a_theta_estimate_N_per_s: tuple[float, ...]
    knee_moment_arm_m: float
    pd0_s: float
    pdt_s: float
    tauc_s: float
    r0: float
    omega1_rad_per_s: float
    omega2_rad_per_s: float
    ci95: dict[str, tuple[float, float]]

    @property
    def knee_range_deg(self) -> tuple[float, float]:
        return (min(self.a_theta_knee_deg), max(self.a_theta_knee_deg))

    def ding(self, source: str = "") -> Ding2007Params:
        """The Ding 2007 parameters of this group with a(θ) (the force scale A is a(θ) at
        knee flexion 0, clipped at 1 N/s: the plant evaluates the polynomial itself)."""
        lo, hi = self.knee_range_deg
        return Ding2007Params(
            a_scale_N_per_s=max(self.a_theta_poly_N_per_s[0], 1.0), pd0_s=self.pd0_s,
            pdt_s=self.pdt_s, tau1_s=self.tau1_s, tau2_s=self.tau2_s, km=self.km,
            tauc_s=self.tauc_s, r0=self.r0, r0_tracks_km=False,
            a_theta_poly=self.a_theta_poly_N_per_s,
            a_theta_range_rad=(math.radians(lo), math.radians(hi)), source=source)


@dataclass(frozen=True)
class IdentifiedAnderson:
    """The Anderson 2007 isometric torque generator identified for one group (the
    ``anderson`` block of params.json): T_MAX (N·m), θ0 and Δθ (rad) of A_TA (Jafari eq. 1);
    ω1, ω2 only with isokinetic trials (NaN otherwise)."""

    group: str
    t_max_nm: float
    theta0_rad: float
    delta_theta_rad: float
    omega1_rad_per_s: float = math.nan
    omega2_rad_per_s: float = math.nan


def anderson_blocks(data: Mapping, where: str = "params.json") -> dict[str, IdentifiedAnderson]:
    """{group: :class:`IdentifiedAnderson`} of the groups of a checked identification
    document that carry an Anderson block (the seat study reads these alone, so a result
    without Ding blocks is allowed here: ``check_identification(require_ding=False)``)."""
    out = {}
    for group, rec in (data.get("muscles") or {}).items():
        a = rec.get("anderson") if isinstance(rec, Mapping) else None
        if a is None:
            continue
        w = f"{where}:muscles.{group}.anderson"
        if not isinstance(a, Mapping):
            raise InputError(w, a, "must be an object")
        om = [_num(a, n, "estimate", where=w) if n in a else math.nan
              for n in ("omega1_rad_per_s", "omega2_rad_per_s")]
        if any(math.isnan(x) for x in om):
            om = [math.nan, math.nan]
        out[str(group)] = IdentifiedAnderson(
            str(group), _num(a, "T_MAX_Nm", "estimate", where=w),
            math.radians(_num(a, "theta0_deg", "estimate", where=w)),
            math.radians(_num(a, "delta_theta_deg", "estimate", where=w)), *om)
    return out


def _muscle_view(group: str, rec: Mapping, where: str) -> IdentifiedMuscle:
    w = f"{where}:muscles.{group}"
    par = rec.get("parameters") or {}
    fixed = rec.get("fixed", {})
    at = rec.get("a_theta") or {}
    poly = tuple(float(c) for c in at.get("poly_N_per_s", ()))
    knee_deg = tuple(float(k) for k in at.get("knee_deg", ()))
    if len(poly) < 1 or len(knee_deg) < 2:
        raise InputError(f"{w}.a_theta", rec.get("a_theta"), "needs poly_N_per_s and the "
                         "knee_deg it was fitted on")

    def est(name):      # delay and drift: 0 when not identified
        v = par.get(name)
        return _num(par, name, "estimate", where=w) if isinstance(v, Mapping) \
            and "estimate" in v else 0.0

    anderson = rec.get("anderson") or {}
    om = [_num(anderson, n, "estimate", where=f"{w}.anderson") if n in anderson else math.nan
          for n in ("omega1_rad_per_s", "omega2_rad_per_s")]
    if any(math.isnan(x) for x in om):      # both or neither (isokinetic trials)
        om = [math.nan, math.nan]
    ci = {n: tuple(map(float, par[n]["ci95"])) for n in ("tau1_s", "tau2_s", "km")
          if isinstance(par.get(n), Mapping) and "ci95" in par[n]}
    return IdentifiedMuscle(
        group=str(group), channel=GROUP_CHANNELS[str(group).lower()],
        tau1_s=_num(par, "tau1_s", "estimate", where=w),
        tau2_s=_num(par, "tau2_s", "estimate", where=w),
        km=_num(par, "km", "estimate", where=w), delay_s=est("delay_s"),
        drift_per_s=est("drift_per_s"), a_theta_poly_N_per_s=poly, a_theta_knee_deg=knee_deg,
        a_theta_estimate_N_per_s=tuple(map(float, at.get("estimate_N_per_s", ()))),
        knee_moment_arm_m=_num(fixed, "knee_moment_arm_m", where=w),
        pd0_s=_num(fixed, "pd0_s", where=w), pdt_s=_num(fixed, "pdt_s", where=w),
        tauc_s=_num(fixed, "tauc_s", where=w), r0=_num(fixed, "r0", where=w),
        omega1_rad_per_s=om[0], omega2_rad_per_s=om[1], ci95=ci)


@dataclass(frozen=True)
class IdentifiedSubject:
    """An identification result (``params.json`` of ``fesmsk identify``), typed and checked.

    ``document`` is the file's JSON content (format ``fesmsk-identification``, versions
    :data:`SUPPORTED_VERSIONS`); it is checked on construction by
    :func:`check_identification` and written back unchanged by the spec codec (so a spec
    embedding a subject reruns without the file). ``source`` is the path it was read from
    (information only). Plants, the seat study and the CLI read a result through this
    class: :attr:`muscles` (the per-group :class:`IdentifiedMuscle`), :meth:`body` (the
    person and the identification's locked-crank ergometer)."""

    document: dict[str, Any]
    source: str = ""

    def __post_init__(self):
        check_identification(self.document, self.source or "params.json")

    @classmethod
    def from_file(cls, path) -> "IdentifiedSubject":
        doc = dict(load_identification(path))
        doc.pop("_path", None)
        return cls(document=doc, source=str(path))

    def as_mapping(self) -> dict:
        """The document with ``_path`` (the form :func:`load_identification` returns)."""
        return {**self.document, "_path": self.source}

    @property
    def where(self) -> str:
        return self.source or "params.json"

    @property
    def subject_id(self) -> str:
        return str(self.document.get("subject_id", ""))

    @property
    def quality(self) -> str:
        return str((self.document.get("quality") or {}).get("status", "unchecked"))

    @property
    def muscles(self) -> dict[str, IdentifiedMuscle]:
        """{group: :class:`IdentifiedMuscle`}, in the document's order."""
        return {str(g): _muscle_view(g, rec, self.where)
                for g, rec in self.document["muscles"].items()}

    @property
    def anderson(self) -> dict[str, IdentifiedAnderson]:
        """{group: :class:`IdentifiedAnderson`} of the groups with an Anderson fit."""
        return anderson_blocks(self.document, self.where)

    def body(self):
        """(Subject, identification CycleGeometry or None): :func:`identified_subject`."""
        return identified_subject(self)


def as_identified(params) -> IdentifiedSubject:
    """An :class:`IdentifiedSubject` from itself, a params.json path, or a loaded document
    (the mapping :func:`load_identification` returns, ``_path`` naming its file)."""
    if isinstance(params, IdentifiedSubject):
        return params
    if isinstance(params, Mapping):
        doc = dict(params)
        src = str(doc.pop("_path", ""))
        return IdentifiedSubject(document=doc, source=src)
    return IdentifiedSubject.from_file(params)


def identified_muscles(params, sides=("r", "l"), torque_velocity: bool = True) -> tuple:
    """One :class:`MuscleDrive` per identified group and side (knee-torque actuation) of an
    identification result (:func:`as_identified`: the typed subject, a path or a document)."""
    ident = as_identified(params)
    out = []
    for group, m in ident.muscles.items():
        sign = _KNEE_SIGN.get(m.channel)
        if sign is None:
            raise InputError(f"{ident.where}:muscles.{group}", group,
                             "has no knee action in the identification torque map")
        ding = m.ding(source=f"identified: {ident.where} ({ident.subject_id or '?'} {group})")
        om1, om2 = (m.omega1_rad_per_s, m.omega2_rad_per_s) if torque_velocity \
            else (math.nan, math.nan)
        for side in sides:
            out.append(MuscleDrive(f"{group}_{side}", m.channel, ding, sign,
                                   m.knee_moment_arm_m, om1, om2, source=ding.source))
    return tuple(out)


def identified_subject(params):
    """(Subject, identification CycleGeometry or None) of an identification result
    (:func:`as_identified`: the typed subject, a path or a document).

    Read from params.json's ``subject`` block; older results without it fall back to the
    ``subject.json`` of the identified data folder (``source``) when that still exists.
    """
    from fesmsk.anthropometry import Subject  # noqa: PLC0415
    from fesmsk.ergometers.cycle import CycleGeometry  # noqa: PLC0415

    ident = as_identified(params)
    data, where = ident.document, ident.where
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
