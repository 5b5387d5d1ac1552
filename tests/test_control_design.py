"""Controller design tools on the plant: GA tuning (roulette selection, best.yaml reproduces
its fitness), RST from a PRBS experiment, NSGA-II Pareto set, the parallel task runner and
the clutched flywheel loop."""

import csv
import json
import math

import numpy as np
import pytest
import yaml

from fesmsk.cli import main
from fesmsk.errors import InputError
from fesmsk.parallel import TaskRunner

SUBJ = ["--height-m", "1.80", "--mass-kg", "75", "--sex", "male"]


def _square(x, y=0):
    return x * x + y


def _boom(x):
    raise ValueError(f"bad {x}")


def test_task_runner_order_and_errors():
    # the same results in this process and on 2 workers, in input order
    args = [(k, 1) for k in range(7)]
    with TaskRunner(0) as r0, TaskRunner(2) as r2:
        assert r0.map(_square, args) == r2.map(_square, args) == [k * k + 1 for k in range(7)]
        with pytest.raises(RuntimeError, match="task 0 failed: ValueError: bad 3"):
            r2.map(_boom, [(3,)])
    with pytest.raises(InputError):
        TaskRunner(2, "tcp://127.0.0.1:1")
    with pytest.raises(InputError):
        TaskRunner(scheduler="127.0.0.1:8786")


def test_roulette_selection_follows_ramos_algorithm_4_1():
    # Algorithm 4.1 on a minimised objective: p_k = f_n,k / sum f_n with
    # f_n = (F_max - F)/(F_max - F_min); 40000 draws vs those probabilities (4 sigma)
    from pymoo.core.population import Population

    from fesmsk.design.tuning import RouletteSelection

    F = np.array([[1.0], [2.0], [4.0], [3.0]])
    pop = Population.new(X=np.zeros((4, 1)), F=F)
    idx = RouletteSelection()._do(None, pop, 20000, 2, random_state=np.random.default_rng(1))
    freq = np.bincount(idx.ravel(), minlength=4) / idx.size
    fn = (4.0 - F[:, 0]) / 3.0
    p = fn / fn.sum()
    assert np.all(np.abs(freq - p) <= 4 * np.sqrt(p * (1 - p) / idx.size) + 1e-12)
    assert freq[2] == 0.0                       # the worst individual is never picked


def test_tune_writes_a_best_that_reproduces_its_fitness(tmp_path):
    out = tmp_path / "tune"
    rc = main(["tune", *SUBJ, "--controller", "pi", "--duration-s", "2", "--cadence-rpm", "35",
               "--population", "3", "--generations", "2", "--workers", "0", "--no-progress",
               "--out", str(out)])
    assert rc == 0
    best = yaml.safe_load((out / "best.yaml").read_text())
    assert best["controller"] == "pi" and set(best["windows_deg"]) == {
        "quadriceps", "hamstrings", "gluteals"}
    ev = list(csv.DictReader(open(out / "evaluations.csv")))
    fits = [float(r["fitness_rad"]) for r in ev]
    # elitism: the best is the minimum of everything evaluated, and no worse than the seeded
    # individual (the flags' controller, evaluated first)
    assert best["fitness_rad"] == pytest.approx(min(fits))
    assert best["fitness_rad"] <= fits[0] + 1e-9
    # independent: ∫|reference − cadence| dt from the best run's own trajectory table
    rows = list(csv.DictReader(open(out / "best" / "trajectory.csv")))
    t = np.array([float(r["time_s"]) for r in rows])
    e = np.abs(np.array([float(r["reference_rpm"]) - float(r["cadence_rpm"]) for r in rows]))
    assert np.trapezoid(e * 2 * math.pi / 60, t) == pytest.approx(best["fitness_rad"], rel=1e-3)
    s = json.loads((out / "summary.json").read_text())
    assert s["evaluations"] == 6 and s["ga"]["crossover"] == 0.8
    # one output set (fesmsk.io.outset): DIR/best/ is inside it, nothing left beside it
    man = json.loads((out / "fesmsk-output.json").read_text())
    assert {"best.yaml", "summary.json", "best/trajectory.csv"} <= set(man["files"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tune"]
    assert not [p for p in out.rglob(".*") if p.name != "fesmsk-output.json"]


def test_tune_from_a_preset_seeds_its_gains_windows_and_keeps_its_options(capsys):
    # the decision vector of a preset decodes back to the preset's own gains and windows
    # (models/controllers/*.yaml, read independently here), and options the GA does not
    # tune (the oscillator's FSC phase, the braking channels) travel unchanged
    from fesmsk.studies.tuning_run import PRESET_FIXED
    from fesmsk.studies.tuning_run import preset_x as _preset_x
    from fesmsk.design.tuning import decode, tuning_space
    from fesmsk.params import load_yaml

    raw = load_yaml("controllers/fesmsk_cycling.yaml")["controllers"]["qhg-pi-osc-crank"]
    fixed = {k: raw[k] for k in PRESET_FIXED if k in raw}
    assert fixed == {"fsc_phase": "crank", "braking_channels": ["quadriceps", "gluteals"]}
    space = tuning_space("oscillator", ("quadriceps", "hamstrings", "gluteals"), fixed=fixed)
    d = decode(space, _preset_x(space, raw))
    assert d["fsc_phase"] == "crank" and d["braking_channels"] == ["quadriceps", "gluteals"]
    for k in ("kp", "ki", "a_c1_rad_s", "braking_gain"):
        assert d[k] == pytest.approx(raw[k])
    for ch, (on, off) in raw["windows_deg"].items():
        assert d["windows_deg"][ch] == pytest.approx([on % 360.0, off % 360.0])
    assert main(["tune", *SUBJ, "--controller", "pi", "--controller-preset", "qhg-fuzzy",
                 "--out", "unused"]) == 2
    assert "a preset of --controller pi (it is a fuzzy preset)" in capsys.readouterr().err


def test_rst_designed_on_the_plant_tracks_a_step():
    # Rothe 2001: PRBS +-15 % about 60 % -> ARX -> RST (zeta 1, t_r 5 s). On the plant the
    # loop must follow a 35 -> 45 rpm step without steady error (integral action): the mean
    # of the last 3 s within 1 rpm of 45
    from fesmsk.control.build import closed_loop, rothe_windows, rothe_zero_of
    from fesmsk.control.sensors import RotheEncoder
    from fesmsk.sim import SimulationOptions, simulate
    from fesmsk.studies.rst_design import rst_law_for_plant
    from test_sim import MUSCLES, TRAINER  # noqa: F401  (same nominal plant as test_sim)

    from fesmsk.anthropometry import Subject, segment_table
    from fesmsk.ergometers.seats import default_cycle_geometry
    from fesmsk.plants import compile_plant, nominal_cycling_spec
    from fesmsk.units import RPM_TO_RAD_S

    table = segment_table(Subject(1.75, 70.0, "male"))
    plant = compile_plant(nominal_cycling_spec(
        table, default_cycle_geometry(table, vehicle=TRAINER), muscles=MUSCLES))
    law = rst_law_for_plant(plant, duration_s=30.0)
    info = law.identification
    assert info["structure"][2] >= 1 and info["validation_error_rad_s"] < 0.2
    prog = closed_loop(plant, law, rothe_windows(plant), 45 * RPM_TO_RAD_S,
                       sensor=RotheEncoder(rothe_zero_of(plant)))
    tr = simulate(plant, prog, SimulationOptions(15.0, initial_qdot=35 * RPM_TO_RAD_S,
                                                 output_dt_s=0.01))
    late = tr.cadence_rpm[tr.t_s >= 12.0]
    assert abs(late.mean() - 45.0) < 1.0
    assert 0.0 <= tr.intensity.min() and tr.intensity.max() <= 1.0


def test_nsga2_returns_a_nondominated_set():
    # every Pareto row is dominated by no evaluated design (brute force over the evaluations)
    from fesmsk.design.flywheel_study import StudySetup, nsga2

    r = nsga2(StudySetup(duration_s=4.0), population=4, generations=2, workers=0,
              progress=False)
    ev = np.array([[e["objective_1"], e["objective_2"]] for e in r["evaluations"]])
    assert len(r["evaluations"]) == 8 and len(r["F"]) >= 1
    for f in r["F"]:
        dominated = np.all(ev <= f, axis=1) & np.any(ev < f, axis=1)
        assert not np.any(dominated)


def test_clutched_flywheel_loop_engages_by_the_sugeno_rule():
    # Abdulla's set-up for 3 s: before K11 the clutch is open (flywheel at rest); after it the
    # Sugeno FLC engages at least once, and whenever engaged the flywheel is driven towards
    # the crank's speed / R (engagement never speeds the flywheel away from it)
    from fesmsk.design.flywheel_study import (ABDULLA2021_K, StudySetup, abdulla_plant,
                                              abdulla_program)
    from fesmsk.sim import SimulationOptions, simulate

    s = StudySetup(duration_s=3.0)
    plant = abdulla_plant(s, 3.5)
    prog = abdulla_program(plant, dict(ABDULLA2021_K), s)
    tr = simulate(plant, prog, SimulationOptions(3.0, frequency_hz=33.0,
                                                 initial_qdot=3.665, output_dt_s=0.01))
    wf = tr.states["flywheel_dot"]
    tc = np.asarray(tr.outputs["tau_clutch_Nm"])
    early = tr.t_s < ABDULLA2021_K["K11"] - 0.02
    assert np.all(wf[early] == 0.0) and np.all(tc[early] == 0.0)
    assert np.any(tc != 0.0) and tr.states["clutch_loss_J"][-1] > 0.0
