"""One rule for every command: ``--out`` (and ``view --html``) may not be an input, lie inside
an input folder, or contain an input; ``/``, the home folder and non-empty folders that hold no
fesmsk result are refused (issue "No data lost", item 1).

Each case runs the real command line in process and compares the input's bytes (SHA-256 of
every file under it) before and after: the expected value is the input itself, computed before
the command ran. ``fesmsk identify D --out D`` used to exit 0 and delete every subject's data.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest

from fesmsk._paths import model_file
from fesmsk.cli import main


def tree_digest(path: Path) -> dict:
    path = Path(path)
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    return {str(p.relative_to(path.parent)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in files}


def run_refused(capsys, argv, field: str, inputs) -> str:
    before = {str(p): tree_digest(p) for p in inputs}
    rc = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2, (argv, err)
    assert len(err) == 1 and err[0].startswith("error: ") and field in err[0], err
    assert {str(p): tree_digest(p) for p in inputs} == before, "an input changed"
    return err[0]


@pytest.fixture()
def data(tmp_path) -> Path:
    """A copy of the shipped example data (three subject folders)."""
    d = tmp_path / "D"
    shutil.copytree(model_file("example_data"), d)
    return d


def test_identify_out_is_input(capsys, data):
    msg = run_refused(capsys, ["identify", str(data), "--out", str(data), "--workers", "0"],
                      "--out", [data])
    assert "is the input" in msg


def test_identify_out_inside_input(capsys, data):
    run_refused(capsys, ["identify", str(data), "--out", str(data / "S001" / "ident"),
                         "--workers", "0"], "--out", [data])
    assert not (data / "S001" / "ident").exists()


def test_identify_out_contains_input(capsys, data):
    msg = run_refused(capsys, ["identify", str(data / "S002"), "--out", str(data),
                               "--workers", "0"], "--out", [data])
    assert "contains the input" in msg


def test_identify_out_root_and_home(capsys, data):
    root_before = sorted(os.listdir("/"))
    run_refused(capsys, ["identify", str(data), "--out", "/", "--workers", "0"], "--out", [data])
    assert sorted(os.listdir("/")) == root_before
    run_refused(capsys, ["identify", str(data), "--out", str(Path.home()), "--workers", "0"],
                "--out", [data])


def test_identify_out_foreign_folder(capsys, data, tmp_path):
    user = tmp_path / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("keep me")
    msg = run_refused(capsys, ["identify", str(data), "--out", str(user), "--workers", "0"],
                      "--out", [data, user])
    assert "notes.txt" in msg


def test_identify_subject_folder_never_replaced(data, tmp_path):
    """Library path too: identify_one refuses an OUT/<subject> that is not an identify result
    (before, it replaced it by params.json + manifest)."""
    from fesmsk.errors import InputError
    from fesmsk.ocp.identification.batch import identify_one

    out = tmp_path / "out"
    (out / "S001").mkdir(parents=True)
    (out / "S001" / "torque.csv").write_text("user data")
    before = tree_digest(out)
    with pytest.raises(InputError, match="no fesmsk result"):
        identify_one(str(data / "S001"), str(out), plot=False)
    assert tree_digest(out) == before


def test_data_star_skips_own_manifest(tmp_path):
    """``fesmsk identify DATA/*`` on a `data synth` folder: its manifest is not a subject."""
    from fesmsk.io.isometric import find_subjects
    from fesmsk.io.outset import MANIFEST_NAME

    d = tmp_path / "D"
    shutil.copytree(model_file("example_data"), d)
    (d / MANIFEST_NAME).write_text("{}")
    found = find_subjects(sorted(str(p) for p in d.iterdir()))
    assert [p.name for p in found] == ["S001", "S002", "S003"]


@pytest.fixture()
def params_dir(tmp_path) -> Path:
    """A folder holding a params.json-named input (its content is never read: the output is
    refused first)."""
    d = tmp_path / "ident" / "S001"
    d.mkdir(parents=True)
    (d / "params.json").write_text('{"format": "fesmsk-params"}')
    (d / "fit.png").write_bytes(b"\x89PNG")
    return d


@pytest.mark.parametrize("command", [
    ["simulate", "--duration-s", "1"],
    ["optimise", "--duration-s", "1"],
    ["seat-study"],
    ["simulate", "--ergometer", "rowing", "--duration-s", "1"],
])
def test_params_folder_as_out(capsys, params_dir, command):
    p = params_dir / "params.json"
    run_refused(capsys, [*command, "--params", str(p), "--out", str(params_dir)], "--out",
                [params_dir])
    run_refused(capsys, [*command, "--params", str(p), "--out", str(params_dir.parent)],
                "--out", [params_dir])
    run_refused(capsys, [*command, "--params", str(p), "--out", str(p)], "--out", [params_dir])


def test_gains_folder_as_out(capsys, tmp_path):
    g = tmp_path / "tune" / "best.yaml"
    g.parent.mkdir()
    g.write_text("kp: 0.3\n")
    run_refused(capsys, ["simulate", "--height-m", "1.8", "--mass-kg", "75", "--sex", "male",
                         "--gains", str(g), "--out", str(g.parent)], "--out", [g.parent])


def test_seat_subjects_file_folder_as_out(capsys, tmp_path):
    y = tmp_path / "cfg" / "subjects.yaml"
    y.parent.mkdir()
    shutil.copy(model_file("subjects", "jafari2022.yaml"), y)
    run_refused(capsys, ["seat-study", "--subjects", str(y), "--out", str(y.parent)], "--out",
                [y.parent])


def test_muscle_simulate_out_is_pulse_file(capsys, tmp_path):
    f = tmp_path / "pw.csv"
    f.write_text("time_s,pulse_width_us\n0,300\n")
    run_refused(capsys, ["muscle", "simulate", "--model", "ding2007", "--frequency-hz", "33",
                         "--duration-s", "0.2", "--pulse-width-file", str(f), "--out", str(f)],
                "--out", [f])


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("built") / "subject"
    assert main(["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--ergometer", "cycle", "--out", str(out)]) == 0
    return out


def test_view_html_over_result_file(capsys, built):
    victim = next(p for p in sorted(built.iterdir()) if p.suffix in (".urdf", ".json"))
    run_refused(capsys, ["view", str(built), "--html", str(victim)], "--html", [built])


def test_view_html_beside_result_allowed(capsys, built):
    """A new file beside a result (README: view.html in the model folder) replaces nothing."""
    before = tree_digest(built)
    assert main(["view", str(built), "--html", str(built / "snap.html")]) == 0
    after = tree_digest(built)
    assert (built / "snap.html").is_file()
    after.pop(f"{built.name}/snap.html")
    after.pop(f"{built.name}/snap.spec.json")       # the view's spec, beside its file
    assert after == before


@pytest.mark.parametrize("command", [
    ["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
     "--ergometer", "cycle"],
    ["data", "synth", "--subjects", "1", "--seed", "1"],
])
def test_root_and_home_refused(capsys, command):
    root_before = sorted(os.listdir("/"))
    for target in ("/", str(Path.home())):
        rc = main([*command, "--out", target])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1 and "--out" in err[0], err
    assert sorted(os.listdir("/")) == root_before
