"""Output sets (fesmsk.io.outset) and the output-folder lock (fesmsk.io.lock).

Independent expectations: what is on disk after each scenario follows from the scenario
alone (a success replaces the folder, a failure or a SIGKILL leaves the old files with their
old bytes and a STALE.json, a second run on a locked folder is refused); nothing is read back
from the code under test except the file contents it wrote.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import textwrap

import pytest

from fesmsk.cli import main
from fesmsk.errors import InputError, SolverError
from fesmsk.io.outset import MANIFEST_NAME, STALE_NAME, OutputSet, stale_reason


def _files(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


def _write_set(path, files, command="test"):
    outs = OutputSet(path, command).begin()
    for name, data in files.items():
        (outs.tmp / name).write_bytes(data)
    return outs.commit()


def test_commit_replaces_the_folder_as_a_unit_with_a_manifest(tmp_path):
    out = tmp_path / "res"
    _write_set(out, {"a.csv": b"1\n", "b.csv": b"2\n"})
    _write_set(out, {"a.csv": b"3\n", "c.png": b"x"})
    assert set(_files(out)) == {"a.csv", "c.png", MANIFEST_NAME}   # b.csv from run 1 is gone
    man = json.loads((out / MANIFEST_NAME).read_text())
    assert set(man["files"]) == {"a.csv", "c.png"}
    assert man["files"]["a.csv"]["bytes"] == 2
    import hashlib
    assert man["files"]["a.csv"]["sha256"] == hashlib.sha256(b"3\n").hexdigest()
    assert [p.name for p in tmp_path.iterdir()] == ["res"]          # no debris, no lock file


def test_failure_keeps_old_results_marked_stale(tmp_path):
    out = tmp_path / "res"
    _write_set(out, {"a.csv": b"old\n"})
    with pytest.raises(RuntimeError):
        with OutputSet(out, "test") as outs:
            (outs.tmp / "a.csv").write_bytes(b"new\n")
            raise RuntimeError("solver exploded")
    assert (out / "a.csv").read_bytes() == b"old\n"
    assert "solver exploded" in stale_reason(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]
    _write_set(out, {"a.csv": b"newer\n"})                           # success clears it
    assert stale_reason(out) is None and not (out / STALE_NAME).exists()


def test_sigkill_while_writing_leaves_old_files_unmixed_and_marked(tmp_path):
    out = tmp_path / "res"
    _write_set(out, {"controls.csv": b"old c\n", "summary.json": b"{}\n"})
    code = textwrap.dedent(f"""
        import os, signal
        from fesmsk.io.outset import OutputSet
        s = OutputSet({str(out)!r}, "optimise").begin()
        (s.tmp / "controls.csv").write_bytes(b"new c\\n")
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    rc = subprocess.run([sys.executable, "-c", code]).returncode
    assert rc == -signal.SIGKILL
    assert _files(out)["controls.csv"] == b"old c\n"                 # never the new one
    assert "has not finished" in stale_reason(out)
    assert any(".res.partial-" in p.name for p in tmp_path.iterdir())
    _write_set(out, {"controls.csv": b"new c\n"})                    # next run cleans up
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]
    assert stale_reason(out) is None


def test_refuses_a_user_folder_and_a_locked_one(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("precious")
    with pytest.raises(InputError, match="holds no fesmsk result"):
        OutputSet(mine, "optimise")
    first = OutputSet(tmp_path / "res", "optimise").begin()
    with pytest.raises(InputError, match=r"in use by another fesmsk run \(pid " + str(os.getpid())):
        OutputSet(tmp_path / "res", "simulate").begin()
    first.abort("test")
    OutputSet(tmp_path / "res", "simulate").begin().commit()       # free again


def test_failed_optimise_keeps_the_earlier_result_and_marks_it(tmp_path, monkeypatch, capsys):
    """The CLI path: the output set is begun before the solve, a SolverError aborts it."""
    import fesmsk.studies.predictive as pred

    out = tmp_path / "optimal"
    _write_set(out, {"controls.csv": b"earlier\n", "summary.json": b"{}\n"}, "optimise")

    def failing_plant(*_a, **_k):
        raise SolverError("optimise failed", status="Infeasible_Problem_Detected")

    monkeypatch.setattr(pred, "optimise_cycling", failing_plant)   # the solve fails
    rc = main(["optimise", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
               "--duration-s", "1", "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Infeasible_Problem_Detected" in err[0]
    assert (out / "controls.csv").read_bytes() == b"earlier\n"
    assert "Infeasible_Problem_Detected" in stale_reason(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["optimal"]


def test_model_build_twice_and_view_warns_on_stale(tmp_path, capsys):
    out = tmp_path / "subject"
    args = ["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
            "--ergometer", "cycle", "--out", str(out)]
    assert main(args) == 0
    first = json.loads((out / MANIFEST_NAME).read_text())
    assert set(first["files"]) == {"subject.urdf", "model.json", "stick.png", "spec.json"}
    assert main(args) == 0                                            # replaces its own set
    (out / STALE_NAME).write_text(json.dumps({"reason": "a later run failed"}))
    assert main(["view", str(out), "--html", str(tmp_path / "v.html")]) == 0
    assert "marked stale: a later run failed" in capsys.readouterr().err


SUBJ = ["--height-m", "1.75", "--mass-kg", "70", "--sex", "male"]


def _interrupt(*_a, **_k):
    raise KeyboardInterrupt


def test_simulate_writes_its_set_and_ctrl_c_keeps_the_earlier_one(tmp_path, monkeypatch, capsys):
    """main's closed-loop simulate (controller, sensor, reference in the summary) as a unit."""
    import fesmsk.sim

    out = tmp_path / "sim"
    args = ["simulate", *SUBJ, "--duration-s", "0.5", "--cadence-rpm", "35", "--no-progress",
            "--out", str(out)]
    assert main(args) == 0
    man = json.loads((out / MANIFEST_NAME).read_text())
    assert set(man["files"]) == {"trajectory.csv", "summary.json", "motion.mot",
                                 "activations.sto", "simulation.png", "spec.json"}
    s = json.loads((out / "summary.json").read_text())
    assert {"controller", "sensor", "stimulator", "reference", "disturbances"} <= set(s)
    before = _files(out)
    capsys.readouterr()
    monkeypatch.setattr(fesmsk.sim, "simulate", _interrupt)
    assert main(args) == 130
    assert capsys.readouterr().err.strip() == "interrupted"
    after = _files(out)
    assert after.pop(STALE_NAME) and after == before              # old bytes, marked stale
    assert "interrupted (Ctrl-C)" in stale_reason(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sim"]  # no partial folder, no lock


def test_interrupted_tune_and_design_study_keep_earlier_results(tmp_path, monkeypatch, capsys):
    import fesmsk.design.flywheel_study
    import fesmsk.design.tuning

    monkeypatch.setattr(fesmsk.design.tuning, "tune", _interrupt)
    monkeypatch.setattr(fesmsk.design.flywheel_study, "evaluate_setting", _interrupt)
    for name, argv in (("tune", ["tune", *SUBJ, "--controller", "pi", "--duration-s", "1",
                                 "--cadence-rpm", "35", "--workers", "0", "--no-progress"]),
                       ("design", ["design-study", "--study", "sweeps", "--workers", "0",
                                   "--no-progress"])):
        out = tmp_path / name
        _write_set(out, {"best.yaml": b"kp: 1\n"}, name)
        assert main([*argv, "--out", str(out)]) == 130, name
        assert capsys.readouterr().err.strip().splitlines()[-1] == "interrupted"
        assert (out / "best.yaml").read_bytes() == b"kp: 1\n"
        assert "interrupted (Ctrl-C)" in stale_reason(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["design", "tune"]


def test_design_study_sweeps_write_one_set(tmp_path, monkeypatch):
    """The CLI path of design-study end to end (two positions and two gears instead of 25 and
    17, so that it is quick); the rows written are the settings asked for."""
    import fesmsk.design.flywheel_study as fs

    monkeypatch.setattr(fs, "CRANK_POSITIONS_M", ((0.70, 0.0), (0.75, 0.05)))
    monkeypatch.setattr(fs, "GEAR_RATIOS", (0.5, 1.0))
    out = tmp_path / "design"
    assert main(["design-study", "--study", "sweeps", "--duration-s", "2", "--workers", "0",
                 "--no-progress", "--out", str(out)]) == 0
    man = json.loads((out / MANIFEST_NAME).read_text())
    assert set(man["files"]) == {"positions.csv", "positions.png", "gears.csv", "gears.png",
                                 "summary.json", "spec.json"}
    with open(out / "positions.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [(float(r["seat_x_m"]), float(r["vertical_m"])) for r in rows] == [(0.70, 0.0),
                                                                              (0.75, 0.05)]
    with open(out / "gears.csv") as fh:
        assert [float(r["gear_ratio"]) for r in csv.DictReader(fh)] == [0.5, 1.0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["design"]
