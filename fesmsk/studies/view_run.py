"""A :class:`~fesmsk.studies.specs.ModelView` run: the meshcat scene of a folder written by
``fesmsk model build`` (the model, posed or animated) or by ``simulate`` / ``optimise`` (the
computed motion, muscle paths coloured by activation); written as a self-contained HTML file
(meshcat's static export; no server)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from fesmsk.studies.muscle_run import OneFileResult

__all__ = ["ViewResult", "run_view", "load_built", "scene_inputs"]


@dataclass
class ViewResult(OneFileResult):
    spec: object
    #: (model, visual_model, q or None, qs or None, lines or None, fps)
    scene: tuple
    #: why the source folder is marked stale ("" when it is not)
    stale: str = ""
    path: Path | None = None
    FILE_NAME = "view.html"

    def _write_to(self, path) -> Path:
        from fesmsk.viz import export_html  # noqa: PLC0415
        model, visual, q, qs, lines, fps = self.scene
        return Path(export_html(model, visual, path, q=q, qs=qs, fps=fps, lines=lines))


def run_view(spec) -> ViewResult:
    from fesmsk.io.outset import stale_reason  # noqa: PLC0415
    from fesmsk.viz.result_view import is_result_folder, result_scene  # noqa: PLC0415
    stale = stale_reason(spec.source) or ""
    if is_result_folder(spec.source):
        sc = result_scene(spec.source)
        return ViewResult(spec, (sc["model"], sc["visual_model"], None, sc["qs"], sc["lines"],
                                 sc["fps"]), stale)
    table, geometry, kind = load_built(spec.source)
    model, visual, q, qs = scene_inputs(table, geometry, kind, spec.animate, spec.frames,
                                        spec.crank_angle_rad)
    return ViewResult(spec, (model, visual, q, qs, None, 30.0), stale)


def load_built(directory):
    """(table, geometry, kind) from a folder written by ``fesmsk model build``."""
    import json
    from pathlib import Path

    from fesmsk.anthropometry import Subject, segment_table
    from fesmsk.errors import InputError

    path = Path(directory) / "model.json"
    if not path.is_file():
        raise InputError("dir", str(directory), "has no model.json (run `fesmsk model build`)")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        table = segment_table(Subject(**doc["segment_table"]["subject"]))
        kind, g = doc["ergometer"], dict(doc["geometry"])
        if kind == "cycle":
            from fesmsk.ergometers.cycle import CrankLoad, CycleGeometry, Flywheel
            if g.get("flywheel") is not None:
                g["flywheel"] = Flywheel(**g["flywheel"])
            if g.get("load") is not None:
                g["load"] = CrankLoad(**g["load"])
            return table, CycleGeometry(**g), kind
        from fesmsk.ergometers.rowing import RowingGeometry
        if kind != "rowing":
            raise ValueError(f"unknown ergometer {kind!r}")
        return table, RowingGeometry(**g), kind
    except InputError as exc:
        raise InputError(f"{path}:{exc.field}", exc.value, exc.allowed, exc.where) from None
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError,
            AttributeError) as exc:
        raise InputError("model.json", str(path), f"is not a readable `fesmsk model build` "
                         f"model ({type(exc).__name__}: {exc})") from None


def scene_inputs(table, geometry, kind, animate=False, frames=60, crank_angle_rad=0.0):
    """(model, visual_model, q or None, qs or None) for the viewer from the assembled model."""
    import numpy as np

    from fesmsk.ergometers import build_cycle_model, build_rowing_model

    if kind == "cycle":
        am = build_cycle_model(table, geometry)
        xs = crank_angle_rad + np.linspace(0.0, 2 * np.pi, int(frames), endpoint=False)
        x0 = crank_angle_rad
    else:
        am = build_rowing_model(table, geometry)
        t = np.linspace(0.0, 1.0, int(frames))
        xs = geometry.seat_min_m + (geometry.seat_max_m - geometry.seat_min_m) * \
            0.5 * (1 - np.cos(2 * np.pi * t))
        x0 = geometry.seat_min_m
    if animate:
        return am.model, am.visual_model, None, np.array([am.q_from_reduced(x) for x in xs])
    return am.model, am.visual_model, am.q_from_reduced(x0), None
