"""Batch identification: process pool, Dask LocalCluster (127.0.0.1), failures, skip/force, CLI.

Subjects are tiny synthetic ones (quadriceps, 4 knee angles, one contraction) so that each
identifies in about a second. Independent expectations: the statuses follow from what the
test did to each folder (a NaN written into one, an iteration limit of 1 for another), and
the Dask run must reproduce the process-pool estimates of the same subjects bit for bit up
to solver round-off (same task, same data).
"""

import csv
import json
import shutil

import pytest

from fesmsk.cli import main
from fesmsk.ocp.identification.batch import identify_one, run_batch
from fesmsk.ocp.identification.synthetic import synthesize

TINY = dict(muscles=("quadriceps",), knee_deg=(70, 85, 105, 120), contractions=1,
            pulse_width_series=False, isokinetic=False)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny")
    data = root / "data"
    synthesize(data, 2, seed=11, **TINY)
    broken = data / "S003"
    shutil.copytree(data / "S001", broken)
    rows = (broken / "torque.csv").read_text().splitlines()
    cells = rows[7].split(",")
    cells[2] = "nan"
    rows[7] = ",".join(cells)
    (broken / "torque.csv").write_text("\n".join(rows) + "\n")
    return root, data


def _summary(out):
    with open(out / "summary.csv", newline="") as fh:
        return {r["subject"]: r for r in csv.DictReader(fh)}


def test_pool_batch_reports_failures_skips_done_and_forces(tiny):
    root, data = tiny
    out = root / "pool"
    rows = run_batch([data], out, workers=2, progress=False)
    assert [r["status"] for r in rows] == ["ok", "ok", "failed"]
    s = _summary(out)
    assert set(s) == {"S001", "S002", "S003"}
    assert "torque.csv line 8" in s["S003"]["error"] and "torque_Nm" in s["S003"]["error"]
    assert not (out / "S003" / "params.json").exists()
    assert json.loads((out / "S003" / "error.json").read_text())["type"] == "InputError"
    for sid in ("S001", "S002"):
        p = json.loads((out / sid / "params.json").read_text())
        assert p["format"] == "fesmsk-identification" and p["format_version"] == 2
        assert p["quality"]["status"] == "ok" and len(p["provenance"]["key_sha256"]) == 64
        assert float(s[sid]["quadriceps_tau1_s"]) == pytest.approx(   # CSV keeps 10 digits
            p["muscles"]["quadriceps"]["parameters"]["tau1_s"]["estimate"], rel=1e-9)
        assert (out / sid / "fit.png").read_bytes()[:4] == b"\x89PNG"
    assert not list(out.rglob("*.tmp"))                       # atomic writes leave no debris
    mtime = (out / "S001" / "params.json").stat().st_mtime_ns
    again = run_batch([data], out, workers=0, progress=False)
    assert [r["status"] for r in again] == ["ok", "ok", "failed"]
    assert [r["run"] for r in again] == ["skipped (unchanged)", "skipped (unchanged)",
                                         "identified"]          # failures are retried
    assert (out / "S001" / "params.json").stat().st_mtime_ns == mtime
    assert _summary(out)["S002"]["quadriceps_km"] == s["S002"]["quadriceps_km"]
    forced = run_batch([data / "S001"], out, workers=0, progress=False, force=True)
    assert forced[0]["status"] == "ok"
    assert (out / "S001" / "params.json").stat().st_mtime_ns != mtime


def test_failed_solve_writes_no_parameter_file(tiny):
    root, data = tiny
    out = root / "fail"
    row = identify_one(str(data / "S002"), str(out), config={"max_iter": 1}, plot=False)
    assert row["status"] == "failed" and "Maximum_Iterations_Exceeded" in row["error"]
    assert not (out / "S002" / "params.json").exists()
    err = json.loads((out / "S002" / "error.json").read_text())
    assert err["solver_status"] == "Maximum_Iterations_Exceeded"


def test_dask_local_cluster_runs_the_same_tasks(tiny):
    distributed = pytest.importorskip("distributed")
    root, data = tiny
    ref = root / "ref"
    run_batch([data / "S001", data / "S002"], ref, workers=0, progress=False, plot=False)
    out = root / "dask"
    with distributed.LocalCluster(host="127.0.0.1", n_workers=2, threads_per_worker=1,
                                  processes=True, dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        rows = run_batch([data / "S001", data / "S002"], out,
                         scheduler=cluster.scheduler_address, progress=False, plot=False)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for sid in ("S001", "S002"):
        a = json.loads((ref / sid / "params.json").read_text())["muscles"]["quadriceps"]
        b = json.loads((out / sid / "params.json").read_text())["muscles"]["quadriceps"]
        for name in ("tau1_s", "tau2_s", "km"):
            assert b["parameters"][name]["estimate"] == pytest.approx(
                a["parameters"][name]["estimate"], rel=1e-9)


def test_cli_synth_validate_identify(tiny, tmp_path, capsys):
    root, data = tiny
    assert main(["data", "validate", str(data / "S001")]) == 0
    assert "ok (4 trials" in capsys.readouterr().out
    assert main(["data", "validate", str(data / "S003")]) == 2      # InputError -> exit 2
    assert "torque.csv line 8" in capsys.readouterr().err
    out = tmp_path / "cli"
    rc = main(["identify", str(data / "S001"), str(data / "S003"), "--out", str(out),
               "--workers", "0", "--no-plot"])
    cap = capsys.readouterr()
    assert rc == 1 and "1 of 2 subjects ok" in cap.out
    assert "subjects: 100%" in cap.err                                # the progress bar
    assert main(["data", "synth", "--subjects", "1", "--seed", "5", "--out",
                 str(tmp_path / "syn")]) == 0
    assert main(["data", "validate", str(tmp_path / "syn")]) == 0
    assert "43 trials, muscles quadriceps, hamstrings" in capsys.readouterr().out
    # --protocol coelho2025+frequency adds 2 frequencies x 4 knee angles x 2 muscles = 16 trials
    assert main(["data", "synth", "--subjects", "1", "--seed", "5", "--out",
                 str(tmp_path / "synf"), "--protocol", "coelho2025+frequency"]) == 0
    assert main(["data", "validate", str(tmp_path / "synf")]) == 0
    assert "59 trials, muscles quadriceps, hamstrings" in capsys.readouterr().out


def test_dead_worker_becomes_a_failed_row(tmp_path):
    from concurrent.futures import Future
    from concurrent.futures.process import BrokenProcessPool

    from fesmsk.ocp.identification.batch import _result

    (tmp_path / "S009").mkdir()
    (tmp_path / "S009" / "params.json").write_text("{}")   # from an earlier run (its
    (tmp_path / "S009" / "fesmsk-output.json").write_text(    # output set's manifest)
        json.dumps({"format": "fesmsk-output", "command": "identify", "files": {}}))
    fut = Future()
    fut.set_exception(BrokenProcessPool("a worker process died"))
    row = _result(fut, "data/S009", tmp_path)
    assert row["subject"] == "S009" and row["status"] == "failed"
    assert "BrokenProcessPool" in row["error"]
    assert not (tmp_path / "S009" / "params.json").exists()
    assert json.loads((tmp_path / "S009" / "error.json").read_text())["type"] == \
        "BrokenProcessPool"


@pytest.mark.parametrize("kw", [{"workers": -1}, {"scheduler": "localhost:8786"}])
def test_invalid_batch_arguments_create_no_output_folder(tiny, tmp_path, kw):
    from fesmsk.errors import InputError

    _, data = tiny
    with pytest.raises(InputError):
        run_batch([data / "S001"], tmp_path / "never", progress=False, **kw)
    assert not (tmp_path / "never").exists()
