"""The rowing NMPC (fesmsk.control.nmpc.rowing) against independent values.

- the prediction model (the stroke OCP's pulse interval, 1 RK4 substep per 20 ms pulse, exact
  Ding transitions, the arm force as a known control) against the event-driven simulator
  (fesmsk.sim: RK4 <= 0.5 ms, its own calcium bookkeeping): on the OCP's plant itself (the
  transcription) and on the real plant the NMPC controls (the model mismatch of the smoothed
  stops and clutch);
- ``fesmsk simulate --ergometer rowing --controller nmpc`` end to end (summary's nmpc block,
  strokes at the target rate, the arm pull predicted and delivered).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

H = 0.02                                        # the rowing stimulation period (50 Hz)


@pytest.fixture(scope="module")
def plants():
    """(real plant, OCP plant) of the nominal rower (1.80 m, 75 kg male, ramos2017_rowing)."""
    from fesmsk.anthropometry import Subject
    from fesmsk.studies.rowing import rowing_plant
    from fesmsk.studies.rowing_stroke import stroke_ocp_plant
    sub = Subject(height_m=1.80, mass_kg=75.0, sex="male")
    return rowing_plant(sub), stroke_ocp_plant(sub)


def _drive(plant, n):
    """Widths (n, muscles) and arm force (n, 1) of a drive from rest: quadriceps at
    u = 0.6, hamstrings off (the p_d0 pulse), the arm pulling 60 N from pulse 6 on."""
    from fesmsk.control.stimulator import DingLinearStimulator
    stim = DingLinearStimulator()
    u = np.array([0.6 if plant.channels[m] == "quadriceps" else 0.0 for m in plant.muscles])
    widths = np.tile(stim.width_s(u), (n, 1))
    arm = np.zeros((n, 1))
    arm[6:] = 60.0
    return widths, arm


def _simulate(plant, widths, arm):
    from fesmsk.control.stimulation import PulseInputReplay
    from fesmsk.sim import SimulationOptions, simulate
    n = widths.shape[0]
    return simulate(plant, PulseInputReplay(H * np.arange(n), widths, arm, ts_s=H),
                    SimulationOptions(duration_s=n * H, frequency_hz=1 / H, initial_q=None,
                                      initial_state=tuple(plant.rest_state), output_dt_s=H,
                                      max_step_s=5e-4))


def test_one_step_prediction_matches_the_simulator(plants):
    """12 pulses (0.24 s) of the drive of :func:`_drive` from rest at the catch, simulated;
    from each simulated state x_k (the state the EKF gives the NMPC) the model's one-step
    prediction of x_{k+1} (the OCP plant's IntervalModel, the pulse's amplitudes and the
    arm force as controls) against the simulator's x_{k+1}.

    Simulated on the OCP plant (model = plant: the transcription): seat within 1e-5 m and
    1e-3 m/s (measured 4.3e-6 m, 2.7e-4 m/s: one 20 ms RK4 step against 0.5 ms ones). On the
    real plant the NMPC controls (stiff stops, clutch slip gain 1.0 instead of the model's
    0.1): within 1 mm and 0.06 m/s (measured 0.35 mm, 0.035 m/s per pulse, the clutch taking
    up the flywheel from rest: the mismatch the EKF's seat-acceleration disturbance absorbs).
    The Ding forces to 1e-5 of their maximum on both (measured 2.8e-6: the transition is
    exact for the interval's calcium; the knee angle's g(s) moves with the seat within it)."""
    from fesmsk.control.nmpc import IntervalModel
    from fesmsk.ocp.predictive.rowing import _bounds

    real, ocp = plants
    n = 12
    widths, arm = _drive(ocp, n)
    _, _, sc = _bounds(ocp)
    model = IntervalModel(ocp, n, H, sc, codegen="off")
    rho = ocp.controls_of_widths(widths)
    iF = [ocp.state_index(f"F_{m}") for m in ocp.muscles]
    for plant, tol_s, tol_v in ((ocp, 1e-5, 1e-3), (real, 1e-3, 0.06)):
        tr = _simulate(plant, widths, arm)
        X = np.column_stack([tr.states[name] for name in ocp.state_names])
        assert X[n, 0] - X[0, 0] > 0.01 and X[n, 1] > 0.1           # the seat moved
        for k in range(n):
            xs, *_ = model.step(X[k] / sc, np.concatenate([rho[k], arm[k]]), k)
            x = xs * sc
            assert abs(x[0] - X[k + 1, 0]) < tol_s, (plant.name, k)
            assert abs(x[1] - X[k + 1, 1]) < tol_v, (plant.name, k)
            F = X[k + 1, iF]
            assert np.max(np.abs(x[iF] - F)) < 1e-5 * max(1.0, np.max(F)), (plant.name, k)


def test_cli_rowing_nmpc(tmp_path):
    """``fesmsk simulate --ergometer rowing --controller nmpc`` for 5.2 s (three Drives):
    summary.json has the nmpc block with one solve per pulse; the strokes come at the
    reference's 24 strokes/min within 3 % (two periods, the first from rest shorter: 24.49
    measured; the benchmark's 30 s run is the ± 2 % goal); no stall; the Handle Pull's arm
    force was delivered. Horizon 0.16 s (8 intervals): the suite runs CasADi's VM
    (FESMSK_CODEGEN=off), whose 0.5 s horizon takes ~25 ms per pulse, over the 20 ms budget
    (every plan would be the shifted one); 8 intervals take 7 ms (no miss measured)."""
    from fesmsk.cli import main
    out = tmp_path / "row"
    assert main(["simulate", "--ergometer", "rowing", "--controller", "nmpc", "--height-m",
                 "1.80", "--mass-kg", "75", "--sex", "male", "--duration-s", "5.2",
                 "--horizon-s", "0.16", "--out", str(out), "--no-progress"]) == 0
    s = json.loads((out / "summary.json").read_text())
    nm = s["nmpc"]
    assert set(nm) >= {"median_ms", "p95_ms", "max_ms", "mean_iterations", "budget_misses"}
    assert nm["solves"] == 261                    # one per pulse, 0 … 5.2 s at 50 Hz
    assert s["program"]["controller"]["kind"] == "nmpc"
    assert s["program"]["controller"]["n_intervals"] == 8
    m = s["metrics"]
    assert m["strokes"] >= 3 and m["stalls"] == 0
    assert m["strokes_per_min"] == pytest.approx(24.0, rel=0.03)
    assert nm["budget_misses"] < 0.25 * nm["solves"]   # mostly closed loop, even on the VM
    import csv
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert max(float(r["arm_force_N"]) for r in rows) > 100.0          # the pull happened
    assert {r["state"] for r in rows} == {"catch", "drive", "handle_pull", "recovery"}
