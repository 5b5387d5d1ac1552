"""`fesmsk muscle moment-arms` CSV grid and `plot_moment_arms` PNGs."""

import csv

import numpy as np
import pytest

from fesmsk.cli import main


def test_moment_arms_csv_grid_and_values(tmp_path):
    out = tmp_path / "ma.csv"
    assert main(["muscle", "moment-arms", "--height-m", "1.80", "--mass-kg", "75", "--sex",
                 "male", "--out", str(out)]) == 0
    rows = list(csv.DictReader(open(out)))
    assert list(rows[0]) == ["muscle", "hip_deg", "knee_deg", "mtu_length_m",
                             "moment_arm_hip_m", "moment_arm_knee_m"]
    # 12 hip values (-10..100) x 13 knee values (0..120) per muscle, 9 right-leg muscles
    assert len(rows) == 9 * 12 * 13
    assert {int(r["hip_deg"]) for r in rows} == set(range(-10, 101, 10))
    # Same value as the library at hip 30, knee 60 (the CSV is only a view of MuscleGeometry)
    from fesmsk.anthropometry import Subject, segment_table
    from fesmsk.body import build_urdf, load_body
    from fesmsk.muscles.geometry import MuscleGeometry
    g = MuscleGeometry(load_body(build_urdf(segment_table(Subject(1.80, 75.0, "male")))),
                       muscles=["vasti_r"])
    r = g.moment_arms(g.q_from_angles("r", np.radians(30), np.radians(60)))[0, 0, 1]
    row = next(x for x in rows if x["muscle"] == "vasti_r" and x["hip_deg"] == "30"
               and x["knee_deg"] == "60")
    assert float(row["moment_arm_knee_m"]) == pytest.approx(r, rel=1e-8)
    assert float(row["moment_arm_hip_m"]) == pytest.approx(0.0, abs=1e-12)   # uniarticular


def test_bad_subject_is_an_input_error(tmp_path, capsys):
    rc = main(["muscle", "moment-arms", "--height-m", "9", "--mass-kg", "75", "--sex", "male",
               "--out", str(tmp_path / "x.csv")])
    assert rc == 2 and "height" in capsys.readouterr().err


def test_plot_moment_arms_writes_pngs(tmp_path):
    from fesmsk.viz.muscle_plots import plot_moment_arms
    paths = plot_moment_arms(tmp_path)
    assert [p.name for p in paths] == ["moment_arms_knee.png", "moment_arms_hip.png",
                                       "crank_torque_per_muscle.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
