"""Import of an OpenSim leg model (issue 22 item 3): gait10dof18musc.osim → fesmsk muscle set.

References: the shipped models/muscles/gait10dof18musc.yaml, transcribed by hand from the
same file (the import must reproduce it); OpenSim 4.6's own moment arms on the original
.osim (``Muscle.computeMomentArm``, in a separate process: tests/osim_probe.py) against
fesmsk's MuscleGeometry on the imported set, on a hip × knee grid, to 1 mm.

The .osim is ``tests/data/gait10dof18musc.osim`` (opensim-org/opensim-models,
Models/Gait10dof18musc, CC BY 3.0, A. Seth; based on Delp et al. 1990).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fesmsk.anthropometry import Subject, segment_table
from fesmsk.body import build_urdf, load_body
from fesmsk.errors import InputError
from fesmsk.io.osim_import import import_osim, write_muscle_set
from fesmsk.muscles.geometry import MuscleGeometry
from fesmsk.muscles.musclesets import load_muscle_set

OSIM = Path(__file__).with_name("data") / "gait10dof18musc.osim"
PROBE = Path(__file__).with_name("osim_probe.py")


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    doc, notes = import_osim(OSIM)
    path = write_muscle_set(doc, tmp_path_factory.mktemp("imp") / "gait_imported.yaml")
    return load_muscle_set(str(path)), notes, path


def test_import_reproduces_the_hand_transcribed_set(imported):
    ms, notes, _ = imported
    ref = load_muscle_set("gait10dof18musc")
    assert [m.opensim_name for m in ms.muscles] == [m.opensim_name for m in ref.muscles]
    assert np.allclose(ms.hip_in_pelvis_m, ref.hip_in_pelvis_m, atol=1e-12)
    assert np.allclose(ms.ankle_in_tibia_m, ref.ankle_in_tibia_m, atol=1e-12)
    assert np.allclose(ms.calcn_in_talus_m, ref.calcn_in_talus_m, atol=1e-12)
    # the shipped file rounds the femur length to 0.1 mm (0.3958)
    assert ms.femur_length_m == pytest.approx(ref.femur_length_m, abs=1e-4)
    for a, b in zip(ms.muscles, ref.muscles):
        for f in ("f_max_N", "l_opt_m", "l_ts_m", "pennation_rad", "v_max_lopt_per_s"):
            assert getattr(a.mtu, f) == pytest.approx(getattr(b.mtu, f), rel=1e-7), (a.name, f)
        assert [p.name for p in a.path] == [p.name for p in b.path]
        for p, q in zip(a.path, b.path):
            assert p.body == q.body and p.active_coordinate == q.active_coordinate
            if p.location_m is not None:
                assert np.allclose(p.location_m, q.location_m, atol=1e-12), p.name
            if p.active_range_rad is not None:
                assert np.allclose(p.active_range_rad, q.active_range_rad, atol=1e-9), p.name
            assert (p.moving is None) == (q.moving is None)
            if p.moving is not None:
                assert np.allclose(p.moving.x_coeffs, q.moving.x_coeffs, rtol=1e-6, atol=1e-9)
    # what is not carried is said
    assert any("pelvis_tilt" in n and "lumbar_extension" in n for n in notes)


def test_imported_moment_arms_equal_opensims_own(imported):
    _, _, path = imported
    t = segment_table(Subject(1.80, 75.0, "male", segment_lengths_m={"thigh": 0.3958,
                                                                     "shank": 0.43}))
    geo = MuscleGeometry(load_body(build_urdf(t)), muscle_set=str(path),
                         muscles=[f"{m}_r" for m in ("hamstrings", "bifemsh", "glut_max",
                                                     "iliopsoas", "rect_fem", "vasti",
                                                     "gastroc")])
    hips = np.radians([-5.0, 20.0, 45.0, 70.0, 95.0])
    knees = np.radians([8.0, 30.0, 55.0, 80.0, 105.0])
    H, K = np.meshgrid(hips, knees, indexing="ij")
    Q = geo.q_from_angles("r", H.ravel(), K.ravel(), 0.0)
    R = geo.moment_arms(Q)                                        # (N, m, c)
    states = [{"hip_flexion_r": float(h), "knee_angle_r": -float(k)}
              for h, k in zip(H.ravel(), K.ravel())]
    req = {"model": str(OSIM), "muscles": {"states": states,
                                           "coordinates": ["hip_flexion_r", "knee_angle_r"]}}
    r = subprocess.run([sys.executable, str(PROBE)], input=json.dumps(req),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    worst = {}
    for name in geo.names:
        i = geo.names.index(name)
        j = out["muscle_names"].index(name)
        for c_os, c_fes, sgn in (("hip_flexion_r", "hip_flexion_r", 1.0),
                                 ("knee_angle_r", "knee_flexion_r", -1.0)):
            r_os = np.array([row["moment_arm"][c_os][j] for row in out["muscles"]])
            r_fes = sgn * R[:, i, geo.coordinates.index(c_fes)]
            worst[(name, c_os)] = float(np.max(np.abs(r_os - r_fes)))
    print("largest moment-arm difference (mm):",
          {f"{k[0]}/{k[1]}": round(1e3 * v, 3) for k, v in worst.items()})
    assert max(worst.values()) < 1e-3


def test_outside_the_subset_is_a_clear_error(tmp_path):
    bad = tmp_path / "old.osim"
    bad.write_text('<?xml version="1.0"?><OpenSimDocument Version="30000"><Model/>'
                   '</OpenSimDocument>')
    with pytest.raises(InputError, match="an OpenSim 4 document"):
        import_osim(bad)
    no_leg = tmp_path / "arm.osim"
    no_leg.write_text('<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="a">'
                      '<BodySet><objects><Body name="humerus"/></objects></BodySet>'
                      '<JointSet><objects/></JointSet></Model></OpenSimDocument>')
    with pytest.raises(InputError, match="needs pelvis, femur_r, tibia_r and calcn_r"):
        import_osim(no_leg)


def test_cli_import_writes_a_muscle_set_and_body_fesmsk_uses(tmp_path):
    from fesmsk.cli import main
    out = tmp_path / "imp"
    assert main(["model", "import-osim", str(OSIM), "--out", str(out)]) == 0
    doc = json.loads((out / "import.json").read_text())
    assert doc["segment_lengths_m"]["thigh"] == pytest.approx(0.3958, abs=1e-4)
    assert "lumbar_extension" in doc["not_carried"][0]
    # the written body and muscle set work together: vasti extends the knee at 60°
    geo = MuscleGeometry(load_body(str(out / "subject.urdf")),
                         muscle_set=str(out / "muscles.yaml"), muscles=["vasti_r"])
    Q = geo.q_from_angles("r", 0.3, np.radians(60.0), 0.0)
    r = geo.moment_arms(Q)[0, 0, geo.coordinates.index("knee_flexion_r")]
    assert -0.06 < r < -0.03          # knee extensor, 3-6 cm (Delp 1990 range)


def _muscles_xml(path):
    """{muscle: (parameters, [(point tag, name, every number of the point)])} of a .osim."""
    import xml.etree.ElementTree as ET
    keys = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
            "pennation_angle_at_optimal", "max_contraction_velocity")
    out = {}
    for m in ET.parse(path).getroot().iter("DeGrooteFregly2016Muscle"):
        pts = []
        for pt in m.find("GeometryPath").find("PathPointSet").find("objects"):
            nums = [float(v) for el in pt.iter() if el.tag in ("location", "x", "y", "range")
                    for v in el.text.split()]
            socks = [el.text for el in pt.iter() if el.tag.startswith("socket_")]
            pts.append((pt.tag, pt.get("name"), socks, np.array(nums)))
        out[m.get("name")] = (np.array([float(m.findtext(k)) for k in keys]), pts)
    return out


def test_export_import_export_gives_the_same_muscles(tmp_path):
    """fesmsk's own export read back by `fesmsk model import-osim` and exported again: every
    muscle's F_max, l_opt, l_ts, pennation and v_max (relative; absolute for a zero
    pennation) and every path point (fixed,
    conditional with its range, moving with its spline samples; m or rad) equal the first
    export to 1e-9 (issue 22). The reference is the first export's XML itself."""
    from fesmsk.cli import main
    from fesmsk.ergometers.assembly import build_cycle_model
    from fesmsk.ergometers.seats import default_cycle_geometry
    from fesmsk.io.osim_export import write_osim
    t = segment_table(Subject(height_m=1.70, mass_kg=64.0, sex="male"))
    am = build_cycle_model(t, default_cycle_geometry(t))
    first = write_osim(am, tmp_path / "subject.osim")
    assert main(["model", "import-osim", str(first), "--out", str(tmp_path / "imp")]) == 0
    second = write_osim(am, tmp_path / "again.osim",
                        muscle_set=str(tmp_path / "imp" / "muscles.yaml"))
    a, b = _muscles_xml(first), _muscles_xml(second)
    assert list(a) == list(b) and len(a) == 18
    worst_par = worst_pt = 0.0
    for name in a:
        scale = np.where(a[name][0] == 0.0, 1.0, np.abs(a[name][0]))   # pennation 0: absolute
        worst_par = max(worst_par, float(np.max(np.abs(a[name][0] - b[name][0]) / scale)))
        assert [p[:3] for p in a[name][1]] == [p[:3] for p in b[name][1]], name
        for p, q in zip(a[name][1], b[name][1]):
            worst_pt = max(worst_pt, float(np.max(np.abs(p[3] - q[3]))))
    kinds = {p[0] for m in a.values() for p in m[1]}
    assert kinds == {"PathPoint", "ConditionalPathPoint", "MovingPathPoint"}
    print(f"round trip: parameters {worst_par:.1e} relative, path points {worst_pt:.1e} m")
    assert worst_par < 1e-9 and worst_pt < 1e-9
