"""A :class:`~fesmsk.studies.specs.TuningStudy` run: the GA of :mod:`fesmsk.design.tuning` on
candidates that are the evaluation run with its controller replaced, and the files.

A candidate is ``replace(evaluation, controller=replace(evaluation.controller, tuned=d))``
with ``d`` the decoded decision vector (a best.yaml mapping): a frozen spec, so it pickles to
any pool or Dask worker. The result writes best.yaml (read by ``fesmsk simulate --gains``),
history.csv, evaluations.csv, summary.json, convergence.png, spec.json and best/ (the best
controller simulated, an output set of its own with its spec.json).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from fesmsk.errors import InputError

#: law options of a preset that the GA keeps (not tuned)
PRESET_FIXED = ("braking_channels", "incremental", "output_gain", "fsc_phase", "c2_start")
def _seed_defaults() -> dict:
    """The controller defaults a seed individual takes for gains the run does not give: the
    laws' own (Ramos 2017 Table 5.3 QHG-PI kp, ki; QHG-PID kd; the oscillator's a_c1) and
    fesmsk's fuzzy and RST defaults."""
    import inspect  # noqa: PLC0415

    from fesmsk.control.fuzzy import RAMOS2017_G_DE, RAMOS2017_G_E  # noqa: PLC0415
    from fesmsk.control.oscillator import RAMOS2017_A_C1  # noqa: PLC0415
    from fesmsk.control.pid import RAMOS2017_GAINS  # noqa: PLC0415
    from fesmsk.studies.cycling_run import DEFAULT_KD  # noqa: PLC0415
    from fesmsk.studies.rst_design import rst_law_for_plant  # noqa: PLC0415
    qhg = RAMOS2017_GAINS["qhg-pi"]
    rst = inspect.signature(rst_law_for_plant).parameters
    return {"kp": qhg.kp, "ki": qhg.ki, "kd": DEFAULT_KD, "a_c1_rad_s": RAMOS2017_A_C1,
            "g_e": RAMOS2017_G_E, "g_de": RAMOS2017_G_DE,
            "damping": rst["damping"].default, "rise_time_s": rst["rise_time_s"].default}


def candidate(run, tuned: dict):
    """The evaluation run with ``tuned`` as its controller's gains and windows."""
    return dataclasses.replace(run, controller=dataclasses.replace(run.controller, tuned=tuned,
                                                                   preset=None))


def build_candidate(run, tuned: dict):
    """(plant, program, options, reference) of one GA candidate (:func:`candidate`)."""
    c = candidate(run, tuned).resolved()
    plant, _, program, opts, _ = c.build()
    return plant, program, opts, c.reference.build(c.duration_s)


def preset_x(space, preset: dict):
    """A Ramos/fesmsk preset (models/controllers/) as a decision vector: its gains, braking
    gain and windows (start, length); names the preset lacks take the space's midpoint."""
    import numpy as np  # noqa: PLC0415

    wins = preset.get("windows_deg", {})
    x = []
    for n, lo, hi in zip(space.names, space.lower, space.upper):
        if n.endswith("_on_deg") and n[:-7] in wins:
            x.append(float(wins[n[:-7]][0]) % 360.0)
        elif n.endswith("_length_deg") and n[:-11] in wins:
            a, b = wins[n[:-11]]
            x.append((float(b) - float(a)) % 360.0)
        elif n in preset:
            x.append(float(preset[n]))
        else:
            x.append(0.5 * (lo + hi))
    return np.clip(np.array(x, float), space.lower, space.upper)


def current_x(space, ctrl, plant):
    """A controller spec as a decision vector (Rothe's windows on the plant)."""
    import numpy as np  # noqa: PLC0415

    from fesmsk.control.build import rothe_windows  # noqa: PLC0415
    from fesmsk.studies.cycling_run import DEFAULT_BRAKING_GAIN  # noqa: PLC0415

    defaults = {**_seed_defaults(), "intensity": ctrl.intensity,
                "braking_gain": DEFAULT_BRAKING_GAIN if ctrl.braking_gain is None
                else ctrl.braking_gain}
    given = {"kp": ctrl.kp, "ki": ctrl.ki, "kd": ctrl.kd, "a_c1_rad_s": ctrl.a_c1_rad_s}
    wins = {w.channel: w for w in rothe_windows(plant, ctrl.delay_s).windows}
    x = []
    for n in space.names:
        if n.endswith("_on_deg"):
            x.append(math.degrees(wins[n[:-7]].on_rad) if n[:-7] in wins else 0.0)
        elif n.endswith("_length_deg"):
            w = wins.get(n[:-11])
            x.append(math.degrees((w.off_rad - w.on_rad) % (2 * math.pi)) if w else 120.0)
        else:
            x.append(given.get(n) if given.get(n) is not None else defaults[n])
    return np.clip(np.array(x, float), space.lower, space.upper)


def study_space(study, plant):
    """(space, seed vector or None) of a :class:`TuningStudy` on ``plant``."""
    from fesmsk.control.build import plant_channels, ramos2017_presets  # noqa: PLC0415
    from fesmsk.control.stimulator import channel_set  # noqa: PLC0415
    from fesmsk.design.tuning import tuning_space  # noqa: PLC0415

    ctrl = study.evaluation.controller
    preset = None
    from fesmsk.studies.cycling_run import family_preset_for  # noqa: PLC0415
    name = study.preset or (ctrl.family_preset if family_preset_for(ctrl, plant) is not None
                            else None)           # the verified family default seeds too
    if name is not None:
        presets = ramos2017_presets()
        preset = presets.get(name)
        if preset is None:
            raise InputError("preset", name, f"one of {', '.join(presets)}")
        if preset["law"] != ctrl.law:
            raise InputError("preset", name, f"a preset of the law {ctrl.law} (it is "
                             f"a {preset['law']} preset)")
    chans = tuple(c for c in channel_set(ctrl.channels) if c in plant_channels(plant))
    fixed = {k: preset[k] for k in PRESET_FIXED if k in preset} if preset else {}
    if preset and not study.windows:
        fixed["windows_deg"] = preset["windows_deg"]
    space = tuning_space(ctrl.law, chans, windows=study.windows, fixed=fixed)
    x0 = None if not study.seed_current else (
        preset_x(space, preset) if preset else current_x(space, ctrl, plant))
    return space, x0


@dataclass
class TuningStudyResult:
    spec: object
    ga: object                    # fesmsk.design.tuning.TuningResult
    best: dict                    # best.yaml's mapping
    best_run: object              # the CyclingResult of the best controller

    def summary(self) -> dict:
        res, s = self.ga, self.spec
        per_run = [e["info"]["wall_s"] for e in res.evaluations if "wall_s" in e["info"]]
        return {"controller": s.evaluation.controller.law,
                "space": {"names": list(res.space.names), "lower": list(res.space.lower),
                          "upper": list(res.space.upper)},
                "best": self.best, "history": res.history, "wall_s": res.wall_s,
                "workers": res.workers, "evaluations": len(res.evaluations),
                "mean_run_wall_s": sum(per_run) / max(len(per_run), 1),
                "speedup_vs_serial": sum(per_run) / res.wall_s if res.wall_s > 0 else None,
                "ga": {"population": s.population, "generations": s.generations,
                       "crossover": s.crossover, "mutation": s.mutation,
                       "selection": "roulette (Ramos 2017 Algorithm 4.1) + elitism",
                       "seed": s.ga_seed}}

    def write(self, out) -> Path:
        import yaml  # noqa: PLC0415

        from fesmsk.io.atomic import atomic_write_text, write_csv, write_json  # noqa: PLC0415
        from fesmsk.io.outset import OutputSet  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415

        out, res = Path(out), self.ga
        atomic_write_text(out / "best.yaml", yaml.safe_dump(self.best, sort_keys=False))
        write_csv(out / "history.csv", res.history)
        write_csv(out / "evaluations.csv", [
            {"generation": e["generation"], "fitness_rad": e["fitness"],
             **dict(zip(res.space.names, e["x"])), "wall_s": e["info"].get("wall_s"),
             "error": e["info"].get("error", "")} for e in res.evaluations])
        write_json(out / "summary.json", self.summary())
        plot_history(res, out / "convergence.png")
        write_spec(out / SPEC_FILE, self.spec)
        best = OutputSet(out / "best", "simulate", lock=False, argv=["(fesmsk tune best)"])
        best.begin()
        self.best_run.write(best.tmp)      # DIR/best/: its own set (manifest, spec.json)
        best.commit()
        return out


def run_tuning(study, progress: bool = False, workers: int | None = None,
               scheduler: str | None = None, tls: dict | None = None) -> TuningStudyResult:
    from fesmsk.design.tuning import tune  # noqa: PLC0415

    run = study.evaluation.resolved()
    plant, *_ = run.build()
    space, x0 = study_space(study, plant)
    res = tune(build_candidate, run, space, population=study.population,
               generations=study.generations, crossover=study.crossover,
               mutation=study.mutation, seed=study.ga_seed, workers=workers,
               scheduler=scheduler, tls=tls, x0=x0, progress=progress)
    profile = run.reference.profile
    best = {**res.best, "fitness_rad": res.best_fitness,
            "source": f"fesmsk tune (GA {study.population} x {study.generations}, seed "
                      f"{study.ga_seed}, profile {profile})"}
    best_run = candidate(run, best).run()
    return TuningStudyResult(study, res, best, best_run)


def plot_history(res, path):
    """Best-so-far and generation-mean fitness per generation (convergence.png)."""
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    from fesmsk.io.atomic import write_png  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(6, 3.5), constrained_layout=True)
    g = [h["generation"] for h in res.history]
    ax.plot(g, [h["best"] for h in res.history], "o-", label="best so far")
    ax.plot(g, [h["mean"] for h in res.history], "s--", label="generation mean")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness: integral |reference - cadence| dt (rad)")
    ax.set_yscale("log")
    ax.legend()
    ax.set_title(f"GA tuning of {res.space.controller}")
    return write_png(fig, path, dpi=110)
