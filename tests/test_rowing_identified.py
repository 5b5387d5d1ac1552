"""Identified subjects on the rowing plant (fesmsk.plants.identified_rowing_spec, `--params`).

The identification of S001 of the shipped example data (the session's ``identified`` fixture,
fesmsk identify's task) drives the rowing plant through its own knee-torque map. Checks:

- the muscles' seat force equals Σ_m J_knee,m(s) s_m r_m F_m A_TV(s_m J_knee ṡ), recomputed
  here from params.json's numbers (sign from the group, r and ω1, ω2 as identified) and
  J_knee = ∂θ_knee/∂s by central finite differences of the plant's joint angles;
- the force scale a(θ) of each pulse is the identified polynomial at the pulse's knee angle
  (held at the ends of the identified range), evaluated here with numpy's polyval;
- `fesmsk simulate --ergometer rowing --params` writes its files and records the actuation;
- the seat of this subject, unstimulated, slides to the back stop (Silder passive moments and
  the 1° rail), a physical property the docs use to explain why its Recovery stalls.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from fesmsk.cli import main
from fesmsk.plants.identified import identified_subject, load_identification
from fesmsk.studies.rowing import rowing_plant, rowing_program, run_rowing

KNEE_SIGN = {"quadriceps": -1.0, "hamstrings": +1.0}     # knee extensor / flexor


@pytest.fixture(scope="module")
def ident(identified):
    return load_identification(identified[1])


@pytest.fixture(scope="module")
def plant(ident):
    return rowing_plant(identified_subject(ident)[0], params=ident)


def _tv(w, w1, w2):
    # Anderson 2007 eq. 9 in its resolved reading (0.75 at ω1, 0.5 at ω2), concentric range
    return (2 * w1 * w2 + w * (w2 - 3 * w1)) / (2 * w1 * w2 + w * (2 * w2 - 4 * w1))


def test_identified_rowing_plant_is_the_identified_torque_map(plant, ident):
    assert plant.spec.actuation == "knee_torque" and plant.muscle_layer is None
    assert set(plant.channels.values()) == {"quadriceps", "hamstrings"}
    assert plant.spec.muscle_scale == ()           # Ramos's F_max factors do not apply
    nm = len(plant.muscles)
    ang = plant.functions["joint_angles"]
    names = list(plant.joint_names)
    rng = np.random.default_rng(7)
    g = plant.spec.geometry
    for _ in range(5):
        x = np.array(plant.rest_state, float)
        s = rng.uniform(g.seat_min_m + 0.02, g.seat_max_m - 0.02)
        sd = rng.uniform(0.0, 0.4)       # the Drive (seat moving back)
        F = rng.uniform(20.0, 400.0, nm)
        x[plant.state_index("seat")], x[plant.state_index("seat_dot")] = s, sd
        for i, m in enumerate(plant.muscles):
            x[plant.state_index(f"F_{m}")] = F[i]
        u = np.zeros(plant.nu)
        d = np.zeros(plant.n_data)
        out = dict(zip(plant.output_names, plant.outputs(x, u, d, 0.01)))
        f_m = np.array(out["seat_force_per_muscle_N"]).ravel()
        for i, m in enumerate(plant.muscles):
            group, side = m.rsplit("_", 1)
            rec = ident["muscles"][group]
            k = names.index(f"knee_flexion_{side}")
            h = 1e-6
            jk = (float(ang(s + h)[k]) - float(ang(s - h)[k])) / (2 * h)
            tau = KNEE_SIGN[group] * rec["fixed"]["knee_moment_arm_m"] * F[i]
            an = rec.get("anderson") or {}
            if "omega1_rad_per_s" in an:           # the quadriceps (isokinetic trials)
                w = KNEE_SIGN[group] * jk * sd
                assert w >= 0.0                    # ṡ >= 0 extends the knee: concentric
                tau *= _tv(w, an["omega1_rad_per_s"]["estimate"],
                           an["omega2_rad_per_s"]["estimate"])
            assert f_m[i] == pytest.approx(jk * tau, rel=1e-5, abs=1e-6)


def test_identified_force_scale_is_the_identified_polynomial(plant, ident):
    inp = plant.functions["input"]
    names = list(plant.joint_names)
    g = plant.spec.geometry
    for s in np.linspace(g.seat_min_m, g.seat_max_m, 4):
        x = np.array(plant.rest_state, float)
        x[plant.state_index("seat")] = s
        q = np.array(plant.functions["joint_angles"](s)).ravel()
        p = np.r_[np.full(len(plant.muscles), 0.5), 0.0]
        A = np.array(inp(x, p)).ravel()
        for i, m in enumerate(plant.muscles):
            group, side = m.rsplit("_", 1)
            at = ident["muscles"][group]["a_theta"]
            knee = np.clip(q[names.index(f"knee_flexion_{side}")],
                           np.radians(min(at["knee_deg"])), np.radians(max(at["knee_deg"])))
            a = np.polyval(at["poly_N_per_s"][::-1], knee)
            assert A[i] == pytest.approx(a * 0.5, rel=1e-9)


def test_unstimulated_identified_seat_slides_to_the_back_stop(plant):
    class Off:
        name, ts_s = "off", 0.02

        def reset(self):
            pass

        def update(self, m):
            return 0.0, 0.0

        def describe(self):
            return {}

    from fesmsk.control.rowing_loop import RowingClosedLoop
    from fesmsk.control.rowing_stroke import thresholds_of_plant
    from fesmsk.control.stimulator import DingLinearStimulator

    prog = RowingClosedLoop(plant, Off(), DingLinearStimulator(), thresholds_of_plant(plant))
    traj = run_rowing(plant, prog, 5.0)
    s = traj.states["seat"]
    assert s[-1] > plant.spec.geometry.seat_max_m - 0.01 and s[-1] > s[0] + 0.3


def test_simulate_rowing_with_params(identified, tmp_path):
    out = tmp_path / "row_id"
    rc = main(["simulate", "--ergometer", "rowing", "--params", str(identified[1]),
               "--controller", "constant", "--activation", "0.75", "--duration-s", "3",
               "--no-progress", "--out", str(out)])
    assert rc == 0
    summ = json.loads((out / "summary.json").read_text())
    assert summ["subject"]["actuation"] == "knee_torque"
    assert summ["subject"]["muscles"] == ["quadriceps_r", "quadriceps_l", "hamstrings_r",
                                          "hamstrings_l"]
    assert summ["subject"]["height_m"] == pytest.approx(1.8983)
    m = summ["metrics"]
    assert m["nonzero_mean_activation"]["quadriceps"] == pytest.approx(0.75)
    assert m["strokes"] >= 1 and m["seat_travel_m"] > 0.2       # the first Drive happens
    for f in ("trajectory.csv", "motion.mot", "simulation.png"):
        assert (out / f).stat().st_size > 0


def test_identified_rowing_program_runs_the_same_controllers(plant):
    prog = rowing_program(plant, "pd")
    traj = run_rowing(plant, prog, 1.0)
    assert np.all(np.isfinite(traj.states["seat"]))
