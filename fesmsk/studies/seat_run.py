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
    #: with ``uncertainty_draws``: :func:`fesmsk.studies.seat_uncertainty.propagate_seat`'s
    #: {'summary', 'draws'}
    uncertainty: dict | None = None

    def write(self, out) -> Path:
        from fesmsk.design.seat.study import write_results  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        s = self.spec
        meta = {"muscle_model": s.muscle_model,
                **({"muscles": list(s.muscles)} if s.muscles else {}),
                "wall_seconds_compute": round(self.wall_s, 3)}
        if self.uncertainty is not None:
            meta["uncertainty"] = self.uncertainty["summary"]
        self.paths = write_results(self.results, out, s.grid, figures=s.figures, meta=meta)
        if self.uncertainty is not None:
            from fesmsk.io.atomic import write_csv  # noqa: PLC0415
            draws = self.uncertainty["draws"]
            cols = list(dict.fromkeys(k for r in draws for k in r))
            p = write_csv(Path(out) / "uncertainty_draws.csv",
                          [{k: r.get(k, float("nan")) for k in cols} for r in draws])
            self.paths["uncertainty_draws"] = p
            if s.figures:
                from fesmsk.viz.uncertainty_plots import plot_seat_draws  # noqa: PLC0415
                self.paths["uncertainty_png"] = plot_seat_draws(
                    self.uncertainty, self.results[0], Path(out) / "uncertainty.png")
        write_spec(Path(out) / SPEC_FILE, s)
        return Path(out)


def run_seat(study, progress: bool = False, workers: int = 2,
             scheduler: str | None = None) -> SeatResult:
    from fesmsk.design.seat.study import run_subjects  # noqa: PLC0415
    t0 = time.perf_counter()
    results = run_subjects({s.name: s for s in study.subjects}, study.grid,
                           methods=study.methods, refine=study.refine, workers=workers,
                           progress=progress, muscle_model=study.muscle_model,
                           muscles=study.muscles, sensitivity=study.sensitivity)
    unc = None
    if study.uncertainty_draws:
        from fesmsk.studies.seat_uncertainty import propagate_seat  # noqa: PLC0415
        unc = propagate_seat(study, results[0], study.uncertainty_draws,   # 1: in process
                             study.uncertainty_seed, workers if workers > 1 else 0,
                             scheduler, progress)
    return SeatResult(study, results, time.perf_counter() - t0, uncertainty=unc)
