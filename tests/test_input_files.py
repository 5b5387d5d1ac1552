"""Files are checked with the ranges the flags use, by the same tables (issue "No data lost",
item 5): a subject.json of a 0.5 m person, a subjects YAML with height_cm 50, without sex or
without a muscle group are refused with one line naming the file and the field. The
expected ranges are fesmsk.anthropometry's HEIGHT_RANGE_M / MASS_RANGE_KG (the flags' own)."""

from __future__ import annotations

import json
import shutil

import pytest
import yaml

from fesmsk._paths import model_file
from fesmsk.anthropometry import HEIGHT_RANGE_M
from fesmsk.cli import main


def _one_line_error(capsys, needle):
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err
    return err[0]


@pytest.mark.parametrize("command", [["data", "validate"], ["identify", "--workers", "0"]])
def test_subject_json_height_out_of_range(tmp_path, capsys, command):
    d = tmp_path / "S001"
    shutil.copytree(model_file("example_data", "S001"), d)
    meta = json.loads((d / "subject.json").read_text())
    meta["height_m"] = 0.5
    (d / "subject.json").write_text(json.dumps(meta))
    argv = [*command[:1], *command[1:2], str(d)] if command[0] == "data" else \
        ["identify", str(d), "--out", str(tmp_path / "o"), "--workers", "0", "--no-progress"]
    rc = main(argv)
    if command[0] == "data":
        assert rc == 2
        msg = _one_line_error(capsys, "height_m")
        assert f"{HEIGHT_RANGE_M[0]:g}" in msg
    else:        # a batch keeps going: the subject fails with the reason, nothing identified
        assert rc == 1
        rows = (tmp_path / "o" / "summary.csv").read_text()
        assert "failed" in rows and "height_m" in rows
        assert not (tmp_path / "o" / "S001" / "params.json").exists()


def _subjects_file(tmp_path, edit):
    doc = yaml.safe_load(model_file("subjects", "jafari2022.yaml").read_text())
    edit(doc["subjects"]["S1"])
    p = tmp_path / "cfg" / "subjects.yaml"
    p.parent.mkdir(exist_ok=True)
    p.write_text(yaml.safe_dump(doc))
    return p


@pytest.mark.parametrize("edit,needle", [
    (lambda r: r.update(height_cm=50), "height_cm"),
    (lambda r: r.pop("sex"), "sex"),
    (lambda r: r["muscles"].pop("hams"), "muscles"),
    (lambda r: r.update(sex="m"), "sex"),
])
def test_seat_subjects_file_checked(tmp_path, capsys, edit, needle):
    p = _subjects_file(tmp_path, edit)
    assert main(["seat-study", "--subjects", str(p), "--out", str(tmp_path / "o"),
                 "--quiet"]) == 2
    msg = _one_line_error(capsys, needle)
    assert "S1" in msg
    assert not (tmp_path / "o").exists()


def test_near_duplicate_subjects_flagged(tmp_path):
    """A subject whose recording is another's plus noise (sigma 0.02 N m) is flagged; the
    shipped S001 and S002 are different subjects and are not (issue item 7)."""
    import numpy as np

    from fesmsk.ocp.identification.batch import near_duplicates
    for s in ("S001", "S002"):
        shutil.copytree(model_file("example_data", s), tmp_path / s)
    shutil.copytree(model_file("example_data", "S001"), tmp_path / "S009")
    lines = (tmp_path / "S009" / "torque.csv").read_text().splitlines()
    rng = np.random.default_rng(0)
    out = [lines[0]]
    for ln in lines[1:]:
        trial, t, y = ln.split(",")
        out.append(f"{trial},{t},{float(y) + rng.normal(0, 0.02):.6f}")
    (tmp_path / "S009" / "torque.csv").write_text("\n".join(out) + "\n")
    dup = near_duplicates([tmp_path / s for s in ("S001", "S002", "S009")])
    assert dup == {"S001": ["S009"], "S009": ["S001"]}


def test_view_html_over_a_writable_file(tmp_path, capsys):
    """An existing writable (mode 0644, no x bit) --html file is replaced, not called
    read-only (issue item 7); a 0444 file is refused naming the flag."""
    import os
    model = tmp_path / "m"
    assert main(["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--ergometer", "cycle", "--out", str(model)]) == 0
    html = tmp_path / "v.html"
    html.write_text("old")
    os.chmod(html, 0o644)
    assert main(["view", str(model), "--html", str(html)]) == 0
    assert html.read_text() != "old"
    os.chmod(html, 0o444)
    capsys.readouterr()
    assert main(["view", str(model), "--html", str(html)]) == 2   # the bits decide, as root too
    _one_line_error(capsys, "--html")
