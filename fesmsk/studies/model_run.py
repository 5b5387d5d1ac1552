"""A :class:`~fesmsk.studies.specs.ModelBuild` run: the scaled segment table, the checked
ergometer geometry, and the files (subject.urdf, model.json, stick.png, spec.json, and with
``osim`` subject.osim)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path


@dataclass
class ModelResult:
    spec: object
    table: object
    geometry: object
    paths: tuple = ()

    def write(self, out) -> Path:
        from fesmsk.body import write_urdf  # noqa: PLC0415
        from fesmsk.io.atomic import write_json  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.viz.stick import plot_cycle, plot_rowing  # noqa: PLC0415

        out, kind = Path(out), self.spec.ergometer
        name = self.spec.subject.name
        urdf = write_urdf(self.table, out / "subject.urdf", name=name)
        doc = {"fesmsk_model_version": 1, "ergometer": kind,
               "segment_table": self.table.to_dict(),
               "geometry": dataclasses.asdict(self.geometry), "urdf": urdf.name}
        write_json(out / "model.json", doc)
        if kind == "cycle":
            png = plot_cycle(self.table, self.geometry, out / "stick.png",
                             crank_angles=(0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi))
        else:
            png = plot_rowing(self.table, self.geometry, out / "stick.png")
        extra = ()
        if self.spec.osim:
            from fesmsk.ergometers.assembly import (build_cycle_model,  # noqa: PLC0415
                                                    build_rowing_model)
            from fesmsk.io.osim_export import write_osim  # noqa: PLC0415
            am = (build_cycle_model if kind == "cycle" else build_rowing_model)(self.table,
                                                                               self.geometry)
            extra = (write_osim(am, out / "subject.osim", name=f"fesmsk_{name}"),)
        write_spec(out / SPEC_FILE, self.spec)
        self.paths = (urdf, out / "model.json", png, *extra)
        return out


def run_model_build(build) -> ModelResult:
    """Scale the subject and check the geometry (InfeasibleError names the problem)."""
    from fesmsk.anthropometry import segment_table  # noqa: PLC0415

    person, _ = build.subject.resolve()
    table = segment_table(person)
    if build.cycle is not None:
        from fesmsk.ergometers.cycle import check_cycle_feasible  # noqa: PLC0415
        check_cycle_feasible(table, build.cycle, joint_limits="body")
        return ModelResult(build, table, build.cycle)
    from fesmsk.ergometers.rowing import check_rowing_feasible  # noqa: PLC0415
    check_rowing_feasible(table.thigh_m, table.segments["shank"].length_m, build.rowing,
                          joint_limits="body")
    return ModelResult(build, table, build.rowing)


@dataclass
class OsimImportResult:
    """An imported OpenSim leg model: the fesmsk muscle-set document, the scaled segment table
    of the body, what was not carried, and the femur/tibia lengths taken from the model."""

    spec: object
    doc: dict
    table: object
    lengths: dict
    notes: list
    paths: tuple = ()

    def write(self, out) -> Path:
        """muscles.yaml (checked: it loads as a muscle set), subject.urdf, import.json and
        spec.json into folder ``out``."""
        from fesmsk.body import write_urdf  # noqa: PLC0415
        from fesmsk.io.atomic import write_json  # noqa: PLC0415
        from fesmsk.io.osim_import import write_muscle_set  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.muscles.musclesets import load_muscle_set  # noqa: PLC0415

        out, s = Path(out), self.spec
        ms_path = write_muscle_set(self.doc, out / "muscles.yaml")
        load_muscle_set(str(ms_path))          # the written set loads (InputError otherwise)
        urdf = write_urdf(self.table, out / "subject.urdf", name=self.doc["name"])
        write_json(out / "import.json", {
            "format": "fesmsk-osim-import", "format_version": 1, "source": str(s.file),
            "muscle_set": "muscles.yaml", "muscles": list(self.doc["muscles"]),
            "segment_lengths_m": self.lengths, "not_carried": self.notes,
            "body": {"height_m": s.height_m, "mass_kg": s.mass_kg, "sex": s.sex,
                     "note": "segment masses and inertias from fesmsk's anthropometric table "
                             "for this stature and mass (the .osim's bodies are not used)"}})
        write_spec(out / SPEC_FILE, s)
        self.paths = (ms_path, urdf, out / "import.json")
        return out


def run_osim_import(spec) -> OsimImportResult:
    """Read ``spec.file`` (:func:`fesmsk.io.osim_import.import_osim`) and scale the body with
    the model's femur and tibia lengths."""
    import numpy as np  # noqa: PLC0415

    from fesmsk.anthropometry import Subject, segment_table  # noqa: PLC0415
    from fesmsk.io.osim_import import import_osim  # noqa: PLC0415

    doc, notes = import_osim(spec.file, spec.name)
    doc["subject_height_m"] = float(spec.height_m)
    fr = doc["frames"]
    lengths = {"thigh": float(fr["femur_length_m"]),
               "shank": float(np.linalg.norm(fr["ankle_in_tibia_m"]))}
    table = segment_table(Subject(height_m=spec.height_m, mass_kg=spec.mass_kg, sex=spec.sex,
                                  segment_lengths_m=lengths))
    return OsimImportResult(spec, doc, table, lengths, list(notes))
