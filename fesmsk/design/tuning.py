"""Controller tuning by genetic algorithm (Ramos 2017 sec. 4.4) on pymoo, in parallel.

Ramos tuned gains and stimulation windows with a GA of population 10 over 10 generations,
crossover probability 0.8, mutation probability 0.15, roulette-wheel selection with elitism
(Algorithm 4.1), fitness "the sum of the absolute value of the error between the desired
velocity and the crank velocity for the entire simulation" (sec. 5.3.1.2). fesmsk:

- decision vector per controller (:func:`tuning_space`): the law's gains (PI/PID: K_p, K_i
  [, K_d]; oscillator: + a_c1; fuzzy: G_e, G_Δe; open: the intensity; RST: damping and rise
  time), the braking gain (laws that brake), and with ``windows`` each channel's right-leg
  window as (start angle, length) — start in [0°, 360°), length in [30°, 240°] so that no
  window degenerates;
- fitness ∫|ω_ref − ω| dt over the whole run (rad; Ramos's sum × T_s), a diverged or stalled
  run gets the fitness of standing still at the reference (∫|ω_ref| dt) plus 1;
- pymoo ``GA`` with Ramos's probabilities: SBX crossover with probability 0.8, polynomial
  mutation of each variable with probability 0.15, :class:`RouletteSelection` (Algorithm
  4.1: normalised fitness (F_max − F)/(F_max − F_min), cumulative probabilities, a uniform
  draw per parent), survival of the best of parents + offspring (elitism);
- evaluation on :class:`fesmsk.parallel.TaskRunner` (local pool or Dask); each worker
  compiles its plant once (the compile cache), a seeded run is reproducible.

A setup is the evaluation run (a frozen :class:`~fesmsk.studies.specs.CyclingRun`: plant,
reference, sensor and disturbances; it pickles to any worker) and ``build(setup, tuned)`` its
candidate builder (:func:`fesmsk.studies.tuning_run.build_candidate`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from fesmsk.errors import InputError, check_range

__all__ = ["TuningSpace", "tuning_space", "decode", "evaluate", "tune", "RouletteSelection",
           "TuningResult"]

_GAINS = {"pi": (("kp", 0.0, 5.0), ("ki", 0.0, 3.0)),
          "pid": (("kp", 0.0, 5.0), ("ki", 0.0, 3.0), ("kd", 0.0, 0.5)),
          "oscillator": (("kp", 0.0, 5.0), ("ki", 0.0, 3.0), ("a_c1_rad_s", 0.0, 5.0)),
          "fuzzy": (("g_e", 0.1, 20.0), ("g_de", 0.0, 0.5)),
          "open": (("intensity", 0.0, 1.0),),
          "rst": (("damping", 0.5, 2.0), ("rise_time_s", 0.5, 10.0))}
_BRAKES = ("pi", "pid", "oscillator", "fuzzy")


@dataclass(frozen=True)
class TuningSpace:
    """Names and bounds of the decision vector; ``channels`` with tuned windows."""

    controller: str
    names: tuple
    lower: tuple
    upper: tuple
    channels: tuple = ()
    #: (key, value) pairs every candidate carries unchanged (a preset's law options such as
    #: ``fsc_phase``, ``incremental``, ``output_gain``, ``braking_channels``)
    fixed: tuple = ()

    @property
    def n(self) -> int:
        return len(self.names)


def tuning_space(controller: str, channels=(), windows: bool = True,
                 braking: bool = True, fixed: dict | None = None) -> TuningSpace:
    """The decision vector of a controller (module docstring); ``fixed``: options copied into
    every candidate (:attr:`TuningSpace.fixed`)."""
    if controller not in _GAINS:
        raise InputError("controller", controller, f"one of {', '.join(_GAINS)}")
    rows = list(_GAINS[controller])
    if braking and controller in _BRAKES:
        rows.append(("braking_gain", 0.0, 1.0))
    chans = tuple(channels) if (windows and controller != "rst") else ()
    for c in chans:
        rows += [(f"{c}_on_deg", 0.0, 360.0), (f"{c}_length_deg", 30.0, 240.0)]
    names, lo, hi = zip(*rows)
    fx = tuple((k, tuple(v) if isinstance(v, list) else v)
               for k, v in sorted((fixed or {}).items()))
    return TuningSpace(controller, names, lo, hi, chans, fx)


def decode(space: TuningSpace, x) -> dict:
    """A best.yaml-style mapping (controller, gains, windows_deg) of a decision vector."""
    x = np.asarray(x, float)
    if x.shape != (space.n,) or not np.all(np.isfinite(x)):
        raise InputError("x", x.shape, f"({space.n},) finite values")
    v = dict(zip(space.names, map(float, x)))
    out = {"controller": space.controller}
    out.update({k: list(v) if isinstance(v, tuple) else v for k, v in space.fixed})
    for k in list(v):
        if not (k.endswith("_on_deg") or k.endswith("_length_deg")):
            out[k] = v[k]
    if space.channels:
        out["windows_deg"] = {c: [v[f"{c}_on_deg"] % 360.0,
                                  (v[f"{c}_on_deg"] + v[f"{c}_length_deg"]) % 360.0]
                              for c in space.channels}
    return out


def evaluate(build, setup, space: TuningSpace, x) -> tuple[float, dict]:
    """(fitness ∫|e| dt in rad, run summary) of one decision vector (module docstring).

    ``build(setup, tuned) -> (plant, program, options, reference)`` makes the run of a
    candidate (``tuned``: the decoded mapping); a module-level function so that it pickles to
    pool and Dask workers (``fesmsk tune`` passes
    :func:`fesmsk.studies.tuning_run.build_candidate`)."""
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    from fesmsk.sim import simulate  # noqa: PLC0415

    tuned = {**decode(space, x), "source": "fesmsk tune candidate"}
    t0 = time.perf_counter()
    plant, prog, opts, profile = None, None, None, None
    try:
        plant, prog, opts, profile = build(setup, tuned)
        tr = simulate(plant, prog, opts)
        e = np.abs(tr.reference_rad_s - tr.crank_velocity_rad_s)
        fit = float(np.trapezoid(e, tr.t_s))
        ok = bool(np.isfinite(fit))
        m = tr.metrics
        info = {"rmse_rad_s": [w["rmse_rad_s"] for w in m["windows"]],
                "mean_activation": m["mean_activation"]}
    except FesmskError as exc:
        ok, info = False, {"error": str(exc)}
    if not ok:
        if opts is None or profile is None:
            raise RuntimeError(f"the tuning setup itself fails: {info.get('error')}")
        t = np.linspace(0.0, opts.duration_s, 1001)
        fit = float(np.trapezoid(np.abs(profile(t)), t)) + 1.0
    info["wall_s"] = time.perf_counter() - t0
    return fit, info


try:                                                  # pymoo's selection base class
    from pymoo.core.selection import Selection as _Selection
except ImportError:  # pragma: no cover - pymoo is a dependency
    _Selection = object


class RouletteSelection(_Selection):
    """Ramos 2017 Algorithm 4.1 on a minimised objective: f_n = (F_max − F)/(F_max − F_min),
    p_k = f_n,k/Σ f_n, a uniform draw r picks the first k with r ≤ q_k = Σ_{j≤k} p_j (all
    equal when the population's fitness is flat)."""

    def _do(self, _, pop, n_select, n_parents, *args, random_state=None, **kwargs):
        F = pop.get("F")[:, 0]
        span = float(np.max(F) - np.min(F))
        fn = (np.max(F) - F) / span if span > 0 else np.ones_like(F)
        if not np.sum(fn) > 0:
            fn = np.ones_like(F)
        q = np.cumsum(fn / np.sum(fn))
        rng = random_state if random_state is not None else np.random.default_rng()
        r = rng.random(n_select * n_parents)
        idx = np.minimum(np.searchsorted(q, r, side="left"), len(F) - 1)
        return idx.reshape(n_select, n_parents)


@dataclass
class TuningResult:
    """Best decision, its mapping and fitness, the history (per generation) and every run."""

    space: TuningSpace
    best_x: np.ndarray
    best: dict
    best_fitness: float
    history: list = field(default_factory=list)       # {generation, best, mean, evaluations}
    evaluations: list = field(default_factory=list)   # {generation, x, fitness, info}
    wall_s: float = 0.0
    workers: int = 1


def tune(build, setup, space: TuningSpace, *, population: int = 10, generations: int = 10,
         crossover: float = 0.8, mutation: float = 0.15, seed: int = 0,
         workers: int | None = None, scheduler: str | None = None, tls: dict | None = None,
         x0=None,
         progress: bool = True) -> TuningResult:
    """Run the GA (module docstring) with the run builder ``build`` (:func:`evaluate`);
    ``x0`` seeds one individual (e.g. the preset)."""
    from pymoo.algorithms.soo.nonconvex.ga import GA  # noqa: PLC0415
    from pymoo.core.evaluator import Evaluator  # noqa: PLC0415
    from pymoo.core.population import Population  # noqa: PLC0415
    from pymoo.core.problem import Problem  # noqa: PLC0415
    from pymoo.operators.crossover.sbx import SBX  # noqa: PLC0415
    from pymoo.operators.mutation.pm import PM  # noqa: PLC0415
    from pymoo.operators.sampling.rnd import FloatRandomSampling  # noqa: PLC0415
    from pymoo.problems.static import StaticProblem  # noqa: PLC0415

    from fesmsk.parallel import TaskRunner  # noqa: PLC0415

    population = int(check_range("population", population, 2, 1000))
    generations = int(check_range("generations", generations, 1, 1000))
    check_range("crossover", crossover, 0.0, 1.0)
    check_range("mutation", mutation, 0.0, 1.0)
    check_range("seed", seed, 0, 2**32 - 1)
    problem = Problem(n_var=space.n, n_obj=1, xl=np.array(space.lower), xu=np.array(space.upper))
    sampling = FloatRandomSampling()
    if x0 is not None:
        rng = np.random.default_rng(seed)
        X0 = rng.uniform(space.lower, space.upper, (population, space.n))
        X0[0] = np.clip(np.asarray(x0, float), space.lower, space.upper)
        sampling = Population.new(X=X0)
    algo = GA(pop_size=population, sampling=sampling, selection=RouletteSelection(),
              crossover=SBX(prob=crossover), mutation=PM(prob=1.0, prob_var=mutation),
              eliminate_duplicates=True)
    algo.setup(problem, termination=("n_gen", generations), seed=seed, verbose=False)
    res = TuningResult(space, np.zeros(space.n), {}, math.inf)
    bar = None
    if progress:
        from tqdm import tqdm  # noqa: PLC0415
        bar = tqdm(total=population * generations, desc="tune", unit="run", leave=False)
    t0 = time.perf_counter()
    with TaskRunner(workers, scheduler, tls=tls) as runner:
        res.workers = runner.n_parallel
        for gen in range(generations):
            pop = algo.ask()
            X = pop.get("X")
            outs = runner.map(evaluate, [(build, setup, space, x) for x in X],
                              on_done=(lambda: bar.update(1)) if bar else None)
            F = np.array([[f] for f, _ in outs])
            Evaluator().eval(StaticProblem(problem, F=F), pop)
            algo.tell(infills=pop)
            for x, (f, info) in zip(X, outs):
                res.evaluations.append({"generation": gen, "x": list(map(float, x)),
                                        "fitness": f, "info": info})
                if f < res.best_fitness:
                    res.best_fitness, res.best_x = f, np.array(x, float)
            res.history.append({"generation": gen, "best": res.best_fitness,
                                "mean": float(np.mean(F)), "evaluations": len(X)})
            if bar is not None:
                bar.set_postfix(best=f"{res.best_fitness:.3g}")
    if bar is not None:
        bar.close()
    res.wall_s = time.perf_counter() - t0
    res.best = decode(space, res.best_x)
    return res
