"""Every interrupt path ends within 10 s with exit status 130, no traceback and no orphan
process (issue "No data lost", item 2): Ctrl-C sent to the process group, as a terminal
does, at several moments of `fesmsk tune` and `fesmsk design-study` on two workers (the
start-up of the pool, the GA, the writing of the results). Before, a Ctrl-C while a pool
worker was still starting left every process at 0 % CPU.

The expected values are the contract itself: the clock (10 s), the exit status, stderr, and
psutil's list of the command's descendants after it ended.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import psutil
import pytest
from _signals import from_a_terminal

TUNE = ["tune", "--height-m", "1.80", "--mass-kg", "75", "--sex", "male", "--controller",
        "pi", "--reference-profile", "constant", "--cadence-rpm", "35", "--duration-s", "5",
        "--population", "4", "--generations", "3", "--workers", "2", "--no-progress"]
DESIGN = ["design-study", "--study", "nsga2", "--population", "4", "--generations", "3",
          "--duration-s", "4", "--workers", "2", "--no-progress"]


@pytest.mark.parametrize("argv,after_s", [(TUNE, 1.5), (TUNE, 4.0), (TUNE, 8.0),
                                          (DESIGN, 2.0), (DESIGN, 6.0)])
def test_ctrl_c_ends_within_10_s(tmp_path, argv, after_s):
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "fesmsk.cli", *argv, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, cwd=tmp_path, preexec_fn=from_a_terminal)
    time.sleep(after_s)
    if proc.poll() is not None:
        pytest.skip("finished before the signal")      # nothing to interrupt on this machine
    tree = [proc.pid] + [c.pid for c in psutil.Process(proc.pid).children(recursive=True)]
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"still running 10 s after Ctrl-C ({argv[0]} at {after_s} s)")
    waited = time.monotonic() - t0
    assert proc.returncode in (130, 0), err            # 0: it had just finished writing
    assert "Traceback" not in err, err
    if proc.returncode == 130:
        assert err.strip().splitlines()[-1] in ("interrupted", "interrupted (SIGINT)")
    time.sleep(0.5)
    alive = [p for p in tree if psutil.pid_exists(p)
             and psutil.Process(p).status() != psutil.STATUS_ZOMBIE]
    assert not alive, alive
    assert waited < 10.0
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert not leftovers, leftovers                    # no partial folder, no lock file


SEAT = ["seat-study", "--subjects", "models/subjects/jafari2022.yaml", "--workers", "2",
        "--quiet"]


def test_seat_study_ctrl_c(tmp_path):
    """The seat study's pool is fesmsk's TaskRunner: Ctrl-C ends it as the GA's."""
    import shutil
    from fesmsk._paths import model_file
    (tmp_path / "models" / "subjects").mkdir(parents=True)
    shutil.copy(model_file("subjects", "jafari2022.yaml"),
                tmp_path / "models" / "subjects" / "jafari2022.yaml")
    test_ctrl_c_ends_within_10_s(tmp_path, SEAT, 2.0)


@pytest.mark.parametrize("workers", ["0", "1"])
def test_identify_ctrl_c(tmp_path, workers):
    """identify gives the subjects in flight 7 s to finish after a Ctrl-C, then stops them:
    the whole interrupt ends within 10 s, in this process or on a pool."""
    import shutil
    from fesmsk._paths import model_file
    shutil.copytree(model_file("example_data"), tmp_path / "data")
    test_ctrl_c_ends_within_10_s(tmp_path, ["identify", "data", "--workers", workers,
                                            "--no-progress"], 4.0)
    assert "interrupted" in (tmp_path / "out" / "summary.csv").read_text()
