"""Periodic rowing-stroke OCP (fesmsk.ocp.predictive.rowing) and `fesmsk optimise --ergometer
rowing`.

Formulation: the grid from the stroke rate, the seat reference's travel and period
(analytic), the periodic pairs (every non-work state), the guess from the forward
simulation, and the tracking goal's value against its definition. Solve (nominal 1.80 m /
75 kg subject, 24 strokes/min, 0.30 m; the OCP's softened plant, docs/rowing.md): IPOPT's
success status; the period (60/24 s = 125 pulse intervals at 50 Hz, exact) and the seat
travel within TRAVEL_TOLERANCE_REL of the target; the mean activation recomputed from the
force states by the plant's activation law; and, as the independent check, the optimal
pulses and arm force replayed by fesmsk's forward simulator (RK4 event simulation, not the
OCP's Radau collocation) reproduce the seat trajectory, the travel and the period.
"""

from __future__ import annotations

import csv
import json
import math

import casadi as ca
import numpy as np
import pytest

from fesmsk.anthropometry import Subject
from fesmsk.errors import InputError
from fesmsk.ocp.predictive import goals as G
from fesmsk.cli import main
from fesmsk.io.opensim import read_mot
from fesmsk.ocp.ipopt import SUCCESS_STATUSES
from fesmsk.ocp.predictive.rowing import MUSCLE_GROUPS, TRAVEL_TOLERANCE_REL, WORK
from fesmsk.studies.rowing_stroke import (build_stroke_problem, replay_stroke, seat_reference,
                                          solve_stroke, stroke_ocp_plant)
from fesmsk.studies.rowing import rowing_plant


@pytest.fixture(scope="module")
def plant():
    return rowing_plant(Subject(1.80, 75.0, "male"))


def test_seat_reference_has_the_travel_and_period():
    t = np.linspace(0.0, 3.0, 301)
    r = seat_reference(t, 3.0, 0.44, 0.30)
    assert abs(r.max() - r.min() - 0.30) < 1e-12 and abs(r[0] - r[-1]) < 1e-12
    assert abs(r[150] - 0.74) < 1e-12                      # half a period: s_0 + X


def test_stroke_formulation(plant):
    f = build_stroke_problem(plant, 20.0, 0.30)
    assert f.n_intervals == 150 and abs(f.duration_s - 3.0) < 1e-12      # 60/20 s at 50 Hz
    per = f.goal("periodicity")
    assert {a for a, _, _ in per.pairs} == set(plant.state_names) - set(WORK)
    assert f.x_guess.shape == (151, plant.nx) and f.u_guess.shape == (150, plant.np_)
    assert np.all(f.x_guess[0, [plant.state_index(w) for w in WORK]] == 0.0)
    # the guess is the third stroke of the seat-tracking simulation: close to the target
    # stroke (the analytic reference, seat_reference) and nearly periodic
    s = f.x_guess[:, plant.state_index("seat")]
    ref = np.array(f.goal("seat_tracking").reference)
    assert np.sqrt(np.mean((s - ref) ** 2)) < 0.02
    assert abs(s.max() - s.min() - 0.30) < 0.03
    assert abs(s[-1] - s[0]) < 2e-3
    with pytest.raises(InputError, match="seat_travel_m"):
        build_stroke_problem(plant, 20.0, 0.6, guess=(f.x_guess, f.u_guess))


def test_tracking_goal_value(plant):
    # J = (1/N) Σ_{k<N} ((x_k − r_k)/X)²: an offset of 0.1 X gives 0.01
    f = build_stroke_problem(plant, 30.0, 0.20)
    ref = np.array(f.goal("seat_tracking").reference)
    X = f.x_guess.T.copy()
    X[plant.state_index("seat"), :] = ref + 0.1 * 0.20
    ctx = G.GoalContext(f, ca.DM(X), ca.DM(f.u_guess.T))
    assert abs(float(f.goal("seat_tracking").cost(ctx)) - 0.01) < 1e-12
    assert math.isclose(f.meta["period_s"], 2.0)


# ------------------------------------------------------------------------ the solved stroke
SUBJECT = ["--height-m", "1.80", "--mass-kg", "75", "--sex", "male"]


@pytest.fixture(scope="module")
def stroke():
    """The nominal subject's stroke at 24 strokes/min and 0.30 m (the issue's target rate)."""
    ocp_plant = stroke_ocp_plant(Subject(1.80, 75.0, "male"))
    return ocp_plant, solve_stroke(ocp_plant, 24.0, 0.30)


def test_stroke_ocp_converges_to_the_targets(stroke):
    p, res = stroke
    f, sol, m = res.formulation, res.solution, res.metrics
    print(f"[stroke ocp] {sol.status}: {sol.iterations} it, formulation {res.formulation_s:.2f} s,"
          f" build {res.build_s:.2f} s, solve {res.solve_s:.2f} s; travel "
          f"{m['achieved']['seat_travel_m']:.4f} m, mean act. {m['mean_activation']}")
    assert sol.status in SUCCESS_STATUSES
    # period: 60/24 = 2.5 s = 125 pulse intervals of 1/50 s exactly
    assert f.n_intervals == 125 and abs(m["achieved"]["period_s"] - 2.5) < 1e-12
    # seat travel: max − min of the node seat positions, within TRAVEL_TOLERANCE_REL (5 %)
    s = sol.states["seat"]
    assert abs((s.max() - s.min()) - 0.30) <= TRAVEL_TOLERANCE_REL * 0.30
    assert m["target_met"]
    # periodic: every non-work state back to its start (constraint tolerance)
    for n in p.state_names:
        if n not in WORK:
            sc = 1.0 if n.startswith("F_") else 1e-3
            assert abs(sol.states[n][-1] - sol.states[n][0]) < 1e-6 * max(sc, 1.0), n
    # mean activation recomputed from the force states: a_m = s_FES k_m F_m / F_ref,m (the
    # plant's definition, fesmsk.plants.rowing), averaged over the N intervals and the group
    scale = dict(p.spec.muscle_scale)
    for g, bases in MUSCLE_GROUPS.items():
        a = [p.spec.fes_strength * scale.get(mm.rsplit("_", 1)[0], 1.0)
             * sol.states[f"F_{mm}"][:-1] / fr
             for mm, fr in zip(p.muscles, p.reference_force_N) if mm.rsplit("_", 1)[0] in bases]
        assert m["mean_activation"][g] == pytest.approx(float(np.mean(a)), rel=1e-9)
    # the seat stays on the rail (bounds: stops ± 5 mm)
    g = p.spec.geometry
    assert s.min() >= g.seat_min_m - 0.005 - 1e-6 and s.max() <= g.seat_max_m + 0.005 + 1e-6


def test_forward_simulator_replays_the_optimal_stroke(stroke):
    # independent check: fesmsk.sim.simulate (RK4 ≤ 0.5 ms between pulses, exact calcium from
    # zero, the widths p(ρ) and arm force of the optimum, repeated for two strokes) from x(0)
    p, res = stroke
    f, sol = res.formulation, res.solution
    N, T = f.n_intervals, f.duration_s
    tr = replay_stroke(p, f, sol, strokes=2)
    assert tr.t_s.size == 2 * N + 1
    seat = tr.states["seat"]
    dev1 = np.max(np.abs(seat[:N + 1] - sol.states["seat"]))
    dev2 = np.max(np.abs(seat[N:] - sol.states["seat"]))
    print(f"[stroke replay] max |Δseat| stroke 1 {1e3 * dev1:.2f} mm, "
          f"stroke 2 {1e3 * dev2:.2f} mm")
    # the Radau 3 discretisation error of 20 ms intervals plus the calcium's start from zero
    assert dev1 < 2e-3 and dev2 < 5e-3
    # the replay's own stroke: travel within 5 % of the target in both strokes, and the
    # finish (seat maximum) recurs after one period (± 2 pulse intervals)
    for k in range(2):
        sk = seat[k * N:(k + 1) * N + 1]
        assert abs(sk.max() - sk.min() - 0.30) <= TRAVEL_TOLERANCE_REL * 0.30
    i1, i2 = int(np.argmax(seat[:N])), N + int(np.argmax(seat[N:2 * N]))
    assert abs((tr.t_s[i2] - tr.t_s[i1]) - T) <= 2 * f.interval_s


def test_optimise_rowing_cli(tmp_path, capsys):
    out = tmp_path / "stroke"
    rc = main(["optimise", "--ergometer", "rowing", *SUBJECT, "--stroke-rate-spm", "24",
               "--seat-travel-m", "0.30", "--duration-s", "5", "--no-progress", "--out",
               str(out)])
    assert rc == 0
    for name in ("trajectory.csv", "summary.json", "motion.mot", "optimal.png"):
        assert (out / name).stat().st_size > 0
    summ = json.loads((out / "summary.json").read_text())
    assert summ["ipopt_status"] in SUCCESS_STATUSES
    tg = summ["targets"]
    assert tg["target_met"] and tg["stroke_rate_spm"] == 24.0
    assert abs(tg["seat_travel_m_achieved"] - 0.30) <= TRAVEL_TOLERANCE_REL * 0.30
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.DictReader(fh))
    t = np.array([float(r["time_s"]) for r in rows])
    assert abs(t[-1] - 5.0) < 1e-9 and len(rows) == 251          # 5 s at 50 Hz, 2 strokes
    seat = np.array([float(r["seat_m"]) for r in rows])
    assert abs(seat[125] - seat[0]) < 1e-6 and abs(seat[250] - seat[0]) < 1e-6   # periodic
    header, mot = read_mot(out / "motion.mot")
    assert header["nRows"] == "251" and "knee_angle_r" in mot and "seatToBase" in mot


def test_optimise_rowing_failed_solve_exits_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "failed"
    rc = main(["optimise", "--ergometer", "rowing", *SUBJECT, "--duration-s", "2.5",
               "--max-iter", "3", "--no-progress", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and "Maximum_Iterations_Exceeded" in err
    assert not out.exists()


def test_stroke_with_fatigue_balances_fatigue_and_recovery():
    """With Ramos 2017's fatigue states (eq. 4.2) the stroke is periodic in f too, so over one
    stroke ∫ (1 − f) u / T_f dt = ∫ f / T_r dt (u = A/A_ref held per pulse interval; f
    integrated by the trapezoid rule on the nodes): a conservation law of the optimum."""
    from fesmsk.muscles.activation.fatigue import RAMOS2017

    p = stroke_ocp_plant(Subject(1.80, 75.0, "male"), fatigue=RAMOS2017)
    res = solve_stroke(p, 24.0, 0.30)
    sol, f, m = res.solution, res.formulation, res.metrics
    assert sol.status in SUCCESS_STATUSES and m["target_met"]
    assert "fatigue_vasti_r" in sol.cost_terms
    N, h = f.n_intervals, f.interval_s
    nm = len(p.muscles)
    A = np.array(p.input.map(N)(sol.X[:N].T, sol.U.T))[:nm]
    for i, mu in enumerate(p.muscles):
        fz = sol.states[f"fatigue_{mu}"]
        assert abs(fz[-1] - fz[0]) < 1e-6                       # periodic
        u = A[i] / p.input_scale[i]
        gain = np.sum(u * h * (1.0 - 0.5 * (fz[:-1] + fz[1:]))) / RAMOS2017.t_fatigue_s
        loss = np.sum(h * 0.5 * (fz[:-1] + fz[1:])) / RAMOS2017.t_recovery_s
        assert gain == pytest.approx(loss, rel=2e-3, abs=1e-7), mu
    assert m["mean_fatigue"]["hamstrings"] > m["mean_fatigue"]["quadriceps"] >= 0.0


def test_fatigue_flags_write_fatigue_columns(tmp_path):
    from fesmsk.studies.rowing import rowing_columns, rowing_program, run_rowing
    from fesmsk.muscles.activation.fatigue import RAMOS2017

    p = rowing_plant(Subject(1.80, 75.0, "male"), fatigue=RAMOS2017)
    prog = rowing_program(p, "constant", activation=0.5)
    cols = rowing_columns(run_rowing(p, prog, 1.0), prog)
    f = cols["vasti_r_fatigue"]
    assert f[0] == 0.0 and f.max() > 0.0 and np.all((f >= 0.0) & (f < 1.0))   # from rest
