"""Child processes as a terminal starts them: SIGINT at its default and not blocked.

A shell running a script in the background (``cmd &`` without job control) starts it with
SIGINT ignored, and a child inherits that (and a blocked mask) across exec; Python then
installs no KeyboardInterrupt handler, so a test that sends Ctrl-C to a ``fesmsk`` child
would measure nothing. The interrupt tests start their children with
``preexec_fn=from_a_terminal``.
"""

import signal


def from_a_terminal() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
