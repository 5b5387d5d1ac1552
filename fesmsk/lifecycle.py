"""Child processes that end with their parent: pool workers and the meshcat server.

A process started by fesmsk (an identification worker, the loopback meshcat server) calls
:func:`exit_with_parent` first. It then ends when its parent ends, however the parent ends
(SIGKILL included), instead of finishing a queue or holding ports nobody can use:

* on Linux the kernel's parent-death signal (``prctl(PR_SET_PDEATHSIG)``) is set when
  ``pdeathsig`` is given; it fires the moment the parent thread that forked the child exits;
* everywhere a daemon thread polls ``os.getppid()`` and ends the process when it changes
  (re-parented to init or a subreaper): process-level semantics, within ``poll_s``.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

PR_SET_PDEATHSIG = 1


def _set_pdeathsig(sig: int) -> bool:
    if not sys.platform.startswith("linux"):
        return False  # pragma: no cover
    try:
        return ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (AttributeError, OSError):  # pragma: no cover
        return False


def exit_with_parent(parent_pid: int, pdeathsig: int | None = signal.SIGKILL,
                     poll_s: float = 0.5, exit_signal: int = signal.SIGTERM) -> None:
    """Make this process end when process ``parent_pid`` (its parent) ends.

    ``pdeathsig``: the kernel signal on Linux (None: poll only, for children whose parent may
    start them from a short-lived thread); ``exit_signal``: what the watchdog sends this
    process when it sees the parent gone (SIGTERM runs the process's own clean-up).
    """
    if pdeathsig is not None:
        _set_pdeathsig(pdeathsig)
    if os.getppid() != parent_pid:     # the parent died before the line above
        os._exit(1)

    def watch():
        while True:
            time.sleep(poll_s)
            if os.getppid() != parent_pid:
                os.kill(os.getpid(), exit_signal)
                time.sleep(5.0)
                os._exit(1)

    threading.Thread(target=watch, name="fesmsk-exit-with-parent", daemon=True).start()


def pool_worker_init(parent_pid: int) -> None:
    """Initializer of identification pool workers: Ctrl-C is the parent's business (the
    terminal sends SIGINT to the whole process group; the parent decides what stops), and the
    worker dies with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):   # not the parent's
        if sig is not None:                                        # (fesmsk.cli) handlers:
            signal.signal(sig, signal.SIG_DFL)                     # terminate quietly
    # blocked as well: a library that installs its own SIGINT handler later (CasADi does
    # around its calls) must not turn the group's Ctrl-C into a worker traceback
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    exit_with_parent(parent_pid, pdeathsig=signal.SIGKILL, exit_signal=signal.SIGKILL)
