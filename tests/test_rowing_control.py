"""Rowing controllers (Ramos 2017 ch. 6) and the `fesmsk simulate --ergometer rowing` command.

Independent references: Ramos 2017 eq. 6.1–6.2 evaluated in his own seat coordinate (catch
0.29 m, handle pull −0.07 m); Ding 2007 eq. 4 (fesmsk.muscles.activation.ding2007
.pulse_amplitude) for the Ding-linear stimulator; the printed Fig. 6.5 numbers (Ramos 2017
sec. 6.2.1: max velocity grows with activation, 23.86 strokes/min at 0.75); the .mot read
back with fesmsk.io.opensim.read_mot.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fesmsk.anthropometry import Subject
from fesmsk.cli import main
from fesmsk.control.rowing_laws import ConstantRowingLaw, PDRowingLaw, RowingMeasurement
from fesmsk.control.rowing_loop import ArmPullProfile
from fesmsk.control.rowing_stroke import (CATCH, DRIVE, HANDLE_PULL, RECOVERY,
                                          StrokeStateMachine, StrokeThresholds,
                                          normalised_seat, stroke_angle_rad)
from fesmsk.control.stimulator import DingLinearStimulator
from fesmsk.errors import InputError
from fesmsk.io.opensim import read_mot
from fesmsk.muscles.activation.ding2007 import COELHO2025, pulse_amplitude
from fesmsk.sim.rowing_metrics import strokes_per_min
from fesmsk.studies.rowing import RAMOS2017_FIG65, ramos2017_constant_study

SUBJECT = ["--height-m", "1.80", "--mass-kg", "75", "--sex", "male"]


def test_stroke_angle_matches_ramos_eq_6_1_6_2():
    # Ramos's coordinate r: catch 0.29 m, handle pull −0.07 m, r decreasing in the drive,
    # v_R = dr/dt; fesmsk's s = s_c + (0.29 − r) grows in the drive, ṡ = −v_R.
    s_c, s_hp = 0.42, 0.78
    rng = np.random.default_rng(3)
    r = rng.uniform(-0.07, 0.29, 50)
    v_r = rng.uniform(-1.0, 1.0, 50)
    sn_ramos = (r + 0.07) / (0.29 + 0.07) - (0.29 - r) / (0.29 + 0.07)
    th_ramos = np.mod(np.arctan2(-v_r, sn_ramos), 2 * math.pi)
    s = s_c + (0.29 - r)
    np.testing.assert_allclose(normalised_seat(s, s_c, s_hp), sn_ramos, atol=1e-12)
    np.testing.assert_allclose(stroke_angle_rad(s, -v_r, s_c, s_hp), th_ramos, atol=1e-12)
    # Ramos: 0° at the Catch, 180° at the Handle Pull, (0, 180) in the Drive, (180, 360) back
    assert stroke_angle_rad(s_c, 0.0, s_c, s_hp) == 0.0
    assert abs(stroke_angle_rad(s_hp, 0.0, s_c, s_hp) - math.pi) < 1e-12
    assert abs(stroke_angle_rad(0.6, 0.3, s_c, s_hp) - math.pi / 2) < 1e-12
    assert abs(stroke_angle_rad(0.6, -0.3, s_c, s_hp) - 3 * math.pi / 2) < 1e-12


def test_state_machine_runs_the_four_states_in_order():
    th = StrokeThresholds(catch_seat_m=0.44, pull_start_handle_m=0.4, pull_end_handle_m=0.9,
                          catch_m=0.42, handle_pull_m=0.78, catch_hold_s=0.1)
    fsm = StrokeStateMachine(th, pull_duration_s=0.6, pace_period_s=3.0)
    seq = [(0.0, 0.42, 0.05), (0.1, 0.45, 0.1), (0.5, 0.7, 0.41), (0.7, 0.78, 0.95),
           (1.5, 0.43, 0.1), (1.7, 0.42, 0.05), (3.2, 0.42, 0.05)]
    states = [fsm.update(*x) for x in seq]
    assert states == [CATCH, DRIVE, HANDLE_PULL, RECOVERY, CATCH, CATCH, DRIVE]
    assert fsm.drive_starts_s == [0.1, 3.2]        # paced: 3 s between Drive starts
    assert strokes_per_min(fsm.drive_starts_s) == pytest.approx(60.0 / 3.1)


def _m(state, seat, v):
    return RowingMeasurement(0.0, state, 0.0, seat, v, 0.0, 0.0, 0.42, 0.78)


def test_constant_and_pd_laws():
    c = ConstantRowingLaw(0.75)
    assert c.update(_m(DRIVE, 0.5, 0.5)) == (0.75, 0.0)
    assert c.update(_m(HANDLE_PULL, 0.78, 0.0)) == (0.75, 0.0)
    assert c.update(_m(RECOVERY, 0.6, -0.5)) == (0.0, 0.75)
    assert c.update(_m(CATCH, 0.42, 0.0)) == (0.0, 0.75)
    pd = PDRowingLaw(kp_per_m=6.0, kd_s_per_m=0.6, u_max=0.75)
    # Drive far from the target at rest: quadriceps at K_p e = 6 × 0.26, clipped to 0.75
    assert pd.update(_m(DRIVE, 0.52, 0.0)) == (0.75, 0.0)
    # Drive near the target and fast: u = 6 × 0.03 − 0.6 × 1.0 < 0 -> the antagonist brakes
    uq, uh = pd.update(_m(DRIVE, 0.75, 1.0))
    assert uq == 0.0 and uh == pytest.approx(0.6 - 0.18)
    # Recovery mirrors it: hamstrings drive towards the catch
    uq, uh = pd.update(_m(RECOVERY, 0.70, 0.0))
    assert uh == pytest.approx(min(0.75, 6 * 0.28)) and uq == 0.0


def test_ding_linear_stimulator_makes_the_amplitude_linear():
    st = DingLinearStimulator()
    u = np.linspace(0.05, 1.0, 20)
    w = st.width_s(u)
    rho = np.array([float(pulse_amplitude(x, COELHO2025, a_scale=1.0)) for x in w])
    rho_max = float(pulse_amplitude(1200e-6, COELHO2025, a_scale=1.0))
    np.testing.assert_allclose(rho / rho_max, u, rtol=1e-9)      # Ding 2007 eq. 4
    np.testing.assert_allclose(st.intensity_of_width(w), u, rtol=1e-9)
    assert abs(st.width_s(1.0) - 1200e-6) < 1e-12


def test_bad_rowing_inputs_name_the_field():
    with pytest.raises(InputError, match="activation"):
        ConstantRowingLaw(1.5)
    with pytest.raises(InputError, match="arm peak_force_N"):
        ArmPullProfile(peak_force_N=-1.0)
    with pytest.raises(InputError, match="pull_end_handle_m"):
        StrokeThresholds(0.44, 0.9, 0.4, 0.42, 0.78)


def test_constant_activation_study_orders_as_ramos_fig_6_5():
    rows = ramos2017_constant_study(Subject(1.80, 75.0, "male"))
    v = [r["max_seat_velocity_m_s"] for r in rows]
    spm = [r["strokes_per_min"] for r in rows]
    for r in rows:
        print(f"\n[fig6.5] a = {r['activation']:.2f}: max velocity {r['max_seat_velocity_m_s']:.3f}"
              f" m/s, {r['strokes_per_min']:.2f} strokes/min, travel {r['seat_travel_m']:.3f} m")
    # Ramos 2017 sec. 6.2.1: velocity and stroke rate increase with the activation
    assert v[0] < v[1] < v[2] and spm[1] < spm[2]
    # 0.25 stalls at the Handle Pull in fesmsk (Ramos: "took a long time to exit"; "below 0.25
    # could not be enough"); 0.50 and 0.75 row
    assert rows[0]["strokes"] <= 2 and all(r["strokes"] >= 3 for r in rows[1:])
    # the paper's highest stroke rate (0.75): 23.86 strokes/min; fesmsk within 15 %
    assert abs(spm[2] / RAMOS2017_FIG65[0.75]["strokes_per_min"] - 1.0) < 0.15
    # seat travel per stroke: Ramos's 0.36 m between the stops, plus the stops' penetration
    assert all(0.33 < r["seat_travel_m"] < 0.40 for r in rows[1:])


def test_simulate_rowing_cli_writes_outputs(tmp_path, capsys):
    out = tmp_path / "row"
    rc = main(["simulate", "--ergometer", "rowing", *SUBJECT, "--controller", "constant",
               "--activation", "0.75", "--duration-s", "3", "--no-progress", "--out", str(out)])
    assert rc == 0
    for f in ("trajectory.csv", "summary.json", "motion.mot", "simulation.png"):
        assert (out / f).stat().st_size > 0
    m = json.loads((out / "summary.json").read_text())["metrics"]
    for k in ("strokes_per_min", "max_seat_velocity_m_s", "seat_travel_m", "handle_travel_m",
              "mean_activation", "nonzero_mean_activation", "metabolic_energy_J",
              "efficiency_pct"):
        assert k in m
    assert m["nonzero_mean_activation"]["quadriceps"] == pytest.approx(0.75)
    header, mot = read_mot(out / "motion.mot")
    for c in ("seatToBase", "knee_angle_r", "hip_flexion_l", "ankle_angle_r", "cylinderToBase"):
        assert c in mot
    assert np.all(mot["knee_angle_r"] <= 0.0)               # OpenSim: negative in flexion
    assert "strokes/min" in capsys.readouterr().out


def test_simulate_rowing_cli_rejects_bad_input(tmp_path, capsys):
    rc = main(["simulate", "--ergometer", "rowing", *SUBJECT, "--activation", "1.5",
               "--duration-s", "1", "--no-progress", "--out", str(tmp_path / "bad")])
    assert rc == 2 and "activation" in capsys.readouterr().err
    rc = main(["simulate", *SUBJECT, "--controller", "pd", "--duration-s", "1",
               "--no-progress", "--out", str(tmp_path / "bad2")])
    assert rc == 2 and "rowing controller" in capsys.readouterr().err
    # a 1.60 m rower does not fit the preset's stops: the error names the field and the remedy,
    # nothing is written
    rc = main(["simulate", "--ergometer", "rowing", "--height-m", "1.60", "--mass-kg", "60",
               "--sex", "male", "--duration-s", "1", "--no-progress",
               "--out", str(tmp_path / "short")])
    err = capsys.readouterr().err
    assert rc == 2 and "hip_to_ankle_m" in err and "--fit-stretcher" in err
    assert not (tmp_path / "short" / "summary.json").exists()


def test_fuzzy_law_is_a_pd_surface_per_phase():
    # Reference: the standard PD rule base is antisymmetric, y(x_e, x_ė) = −y(−x_e, −x_ė), and
    # y(0, 0) = 0 (Lee 1990); far from the target at rest it gives PB → the full gain.
    from fesmsk.control.fuzzy import STANDARD_PD_RULES, MamdaniPD
    from fesmsk.control.rowing_fuzzy import FuzzyRowingLaw

    flc = MamdaniPD(rules=STANDARD_PD_RULES)
    assert abs(flc.infer(0.0, 0.0)) < 1e-9
    assert abs(flc.infer(0.4, -0.7) + flc.infer(-0.4, 0.7)) < 1e-9
    law = FuzzyRowingLaw()
    uq, uh = law.update(_m(DRIVE, 0.42, 0.0))               # e = 0.36 m: x_e = 1, at rest
    assert uh == 0.0 and abs(uq - flc.infer(1.0, 0.0)) < 2e-3
    uq, uh = law.update(_m(DRIVE, 0.77, 1.0))               # 1 cm left at 1 m/s: brake
    assert uq == 0.0 and uh > 0.3
    uq, uh = law.update(_m(RECOVERY, 0.70, 0.0))            # Recovery: hamstrings pull
    assert uq == 0.0 and abs(uh - flc.infer(1.0, 0.0)) < 2e-3   # the centroid of PB: 0.66


def test_fuzzy_controller_rows_with_less_stimulation_than_constant():
    from fesmsk.studies.rowing import rowing_plant, rowing_program, run_rowing

    plant = rowing_plant(Subject(1.80, 75.0, "male"))
    m = run_rowing(plant, rowing_program(plant, "fuzzy"), 10.0).metrics
    c = run_rowing(plant, rowing_program(plant, "constant", activation=0.5), 10.0).metrics
    print(f"\n[fuzzy] {m['strokes_per_min']:.2f} strokes/min ({m['strokes']}), max velocity "
          f"{m['max_seat_velocity_m_s']:.3f} m/s, mean Q/H {m['mean_activation']}")
    # Davoodi & Andrews 2004 (Ramos sec. 3.2, 6.2.3): the FLC rows at a stimulation level no
    # higher than constant stimulation; their SCI subjects reached 0.59–0.74 m/s
    assert m["strokes"] >= 3 and m["stalls"] == 0
    assert m["strokes_per_min"] >= c["strokes_per_min"]
    assert sum(m["mean_activation"].values()) < sum(c["mean_activation"].values())


def test_attractor_gains_retuned_on_fesmsk_plant_row_without_stalls(tmp_path):
    # docs/rowing.md "Table 6.3 re-tuned": Table 6.3's ATT+OSC stalls on fesmsk's plant (1
    # stroke, 2 stalls in 10 s); the GA re-tuning (pipelines/ramos2017_rowing/retune.py,
    # FESMSK_RETUNED) rows at its 24 strokes/min target without a stall
    out = {}
    for gains in ("ramos2017", "fesmsk"):
        d = tmp_path / gains
        assert main(["simulate", "--ergometer", "rowing", *SUBJECT, "--controller", "attractor",
                     "--attractor-variant", "att_osc", "--attractor-gains", gains,
                     "--duration-s", "10", "--no-progress", "--out", str(d)]) == 0
        out[gains] = json.loads((d / "summary.json").read_text())["metrics"]
    assert out["ramos2017"]["stalls"] >= 1
    assert out["fesmsk"]["stalls"] == 0 and out["fesmsk"]["strokes"] >= 4
    assert abs(out["fesmsk"]["strokes_per_min"] - 24.0) < 0.5
