"""CLI: `fesmsk model build` and `fesmsk view` through fesmsk.cli.main in a tmp dir."""

import base64
import json
import re

import pytest
import umsgpack

from fesmsk.anthropometry import Subject, segment_table
from fesmsk.body import load_body
from fesmsk.cli import main

BUILD = ["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
         "--table", "winter"]


@pytest.fixture(scope="module")
def cycle_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("cycle")
    rc = main(BUILD + ["--ergometer", "cycle", "--seat-x-m", "0.62", "--seat-y-m", "0.05",
                       "--crank-length-m", "0.15", "--trunk-rad", "1.1", "--out", str(out)])
    assert rc == 0
    return out


def test_build_writes_urdf_json_png(cycle_dir):
    doc = json.loads((cycle_dir / "model.json").read_text())
    t = segment_table(Subject(1.75, 70, "male", "winter"))
    # model.json carries the table (SI, units in keys) and the ergometer geometry
    assert doc["ergometer"] == "cycle"
    assert doc["segment_table"]["thigh_m"] == pytest.approx(0.245 * 1.75)
    assert doc["segment_table"]["leg_m"] == pytest.approx(t.leg_m)
    assert doc["segment_table"]["segments"]["shank"]["mass_kg"] == pytest.approx(0.0465 * 70)
    assert doc["geometry"]["seat_x_m"] == 0.62 and doc["geometry"]["trunk_rad"] == 1.1
    body = load_body(cycle_dir / "subject.urdf")
    assert sum(i.mass for i in body.model.inertias) == pytest.approx(70.0)
    assert (cycle_dir / "stick.png").read_bytes()[:4] == b"\x89PNG"


def test_infeasible_geometry_exits_2(tmp_path, capsys):
    rc = main(BUILD + ["--ergometer", "cycle", "--seat-x-m", "1.3", "--out", str(tmp_path)])
    assert rc == 2
    err = capsys.readouterr().err
    assert "error: hip_to_pedal_m" in err and "Traceback" not in err
    assert not (tmp_path / "subject.urdf").exists()


def test_bad_subject_exits_2(tmp_path, capsys):
    rc = main(["model", "build", "--height-m", "2.5", "--mass-kg", "70", "--sex", "male",
               "--ergometer", "cycle", "--out", str(tmp_path)])
    assert rc == 2 and "height_m" in capsys.readouterr().err


def test_rowing_build_with_measured_thigh(tmp_path):
    rc = main(["model", "build", "--height-m", "1.62", "--mass-kg", "58", "--sex", "female",
               "--ergometer", "rowing", "--seat-min-m", "0.35", "--seat-max-m", "0.7",
               "--thigh-m", "0.40",
               "--out", str(tmp_path)])
    assert rc == 0
    doc = json.loads((tmp_path / "model.json").read_text())
    assert doc["segment_table"]["thigh_m"] == 0.40
    assert doc["geometry"]["seat_min_m"] == 0.35


def test_view_html_snapshot_and_animation(cycle_dir):
    from fesmsk.ergometers import build_cycle_model
    from fesmsk.studies.view_run import load_built
    html = cycle_dir / "view.html"
    assert main(["view", str(cycle_dir), "--html", str(html)]) == 0
    text = html.read_text()
    table, geometry, kind = load_built(cycle_dir)
    am = build_cycle_model(table, geometry)
    # every visual of the assembled model (body + ergometer parts) is in the snapshot
    assert text.count("base64,") >= len(am.visual_model.geometryObjects)
    anim = cycle_dir / "anim.html"
    assert main(["view", str(cycle_dir), "--html", str(anim), "--animate", "--frames", "6"]) == 0
    kinds = lambda t: [umsgpack.unpackb(base64.b64decode(b))["type"] for b in
                       re.findall(r"octet-binary;base64,([A-Za-z0-9+/=]+)", t)]
    assert "set_animation" not in kinds(text)
    assert kinds(anim.read_text()).count("set_animation") == 1


def test_view_serves_on_loopback(cycle_dir, capsys):
    assert main(["view", str(cycle_dir), "--seconds", "0"]) == 0
    assert "http://127.0.0.1:" in capsys.readouterr().out


def test_view_missing_dir_exits_2(tmp_path):
    assert main(["view", str(tmp_path)]) == 2
