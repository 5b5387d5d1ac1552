"""Code generation is an explicit solver option (fesmsk.codegen): ``auto`` resolves to the
environment's choice, else to compiled C when a compiler is there, else the VM; compiled
derivatives give the solution the VM gives.

Expected values: the same NLP solved by CasADi's VM (the reference: no generated code
involved) - primal solution and objective to 1e-6 relative, the same IPOPT status.
"""

from __future__ import annotations

import numpy as np
import pytest

from fesmsk.codegen import codegen_mode
from fesmsk.errors import InputError


def test_auto_resolution(monkeypatch):
    monkeypatch.delenv("FESMSK_CODEGEN", raising=False)
    monkeypatch.setenv("CC", "cc")
    import shutil
    assert codegen_mode("auto") == ("on" if shutil.which("cc") else "off")
    assert codegen_mode(None) == codegen_mode("auto")
    monkeypatch.setenv("CC", "no-such-compiler-xyz")
    assert codegen_mode("auto") == "off"
    monkeypatch.setenv("FESMSK_CODEGEN", "cached")
    assert codegen_mode("auto") == "cached"
    assert codegen_mode("off") == "off" and codegen_mode("on") == "on"
    monkeypatch.setenv("FESMSK_CODEGEN", "fast")
    with pytest.raises(InputError, match="FESMSK_CODEGEN"):
        codegen_mode("auto")
    with pytest.raises(InputError, match="codegen"):
        codegen_mode("sometimes")


def test_compiled_equals_vm(tmp_path, monkeypatch):
    import shutil
    if shutil.which("cc") is None:
        pytest.skip("no C compiler")    # auto then means off; nothing to compare
    monkeypatch.setenv("FESMSK_CACHE_DIR", str(tmp_path / "cache"))
    from fesmsk.studies.specs import PredictiveStudy, SubjectSpec
    base = PredictiveStudy(subject=SubjectSpec(height_m=1.75, mass_kg=70.0, sex="male"),
                           duration_s=0.4, codegen="off")
    vm = base.run()
    import dataclasses
    cg = dataclasses.replace(base, codegen="on").run()
    assert cg.codegen_used == "on" and vm.codegen_used == "off"
    assert cg.summary()["codegen"] == {"option": "on", "used": "on"}
    assert list((tmp_path / "cache").glob("*.so")), "no library compiled"
    a, b = vm.result.solution, cg.result.solution
    assert a.status == b.status
    assert np.allclose(a.X, b.X, rtol=1e-6, atol=1e-8)
    assert abs(a.objective - b.objective) <= 1e-6 * max(1.0, abs(a.objective))
