"""pipelines/control_studies: the case matrix, one run's metrics against the run's own
trajectory, and the Table 1 join with Ramos's printed values."""

import importlib.util
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location(
    "control_studies_run", ROOT / "pipelines" / "control_studies" / "run.py")
cs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cs)


def test_case_matrix_covers_heights_and_disturbances():
    cases = cs.ramos_cases()
    every = [c for c in cs.RAMOS_CONTROLLERS if c[4]]
    n = len(every) * 3 * 4 + (len(cs.RAMOS_CONTROLLERS) - len(every)) * 4
    assert len(cases) == n
    metas = {(m["controller"], m["height_m"], m["disturbance"]) for m, _ in cases}
    assert len(metas) == n                                   # no duplicate run
    assert all(r.reference.profile == "ramos2017" for _, r in cases)
    # the tables' command column builds the same spec through the CLI
    from fesmsk._commands._specs import cycling_run
    from fesmsk.cli import build_parser
    m, r = next(c for c in cases if c[0]["disturbance"] == "load")
    argv = cs.command_of(r).split()[1:]
    assert cycling_run(build_parser().parse_args([*argv, "--out", "x"])) == r


def test_table_1_joins_ramos_values_with_the_matching_runs():
    # Ramos 2017 Table 1 (Portuguese summary), 1.80 m without modifications: 0.1485 / 0.1423 /
    # 0.1795 rad/s for PI / PI+OSC / FLC
    rows = [{"controller": "QHG-PI", "height_m": 1.80, "disturbance": "none", "error": "",
             "t2_rmse_rad_s": 0.05},
            {"controller": "QHG-Fuzzy", "height_m": 1.80, "disturbance": "none",
             "error": "stalled", "t2_rmse_rad_s": None}]
    t = {(r["condition"], r["height_m"]): r for r in cs.table_1(rows)}
    r = t[("none", 1.80)]
    assert (r["PI_ramos_rad_s"], r["PI+OSC_ramos_rad_s"], r["FLC_ramos_rad_s"]) == (
        0.1485, 0.1423, 0.1795)
    assert r["PI_fesmsk_rad_s"] == 0.05
    assert r["FLC_fesmsk_rad_s"] is None and r["PI+OSC_fesmsk_rad_s"] is None
    assert len(t) == 6


def test_run_case_metrics_match_its_trace_and_failures_are_rows():
    import numpy as np

    from fesmsk.studies.specs import ControllerSpec, CyclingRun, ReferenceSpec, SubjectSpec
    run = CyclingRun(subject=SubjectSpec(height_m=1.75, mass_kg=70.0, sex="male"),
                     reference=ReferenceSpec(cadence_rpm=35.0),
                     controller=ControllerSpec(law="pi"), duration_s=4.0)
    res = cs.run_case(run)
    assert res["error"] == ""
    tr = res["_trace"]
    t, rpm = np.array(tr["t_s"]), np.array(tr["rpm"])
    assert math.isfinite(res["t1_rmse_rad_s"]) and 25.0 < np.mean(rpm[t > 2.0]) < 45.0
    # a failure inside the run is a row: a seat too far for the legs (Jafari eq. 20)
    import dataclasses

    from fesmsk.studies.specs import CycleSpec
    bad = cs.run_case(dataclasses.replace(run, ergometer=CycleSpec(seat_x_m=1.2)))
    assert "hip_to_pedal_m" in bad["error"]


def test_rothe_rows_score_each_step_on_its_last_five_seconds():
    # a trace that sits exactly on the staircase except +2 rpm during step 3's last 5 s
    import numpy as np

    t = np.arange(0.0, 80.0, 0.05)
    ref = np.repeat(cs.ROTHE_STEPS_RPM, len(t) // 8).astype(float)
    rpm = ref.copy()
    rpm[(t >= 25.0) & (t < 30.0)] += 2.0
    rows = cs.rothe_rows({"t_s": t.tolist(), "rpm": rpm.tolist(), "ref_rpm": ref.tolist()})
    assert [r["reference_rpm"] for r in rows] == list(cs.ROTHE_STEPS_RPM)
    assert rows[2]["rmse_rpm"] == pytest.approx(2.0) and rows[2]["mean_rpm"] == pytest.approx(62.0)
    assert all(r["rmse_rpm"] == pytest.approx(0.0) for i, r in enumerate(rows) if i != 2)
