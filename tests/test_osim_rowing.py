"""The .osim export of a subject on the rowing ergometer, checked by OpenSim 4.6 (issue 22).

References: OpenSim's own multibody code (``SimbodyMatterSubsystem.calcM`` and
``InverseDynamicsSolver``, in a separate process, tests/osim_probe.py, because the ``opensim``
wheel cannot share a process with ``casadi``) against Pinocchio's CRBA and RNEA on fesmsk's
rowing model; OpenSim's GeometryPath against fesmsk's MuscleGeometry; OpenSim's WeldConstraint
frames at fesmsk's closed-form stroke configuration (``q_from_reduced``).
"""


import numpy as np
import pinocchio as pin
import pytest

from fesmsk.anthropometry import Subject, segment_table
from fesmsk.ergometers.assembly import build_rowing_model
from fesmsk.ergometers.rowing import RowingGeometry
from fesmsk.io.osim_export import coordinate_name, write_osim

from _osim import PROBE, probe as _probe  # noqa: E402,F401  (OpenSim in its own process)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    t = segment_table(Subject(height_m=1.78, mass_kg=72.0, sex="male"))
    am = build_rowing_model(t, RowingGeometry(seat_max_m=0.75))
    return am, write_osim(am, tmp_path_factory.mktemp("osimrow") / "rowing.osim")


def _coords(am, vec):
    m = am.model
    return {coordinate_name(m.names[j])[0]: coordinate_name(m.names[j])[1]
            * float(vec[m.joints[j].idx_q]) for j in range(1, m.njoints)}


def test_rowing_mass_matrix_and_inverse_dynamics_equal_pinocchio(exported):
    """The exported model loads, initSystem succeeds with its 2 foot welds; at 20 random
    states OpenSim's mass matrix and inverse dynamics (gravity, Coriolis) equal Pinocchio's
    CRBA and RNEA on fesmsk's model to 1e-8 relative (issue 22), seat and handle sliders
    included."""
    am, path = exported
    m = am.model
    d = m.createData()
    rng = np.random.default_rng(5)
    states, ref = [], []
    for _ in range(20):
        q, v, a = (rng.uniform(-1.2, 1.2, m.nq), rng.uniform(-3, 3, m.nv),
                   rng.uniform(-5, 5, m.nv))
        states.append({"q": _coords(am, q), "u": _coords(am, v), "udot": _coords(am, a)})
        M = pin.crba(m, d, q)
        ref.append((np.triu(M) + np.triu(M, 1).T, pin.rnea(m, d, q, v, a)))
    out = _probe({"model": str(path), "states": states})
    assert out["constraints"] == 2
    by_name = {coordinate_name(m.names[j])[0]: j for j in range(1, m.njoints)}
    assert set(out["coordinates"]) == set(by_name)
    idx = [m.joints[by_name[c]].idx_v for c in out["coordinates"]]
    S = np.diag([coordinate_name(m.names[by_name[c]])[1] for c in out["coordinates"]])
    worst_m = worst_t = 0.0
    for st, (M_ref, tau_ref) in zip(out["states"], ref):
        M_pin = S @ M_ref[np.ix_(idx, idx)] @ S
        worst_m = max(worst_m, np.max(np.abs(np.array(st["M"]) - M_pin)) / np.max(np.abs(M_pin)))
        tau_pin = S @ tau_ref[idx]
        worst_t = max(worst_t, np.max(np.abs(np.array(st["tau"]) - tau_pin))
                      / np.max(np.abs(tau_pin)))
    print(f"rowing: mass matrix {worst_m:.1e}, inverse dynamics {worst_t:.1e} relative")
    assert worst_m < 1e-8 and worst_t < 1e-8


def test_rowing_welds_and_muscle_paths_equal_fesmsk(exported):
    """At fesmsk's closed-form stroke configurations (q_from_reduced, 3 seat positions) the
    welded feet sit on their stretchers in OpenSim's kinematics (foot and stretcher frames
    coincide to 1e-12 m), and OpenSim's muscle-tendon lengths equal fesmsk's MuscleGeometry
    to 1e-6 m."""
    import xml.etree.ElementTree as ET

    from fesmsk.muscles.geometry import MuscleGeometry
    am, path = exported
    g = am.geometry
    frames = {f.get("name"): [f.findtext("socket_parent"),
                              [float(x) for x in f.findtext("translation").split()]]
              for wc in ET.parse(path).getroot().iter("WeldConstraint")
              for f in wc.find("frames")}
    pts = [frames[f"foot_{s}_{k}"] for s in "rl" for k in ("foot", "stretcher")]
    geo = MuscleGeometry(am)
    seats = np.linspace(g.seat_min_m + 0.05, g.seat_max_m - 0.05, 3)
    Q = [am.q_from_reduced(s) for s in seats]
    worst_gap = 0.0
    for s, q in zip(seats, Q):
        c = _coords(am, q)
        out = _probe({"model": str(path), "assemble": {"seatToBase": c["seatToBase"]},
                      "guess": c, "points": [[p if p != "/ground" else "/ground", x]
                                             for p, x in pts]})
        P = np.array(out["points"])
        worst_gap = max(worst_gap, np.max(np.abs(P[0] - P[1])), np.max(np.abs(P[2] - P[3])))
    out = _probe({"model": str(path), "muscles": {"states": [_coords(am, q) for q in Q],
                                                  "coordinates": []}})
    col = [out["muscle_names"].index(n) for n in geo.names]
    L = geo.lengths(np.array(Q))
    worst_l = max(float(np.max(np.abs(np.array(row["length"])[col] - L[n])))
                  for n, row in enumerate(out["muscles"]))
    print(f"rowing: weld gap {worst_gap:.1e} m, muscle lengths {worst_l:.1e} m")
    assert worst_gap < 1e-12 and worst_l < 1e-6


def test_rowing_visuals_are_where_pinocchio_places_them(exported):
    """The rowing model's visuals (meshes, rails, stretcher, seat, handle) at OpenSim's
    default pose (the closed loop at mid-rail) sit where Pinocchio places them, to 1e-9."""
    from _osim_visuals import check_visuals
    am, path = exported
    g = am.geometry
    assert check_visuals(am, path, am.q_from_reduced(0.5 * (g.seat_min_m + g.seat_max_m)),
                         _probe) > 20

