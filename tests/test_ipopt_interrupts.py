"""A Ctrl-C during any IPOPT solve reaches the caller (fesmsk.ocp.ipopt.call).

CasADi 3.8 polls Python's signals inside IPOPT and swallows the KeyboardInterrupt a handler
raises there (it logs WARNING("KeyboardInterruptException") and IPOPT goes on, even to
Solve_Succeeded): the bare call below is the control showing that behaviour, so the test
fails if the wrapper stops being needed or stops working. Each case runs in a subprocess so
the SIGINT goes to that process only."""

import subprocess
import sys

import pytest

from _signals import from_a_terminal

CODE = """
import os, signal, sys, threading, time
import casadi as ca
import numpy as np
from fesmsk.ocp.ipopt import call
n = 60            # a dense, non-convex least squares that never meets tol: ~0.5 s per solve
A = ca.DM(np.random.default_rng(0).normal(size=(n, n)))
x = ca.SX.sym("x", n)
f = ca.sumsqr(ca.sin(ca.mtimes(A, x)) - 0.5) + 1e-3 * ca.sumsqr(x)
S = ca.nlpsol("s", "ipopt", {"x": x, "f": f}, {"ipopt.print_level": 0, "print_time": False,
              "ipopt.sb": "yes", "ipopt.max_iter": 400, "ipopt.tol": 1e-30,
              "ipopt.acceptable_iter": 0})
solve = call if sys.argv[1] == "call" else (lambda s, **kw: s(**kw))
threading.Thread(target=lambda: (time.sleep(0.3), os.kill(os.getpid(), signal.SIGINT)),
                 daemon=True).start()
t0 = time.perf_counter()
try:
    while time.perf_counter() - t0 < 2.0:     # solves back to back for 2 s
        solve(S, x0=1.0)
    print("FINISHED", time.perf_counter() - t0)
except KeyboardInterrupt:
    print("INTERRUPTED", time.perf_counter() - t0)
"""


@pytest.mark.parametrize("how, expected", [("bare", "FINISHED"), ("call", "INTERRUPTED")])
def test_a_ctrl_c_inside_ipopt_reaches_the_caller_only_through_call(how, expected):
    r = subprocess.run([sys.executable, "-c", CODE, how], capture_output=True, text=True,
                       timeout=60, preexec_fn=from_a_terminal)
    word, secs = r.stdout.split()[-2:]
    assert word == expected, r.stdout + r.stderr[-2000:]
    if expected == "INTERRUPTED":
        assert float(secs) < 2.0, r.stdout
