"""A :class:`~fesmsk.studies.specs.SeatStudy` run: the seat grid of :mod:`fesmsk.design.seat`
computed in memory, then written (optimum.csv, intervals.csv, rms.csv, refined.csv,
postures.csv, sensitivity.csv, summary.json, one PNG per subject, spec.json)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path


@dataclass
class SeatResult:
    spec: object
    results: list
    wall_s: float
    paths: dict | None = None

    def write(self, out) -> Path:
        from fesmsk.design.seat.study import write_results  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        s = self.spec
        meta = {"muscle_model": s.muscle_model,
                **({"muscles": list(s.muscles)} if s.muscles else {}),
                "wall_seconds_compute": round(self.wall_s, 3)}
        self.paths = write_results(self.results, out, s.grid, figures=s.figures, meta=meta)
        write_spec(Path(out) / SPEC_FILE, s)
        return Path(out)


def run_seat(study, progress: bool = False, workers: int = 2) -> SeatResult:
    from fesmsk.design.seat.study import run_subjects  # noqa: PLC0415
    t0 = time.perf_counter()
    results = run_subjects({s.name: s for s in study.subjects}, study.grid,
                           methods=study.methods, refine=study.refine, workers=workers,
                           progress=progress, muscle_model=study.muscle_model,
                           muscles=study.muscles, sensitivity=study.sensitivity)
    return SeatResult(study, results, time.perf_counter() - t0)
