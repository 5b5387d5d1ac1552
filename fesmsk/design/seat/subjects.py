"""Seat-study subjects: segment lengths and Anderson 2007 joint-torque parameters per muscle group.

A :class:`SeatSubject` is what the Jafari 2022 seating study needs of a person: thigh length
l_th (hip → knee), lower-leg length l_l (knee → pedal, shank + ankle height) and, per muscle
group, the Anderson et al. 2007 parameters of Jafari's Table II in SI units
(:class:`AndersonGroup`). Sources:

- :func:`load_subjects` reads a subject file such as ``models/subjects/jafari2022.yaml``
  (Tables I–II verbatim; T_MAX normalised by m·g·H, the third row π/Δθ).
- :func:`subject_from_anthropometry` builds any subject from height, mass and sex: segment
  lengths from :mod:`fesmsk.anthropometry` (Winter 2009 by default, as Jafari), muscle
  parameters either from a parameter file (e.g. identification output, see
  :func:`load_muscle_params`) or the Jafari/Anderson averaged subject of the same sex and the
  nearest age group, with T_MAX re-scaled by the new subject's m·g·H.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Mapping

from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG
from fesmsk.errors import InputError, check_choice, check_range
from fesmsk.params import build, load_yaml

#: muscle group -> joint angle it acts on (Jafari eq. 8): hip flexion or knee flexion
GROUP_JOINT = {"glut": "hip", "quad": "knee", "hams": "knee"}
#: muscle group -> +1 if its torque is in the joint's flexion direction, -1 if extensor
GROUP_SIGN = {"glut": -1.0, "quad": -1.0, "hams": +1.0}
MUSCLE_GROUPS = tuple(GROUP_JOINT)
DEFAULT_SUBJECT_FILE = "subjects/jafari2022.yaml"


@dataclasses.dataclass(frozen=True)
class AndersonTableEntry:
    """One muscle group's column of Jafari 2022 Table II, units as printed."""

    t_max_per_mgh: float | None = None          # T_MAX / (m g H), dimensionless
    t_max_nm: float | None = None               # or T_MAX directly in N·m (identification)
    theta0_rad: float = math.nan
    pi_over_delta_theta_per_rad: float | None = None
    delta_theta_rad: float | None = None
    omega1_rad_per_s: float = math.nan          # 75 % of isometric torque (resolved eq. 2)
    omega2_rad_per_s: float = math.nan          # 50 % of isometric torque


@dataclasses.dataclass(frozen=True)
class AndersonGroup:
    """Anderson 2007 joint-level model of one muscle group (Jafari eq. 1–3), SI units.

    T = t_max_nm · A_TA(θ; theta0_rad, delta_theta_rad) · A_TV(ω; omega1, omega2) with θ the
    joint angle of ``joint`` ('hip' flexion or 'knee' flexion) and ω the group's shortening
    velocity. ``sign`` is −1 for an extensor (torque in the extension direction), +1 for a
    flexor.
    """

    name: str
    joint: str
    sign: float
    t_max_nm: float
    theta0_rad: float
    delta_theta_rad: float
    omega1_rad_per_s: float
    omega2_rad_per_s: float


@dataclasses.dataclass(frozen=True)
class SeatSubject:
    """Segment lengths and muscle groups of one subject for the seat study (SI units)."""

    name: str
    thigh_m: float
    leg_m: float
    groups: tuple[AndersonGroup, ...]
    height_m: float = math.nan
    mass_kg: float = math.nan
    sex: str = ""
    age_years: float = math.nan
    source: str = ""

    def group(self, name: str) -> AndersonGroup:
        for g in self.groups:
            if g.name == name:
                return g
        raise InputError("muscle", name, f"not a group of {self.name}: "
                         f"{', '.join(g.name for g in self.groups)}")


def _group_from_entry(name: str, entry: AndersonTableEntry, mgh_nm: float | None,
                      where: str) -> AndersonGroup:
    if (entry.t_max_nm is None) == (entry.t_max_per_mgh is None):
        raise InputError(f"{where}.t_max", None, "give exactly one of t_max_nm or t_max_per_mgh")
    if entry.t_max_nm is not None:
        t_max = check_range(f"{where}.t_max_nm", entry.t_max_nm, 0.0, None, "N m")
    else:
        if mgh_nm is None:
            raise InputError(f"{where}.t_max_per_mgh", entry.t_max_per_mgh,
                             "needs the subject's mass and height (m g H); give t_max_nm instead")
        t_max = check_range(f"{where}.t_max_per_mgh", entry.t_max_per_mgh, 0.0, None) * mgh_nm
    if (entry.delta_theta_rad is None) == (entry.pi_over_delta_theta_per_rad is None):
        raise InputError(f"{where}.delta_theta", None,
                         "give exactly one of delta_theta_rad or pi_over_delta_theta_per_rad")
    if entry.delta_theta_rad is not None:
        dth = check_range(f"{where}.delta_theta_rad", entry.delta_theta_rad, 1e-6, None, "rad")
    else:
        dth = math.pi / check_range(f"{where}.pi_over_delta_theta_per_rad",
                                    entry.pi_over_delta_theta_per_rad, 1e-6, None, "1/rad")
    w1 = check_range(f"{where}.omega1_rad_per_s", entry.omega1_rad_per_s, 1e-9, None, "rad/s")
    w2 = check_range(f"{where}.omega2_rad_per_s", entry.omega2_rad_per_s, w1 * (1 + 1e-12),
                     None, "rad/s (must exceed omega1)")
    th0 = check_range(f"{where}.theta0_rad", entry.theta0_rad, -2 * math.pi, 2 * math.pi, "rad")
    check_choice(f"{where} muscle group", name, MUSCLE_GROUPS)
    return AndersonGroup(name=name, joint=GROUP_JOINT[name], sign=GROUP_SIGN[name],
                         t_max_nm=t_max, theta0_rad=th0, delta_theta_rad=dth,
                         omega1_rad_per_s=w1, omega2_rad_per_s=w2)


def _groups(muscles: Mapping, mgh_nm: float | None, where: str) -> tuple[AndersonGroup, ...]:
    if not isinstance(muscles, Mapping) or not muscles:
        raise InputError(f"{where}.muscles", muscles,
                         f"must map muscle groups ({', '.join(MUSCLE_GROUPS)}) to parameters")
    out = []
    for name in muscles:
        check_choice(f"{where}.muscles", name, MUSCLE_GROUPS)
        entry = build(AndersonTableEntry, muscles[name], where=f"{where}.muscles.{name}")
        out.append(_group_from_entry(name, entry, mgh_nm, f"{where}.muscles.{name}"))
    return tuple(out)


_SUBJECT_KEYS = {"sex", "age_years", "height_cm", "mass_kg", "l_th_cm", "l_l_cm", "muscles"}


def _resolve(path: str | Path) -> str | Path:
    """A path as given if it exists, else ``models/...`` looked up in the shipped data folder."""
    p = Path(path)
    if not p.exists() and p.parts and p.parts[0] == "models":
        from fesmsk._paths import models_dir
        alt = models_dir().joinpath(*p.parts[1:])
        if alt.exists():
            return alt
    return path


def load_subjects(path: str | Path = DEFAULT_SUBJECT_FILE) -> dict[str, SeatSubject]:
    """Read a subject file (format of ``models/subjects/jafari2022.yaml``) -> {name: SeatSubject}."""
    data = load_yaml(_resolve(path), "subjects")
    if not isinstance(data, Mapping) or not isinstance(data.get("subjects"), Mapping) \
            or not data["subjects"]:
        raise InputError("subjects", str(path), "file must hold a non-empty 'subjects' mapping")
    g = check_range("gravity_m_per_s2", data.get("gravity_m_per_s2", 9.81), 0.0, None, "m/s^2")
    source = str(data.get("source", path))
    out = {}
    for name, rec in data["subjects"].items():
        where = f"{path}:subjects.{name}"
        if not isinstance(rec, Mapping):
            raise InputError(where, rec, "must be a mapping")
        unknown = sorted(set(rec) - _SUBJECT_KEYS)
        if unknown:
            raise InputError(f"{where}.{unknown[0]}", rec[unknown[0]],
                             f"unknown key; allowed: {', '.join(sorted(_SUBJECT_KEYS))}")
        for k in ("sex", "l_th_cm", "l_l_cm", "muscles"):
            if k not in rec:
                raise InputError(f"{where}.{k}", None, "required key is missing")
        check_choice(f"{where}.sex", rec["sex"], ("male", "female"))
        if isinstance(rec["muscles"], Mapping):
            missing = [g for g in MUSCLE_GROUPS if g not in rec["muscles"]]
            if missing:
                raise InputError(f"{where}.muscles", sorted(rec["muscles"]),
                                 f"needs every group of the study ({', '.join(MUSCLE_GROUPS)}); "
                                 f"missing {', '.join(missing)}")
        h = check_range(f"{where}.height_cm", rec["height_cm"], 100 * HEIGHT_RANGE_M[0],
                        100 * HEIGHT_RANGE_M[1], "cm") / 100 \
            if "height_cm" in rec else math.nan
        m = check_range(f"{where}.mass_kg", rec["mass_kg"], *MASS_RANGE_KG, "kg") \
            if "mass_kg" in rec else math.nan
        mgh = m * g * h if math.isfinite(m * h) else None
        out[str(name)] = SeatSubject(
            name=str(name),
            thigh_m=check_range(f"{where}.l_th_cm", rec["l_th_cm"], 5, 100, "cm") / 100,
            leg_m=check_range(f"{where}.l_l_cm", rec["l_l_cm"], 5, 120, "cm") / 100,
            groups=_groups(rec["muscles"], mgh, where), height_m=h, mass_kg=m,
            sex=str(rec.get("sex", "")),
            age_years=(check_range(f"{where}.age_years", rec["age_years"], 0.0, 120.0, "years")
                       if "age_years" in rec else math.nan),
            source=source)
    return out


#: muscle names of identification results -> seat-study groups
_GROUP_ALIASES = {"glut": "glut", "gluteal": "glut", "gluteals": "glut", "glut_max": "glut",
                  "quad": "quad", "quadriceps": "quad", "hams": "hams", "hamstrings": "hams"}


def load_muscle_params(path: str | Path, height_m: float, mass_kg: float,
                       gravity_m_per_s2: float = 9.81,
                       defaults: tuple[AndersonGroup, ...] = ()) -> tuple[AndersonGroup, ...]:
    """Muscle groups from a parameter file.

    Two formats:

    - YAML/JSON ``muscles: {glut: {...}, ...}`` with the keys of :class:`AndersonTableEntry`
      (``t_max_nm`` or ``t_max_per_mgh``; ``delta_theta_rad`` or
      ``pi_over_delta_theta_per_rad``; ``theta0_rad``, ``omega1_rad_per_s``,
      ``omega2_rad_per_s``);
    - an identification result (``params.json``, format ``fesmsk-identification``): per muscle
      (quadriceps, hamstrings, gluteal) its ``anderson`` block gives T_MAX (N·m), θ0 and Δθ,
      and ω1, ω2 where isokinetic trials identified them; otherwise those are taken from
      ``defaults`` (Method 2 needs none of them). Only the identified groups enter the study: identified FES torques
      (~10 N·m) and Table II's voluntary ones (~200 N·m) must not be summed in one ψ.
    """
    data = load_yaml(path, "params")
    if isinstance(data, Mapping) and data.get("format") == "fesmsk-identification":
        from fesmsk.plants.identified import check_identification  # noqa: PLC0415
        check_identification(data, str(path), require_ding=False)   # the one reader's checks
        return groups_from_identification(data, str(path), defaults)
    if not isinstance(data, Mapping) or "muscles" not in data:
        raise InputError("params file", str(path), "must hold a 'muscles' mapping")
    return _groups(data["muscles"], mass_kg * gravity_m_per_s2 * height_m, str(path))


def identification_subject(path: str | Path) -> dict:
    """The subject of an identification result (``params.json``) as seat-study subject keys.

    {height_m, mass_kg, sex, thigh_cm, leg_cm, name} from its ``subject`` block and
    ``subject_id`` (``leg`` there is knee → pedal, Jafari's l_l); {} for any other file.
    """
    data = load_yaml(path)
    if not isinstance(data, Mapping) or data.get("format") != "fesmsk-identification":
        return {}
    from fesmsk.plants.identified import check_identification  # noqa: PLC0415
    check_identification(data, str(path), require_ding=False)   # the one reader's
    sub = data.get("subject") or {}
    lengths = sub.get("segment_lengths_m") or {}
    out = {k: sub[k] for k in ("height_m", "mass_kg", "sex") if sub.get(k) is not None}
    if "thigh" in lengths and "leg" in lengths:
        out.update(thigh_cm=100.0 * float(lengths["thigh"]), leg_cm=100.0 * float(lengths["leg"]))
    if data.get("subject_id"):
        out["name"] = str(data["subject_id"])
    return out


def groups_from_identification(data: Mapping, where: str,
                               defaults: tuple[AndersonGroup, ...]) -> tuple[AndersonGroup, ...]:
    """The Anderson groups of an identification document (``params.json``): T_MAX, θ0, Δθ
    identified; ω1, ω2 identified where the subject had isokinetic trials, else those of the
    group in ``defaults``."""
    from fesmsk.plants.identified import anderson_blocks  # noqa: PLC0415 - the one reader
    by_name = {g.name: g for g in defaults}
    found = {}
    for muscle, a in anderson_blocks(data, where).items():
        group = _GROUP_ALIASES.get(muscle.lower())
        if group is None:
            continue
        base = by_name.get(group)
        omegas = (a.omega1_rad_per_s, a.omega2_rad_per_s)
        if not all(math.isfinite(w) for w in omegas):
            if base is None:
                raise InputError(f"{where}:muscles.{muscle}", "omega1/omega2",
                                 "not identified (no isokinetic trials) and no default group "
                                 "to take them from")
            omegas = (base.omega1_rad_per_s, base.omega2_rad_per_s)
        entry = AndersonTableEntry(
            t_max_nm=a.t_max_nm, theta0_rad=a.theta0_rad, delta_theta_rad=a.delta_theta_rad,
            omega1_rad_per_s=omegas[0], omega2_rad_per_s=omegas[1])
        found[group] = _group_from_entry(group, entry, None, f"{where}:muscles.{muscle}")
    if not found:
        raise InputError("params file", where, "identification result without any Anderson "
                         "block for quadriceps, hamstrings or gluteal")
    order = [g for g in MUSCLE_GROUPS if g in found]
    return tuple(found[g] for g in order)


def _age_group(age_years: float | None) -> int:
    """Index of the Jafari/Anderson age group (0: young, 1: middle-aged, 2: older)."""
    if age_years is None or not math.isfinite(age_years):
        return 0
    centres = (19.6, 60.0, 70.0)   # Table I group mean ages (M/F average, rounded)
    return min(range(3), key=lambda i: abs(centres[i] - age_years))


def default_groups(sex: str, height_m: float, mass_kg: float, age_years: float | None = None,
                   path: str | Path = DEFAULT_SUBJECT_FILE) -> tuple[tuple[AndersonGroup, ...], str]:
    """Jafari/Anderson groups of the averaged subject of this sex and nearest age, re-scaled.

    T_MAX is stored per m·g·H (Table II), so the same normalised values are applied to the new
    subject's mass and height. Returns (groups, name of the template subject). Without an age
    the young-adult group (S1 male, S2 female) is used.
    """
    check_choice("sex", sex, ("male", "female"))
    data = load_yaml(path)
    g = float(data.get("gravity_m_per_s2", 9.81))
    names = {"male": ("S1", "S3", "S5"), "female": ("S2", "S4", "S6")}[sex]
    template = names[_age_group(age_years)]
    rec = data["subjects"][template]
    return _groups(rec["muscles"], mass_kg * g * height_m, f"{path}:subjects.{template}"), template


def subject_from_anthropometry(height_m: float, mass_kg: float, sex: str, *,
                               age_years: float | None = None, params_file: str | Path | None = None,
                               table: str = "winter", thigh_m: float | None = None,
                               leg_m: float | None = None, name: str = "subject") -> SeatSubject:
    """Any subject: segment lengths from anthropometry, muscles from a file or the defaults.

    ``table='winter'`` reproduces Jafari's Table I (l_th = 0.245 H, l_l = 0.285 H); measured
    ``thigh_m``/``leg_m`` override the table.
    """
    h = check_range("height_m", height_m, *HEIGHT_RANGE_M, "m")
    m = check_range("mass_kg", mass_kg, *MASS_RANGE_KG, "kg")
    check_choice("sex", sex, ("male", "female"))
    if age_years is not None:
        age_years = check_range("age_years", age_years, 0.0, 120.0, "years")
    if thigh_m is None or leg_m is None:
        from fesmsk.anthropometry import Subject, segment_table
        seg = segment_table(Subject(height_m=h, mass_kg=m, sex=sex, table=table, name=name))
        thigh_m = seg.thigh_m if thigh_m is None else thigh_m
        leg_m = seg.leg_m if leg_m is None else leg_m
        src = f"segment lengths: {seg.source}"
    else:
        src = "segment lengths measured"
    thigh_m = check_range("thigh_m", thigh_m, 0.05, 1.0, "m")
    leg_m = check_range("leg_m", leg_m, 0.05, 1.2, "m")
    defaults, template = default_groups(sex, h, m, age_years)
    if params_file is not None:
        groups = load_muscle_params(params_file, h, m, defaults=defaults)
        src += (f"; muscle parameters: {params_file} (omega1, omega2 identified, or from "
                f"Jafari 2022 Table II subject {template} where not identified)")
    else:
        groups = defaults
        src += (f"; muscle parameters: Jafari 2022 Table II subject {template} "
                f"(T_MAX re-scaled by m g H)")
    return SeatSubject(name=name, thigh_m=thigh_m, leg_m=leg_m, groups=groups, height_m=h,
                       mass_kg=m, sex=sex, age_years=math.nan if age_years is None else age_years,
                       source=src)
