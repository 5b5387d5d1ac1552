"""After an interrupt, summary.csv tells finished subjects from interrupted ones (issue "No
data lost", item 6). Expected values: what the subject's folder holds on disk (a result set
committed by this run is a finished subject) and the futures' own state."""

from __future__ import annotations

import json
import signal
import time

from fesmsk.ocp.identification import report
from fesmsk.ocp.identification.batch import BatchRows, _finished_on_disk
from fesmsk.ocp.identification.executors import run_tasks


class _Late:
    """A future that is seen running by the loop's polls and done from the ``n``-th call on:
    a task that finished between the loop's last poll and the hard stop."""

    def __init__(self, n):
        self.calls, self.n = 0, n

    def done(self):
        self.calls += 1
        return self.calls >= self.n

    def cancelled(self):
        return False

    def cancel(self):
        return False


class _Never(_Late):
    def done(self):
        return False


def test_hard_stop_reports_futures_that_had_finished(monkeypatch):
    import fesmsk.ocp.identification.executors as ex
    futures = {"A": _Late(3), "B": _Never(0)}
    seen, stopped = [], []
    # the first idle wait receives SIGTERM (a hard stop, as a second Ctrl-C)
    monkeypatch.setattr(ex.time, "sleep", lambda _s: signal.raise_signal(signal.SIGTERM))
    flag = run_tasks(["A", "B"], futures.__getitem__, 2, lambda i, f: seen.append(i),
                     lambda i, started: stopped.append((i, started)))
    assert flag.hard and flag.signum == signal.SIGTERM
    assert seen == ["A"] and stopped == [("B", True)]       # A had finished: not interrupted


def test_committed_subject_is_reported_finished(tmp_path):
    rows = BatchRows([report.summary_row("S001", None, "interrupted", "",
                                         run="stopped while running"),
                      report.summary_row("S002", None, "interrupted", "",
                                         run="stopped while running")])
    t0 = time.time() - 1.0
    (tmp_path / "S001").mkdir()
    params = {"format": "fesmsk-identification", "subject_id": "S001",
              "quality": {"status": "ok", "reasons": []}, "muscles": {}}
    (tmp_path / "S001" / "params.json").write_text(json.dumps(params))
    (tmp_path / "S002").mkdir()                     # nothing committed: still interrupted
    _finished_on_disk(rows, tmp_path, t0)
    assert rows[0]["status"] == "ok" and "finished" in rows[0]["run"]
    assert rows[1]["status"] == "interrupted"
