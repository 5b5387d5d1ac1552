"""`fesmsk identify` as a process: kill and resume, Ctrl-C, two runs on one folder, reruns on
changed data; the meshcat server's lifetime; Dask over TLS.

Independent expectations: which subjects may exist after a kill follows from when the test
killed the run; the processes that must be gone are the ones psutil listed as children before
the signal; a rerun must redo exactly the subjects whose input files or options the test
changed. Subjects are tiny synthetic ones (quadriceps, 4 knee angles, one contraction: a few
seconds each).
"""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
from _signals import from_a_terminal

from fesmsk.cli import main
from fesmsk.ocp.identification.batch import run_batch
from fesmsk.ocp.identification.synthetic import synthesize

TINY = dict(muscles=("quadriceps",), knee_deg=(70, 85, 105, 120), contractions=1,
            pulse_width_series=False, isokinetic=False)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("life")
    synthesize(root / "data", 3, seed=21, **TINY)
    return root / "data"


def _identify(data, out, *extra):
    return subprocess.Popen([sys.executable, "-m", "fesmsk.cli", "identify", str(data), "--out",
                             str(out), "--no-plot", "--no-progress", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=from_a_terminal)


def _wait_for(pred, timeout=240.0, what=""):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _summary(out):
    with open(out / "summary.csv", newline="") as fh:
        return {r["subject"]: r for r in csv.DictReader(fh)}


def test_sigkill_leaves_no_worker_and_a_rerun_resumes(data, tmp_path):
    out = tmp_path / "out"
    proc = _identify(data, out, "--workers", "1")
    _wait_for(lambda: (out / "S001" / "params.json").exists(), what="S001")
    children = psutil.Process(proc.pid).children(recursive=True)
    assert children                                   # the pool worker
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, alive                           # workers died with their parent
    assert not (out / "S003" / "params.json").exists()   # the queue was not finished
    rows = run_batch([data], out, workers=1, progress=False, plot=False)
    assert [r["run"] for r in rows] == ["skipped (unchanged)", "identified", "identified"]
    assert [r["status"] for r in rows] == ["ok"] * 3
    assert {k: v["status"] for k, v in _summary(out).items()} == {f"S00{i}": "ok"
                                                                  for i in (1, 2, 3)}
    assert sorted(p.name for p in out.iterdir()) == ["S001", "S002", "S003", "summary.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]    # no lock, no debris


def test_ctrl_c_finishes_running_subjects_marks_the_rest_and_exits_130(data, tmp_path):
    out = tmp_path / "out"
    proc = _identify(data, out, "--workers", "1")
    _wait_for(lambda: (out / "S001" / "params.json").exists(), what="S001")
    children = psutil.Process(proc.pid).children(recursive=True)
    os.killpg(proc.pid, signal.SIGINT)                # what a terminal sends: the whole group
    _, err = proc.communicate(timeout=240)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    s = _summary(out)
    assert s["S001"]["status"] == "ok"
    assert s["S003"]["status"] == "interrupted" and s["S003"]["run"] == "not started"
    assert s["S002"]["status"] in ("ok", "interrupted")   # running at the signal, or not yet
    assert "failed" not in {r["status"] for r in s.values()}
    psutil.wait_procs(children, timeout=10)
    assert not [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]


def test_second_run_on_the_same_folder_is_refused_with_the_owner(data, tmp_path, capsys):
    out = tmp_path / "out"
    proc = _identify(data, out, "--workers", "1")
    lock = tmp_path / ".out.fesmsk-lock"
    _wait_for(lambda: lock.exists() and lock.stat().st_size > 0, what="the lock")
    rc = main(["identify", str(data), "--out", str(out), "--workers", "0", "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and f"is in use by another fesmsk run (pid {proc.pid}" in err
    assert len(err.splitlines()) == 1
    proc.communicate(timeout=240)
    assert proc.returncode == 0
    assert {r["status"] for r in _summary(out).values()} == {"ok"}


def test_rerun_redoes_changed_data_and_options_and_summarises_the_folder(data, tmp_path):
    out = tmp_path / "out"
    run_batch([data / "S001", data / "S002"], out, workers=0, progress=False, plot=False)
    # the same folder name from elsewhere, with other data: redone, not trusted
    other = tmp_path / "elsewhere" / "S001"
    shutil.copytree(data / "S003", other)
    rows = run_batch([other], out, workers=0, progress=False, plot=False)
    assert rows[0]["run"] == "identified"
    p = json.loads((out / "S001" / "params.json").read_text())
    assert p["provenance"]["source"] == str(other.resolve())
    # one changed sample: redone
    lines = (other / "torque.csv").read_text().splitlines()
    cells = lines[30].split(",")
    cells[2] = f"{float(cells[2]) + 0.01:.5g}"
    lines[30] = ",".join(cells)
    (other / "torque.csv").write_text("\n".join(lines) + "\n")
    assert run_batch([other], out, workers=0, progress=False, plot=False)[0]["run"] == \
        "identified"
    assert run_batch([other], out, workers=0, progress=False, plot=False)[0]["run"] == \
        "skipped (unchanged)"
    # other options: redone
    rows = run_batch([other], out, workers=0, progress=False, plot=False,
                     config={"reject_outliers": False})
    assert rows[0]["run"] == "identified"
    s = _summary(out)                                 # the whole folder, not just this run
    assert set(s) == {"S001", "S002"} and s["S002"]["run"] == "earlier run"
    assert s["S002"]["status"] == "ok"


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGKILL])
def test_meshcat_server_ends_with_fesmsk_view(tmp_path, sig):
    model = tmp_path / "m"
    assert main(["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--ergometer", "cycle", "--out", str(model)]) == 0
    proc = subprocess.Popen([sys.executable, "-m", "fesmsk.cli", "view", str(model),
                             "--seconds", "300"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    seen = []                   # meshcat's own client prints its URL banner first
    for line in proc.stdout:
        seen.append(line)
        if line.startswith("meshcat viewer (127.0.0.1 only): ") or len(seen) > 20:
            break
    assert line.startswith("meshcat viewer (127.0.0.1 only): http://127.0.0.1:"), seen
    port = int(line.rsplit("127.0.0.1:", 1)[1].split("/")[0])
    server = psutil.Process(proc.pid).children(recursive=True)
    assert server and any(c.laddr.port == port for s in server for c in s.net_connections()
                          if c.status == psutil.CONN_LISTEN)
    proc.send_signal(sig)
    proc.wait(timeout=30)
    gone, alive = psutil.wait_procs(server, timeout=10)
    assert not alive, alive
    if sig != signal.SIGKILL:
        assert proc.returncode == 128 + sig and "Traceback" not in proc.stderr.read()


def _tls_files(folder):
    """A throw-away CA and one certificate for 127.0.0.1 (scheduler, worker and client), made
    with the openssl command line."""
    folder.mkdir()
    ssl = shutil.which("openssl")
    if ssl is None:
        pytest.skip("openssl not installed")

    def run(*a):
        subprocess.run([ssl, *a], cwd=folder, check=True, capture_output=True)
    run("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out", "ca.pem",
        "-days", "1", "-subj", "/CN=fesmsk-test-ca")
    run("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "node.key", "-out", "node.csr",
        "-subj", "/CN=127.0.0.1")
    (folder / "san.ext").write_text("subjectAltName=IP:127.0.0.1\n")
    run("x509", "-req", "-in", "node.csr", "-CA", "ca.pem", "-CAkey", "ca.key",
        "-CAcreateserial", "-out", "node.pem", "-days", "1", "-extfile", "san.ext")
    return {k: str(folder / f) for k, f in (("ca", "ca.pem"), ("cert", "node.pem"),
                                            ("key", "node.key"))}


def test_dask_scheduler_over_tls_with_client_certificates(data, tmp_path, capsys):
    """A TLS-only scheduler on 127.0.0.1: the client with --scheduler-tls-* gets the same
    results as an in-process run; without the files fesmsk refuses before connecting."""
    distributed = pytest.importorskip("distributed")
    from distributed.security import Security

    tls = _tls_files(tmp_path / "pki")
    sec = Security(tls_ca_file=tls["ca"], tls_scheduler_cert=tls["cert"],
                   tls_scheduler_key=tls["key"], tls_worker_cert=tls["cert"],
                   tls_worker_key=tls["key"], tls_client_cert=tls["cert"],
                   tls_client_key=tls["key"], require_encryption=True)
    ref = run_batch([data / "S001"], tmp_path / "ref", workers=0, progress=False, plot=False)
    with distributed.LocalCluster(protocol="tls://", host="127.0.0.1", security=sec,
                                  n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        addr = cluster.scheduler_address
        assert addr.startswith("tls://127.0.0.1:")
        rc = main(["identify", str(data / "S001"), "--out", str(tmp_path / "no_tls"),
                   "--scheduler", addr, "--no-progress"])
        err = capsys.readouterr().err
        assert rc == 2 and "a tls:// scheduler needs --scheduler-tls-ca/--cert/--key" in err
        assert not (tmp_path / "no_tls").exists()
        rc = main(["identify", str(data / "S001"), "--out", str(tmp_path / "tls"),
                   "--scheduler", addr, "--scheduler-tls-ca", tls["ca"],
                   "--scheduler-tls-cert", tls["cert"], "--scheduler-tls-key", tls["key"],
                   "--no-progress", "--no-plot"])
        assert rc == 0, capsys.readouterr().err
        assert "warning" not in capsys.readouterr().err        # TLS: no security warning
    a = json.loads((tmp_path / "ref" / "S001" / "params.json").read_text())
    b = json.loads((tmp_path / "tls" / "S001" / "params.json").read_text())
    for name in ("tau1_s", "tau2_s", "km"):
        assert b["muscles"]["quadriceps"]["parameters"][name]["estimate"] == pytest.approx(
            a["muscles"]["quadriceps"]["parameters"][name]["estimate"], rel=1e-9)
    assert ref[0]["status"] == "ok"


def test_non_loopback_tcp_scheduler_is_warned_about():
    from fesmsk.parallel import check_scheduler
    assert check_scheduler("tcp://127.0.0.1:8786") == []
    assert check_scheduler("tcp://localhost:8786") == []
    assert check_scheduler("tcp://[::1]:8786") == []
    (w,) = check_scheduler("tcp://192.168.1.20:8786")
    assert w.startswith("warning: scheduler tcp://192.168.1.20:8786 is neither on loopback "
                        "nor TLS")
