"""Scenes of simulate / optimise results: the motion with each muscle coloured by activation.

A result folder (``fesmsk simulate`` or ``fesmsk optimise``) holds ``summary.json`` (the
subject and the seat) and ``trajectory.csv`` (time, crank angle, ``<muscle>_activation``).
:func:`result_scene` rebuilds the subject on the ergometer, poses it at each frame from the
crank angle (the loop-closed q(φ)), or for a rowing result (``"ergometer": "rowing"``) from
the seat position and the handle's chain (q(s) with the handle joint), and draws every muscle path of the gait10dof18musc set
that the plant's muscles stand for, coloured by activation relative to the run's largest
(grey-blue 0 → orange → red 1 in six steps, :func:`fesmsk.viz.meshcat_scene.activation_colour`). An
identified muscle group colours the paths of its channel (quadriceps: rect_fem + vasti,
hamstrings: hamstrings + bifemsh).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from fesmsk.errors import InputError
from fesmsk.muscles.channels import split_side

__all__ = ["is_result_folder", "result_scene", "GROUP_PATHS"]

#: identified group (a channel) -> the muscle-set paths drawn for it
#: (models/muscles/channels.yaml through fesmsk.muscles.channels)
from fesmsk.muscles.channels import channel_map as _channel_map  # noqa: E402

GROUP_PATHS = dict(_channel_map()["channels"])
#: lateral offset of the drawn paths from their anatomical plane (m)
LATERAL_OFFSET_M = 0.08


def is_result_folder(directory) -> bool:
    d = Path(directory)
    return (d / "summary.json").is_file() and (d / "trajectory.csv").is_file()


def _read_trajectory(path: Path, required=("time_s",)) -> dict:
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            raise ValueError("no rows")
        for i, r in enumerate(rows, start=2):
            if None in r or any(v is None for v in r.values()):
                raise ValueError(f"line {i} has {'more' if None in r else 'fewer'} fields than "
                                 "the header (truncated or edited)")
        missing = [k for k in required if k not in rows[0]]
        if missing:
            head = ", ".join(map(str, rows[0]))[:80]
            raise ValueError(f"no column {missing[0]} (header: {head})")
        out = {}
        for k in rows[0]:
            try:
                out[k] = np.array([float(r[k]) for r in rows])
            except ValueError:
                if k != "state":              # the rowing table's stroke-state labels
                    raise ValueError(f"column {k} holds a value that is not a number") from None
        return out
    except (OSError, ValueError, KeyError, UnicodeDecodeError) as exc:
        raise InputError("trajectory.csv", str(path), f"is not a readable fesmsk trajectory "
                         f"table ({exc})") from None


def _geometry(summary: dict):
    from fesmsk.ergometers.cycle import CycleGeometry, Flywheel

    g = summary.get("geometry") or {}
    try:
        return CycleGeometry(float(g["seat_x_m"]), float(g["seat_y_m"]),
                             float(g["crank_length_m"]), float(g["trunk_rad"]),
                             flywheel=Flywheel() if g.get("flywheel_reflected_inertia_kgm2")
                             else None, name=str(g.get("name", "result")))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError("summary.json:geometry", g, f"needs seat_x_m, seat_y_m, "
                         f"crank_length_m, trunk_rad ({exc})") from None


def _rowing_frames(table, summary, tr, idx):
    """(assembled rower, q per frame): the seat from ``seat_m``, the handle joint from the
    chain drawn out (``handle_m``) and the front stop's x (summary constants)."""
    from fesmsk.ergometers import build_rowing_model
    from fesmsk.ergometers.rowing import RowingGeometry

    g = dict(summary.get("geometry") or {})
    fields = {k: g[k] for k in RowingGeometry.__dataclass_fields__ if k in g}
    try:
        geo = RowingGeometry(**fields)
        front = float(g["constants"]["handle_front_x_m"])
        seat, handle = tr["seat_m"][idx], tr["handle_m"][idx]
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError("summary.json:geometry", sorted(g), f"a rowing result needs the "
                         f"rowing geometry, constants.handle_front_x_m and the seat_m / "
                         f"handle_m columns ({exc})") from None
    asm = build_rowing_model(table, geo, check=False)
    # the handle_slide joint runs along −X from x = 0: its value is x_h − x_front
    qs = np.array([asm.q_from_reduced(float(s), float(h) - front) for s, h in zip(seat, handle)])
    return asm, qs


def result_scene(directory, max_frames: int = 300) -> dict:
    """{model, visual_model, qs, fps, lines, muscles} of a result folder (see module doc)."""
    from fesmsk.anthropometry import Subject, segment_table
    from fesmsk.ergometers import build_cycle_model
    from fesmsk.muscles.geometry import MuscleGeometry

    d = Path(directory)
    try:
        summary = json.loads((d / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError("summary.json", str(d / "summary.json"), f"is not readable JSON "
                         f"({exc})") from None
    subj = summary.get("subject") or {}
    try:
        subject = Subject(height_m=float(subj["height_m"]), mass_kg=float(subj["mass_kg"]),
                          sex=str(subj["sex"]), table=str(subj.get("table", "deleva")),
                          segment_lengths_m=dict(subj.get("segment_lengths_m") or {}))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError("summary.json:subject", subj, f"needs height_m, mass_kg, sex "
                         f"({exc})") from None
    table = segment_table(subject)
    rowing = summary.get("ergometer") == "rowing"
    tr = _read_trajectory(d / "trajectory.csv", ("time_s", "seat_m", "handle_m") if rowing
                          else ("time_s", "crank_deg"))
    t = tr["time_s"]
    step = max(1, int(np.ceil(t.size / int(max_frames))))
    idx = np.arange(0, t.size, step)
    if summary.get("ergometer") == "rowing":
        asm, qs = _rowing_frames(table, summary, tr, idx)
    else:
        asm = build_cycle_model(table, _geometry(summary), check=False)
        crank = np.radians(tr["crank_deg"][idx])
        qs = np.array([asm.q_from_reduced(float(x)) for x in crank])
    fps = float(1.0 / np.median(np.diff(t[idx]))) if idx.size > 1 else 30.0
    muscles = [c[:-len("_activation")] for c in tr if c.endswith("_activation")]
    act = {m: tr[f"{m}_activation"][idx] for m in muscles}
    top = max((float(np.max(v)) for v in act.values()), default=0.0) or 1.0
    draw = {}
    for m in muscles:
        base, side = split_side(m)
        for path in GROUP_PATHS.get(base, (base,)):
            draw.setdefault(f"{path}_{side}", []).append(m)
    geom = MuscleGeometry(asm, "gait10dof18musc", sorted(draw))
    points = geom.path_points(qs)
    # the paths run inside the limb meshes: draw them just outside the thigh and shank on
    # each leg's own side (+Z right, −Z left) so that they are visible
    lines = {}
    for p, ms in draw.items():
        pts = points[p].copy()
        pts[..., 2] += LATERAL_OFFSET_M if p.endswith("_r") else -LATERAL_OFFSET_M
        lines[p] = (pts, np.max([act[m] for m in ms], axis=0) / top)
    return {"model": asm.model, "visual_model": asm.visual_model, "qs": qs, "fps": fps,
            "lines": lines, "muscles": muscles, "activation_max": top}
