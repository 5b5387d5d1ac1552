"""The OpenSim probe call shared by the OpenSim tests: tests/osim_probe.py runs OpenSim 4.6 in
its own process (the PyPI wheel cannot be imported beside casadi) and answers one JSON request
(see its docstring)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

PROBE = Path(__file__).with_name("osim_probe.py")


def probe(request: dict) -> dict:
    """OpenSim's answer to ``request`` (the probe's last stdout line, as JSON)."""
    r = subprocess.run([sys.executable, str(PROBE)], input=json.dumps(request),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])
