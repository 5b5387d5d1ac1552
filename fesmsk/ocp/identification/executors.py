"""Where the per-subject tasks of a batch run: this process, a local process pool, or Dask.

All three go through :func:`run_tasks`, which keeps at most ``capacity`` tasks in flight
(submitting the next one when one finishes) and owns the signals while it runs:

* Ctrl-C (SIGINT) once: nothing more is submitted, the subjects in flight may finish within
  :data:`GRACE_S` and are reported; the not-started ones become ``interrupted``. After the
  grace period, a second Ctrl-C, or SIGTERM / SIGHUP: the workers are terminated and the
  subjects still in flight become ``interrupted`` too (every interrupt ends within 10 s).
* Pool workers ignore SIGINT (the terminal sends it to the whole process group; the parent
  decides) and die with the parent (:func:`fesmsk.lifecycle.pool_worker_init`), so a
  SIGKILLed ``fesmsk identify`` leaves no worker finishing its queue.

Dask (``scheduler``): the same tasks on a cluster. A ``tls://`` address needs TLS settings
(``tls`` files or a Dask config with ``distributed.comm.tls``); a scheduler that is neither on
loopback nor TLS gets a warning, because anyone who can reach it can run code on its workers
(docs/identification.md, "Clusters").
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from dataclasses import dataclass


#: seconds the subjects in flight get to finish after a first Ctrl-C
GRACE_S = 7.0
STOP_SIGNALS = tuple(s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None))
                     if s is not None)


@dataclass
class StopFlag:
    """Set by the signal handler of :func:`run_tasks`; read by its loop.

    ``in_process``: the tasks run in this process, so a hard stop raises KeyboardInterrupt
    into the running one (there is no worker to terminate)."""

    in_process: bool = False
    signum: int | None = None
    hard: bool = False
    t_signal: float | None = None

    def handler(self, signum, _frame):
        if self.signum is None and signum == signal.SIGINT:
            self.signum = signum
            self.t_signal = time.monotonic()
            print(f"\ninterrupted: no new subjects; waiting up to {GRACE_S:g} s for those "
                  "running (Ctrl-C again to stop them now)", file=sys.stderr, flush=True)
            if self.in_process and hasattr(signal, "setitimer"):   # no loop polls the clock:
                signal.setitimer(signal.ITIMER_REAL, GRACE_S)      # SIGALRM ends the subject
            return
        self.signum = self.signum or signum
        self.hard = True
        if self.in_process:
            raise KeyboardInterrupt


def _install(flag: StopFlag):
    if threading.current_thread() is not threading.main_thread():
        return {}
    saved = {s: signal.signal(s, flag.handler) for s in STOP_SIGNALS}
    if flag.in_process and hasattr(signal, "SIGALRM"):
        saved[signal.SIGALRM] = signal.signal(signal.SIGALRM, flag.handler)   # grace over
    return saved


def _restore(saved):
    if signal.SIGALRM in saved and hasattr(signal, "setitimer"):
        signal.setitimer(signal.ITIMER_REAL, 0)
    for s, h in saved.items():
        signal.signal(s, h)


def run_tasks(items, submit, capacity: int, on_done, on_stopped, kill=None,
              in_process=None) -> StopFlag:
    """Run ``submit(item) -> future`` for every item, ``capacity`` at a time.

    ``on_done(item, future)`` for each finished task; ``on_stopped(item, started)`` for each
    item not run to the end because of a signal; ``kill()`` terminates the workers (hard
    stop). ``in_process(item)`` instead of futures runs the items here, one by one.
    """
    flag = StopFlag(in_process=in_process is not None)
    saved = _install(flag)
    pending = list(items)
    try:
        if in_process is not None:
            while pending and flag.signum is None:
                item = pending.pop(0)
                try:
                    in_process(item)
                except KeyboardInterrupt:
                    on_stopped(item, True)
                    flag.signum, flag.hard = flag.signum or signal.SIGINT, True
            for item in pending:
                on_stopped(item, False)
            return flag
        running: dict = {}
        while pending or running:
            while pending and len(running) < capacity and flag.signum is None:
                item = pending.pop(0)
                running[submit(item)] = item
            done = [f for f in running if f.done()]
            for f in done:
                on_done(running.pop(f), f)
            if flag.t_signal is not None and time.monotonic() - flag.t_signal > GRACE_S:
                flag.hard = True              # the grace period is over: stop them
            if flag.hard or (flag.signum is not None and not running):
                break
            if not done:
                time.sleep(0.05)
        if flag.hard:
            for f, item in running.items():
                if f.done() and not f.cancelled():     # finished before the stop: report it
                    on_done(item, f)
                    continue
                f.cancel()
                on_stopped(item, True)
            if kill is not None:
                kill()
        for item in pending:
            on_stopped(item, False)
        return flag
    finally:
        _restore(saved)


# ----------------------------------------------------------------------------- local pool

def pool(workers: int):
    """(executor, kill) of a local process pool whose workers die with this process: the
    pool of :class:`fesmsk.parallel.TaskRunner` (workers forked with SIGINT blocked), and its
    kill (terminate the workers, drop the queue)."""
    from fesmsk.parallel import _kill_pool, _started_pool  # noqa: PLC0415
    ex = _started_pool(workers)
    return ex, lambda: _kill_pool(ex)


# ----------------------------------------------------------------------------------- Dask
# the scheduler checks and the TLS client live in fesmsk.parallel (shared with tune and
# design-study); re-exported here for the batch
from fesmsk.parallel import check_scheduler, dask_client  # noqa: E402,F401
