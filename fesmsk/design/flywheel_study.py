"""Abdulla 2021's design study: quadriceps-only FES cycling with a clutched flywheel.

Set-up (Abdulla 2021 sec. 3–5): a stationary cycle (preset ``abdulla2021_cycle``: crank
0.70 m forward and 0.0 m below the hip, 0.14 m crank arm), a solid-disc flywheel on the crank
shaft through a gear R and an electrical clutch switched by a Sugeno FLC
(:class:`fesmsk.control.clutch.SugenoClutch`), only the quadriceps (rectus femoris + vasti)
of each leg stimulated once per cycle at 33 Hz with the pulse width of a Mamdani fuzzy PD
cadence law (:class:`fesmsk.control.fuzzy.FuzzyPDLaw`, Abdulla's output stage), reference
35 rpm, 10 s runs. The 11 design parameters (Table 3) K1, K2 (FLC input scalings), K3
(output scaling, µs), K4 (reference pulse, µs), K5 (flywheel speed scaling), K6, K7 (FLC
output saturation), K8, K9 (start and end of the pushing phase, crank angle), K10 (flywheel
mass, kg), K11 (flywheel activation time, s).

Readings (docs/control.md): K8/K9 are crank angles of the right leg counted from its maximum
hip flexion (Rothe's zero, :func:`fesmsk.control.build.rothe_zero_of`: the quadriceps push
starts there), the left leg's window is +180°; objective 1 (eq. 20) Σ(y_ref − y)²/(N y_ref) is
taken in rpm and × 100 (Abdulla's "9.9 %" then means an RMS error of 1.9 rpm, consistent with
his ±5 rpm band); objective 2 (eq. 21) is 1/efficiency with fesmsk's efficiency (positive
crank work of the stimulated muscles over their Umberger 2003 energy, :mod:`fesmsk.sim.metrics`)
after the flywheel activation time; the subject is Abdulla's 1.80 m, 70 kg humanoid (Winter
tables); fesmsk's Ding 2007 + Hill muscles stand in for his Riener model.

The sweeps of sec. 5.1–5.2 — 25 crank positions (horizontal 0.60–0.80 m, vertical −0.10 to
0.10 m below the hip, 0.05 m steps) and 17 gear ratios 0.33–3.0 — run the Table 3 controller.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from fesmsk.errors import InputError

__all__ = ["FAILED", "K_NAMES", "K_BOUNDS", "ABDULLA2021_K", "GEAR_RATIOS", "CRANK_POSITIONS_M",
           "StudySetup", "abdulla_plant", "abdulla_program", "evaluate_design",
           "evaluate_setting", "nsga2"]

#: objective value of a failed evaluation (kept finite for pymoo; filtered from the front)
FAILED = 1e9
K_NAMES = ("K1", "K2", "K3", "K4", "K5", "K6", "K7", "K8", "K9", "K10", "K11")
#: search bounds around Table 3 (fesmsk's; the paper gives none)
K_BOUNDS = {"K1": (0.002, 0.06), "K2": (0.0, 0.06), "K3": (50.0, 400.0),
            "K4": (0.0, 400.0), "K5": (0.1, 1.5), "K6": (-1.0, 0.0), "K7": (0.0, 1.0),
            "K8": (-40.0, 60.0), "K9": (80.0, 200.0), "K10": (1.0, 8.0), "K11": (0.0, 4.0)}
from fesmsk.control.fuzzy import ABDULLA2021_TABLE_3 as ABDULLA2021_K  # noqa: E402

#: 17 gear ratios 0.33–3.0 (sec. 5.2; the paper names 0.33, 0.60, 0.67, 0.83, 1 and 3.0,
#: the rest of the grid is fesmsk's)
GEAR_RATIOS = (0.33, 0.40, 0.50, 0.60, 0.67, 0.75, 0.83, 0.90, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0,
               2.4, 2.7, 3.0)
#: sec. 5.1: horizontal 0.60–0.80 m, vertical −0.10–0.10 m (0.05 m steps); fesmsk's seat_y_m
#: is the crank's depth below the hip, so Abdulla's vertical v maps to seat_y_m = −v
CRANK_POSITIONS_M = tuple((x, y) for x in (0.60, 0.65, 0.70, 0.75, 0.80)
                          for y in (-0.10, -0.05, 0.0, 0.05, 0.10))


@dataclasses.dataclass(frozen=True)
class StudySetup:
    """A design-study evaluation: subject, run length, reference, seat and gear (plain data)."""

    height_m: float = 1.80
    mass_kg: float = 70.0
    sex: str = "male"
    table: str = "winter"
    duration_s: float = 10.0
    cadence_rpm: float = 35.0
    frequency_hz: float = 33.0
    seat_x_m: float = 0.70
    seat_y_m: float = 0.0
    gear_ratio: float = 0.83
    fatigue: bool = False


def abdulla_plant(setup: StudySetup, flywheel_mass_kg: float):
    """The compiled plant: abdulla2021_cycle with the seat/gear of ``setup``, a controlled
    clutch flywheel of ``flywheel_mass_kg``, rectus femoris and vasti of both legs (Hill)."""
    from fesmsk.anthropometry import Subject, segment_table  # noqa: PLC0415
    from fesmsk.ergometers.seats import default_cycle_geometry  # noqa: PLC0415
    from fesmsk.plants import compile_plant, nominal_cycling_spec  # noqa: PLC0415

    table = segment_table(Subject(setup.height_m, setup.mass_kg, setup.sex, setup.table))
    g = default_cycle_geometry(table, "abdulla2021_cycle", seat_x_m=setup.seat_x_m,
                               seat_y_m=setup.seat_y_m)
    fw = dataclasses.replace(g.flywheel, mass_kg=float(flywheel_mass_kg),
                             gear_ratio=float(setup.gear_ratio), controlled_clutch=True)
    g = dataclasses.replace(g, flywheel=fw, vehicle=None)
    muscles = tuple(f"{m}_{s}" for s in ("r", "l") for m in ("rect_fem", "vasti"))
    spec = nominal_cycling_spec(table, g, muscles=muscles, reference_frequency_hz=35.0)
    if setup.fatigue:
        from fesmsk.muscles.activation.fatigue import RienerFitnessParams  # noqa: PLC0415
        spec = dataclasses.replace(spec, fatigue=RienerFitnessParams(
            t_fat_s=4.0, frequency_hz=setup.frequency_hz,
            source="Abdulla 2021 sec. 6: T_fat dropped from 18 to 4 s"))
    return compile_plant(spec)


def abdulla_program(plant, K: dict, setup: StudySetup):
    """Fuzzy PD (Abdulla output stage) on the K8–K9 quadriceps window + Sugeno clutch."""
    from fesmsk.control.build import closed_loop, rothe_zero_of, schedule_from_degrees  # noqa
    from fesmsk.control.clutch import SugenoClutch  # noqa: PLC0415
    from fesmsk.control.fuzzy import FuzzyPDLaw, PulseWidthMap  # noqa: PLC0415
    from fesmsk.control.stimulator import Stimulator  # noqa: PLC0415
    from fesmsk.units import RPM_TO_RAD_S  # noqa: PLC0415

    zero = math.degrees(rothe_zero_of(plant))
    on, off = (K["K8"] + zero) % 360.0, (K["K9"] + zero) % 360.0
    if (K["K9"] - K["K8"]) < 10.0:
        raise InputError("K8, K9", (K["K8"], K["K9"]), "a pushing phase of at least 10 deg")
    law = FuzzyPDLaw.preset(
        "abdulla2021", g_e=K["K1"] / RPM_TO_RAD_S, g_de=K["K2"] / RPM_TO_RAD_S,
        pulse_map=PulseWidthMap(K["K4"], K["K3"], min(K["K6"], K["K7"]), max(K["K6"], K["K7"]),
                                source="design-study candidate"))
    sched = schedule_from_degrees({"quadriceps": [on, off]}, delay_s=0.0,
                                  source="Abdulla 2021 K8-K9 pushing phase (from max hip "
                                         "flexion)")
    clutch = SugenoClutch.abdulla2021(flywheel_scale=K["K5"], activation_time_s=K["K11"])
    return closed_loop(plant, law, sched, setup.cadence_rpm * RPM_TO_RAD_S,
                       stimulator=Stimulator(frequency_hz=setup.frequency_hz),
                       clutch=clutch.engage, clutch_start_s=K["K11"])


def evaluate_design(setup: StudySetup, x) -> tuple[tuple, dict]:
    """((objective 1, objective 2), metrics) of a K vector (module docstring); a diverged,
    stalled or efficiency-less run gets :data:`FAILED` (1e9) in the objective it lacks."""
    from fesmsk.errors import FesmskError  # noqa: PLC0415
    from fesmsk.sim import SimulationOptions, simulate  # noqa: PLC0415
    from fesmsk.units import RPM_TO_RAD_S  # noqa: PLC0415

    K = dict(zip(K_NAMES, map(float, x)))
    try:
        plant = abdulla_plant(setup, K["K10"])
        prog = abdulla_program(plant, K, setup)
        t0 = min(K["K11"], setup.duration_s - 1.0)
        tr = simulate(plant, prog, SimulationOptions(
            setup.duration_s, frequency_hz=setup.frequency_hz,
            initial_qdot=setup.cadence_rpm * RPM_TO_RAD_S,
            reference_rad_s=setup.cadence_rpm * RPM_TO_RAD_S, output_dt_s=0.01,
            metric_windows_s=((max(t0, 0.0), setup.duration_s),)))
    except FesmskError as exc:
        return (FAILED, FAILED), {"error": str(exc)}
    rpm = tr.cadence_rpm
    e = setup.cadence_rpm - rpm
    obj1 = 100.0 * float(np.mean(e ** 2)) / setup.cadence_rpm            # eq. 20 (reading)
    m = tr.metrics
    eff = m["windows"][0]["efficiency_pct"]
    obj2 = 100.0 / eff if (math.isfinite(eff) and eff > 0) else FAILED   # eq. 21: 1/efficiency
    sel = tr.t_s >= K["K11"]
    out = {"cadence_error_pct": obj1, "efficiency_pct": eff,
           "min_rpm": float(np.min(rpm[sel])), "max_rpm": float(np.max(rpm[sel])),
           "mean_rpm": float(np.mean(rpm[sel])),
           "mean_pulse_width_us": float(np.mean([v for v in m["windows"][0]
                                                 ["mean_pulse_width_us"].values()])),
           "clutch_engaged_fraction": float(np.mean(
               np.asarray(tr.outputs["tau_clutch_Nm"])[sel] != 0.0)),
           "clutch_loss_J": float(tr.states["clutch_loss_J"][-1])}
    return (obj1, obj2), out


def evaluate_setting(setup: StudySetup, K: dict | None = None) -> dict:
    """Metrics of the Table 3 (or given) controller at one seat/gear setting."""
    x = [float((K or ABDULLA2021_K)[k]) for k in K_NAMES]
    (o1, o2), out = evaluate_design(setup, x)
    return {"seat_x_m": setup.seat_x_m, "seat_y_m": setup.seat_y_m,
            "gear_ratio": setup.gear_ratio, "objective_1": o1, "objective_2": o2, **out}


def nsga2(setup: StudySetup, *, population: int = 16, generations: int = 8, seed: int = 0,
          workers: int | None = None, scheduler: str | None = None, tls: dict | None = None,
          progress: bool = True,
          seed_table3: bool = True) -> dict:
    """NSGA-II (pymoo) over the 11 K parameters, both objectives minimised; returns
    {'X', 'F', 'metrics' (final Pareto set), 'history', 'evaluations'}."""
    from pymoo.algorithms.moo.nsga2 import NSGA2  # noqa: PLC0415
    from pymoo.core.evaluator import Evaluator  # noqa: PLC0415
    from pymoo.core.population import Population  # noqa: PLC0415
    from pymoo.core.problem import Problem  # noqa: PLC0415
    from pymoo.problems.static import StaticProblem  # noqa: PLC0415

    from fesmsk.errors import check_range  # noqa: PLC0415
    from fesmsk.parallel import TaskRunner  # noqa: PLC0415

    population = int(check_range("population", population, 4, 1000))
    generations = int(check_range("generations", generations, 1, 1000))
    lo = np.array([K_BOUNDS[k][0] for k in K_NAMES])
    hi = np.array([K_BOUNDS[k][1] for k in K_NAMES])
    problem = Problem(n_var=len(K_NAMES), n_obj=2, xl=lo, xu=hi)
    kw = {}
    if seed_table3:
        rng = np.random.default_rng(seed)
        X0 = rng.uniform(lo, hi, (population, len(K_NAMES)))
        X0[0] = np.clip([ABDULLA2021_K[k] for k in K_NAMES], lo, hi)
        kw["sampling"] = Population.new(X=X0)
    algo = NSGA2(pop_size=population, eliminate_duplicates=True, **kw)
    algo.setup(problem, termination=("n_gen", generations), seed=seed, verbose=False)
    evals, history = [], []
    bar = None
    if progress:
        from tqdm import tqdm  # noqa: PLC0415
        bar = tqdm(total=population * generations, desc="design-study", unit="run",
                   leave=False)
    with TaskRunner(workers, scheduler, tls=tls) as runner:
        for gen in range(generations):
            pop = algo.ask()
            X = pop.get("X")
            outs = runner.map(evaluate_design, [(setup, x) for x in X],
                              on_done=(lambda: bar.update(1)) if bar else None)
            F = np.array([o for o, _ in outs], float)
            Evaluator().eval(StaticProblem(problem, F=F), pop)
            algo.tell(infills=pop)
            for x, (o, info) in zip(X, outs):
                evals.append({"generation": gen, **dict(zip(K_NAMES, map(float, x))),
                              "objective_1": o[0], "objective_2": o[1],
                              **{k: v for k, v in info.items() if k != "error"},
                              "error": info.get("error", "")})
            history.append({"generation": gen, "evaluations": len(X),
                            "best_objective_1": float(F[:, 0].min()),
                            "best_objective_2": float(F[:, 1].min())})
    if bar is not None:
        bar.close()
    opt = algo.opt
    Xo, Fo = opt.get("X"), opt.get("F")
    keep = np.all(Fo < FAILED, axis=1)
    return {"X": Xo[keep], "F": Fo[keep], "history": history, "evaluations": evals}
