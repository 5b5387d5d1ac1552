"""On-disk format of isometric stimulation data for one subject (fesmsk-isometric, version 1).

A subject is a folder with four files (full description in docs/identification.md)::

    <subject>/subject.json   metadata: format + format_version, subject_id, height_m, mass_kg,
                             sex, leg, knee_range_deg, ergometer geometry during the trials,
                             stimulator limits, optional segment_lengths_m {thigh, leg}
    <subject>/trials.csv     one row per trial (columns TRIAL_COLUMNS, optional
                             crank_velocity_rad_s for isokinetic trials)
    <subject>/pulses.csv     one row per stimulation pulse: trial_id, time_s, pulse_width_us,
                             amplitude_mA
    <subject>/torque.csv     one row per torque sample: trial_id, time_s, torque_Nm

Sign conventions (docs/architecture.md): knee torque is positive in knee flexion (so knee
extensors produce negative knee torque); crank torque is positive in the pedalling
direction; angles in degrees at the edge, radians inside.

:func:`load_subject` validates everything and raises :class:`~fesmsk.errors.InputError`
naming the file, the line and the field of the first problem found; :func:`write_subject`
writes the four files atomically.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG
from fesmsk.errors import InputError, check_range
from fesmsk.io.atomic import write_csv, write_json

FORMAT_NAME = "fesmsk-isometric"
FORMAT_VERSION = 1

#: Muscles (or stimulated groups) the identification knows how to map to knee torque.
KNOWN_MUSCLES = ("quadriceps", "rectus_femoris", "vastus_lateralis", "vastus_medialis",
                 "vasti", "hamstrings", "biceps_femoris")
SIDES = ("right", "left")
SEXES = ("male", "female")
TORQUE_KINDS = ("crank", "knee")
PROTOCOLS = ("knee_angle", "pulse_width_series", "frequency_series", "isokinetic")
#: optional trials.csv columns: ``crank_velocity_rad_s`` (absent or blank = 0), the constant
#: crank velocity of an isokinetic trial (crank_deg is then the crank angle at t = 0; isometric
#: trials must have 0); ``session_time_s`` (absent or blank = unknown), when the trial started
#: on the session clock, which lets the identification model a slow force drift
OPTIONAL_TRIAL_COLUMNS = ("crank_velocity_rad_s", "session_time_s")

#: plausibility limits of the measurements (values outside are unit slips or corruption):
#: |torque| ≤ 500 N·m (the strongest voluntary knee extension is ~300 N·m; N·mm is 1000×),
#: a knee range of motion of at least 10° (a range in radians spans < 3.2 "degrees"), and a
#: recording that starts ≥ 3 samples before the first pulse (the torque offset) and ends
#: ≥ 0.2 s (≥ 3 τ1) after the last one (the decay that sets τ1)
MAX_ABS_TORQUE_NM = 500.0
MIN_KNEE_RANGE_DEG = 10.0
MIN_PRE_STIMULUS_SAMPLES = 3
MIN_DECAY_S = 0.2

TRIAL_COLUMNS = ("trial_id", "muscle", "channel", "side", "protocol", "contraction",
                 "knee_deg", "hip_deg", "crank_deg", "torque_kind", "sample_rate_hz")
PULSE_COLUMNS = ("trial_id", "time_s", "pulse_width_us", "amplitude_mA")
TORQUE_COLUMNS = ("trial_id", "time_s", "torque_Nm")


@dataclass(frozen=True)
class ErgometerSetup:
    """Cycle geometry during the trials (docs/architecture.md: crank centre = hip + (x, -y))."""

    seat_x_m: float
    seat_y_m: float
    crank_length_m: float
    trunk_rad: float


@dataclass(frozen=True)
class Stimulator:
    """The stimulator's limits; pulses outside them are rejected as corrupt data."""

    pulse_width_min_us: float
    pulse_width_max_us: float
    amplitude_max_mA: float


@dataclass(frozen=True)
class SubjectMeta:
    """Subject metadata of ``subject.json``."""

    subject_id: str
    height_m: float
    mass_kg: float
    sex: str
    leg: str
    knee_range_deg: tuple[float, float]
    ergometer: ErgometerSetup
    stimulator: Stimulator
    thigh_m: float | None = None
    leg_m: float | None = None
    notes: str = ""


@dataclass(frozen=True)
class Trial:
    """One stimulation trial, SI units (angles rad, pulse widths s, amplitudes A)."""

    trial_id: str
    muscle: str
    channel: int
    side: str
    protocol: str
    contraction: int
    knee_rad: float          # NaN when not measured (then derived from crank_rad)
    hip_rad: float           # NaN when not measured
    crank_rad: float         # NaN for dynamometer (knee-torque) trials
    torque_kind: str
    sample_rate_hz: float
    pulse_times_s: np.ndarray = field(repr=False)
    pulse_widths_s: np.ndarray = field(repr=False)
    amplitudes_A: np.ndarray = field(repr=False)
    time_s: np.ndarray = field(repr=False)
    torque_Nm: np.ndarray = field(repr=False)
    crank_velocity_rad_s: float = 0.0   # isokinetic trials only (crank_rad is then at t = 0)
    session_time_s: float = math.nan    # start on the session clock (NaN: unknown)


@dataclass(frozen=True)
class SubjectData:
    """A validated subject: metadata and trials (in the order of trials.csv)."""

    meta: SubjectMeta
    trials: tuple[Trial, ...]
    path: Path | None = None

    def select(self, muscle: str | None = None, protocol: str | None = None,
               contraction: int | None = None) -> list[Trial]:
        """Trials matching every given filter."""
        return [t for t in self.trials
                if (muscle is None or t.muscle == muscle)
                and (protocol is None or t.protocol == protocol)
                and (contraction is None or t.contraction == contraction)]

    @property
    def muscles(self) -> list[str]:
        """Muscles present, in first-appearance order."""
        return list(dict.fromkeys(t.muscle for t in self.trials))


# --------------------------------------------------------------------------- reading

def _num(value, fieldname, where, lo=None, hi=None, allow_blank=False):
    if value is None or (isinstance(value, str) and value.strip() == ""):
        if allow_blank:
            return math.nan
        raise InputError(fieldname, value, "is required (blank)", where)
    return check_range(fieldname, value, lo, hi, where=where)


def _choice(value, fieldname, choices, where):
    if value not in choices:
        raise InputError(fieldname, value, f"must be one of {', '.join(choices)}", where)
    return value


def _read_csv(path: Path, columns) -> list[tuple[int, dict]]:
    """Rows of a CSV as (line number, dict), checking the header has every column."""
    if not path.is_file():
        raise InputError("file", str(path), "is missing")
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            header = reader.fieldnames or []
            for col in columns:
                if col not in header:
                    raise InputError(col, None, f"column missing (header has: "
                                     f"{', '.join(header)})", f"{path.name} line 1")
            rows = [(i + 2, row) for i, row in enumerate(reader)]
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError("file", str(path), f"is not a UTF-8 CSV table ({exc})") from None
    for line, row in rows:
        if None in row or any(v is None for v in row.values()):
            raise InputError("row", line, f"has a different number of cells than the header "
                             f"({len(header)})", f"{path.name} line {line}")
    return rows


def _read_meta(path: Path) -> SubjectMeta:
    f = path / "subject.json"
    if not f.is_file():
        raise InputError("file", str(f), "is missing")
    try:
        d = json.loads(f.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError("file", str(f), f"is not valid JSON: {exc}") from None
    where = "subject.json"
    if not isinstance(d, dict):
        raise InputError("file", str(f), f"must hold a JSON object, not {type(d).__name__}")

    def req(key, sub=None):
        src = d if sub is None else d.get(sub)
        name = key if sub is None else f"{sub}.{key}"
        if not isinstance(src, dict) or key not in src:
            raise InputError(name, None, "is required", where)
        return src[key]

    if req("format") != FORMAT_NAME:
        raise InputError("format", d["format"], f"must be {FORMAT_NAME!r}", where)
    if req("format_version") != FORMAT_VERSION:
        raise InputError("format_version", d["format_version"],
                         f"this fesmsk reads version {FORMAT_VERSION}", where)
    kr = req("knee_range_deg")
    if not (isinstance(kr, list) and len(kr) == 2):
        raise InputError("knee_range_deg", kr, "must be [min_deg, max_deg]", where)
    k_lo = _num(kr[0], "knee_range_deg[0]", where, 0.0, 180.0)
    k_hi = _num(kr[1], "knee_range_deg[1]", where, k_lo, 180.0)
    if k_hi - k_lo < MIN_KNEE_RANGE_DEG:
        raise InputError("knee_range_deg", kr, f"spans {k_hi - k_lo:g} deg; a range of motion "
                         f"is at least {MIN_KNEE_RANGE_DEG:g} deg (radians given?)", where)
    seg = d.get("segment_lengths_m") or {}
    erg = ErgometerSetup(
        seat_x_m=_num(req("seat_x_m", "ergometer"), "ergometer.seat_x_m", where, 0.0, 2.0),
        seat_y_m=_num(req("seat_y_m", "ergometer"), "ergometer.seat_y_m", where, -1.0, 2.0),
        crank_length_m=_num(req("crank_length_m", "ergometer"), "ergometer.crank_length_m",
                            where, 0.05, 0.4),
        trunk_rad=_num(req("trunk_rad", "ergometer"), "ergometer.trunk_rad", where, 0.0,
                       math.pi))
    pw_min = _num(req("pulse_width_min_us", "stimulator"), "stimulator.pulse_width_min_us",
                  where, 0.0, 10000.0)
    stim = Stimulator(
        pulse_width_min_us=pw_min,
        pulse_width_max_us=_num(req("pulse_width_max_us", "stimulator"),
                                "stimulator.pulse_width_max_us", where, pw_min, 10000.0),
        amplitude_max_mA=_num(req("amplitude_max_mA", "stimulator"),
                              "stimulator.amplitude_max_mA", where, 0.0, 1000.0))
    return SubjectMeta(
        subject_id=str(req("subject_id")),
        height_m=_num(req("height_m"), "height_m", where, *HEIGHT_RANGE_M),
        mass_kg=_num(req("mass_kg"), "mass_kg", where, *MASS_RANGE_KG),
        sex=_choice(req("sex"), "sex", SEXES, where),
        leg=_choice(req("leg"), "leg", SIDES, where),
        knee_range_deg=(k_lo, k_hi), ergometer=erg, stimulator=stim,
        thigh_m=(_num(seg["thigh"], "segment_lengths_m.thigh", where, 0.1, 1.0)
                 if "thigh" in seg else None),
        leg_m=(_num(seg["leg"], "segment_lengths_m.leg", where, 0.1, 1.0)
               if "leg" in seg else None),
        notes=str(d.get("notes", "")))


def _group(rows, fname, value_cols, trial_ids):
    """Group long-format rows by trial_id into float arrays, checking every value."""
    out: dict[str, dict[str, list]] = {}
    lines: dict[str, list[int]] = {}
    for line, row in rows:
        where = f"{fname} line {line}"
        tid = row["trial_id"]
        if tid not in trial_ids:
            raise InputError("trial_id", tid, "is not a trial of trials.csv", where)
        g = out.setdefault(tid, {c: [] for c in value_cols})
        lines.setdefault(tid, []).append(line)
        for c in value_cols:
            g[c].append(_num(row[c], c, where))
    return ({t: {c: np.asarray(v, float) for c, v in g.items()} for t, g in out.items()}, lines)


def _check_monotonic(t, lines, fname, tid):
    bad = np.nonzero(np.diff(t) <= 0.0)[0]
    if bad.size:
        i = int(bad[0]) + 1
        raise InputError("time_s", float(t[i]),
                         f"must increase strictly within trial {tid!r} "
                         f"(previous row has {t[i - 1]:g})", f"{fname} line {lines[i]}")


def _velocity(r, protocol, kind, where) -> float:
    """crank_velocity_rad_s: non-zero (|ω| ≤ 30 rad/s) for isokinetic crank trials, else 0."""
    v = _num(r.get("crank_velocity_rad_s"), "crank_velocity_rad_s", where, -30.0, 30.0,
             allow_blank=True)
    v = 0.0 if math.isnan(v) else v
    if protocol == "isokinetic":
        if kind != "crank" or v == 0.0:
            raise InputError("crank_velocity_rad_s", v, "an isokinetic trial needs torque_kind "
                             "crank and a non-zero crank velocity", where)
    elif v != 0.0:
        raise InputError("crank_velocity_rad_s", v, f"must be 0 or blank for protocol "
                         f"{protocol!r} (isometric)", where)
    return v


def _check_torque(tq, lines, tid, pulse_t) -> None:
    """Plausible values and a recording that covers the stimulation (module constants)."""
    y, t = tq["torque_Nm"], tq["time_s"]
    bad = np.nonzero(np.abs(y) > MAX_ABS_TORQUE_NM)[0]
    if bad.size:
        i = int(bad[0])
        raise InputError("torque_Nm", float(y[i]), f"|torque| must be <= {MAX_ABS_TORQUE_NM:g} "
                         "N·m (a knee or crank torque; N·mm given?)", f"torque.csv line {lines[i]}")
    n_pre = int(np.sum(t < pulse_t[0]))
    if n_pre < MIN_PRE_STIMULUS_SAMPLES:
        raise InputError("time_s", float(t[0]), f"trial {tid!r} has {n_pre} torque samples "
                         f"before its first pulse at {pulse_t[0]:g} s; at least "
                         f"{MIN_PRE_STIMULUS_SAMPLES} are needed (the torque offset)",
                         f"torque.csv line {lines[0]}")
    if t[-1] < pulse_t[-1] + MIN_DECAY_S:
        raise InputError("time_s", float(t[-1]), f"trial {tid!r} ends {t[-1] - pulse_t[-1]:.3g} "
                         f"s after its last pulse; the recording must cover >= {MIN_DECAY_S:g} s "
                         "of force decay (truncated file?)", f"torque.csv line {lines[-1]}")


def load_subject(path: str | Path) -> SubjectData:
    """Read and validate one subject folder; raise InputError naming file, line and field."""
    path = Path(path)
    if not path.is_dir():
        raise InputError("subject folder", str(path), "does not exist")
    meta = _read_meta(path)
    pw_lo, pw_hi = meta.stimulator.pulse_width_min_us, meta.stimulator.pulse_width_max_us
    k_lo, k_hi = meta.knee_range_deg
    trow = _read_csv(path / "trials.csv", TRIAL_COLUMNS)
    if not trow:
        raise InputError("trials.csv", str(path / "trials.csv"), "has no trials")
    heads = []
    seen = set()
    for line, r in trow:
        where = f"trials.csv line {line}"
        tid = r["trial_id"].strip()
        if not tid:
            raise InputError("trial_id", tid, "is required (blank)", where)
        if tid in seen:
            raise InputError("trial_id", tid, "is duplicated", where)
        seen.add(tid)
        kind = _choice(r["torque_kind"], "torque_kind", TORQUE_KINDS, where)
        knee = _num(r["knee_deg"], "knee_deg", where, allow_blank=kind == "crank")
        if not math.isnan(knee) and not (k_lo <= knee <= k_hi):
            raise InputError("knee_deg", knee, f"is outside the subject's range "
                             f"[{k_lo:g}, {k_hi:g}] deg (subject.json knee_range_deg)", where)
        crank = _num(r["crank_deg"], "crank_deg", where, -360.0, 720.0,
                     allow_blank=kind == "knee")
        contraction = _num(r["contraction"], "contraction", where, 1, 1000)
        channel = _num(r["channel"], "channel", where, 0, 64)
        heads.append(dict(
            trial_id=tid, muscle=_choice(r["muscle"], "muscle", KNOWN_MUSCLES, where),
            channel=int(channel), side=_choice(r["side"], "side", SIDES, where),
            protocol=_choice(r["protocol"], "protocol", PROTOCOLS, where),
            contraction=int(contraction), knee_rad=math.radians(knee),
            hip_rad=math.radians(_num(r["hip_deg"], "hip_deg", where, -90.0, 180.0,
                                      allow_blank=True)),
            crank_rad=math.radians(crank), torque_kind=kind,
            sample_rate_hz=_num(r["sample_rate_hz"], "sample_rate_hz", where, 1.0, 1e5),
            crank_velocity_rad_s=_velocity(r, r["protocol"], kind, where),
            session_time_s=_num(r.get("session_time_s"), "session_time_s", where, 0.0, 1e6,
                                allow_blank=True)))
    ids = {h["trial_id"] for h in heads}
    pulses, plines = _group(_read_csv(path / "pulses.csv", PULSE_COLUMNS), "pulses.csv",
                            PULSE_COLUMNS[1:], ids)
    torque, tlines = _group(_read_csv(path / "torque.csv", TORQUE_COLUMNS), "torque.csv",
                            TORQUE_COLUMNS[1:], ids)
    trials = []
    for h in heads:
        tid = h["trial_id"]
        if tid not in pulses:
            raise InputError("trial_id", tid, "has no pulses in pulses.csv", "pulses.csv")
        if tid not in torque or torque[tid]["time_s"].size < 3:
            raise InputError("trial_id", tid, "needs at least 3 torque samples in torque.csv",
                             "torque.csv")
        p, tq = pulses[tid], torque[tid]
        _check_monotonic(p["time_s"], plines[tid], "pulses.csv", tid)
        _check_monotonic(tq["time_s"], tlines[tid], "torque.csv", tid)
        for i, (pw, amp) in enumerate(zip(p["pulse_width_us"], p["amplitude_mA"])):
            where = f"pulses.csv line {plines[tid][i]}"
            if not pw_lo <= pw <= pw_hi:
                raise InputError("pulse_width_us", float(pw), f"is outside the stimulator range "
                                 f"[{pw_lo:g}, {pw_hi:g}] us (subject.json stimulator)", where)
            if not 0.0 <= amp <= meta.stimulator.amplitude_max_mA:
                raise InputError("amplitude_mA", float(amp), f"must lie in [0, "
                                 f"{meta.stimulator.amplitude_max_mA:g}] mA", where)
        _check_torque(tq, tlines[tid], tid, p["time_s"])
        dt = float(np.median(np.diff(tq["time_s"])))
        if abs(dt * h["sample_rate_hz"] - 1.0) > 0.05:
            raise InputError("sample_rate_hz", h["sample_rate_hz"],
                             f"disagrees with the median sample spacing {dt:g} s of trial "
                             f"{tid!r} in torque.csv (more than 5 %)", "trials.csv")
        trials.append(Trial(**h, pulse_times_s=p["time_s"], pulse_widths_s=p["pulse_width_us"] * 1e-6,
                            amplitudes_A=p["amplitude_mA"] * 1e-3, time_s=tq["time_s"],
                            torque_Nm=tq["torque_Nm"]))
    return SubjectData(meta=meta, trials=tuple(trials), path=path)


# --------------------------------------------------------------------------- writing

def _deg(x):
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else float(np.degrees(x))


def meta_to_dict(meta: SubjectMeta) -> dict:
    """The ``subject.json`` content of ``meta``."""
    d = {"format": FORMAT_NAME, "format_version": FORMAT_VERSION,
         "subject_id": meta.subject_id, "height_m": meta.height_m, "mass_kg": meta.mass_kg,
         "sex": meta.sex, "leg": meta.leg, "knee_range_deg": list(meta.knee_range_deg),
         "ergometer": {"kind": "cycle", **meta.ergometer.__dict__},
         "stimulator": dict(meta.stimulator.__dict__), "notes": meta.notes}
    seg = {k: v for k, v in (("thigh", meta.thigh_m), ("leg", meta.leg_m)) if v is not None}
    if seg:
        d["segment_lengths_m"] = seg
    return d


def write_subject(path: str | Path, meta: SubjectMeta, trials) -> Path:
    """Write a subject folder in format version 1 (each file atomically); returns the folder."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    trials = list(trials)
    trial_rows, pulse_rows, torque_rows = [], [], []
    for t in trials:
        trial_rows.append({"trial_id": t.trial_id, "muscle": t.muscle, "channel": t.channel,
                           "side": t.side, "protocol": t.protocol, "contraction": t.contraction,
                           "knee_deg": _deg(t.knee_rad), "hip_deg": _deg(t.hip_rad),
                           "crank_deg": _deg(t.crank_rad), "torque_kind": t.torque_kind,
                           "sample_rate_hz": float(t.sample_rate_hz),
                           "crank_velocity_rad_s": float(t.crank_velocity_rad_s) or "",
                           "session_time_s": ("" if math.isnan(t.session_time_s)
                                              else float(t.session_time_s))})
        for ts, pw, amp in zip(t.pulse_times_s, t.pulse_widths_s, t.amplitudes_A):
            pulse_rows.append({"trial_id": t.trial_id, "time_s": float(ts),
                               "pulse_width_us": float(pw * 1e6), "amplitude_mA": float(amp * 1e3)})
        for ts, tq in zip(t.time_s, t.torque_Nm):
            torque_rows.append({"trial_id": t.trial_id, "time_s": float(ts), "torque_Nm": float(tq)})
    optional = OPTIONAL_TRIAL_COLUMNS if any(math.isfinite(t.session_time_s) for t in trials) \
        else OPTIONAL_TRIAL_COLUMNS[:1]     # no session clock: the version-1 layout exactly
    for r in trial_rows if optional == OPTIONAL_TRIAL_COLUMNS[:1] else ():
        del r["session_time_s"]
    write_csv(path / "trials.csv", trial_rows, fieldnames=TRIAL_COLUMNS + optional,
              float_format="{:.6g}")
    write_csv(path / "pulses.csv", pulse_rows, fieldnames=PULSE_COLUMNS, float_format="{:.7g}")
    write_csv(path / "torque.csv", torque_rows, fieldnames=TORQUE_COLUMNS, float_format="{:.5g}")
    write_json(path / "subject.json", meta_to_dict(meta))
    return path


def _fesmsk_own_file(p: Path) -> bool:
    """A file fesmsk writes beside results (output manifest, stale marker, lock, summary,
    spec.json)."""
    from fesmsk.io.outset import MANIFEST_NAME, STALE_NAME  # noqa: PLC0415
    from fesmsk.io.specs import SPEC_FILE  # noqa: PLC0415
    return p.is_file() and (p.name in (MANIFEST_NAME, STALE_NAME, SPEC_FILE, "summary.csv")
                            or p.name.endswith(".fesmsk-lock"))


def find_subjects(paths) -> list[Path]:
    """Subject folders among ``paths``: each is a subject folder or a folder of them (sorted).
    fesmsk's own files among ``paths`` (``DATA/*`` expands to the manifest too) are skipped."""
    out: list[Path] = []
    for p in map(Path, paths):
        if (p / "subject.json").is_file():
            out.append(p)
        elif p.is_dir():
            subs = sorted(q for q in p.iterdir() if (q / "subject.json").is_file())
            if not subs:
                raise InputError("data folder", str(p), "contains no subject folder "
                                 "(no subject.json in it or its sub-folders)")
            out.extend(subs)
        elif p.exists() and _fesmsk_own_file(p):
            continue            # DATA/* matched the folder's own manifest, stale marker, lock
        elif p.exists():
            raise InputError("data folder", str(p), "is a file, not a subject folder (one "
                             "holding subject.json) or a folder of them")
        else:
            raise InputError("data folder", str(p), "does not exist")
    if not out:
        raise InputError("data folder", [str(p) for p in paths], "names no subject folder "
                         "(only fesmsk's own files)")
    return out


__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "KNOWN_MUSCLES", "ErgometerSetup", "Stimulator",
           "SubjectMeta", "Trial", "SubjectData", "load_subject", "write_subject",
           "find_subjects", "meta_to_dict"]
