"""A :class:`~fesmsk.studies.specs.DesignStudy` run (Abdulla 2021, :mod:`fesmsk.design.
flywheel_study`): NSGA-II and/or the crank-position and gear sweeps, then the files
(pareto.csv, evaluations.csv, positions.csv, gears.csv, their PNGs, summary.json, spec.json)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path


@dataclass
class DesignResult:
    spec: object
    results: dict
    summary: dict

    def write(self, out) -> Path:
        from fesmsk.io.atomic import write_csv, write_json  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.viz.design_plots import plot_results  # noqa: PLC0415

        out = Path(out)
        for name, rows in self.results.items():
            if rows:
                write_csv(out / f"{name}.csv", rows)
        figs = plot_results(self.results, out)
        self.summary["files"] = sorted(str(p.name) for p in figs)
        if self.results.get("pareto"):
            self.summary["lowest_error"] = self.results["pareto"][0]
        write_json(out / "summary.json", self.summary)
        write_spec(out / SPEC_FILE, self.spec)
        return out


def run_design(study, progress: bool = False, workers: int | None = None,
               scheduler: str | None = None, tls: dict | None = None) -> DesignResult:
    from fesmsk.design.flywheel_study import (ABDULLA2021_K, CRANK_POSITIONS_M,  # noqa: PLC0415
                                              GEAR_RATIOS, K_NAMES, evaluate_setting, nsga2)
    from fesmsk.parallel import TaskRunner  # noqa: PLC0415

    setup = study.setup
    summary = {"setup": dataclasses.asdict(setup), "table3": dict(ABDULLA2021_K)}
    results = {}
    if study.study in ("all", "nsga2"):
        r = nsga2(setup, population=study.population, generations=study.generations,
                  seed=study.seed, workers=workers, scheduler=scheduler, tls=tls,
                  progress=progress)
        rows = [{**dict(zip(K_NAMES, map(float, x))), "cadence_error_pct": float(f[0]),
                 "efficiency_pct": 100.0 / float(f[1])} for x, f in zip(r["X"], r["F"])]
        rows.sort(key=lambda row: row["cadence_error_pct"])
        results["pareto"] = rows
        results["evaluations"] = r["evaluations"]
        summary["nsga2"] = {"population": study.population, "generations": study.generations,
                            "seed": study.seed, "history": r["history"],
                            "pareto_size": len(rows)}
    if study.study in ("all", "sweeps"):
        settings = ([("position", dataclasses.replace(setup, seat_x_m=x, seat_y_m=-v))
                     for x, v in CRANK_POSITIONS_M]
                    + [("gear", dataclasses.replace(setup, gear_ratio=g)) for g in GEAR_RATIOS])
        bar = None
        if progress:
            from tqdm import tqdm  # noqa: PLC0415
            bar = tqdm(total=len(settings), desc="sweeps", unit="run", leave=False)
        with TaskRunner(workers, scheduler, tls=tls) as runner:
            outs = runner.map(evaluate_setting, [(s,) for _, s in settings],
                              on_done=(lambda: bar.update(1)) if bar else None)
        if bar is not None:
            bar.close()
        results["positions"] = [{**o, "vertical_m": -o["seat_y_m"]} for (k, _), o
                                in zip(settings, outs) if k == "position"]
        results["gears"] = [o for (k, _), o in zip(settings, outs) if k == "gear"]
    return DesignResult(study, results, summary)
