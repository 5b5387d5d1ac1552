"""The visuals check shared by the cycle and rowing export tests: OpenSim's placement of every
attached geometry (tests/osim_probe.py, ``visuals``) against Pinocchio's
``updateGeometryPlacements`` at the same pose (the independent reference)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

#: fcl cylinders lie along z, OpenSim's along y: the exported frame is turned by Rx(+90°)
Y_TO_Z = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])


def check_visuals(am, path, q, probe) -> int:
    """Assert every visual of ``am`` sits where Pinocchio places it at ``q`` (OpenSim's default
    pose) to 1e-9, meshes found in Geometry/ with fesmsk's scale; the number checked."""
    import pinocchio as pin
    out = probe({"model": str(path), "visuals": True})
    assert "Couldn't find" not in out["log"], out["log"]
    by_frame = {v["frame"]: v for v in out["visuals"]}
    vm = am.visual_model
    assert len(by_frame) == len(vm.geometryObjects)
    data, gdata = am.model.createData(), vm.createData()
    pin.updateGeometryPlacements(am.model, data, vm, gdata, q)
    for k, g in enumerate(vm.geometryObjects):
        v = by_frame[f"{g.name}_visual_frame"]
        M = gdata.oMg[k]
        R = M.rotation @ (Y_TO_Z if v["kind"] == "Cylinder" else np.eye(3))
        assert np.max(np.abs(np.array(v["p"]) - M.translation)) < 1e-9, g.name
        assert np.max(np.abs(np.array(v["R"]) - R)) < 1e-9, g.name
        if g.meshPath:
            assert v["kind"] == "Mesh" and v["mesh_file"] == Path(g.meshPath).name
            assert (Path(path).parent / "Geometry" / v["mesh_file"]).is_file()
            assert v["scale"] == pytest.approx(list(g.meshScale), rel=1e-12)
    return len(by_frame)
