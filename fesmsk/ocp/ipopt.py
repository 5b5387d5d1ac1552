"""IPOPT through CasADi, shared by identification and predictive OCPs: options and status check."""

from __future__ import annotations

import signal
import threading

from fesmsk.errors import SolverError

#: IPOPT return statuses accepted as a solution; anything else raises SolverError.
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")

#: ``nlpsol`` options silencing IPOPT (banner, iteration log and CasADi timings).
QUIET_OPTIONS = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"}


def checked_status(solver, what: str, **stats) -> tuple[str, int]:
    """(return status, iterations) of ``solver``'s last solve; SolverError unless it succeeded.

    ``stats`` are added to the error's ``stats`` (beside ``iterations``).
    """
    st = solver.stats()
    status = str(st.get("return_status", "unknown"))
    iters = int(st.get("iter_count", -1))
    if status not in SUCCESS_STATUSES:
        raise SolverError(f"{what}: IPOPT did not converge after {iters} iterations", status,
                          {"iterations": iters, **stats})
    return status, iters


#: Signals whose Python handlers may raise to stop a solve (Ctrl-C, the identify command's
#: grace alarm, SIGTERM / SIGHUP turned into exceptions by the command line).
_STOP_SIGNALS = tuple(s for s in (signal.SIGINT, getattr(signal, "SIGALRM", None),
                                  signal.SIGTERM, getattr(signal, "SIGHUP", None))
                      if s is not None)
_ACTIVE: list[dict] = []     # the open :func:`call`\ s of the main thread, innermost last


def pending_interrupt() -> BaseException | None:
    """The exception a signal handler raised during the innermost open :func:`call`, if any
    (the identification kernel's Python callbacks return NaN from then on, so IPOPT stops)."""
    return _ACTIVE[-1]["exc"] if _ACTIVE else None


def call(solver, **kwargs):
    """``solver(**kwargs)`` with interrupts that survive CasADi.

    CasADi polls Python's signals while IPOPT runs (``PyErr_CheckSignals`` in its callbacks)
    and *swallows* the KeyboardInterrupt a handler raises there: it logs
    ``WARNING("KeyboardInterruptException")`` and IPOPT goes on, even to Solve_Succeeded, so a
    Ctrl-C during a fit was lost (the fit ran on; seen in CI under load). On the main thread
    the current handlers of SIGINT, SIGALRM, SIGTERM and SIGHUP are wrapped for the call: an
    exception a handler raises is kept and raised again here when the solver returns. Off the
    main thread (no signal handlers run there) this is a plain call."""
    if threading.current_thread() is not threading.main_thread():
        return solver(**kwargs)
    kept: dict = {"exc": None}
    saved = {}
    for sig in _STOP_SIGNALS:
        handler = signal.getsignal(sig)
        if callable(handler):
            def wrapped(signum, frame, _handler=handler):
                try:
                    _handler(signum, frame)
                except BaseException as exc:
                    if kept["exc"] is None:
                        kept["exc"] = exc
                    raise
            saved[sig] = handler
            signal.signal(sig, wrapped)
    _ACTIVE.append(kept)
    try:
        result = solver(**kwargs)
    except Exception:
        if kept["exc"] is not None:    # an evaluation error that was the kept interrupt
            raise kept["exc"] from None
        raise
    finally:
        _ACTIVE.pop()
        for sig, handler in saved.items():
            signal.signal(sig, handler)
    if kept["exc"] is not None:
        raise kept["exc"]
    return result
