"""The .osim export of a subject on the cycle, checked by OpenSim 4.6 itself (issue 22 item 2).

References: OpenSim's own multibody code (Simbody's ``calcM`` and OpenSim's
``InverseDynamicsSolver``, through tests/osim_probe.py in a separate process because the
``opensim`` wheel cannot share a process with ``casadi``) against Pinocchio's CRBA and RNEA
on fesmsk's model; OpenSim's assembler against fesmsk's closed-form loop kinematics
(``q_from_reduced``).
"""


import numpy as np
import pinocchio as pin
import pytest

from fesmsk.anthropometry import Subject, segment_table
from fesmsk.ergometers.assembly import build_cycle_model
from fesmsk.ergometers.seats import default_cycle_geometry
from fesmsk.io.osim_export import coordinate_name, write_osim

from _osim import PROBE, probe as _probe  # noqa: E402,F401  (OpenSim in its own process)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    t = segment_table(Subject(height_m=1.78, mass_kg=72.0, sex="female"))
    am = build_cycle_model(t, default_cycle_geometry(t))
    path = write_osim(am, tmp_path_factory.mktemp("osim") / "cycle.osim")
    return am, path


def _coords(am, vec, which="q"):
    m = am.model
    out = {coordinate_name(k)[0]: (coordinate_name(k)[1] * v if which == "q" else 0.0)
           for k, v in am.locked_joints.items()}     # the feet, locked at the foot angle
    for jid in range(1, m.njoints):
        c, s = coordinate_name(m.names[jid])
        j = m.joints[jid]
        out[c] = s * float(vec[j.idx_q if which == "q" else j.idx_v])
    return out


def test_mass_matrix_and_inverse_dynamics_equal_pinocchio(exported):
    am, path = exported
    m = am.model
    d = m.createData()
    rng = np.random.default_rng(4)
    states, ref = [], []
    for _ in range(20):
        q = rng.uniform(-1.2, 1.2, m.nq)
        v = rng.uniform(-3, 3, m.nv)
        a = rng.uniform(-5, 5, m.nv)
        states.append({"q": _coords(am, q), "u": _coords(am, v, "v"),
                       "udot": _coords(am, a, "v")})
        M = pin.crba(m, d, q)
        ref.append((np.triu(M) + np.triu(M, 1).T, pin.rnea(m, d, q, v, a)))
    out = _probe({"model": str(path), "states": states})
    assert out["constraints"] == 2
    # fesmsk index and sign of each OpenSim coordinate, in OpenSim's mobility order
    # the locked ankles are OpenSim mobilities too (at rest, at the foot angle): the blocks of
    # the other coordinates are fesmsk's reduced model, the feet welded at that angle
    assert {"ankle_angle_r", "ankle_angle_l"} <= set(out["coordinates"])
    idx, sgn, rows = [], [], []
    by_name = {coordinate_name(m.names[j])[0]: j for j in range(1, m.njoints)}
    for k, c in enumerate(out["coordinates"]):
        if c not in by_name:
            continue
        j = by_name[c]
        rows.append(k)
        idx.append(m.joints[j].idx_v)
        sgn.append(coordinate_name(m.names[j])[1])
    assert len(rows) == m.nv
    S = np.diag(sgn)
    for st, (M_ref, tau_ref) in zip(out["states"], ref):
        M_os = np.array(st["M"])[np.ix_(rows, rows)]
        M_pin = S @ M_ref[np.ix_(idx, idx)] @ S
        assert np.max(np.abs(M_os - M_pin)) <= 1e-8 * np.max(np.abs(M_pin))
        tau_pin = S @ tau_ref[idx]
        tau_os = np.array(st["tau"])[rows]
        assert np.max(np.abs(tau_os - tau_pin)) <= 1e-8 * np.max(np.abs(tau_pin))


def _closure_points(path):
    """[[body, point], ...] of the pedal closures read from the file: follower (foot) then
    line (crank) point of each PointOnLineConstraint."""
    import xml.etree.ElementTree as ET
    pts = []
    for pc in ET.parse(path).getroot().iter("PointOnLineConstraint"):
        for body, point in (("socket_follower_body", "point_on_follower"),
                            ("socket_line_body", "point_on_line")):
            pts.append([pc.find(body).text, [float(x) for x in pc.find(point).text.split()]])
    return pts


def test_opensims_assembler_closes_the_planar_loops_from_a_perturbed_start(exported):
    """OpenSim's assembler (Model.assemble, accuracy 1e-10), the crank locked and every leg
    coordinate started 0.05-0.1 rad off fesmsk's closed-form loop configuration: with the
    planar closures (PointOnLineConstraint, two rows per loop) it reaches the loop, the pedal
    points coinciding in the plane to < 1e-6 m (issue 22; with PointConstraints it stopped
    ~1 mm off), and the coordinates are fesmsk's q_from_reduced."""
    am, path = exported
    pts = _closure_points(path)
    rng = np.random.default_rng(3)
    worst_gap = worst_q = 0.0
    for phi in (0.4, 2.2, 3.9):
        coords = _coords(am, am.q_from_reduced(phi))
        guess = {k: v + rng.choice([-1, 1]) * rng.uniform(0.05, 0.1)
                 for k, v in coords.items() if k != "crank" and not k.startswith("ankle")}
        out = _probe({"model": str(path), "assemble": {"crank": float(phi)}, "guess": guess,
                      "accuracy": 1e-10, "points": pts})
        P = np.array(out["points"])
        worst_gap = max(worst_gap, np.max(np.abs(P[0, :2] - P[1, :2])),
                        np.max(np.abs(P[2, :2] - P[3, :2])))
        worst_q = max(worst_q, max(abs(out["assembled"][c] - v) for c, v in coords.items()))
    print(f"assembly from a perturbed start: loop gap {worst_gap:.1e} m, coordinates "
          f"{worst_q:.1e} rad from fesmsk's")
    assert worst_gap < 1e-6 and worst_q < 1e-5


def test_the_pedal_constraints_hold_where_fesmsk_closes_the_loops(exported):
    """OpenSim's closure points, placed by OpenSim's kinematics at fesmsk's closed-form loop
    coordinates (q_from_reduced), coincide: the same loops, built twice."""
    am, path = exported
    pts = _closure_points(path)
    assert len(pts) == 4 and pts[0][0].endswith("foot_r") and pts[1][0].endswith("crank")
    for phi in (0.0, 0.7, 2.5, 4.4):
        q = am.q_from_reduced(phi)
        coords = _coords(am, q)
        out = _probe({"model": str(path), "assemble": {"crank": float(phi)},
                      "guess": {k: v for k, v in coords.items() if k != "crank"},
                      "points": pts})
        P = np.array(out["points"])
        assert np.max(np.abs(P[0] - P[1])) < 1e-12 and np.max(np.abs(P[2] - P[3])) < 1e-12
        for c, v in coords.items():          # and OpenSim's assembly leaves them there
            assert out["assembled"][c] == pytest.approx(v, abs=1e-9), c


def test_visuals_are_where_pinocchio_places_them(exported):
    """Every visual of fesmsk's model (the human meshes, the ergometer's boxes and cylinders)
    is an attached geometry of the exported model, and OpenSim's kinematics place its frame at
    the default pose (the closed loop at crank 0) where Pinocchio's updateGeometryPlacements
    does, to 1e-9; the meshes are found in Geometry/ (no "Couldn't find file" from OpenSim)
    with fesmsk's scale factors."""
    from _osim_visuals import check_visuals
    am, path = exported
    assert check_visuals(am, path, am.q_from_reduced(0.0), _probe) == 30


def test_cli_export_and_a_fesmsk_motion_play_on_the_model(tmp_path):
    from fesmsk.cli import main
    from fesmsk.io.opensim import write_mot
    out = tmp_path / "p01"
    assert main(["model", "export-osim", "--height-m", "1.70", "--mass-kg", "65", "--sex",
                 "female", "--ergometer", "cycle", "--crank-length-m", "0.16",
                 "--out", str(out)]) == 0
    osim_file = out / "subject.osim"
    assert osim_file.is_file() and (out / "subject.urdf").is_file()
    # a motion as fesmsk writes it (the columns of `fesmsk optimise`'s motion.mot)
    from fesmsk.ergometers.assembly import build_cycle_model
    from fesmsk.ergometers.cycle import CycleGeometry
    t = segment_table(Subject(height_m=1.70, mass_kg=65.0, sex="female"))
    am = build_cycle_model(t, CycleGeometry(0.65, 0.05, 0.16, 1.2))
    phis = np.linspace(0, 2 * np.pi, 13)
    cols = {}
    for phi in phis:
        q = am.q_from_reduced(phi)
        for j in range(1, am.model.njoints):
            cols.setdefault(am.model.names[j], []).append(q[am.model.joints[j].idx_q])
    for k, v in am.locked_joints.items():
        cols[k] = [v] * phis.size
    mot = write_mot(tmp_path / "motion.mot", phis / 4.4, {k: np.array(v) for k, v in
                                                          cols.items()}, angular=list(cols))
    res = _probe({"model": str(osim_file), "table": str(mot)})
    assert res["table_rows"] == phis.size
    assert set(res["table_columns"]) == set(res["coordinates"])   # every column plays
    assert res["constraints"] == 2


def test_cli_rowing_export_loads_in_opensim(tmp_path):
    """`fesmsk model export-osim --ergometer rowing` (formerly refused) writes a model OpenSim
    loads and initialises, with the seat and handle sliders and the 2 foot welds (the
    dynamics checks: tests/test_osim_rowing.py)."""
    import xml.etree.ElementTree as ET

    from fesmsk.cli import main
    out = tmp_path / "row"
    assert main(["model", "export-osim", "--height-m", "1.80", "--mass-kg", "75", "--sex",
                 "male", "--ergometer", "rowing", "--seat-min-m", "0.35",
                 "--seat-max-m", "0.75", "--out", str(out)]) == 0
    root = ET.parse(out / "subject.osim").getroot()
    assert {j.get("name") for j in root.iter("SliderJoint")} == {"seat_slide", "handle_slide"}
    res = _probe({"model": str(out / "subject.osim")})
    assert res["constraints"] == 2 and "seatToBase" in res["coordinates"]


def test_passive_forward_simulation_equals_fesmsk_reduced_dynamics(exported):
    """1 s of the legs on the crank under gravity alone (no muscles, load or passive torques):
    OpenSim's Manager on the full constrained multibody model against fesmsk's reduced 1-DOF
    crank dynamics (Kane projection, CasADi) integrated by scipy's DOP853 (rtol 1e-11)."""
    from scipy.integrate import solve_ivp

    from fesmsk.ergometers.dynamics import ReducedCycleDynamics
    am, path = exported
    rd = ReducedCycleDynamics(am)
    fwd = rd.forward()

    def rhs(_t, y):
        return [y[1], float(fwd(y[0], y[1], 0.0))]

    phi0, w0 = 0.3, 4.0
    times = np.linspace(0.0, 1.0, 11)
    sol = solve_ivp(rhs, (0.0, 1.0), [phi0, w0], method="DOP853", rtol=1e-11, atol=1e-12,
                    t_eval=times)
    assert sol.success
    q0 = am.q_from_reduced(phi0)
    u0 = am.v_from_reduced(phi0, w0)
    free = {k: v for k, v in _coords(am, q0).items() if not k.startswith("ankle")}
    out = _probe({"model": str(path), "simulate": {"q": free, "u": _coords(am, u0, "v"),
                                                   "times": times.tolist()}})
    worst = 0.0
    for phi, row in zip(sol.y[0], out["trajectory"]):
        for c, v in _coords(am, am.q_from_reduced(phi)).items():
            worst = max(worst, abs(row[c] - v))
    # the crank turns ~4 rad in the second; every coordinate within 1e-3 rad (issue 22)
    assert abs(out["trajectory"][-1]["crank"] - phi0) > 1.0
    print(f"passive 1 s: largest coordinate difference {worst:.2e} rad")
    assert worst < 1e-3, worst


def test_muscle_lengths_and_moment_arms_equal_fesmsk(exported):
    """OpenSim's GeometryPath (fixed, conditional and moving points) on the exported muscles
    against fesmsk's MuscleGeometry on the assembled model, on a hip x knee grid: lengths
    and moment arms to 1e-6 m (issue 22)."""
    from fesmsk.muscles.geometry import MuscleGeometry
    am, path = exported
    geo = MuscleGeometry(am)
    hips = np.radians([-10.3, 20.6, 50.1, 80.45, 109.7])     # off the spline knots (1°)
    knees = np.radians([5.37, 40.71, 75.22, 110.9, 139.46])
    states, Q = [], []
    for h in hips:
        for k in knees:
            q = np.array(am.q_from_reduced(0.0))
            for s in "rl":
                q[am.joint_q_index(f"hip_flexion_{s}")] = h
                q[am.joint_q_index(f"knee_flexion_{s}")] = k
            Q.append(q)
            states.append(_coords(am, q))
    coords = ["hip_flexion_r", "knee_angle_r", "hip_flexion_l", "knee_angle_l"]
    out = _probe({"model": str(path), "muscles": {"states": states, "coordinates": coords}})
    assert sorted(out["muscle_names"]) == sorted(geo.names)
    col = [out["muscle_names"].index(n) for n in geo.names]
    L, R = geo.lengths_and_moment_arms(np.array(Q))
    fes_coord = {"hip_flexion_r": ("hip_flexion_r", 1.0), "knee_angle_r": ("knee_flexion_r", -1.0),
                 "hip_flexion_l": ("hip_flexion_l", 1.0), "knee_angle_l": ("knee_flexion_l", -1.0)}
    worst_l = worst_r = 0.0
    for n, row in enumerate(out["muscles"]):
        worst_l = max(worst_l, np.max(np.abs(np.array(row["length"])[col] - L[n])))
        for c in coords:
            fc, sgn = fes_coord[c]
            r_fes = sgn * R[n][:, geo.coordinates.index(fc)]
            worst_r = max(worst_r, np.max(np.abs(np.array(row["moment_arm"][c])[col] - r_fes)))
    print(f"muscle paths: largest length difference {worst_l:.2e} m, moment arm {worst_r:.2e} m")
    assert worst_l < 1e-6 and worst_r < 1e-6


def test_fesmsk_curves_equal_opensims_own_curve_functions():
    """fesmsk's default De Groote curves against DeGrooteFregly2016Muscle's own calc*
    functions (OpenSim 4.6, default properties) on grids over their domains: the same
    constants, so equal to rounding; the paper's 3-decimal set differs by up to 1.8e-2."""
    from fesmsk.muscles import curves as C
    l = np.linspace(0.2, 1.8, 33)
    v = np.linspace(-1.0, 1.0, 21)
    fv = np.linspace(0.05, 1.75, 18)
    lt = np.linspace(1.0, 1.06, 13)
    ft = np.linspace(0.0, 1.5, 16)
    out = _probe({"curves": {"fibre_length": l.tolist(), "fibre_velocity": v.tolist(),
                             "force_velocity": fv.tolist(), "tendon_length": lt.tolist(),
                             "tendon_force": ft.tolist()}})["curves"]
    ours = {"active": C.active_force_length(l), "passive": C.passive_force_length(l),
            "velocity": C.force_velocity(v), "velocity_inverse": C.force_velocity_inverse(fv),
            "tendon": C.tendon_force_length(lt), "tendon_inverse": C.tendon_force_length_inverse(ft)}
    worst = {k: float(np.max(np.abs(np.array(out[k]) - ours[k]))) for k in ours}
    P = "degroote2016-paper"
    paper = max(np.max(np.abs(np.array(out["active"]) - C.active_force_length(l, P))),
                np.max(np.abs(np.array(out["passive"]) - C.passive_force_length(l, P))))
    print(f"curves: fesmsk default vs OpenSim {max(worst.values()):.1e}; paper set {paper:.1e}")
    assert max(worst.values()) < 1e-12, worst
    assert paper > 1e-3                     # the named variant is a different curve


def _force_states(am, n, seed):
    rng = np.random.default_rng(seed)
    reqs, qs = [], []
    for _ in range(n):
        phi = rng.uniform(0, 2 * np.pi)
        q = am.q_from_reduced(phi)
        v = am.v_from_reduced(phi, rng.uniform(-6, 6))
        a = float(rng.uniform(0.05, 1.0))
        reqs.append({"q": _coords(am, q), "u": _coords(am, v, "v"), "activation": a})
        qs.append((q, v, a))
    return reqs, qs


def test_muscle_forces_equal_fesmsk_own_curves(exported):
    """OpenSim's DeGrooteFregly2016Muscle (rigid tendon) at 8 random postures, joint speeds
    and activations against fesmsk's own MuscleLayer.muscle_forces (default curve constants =
    OpenSim's): the active fibre force along the tendon and the total (active + passive) to
    1e-6 of F_max and to 1e-6 of the force itself where it exceeds 1 % of F_max (issue 22)."""
    from fesmsk.muscles.layer import MuscleLayer
    am, path = exported
    layer = MuscleLayer(am)
    reqs, qs = _force_states(am, 8, 9)
    out = _probe({"model": str(path), "muscles": {"states": [], "coordinates": [],
                                                  "forces": reqs}})
    col = [out["muscle_names"].index(n) for n in layer.muscle_names]
    worst_act = worst_tot = worst_rel = 0.0
    for (q, v, a), row in zip(qs, out["forces"]):
        act_os = np.array(row["active"])[col]
        tot_os = act_os + np.array(row["passive"])[col]
        act = layer.muscle_forces(q, v, a, passive=False)
        tot = layer.muscle_forces(q, v, a)
        worst_act = max(worst_act, np.max(np.abs(act_os - act) / layer.f_max))
        worst_tot = max(worst_tot, np.max(np.abs(tot_os - tot) / layer.f_max))
        big = np.abs(tot_os) > 0.01 * layer.f_max
        worst_rel = max(worst_rel, np.max(np.abs(tot_os - tot)[big] / np.abs(tot_os[big])))
    print(f"muscle force vs OpenSim: active {worst_act:.1e} F_max, total {worst_tot:.1e} F_max, "
          f"{worst_rel:.1e} of the force")
    assert worst_act < 1e-6 and worst_tot < 1e-6 and worst_rel < 1e-6


@pytest.fixture(scope="module")
def exported_compliant(tmp_path_factory):
    t = segment_table(Subject(height_m=1.78, mass_kg=72.0, sex="female"))
    am = build_cycle_model(t, default_cycle_geometry(t))
    names = ["vasti_r", "rect_fem_r", "hamstrings_r", "glut_max_r", "gastroc_r", "soleus_r"]
    path = write_osim(am, tmp_path_factory.mktemp("osimc") / "cycle_compliant.osim",
                      muscles=names, tendon="compliant")
    return am, path, names


def test_compliant_tendon_equilibrium_and_rate_equal_opensims(exported_compliant):
    """Compliant tendons: OpenSim's DeGrooteFregly2016Muscle (ignore_tendon_compliance false,
    explicit normalised-tendon-force state) equilibrated by Model.equilibrateMuscles at rest,
    against fesmsk's MuscleLayer(tendon='compliant').equilibrium_tendon_force, within 1e-4
    relative (issue 22); and the tendon-force rate of both at the same state off
    equilibrium (joint speeds, F~_T = 0.97 x equilibrium) to 1e-6 relative."""
    from fesmsk.muscles.layer import MuscleLayer
    am, path, names = exported_compliant
    layer = MuscleLayer(am, muscles=names, tendon="compliant")
    reqs, qs = _force_states(am, 5, 21)
    ft_eq = [layer.equilibrium_tendon_force(q, a) for q, _, a in qs]
    rates_req = [{**r, "tendon_force_norm": list(map(float, 0.97 * f))}
                 for r, f in zip(reqs, ft_eq)]
    out = _probe({"model": str(path), "equilibrium": {
        "states": [{"q": r["q"], "activation": r["activation"]} for r in reqs],
        "rates": rates_req}})
    col = [out["muscle_names"].index(n) for n in layer.muscle_names]
    worst_eq = worst_rate = 0.0
    for (q, v, a), row, f, r_os in zip(qs, out["equilibrium"], ft_eq, out["rates"]):
        f_os = np.array(row["tendon_force_norm"])[col]
        assert np.all(f_os > 0.01)
        worst_eq = max(worst_eq, np.max(np.abs(f_os - f) / f_os))
        rate = layer.tendon_force_rate(q, v, a, 0.97 * f)
        r_os = np.array(r_os)[col]
        worst_rate = max(worst_rate, np.max(np.abs(r_os - rate) / np.max(np.abs(r_os))))
    print(f"compliant tendon: equilibrium {worst_eq:.1e} relative, rate {worst_rate:.1e}")
    assert worst_eq < 1e-4
    assert worst_rate < 1e-6


def test_opensim_inverse_dynamics_on_a_fesmsk_motion_gives_the_crank_torque(exported,
                                                                             tmp_path):
    """A pedalling motion written as fesmsk writes motions (``write_mot``: degrees, .mot
    coordinate names and signs), read back by OpenSim (Storage, GCV splines as its ID tool):
    OpenSim's inverse dynamics mapped onto the crank (τ_crank = Jᵀ τ over the loop, Kane)
    against fesmsk's reduced dynamics M_red(φ) φ̈ + h_red(φ, φ̇) within 2 % of its range
    (issue 22). Analytic crank motion φ(t) = φ0 + ω t + A sin(2π f t)."""
    from fesmsk.ergometers.dynamics import ReducedCycleDynamics
    from fesmsk.io.opensim import write_mot
    am, path = exported
    m = am.model
    t = np.linspace(0.0, 2.0, 201)
    w, A, f = 4.0, 0.3, 0.7
    phi = 0.2 + w * t + A * np.sin(2 * np.pi * f * t)
    dphi = w + A * 2 * np.pi * f * np.cos(2 * np.pi * f * t)
    ddphi = -A * (2 * np.pi * f) ** 2 * np.sin(2 * np.pi * f * t)
    cols = {}
    for p_ in phi:
        q = am.q_from_reduced(p_)
        for j in range(1, m.njoints):
            cols.setdefault(m.names[j], []).append(q[m.joints[j].idx_q])
    for k, v in am.locked_joints.items():
        cols[k] = [v] * t.size
    mot = write_mot(tmp_path / "motion.mot", t, {k: np.array(v) for k, v in cols.items()},
                    angular=list(cols))
    ts = t[20:-20:10]                     # away from the spline ends
    out = _probe({"model": str(path), "inverse_dynamics": {"motion": str(mot),
                                                          "times": ts.tolist()}})
    rd = ReducedCycleDynamics(am)
    M_red, h_red = rd.M(), rd.h()
    by_name = {coordinate_name(m.names[j])[0]: j for j in range(1, m.njoints)}
    crank_os, crank_fes = [], []
    for tk, tau in zip(ts, out["inverse_dynamics"]):
        i = int(round(tk / (t[1] - t[0])))
        J = am.dq_dx(phi[i])
        tau_fes_order = np.zeros(m.nv)
        for n, val in zip(out["coordinates"], tau):
            if n in by_name:
                j = by_name[n]
                tau_fes_order[m.joints[j].idx_v] = coordinate_name(m.names[j])[1] * val
        crank_os.append(float(J @ tau_fes_order))
        crank_fes.append(float(M_red(phi[i])) * ddphi[i] + float(h_red(phi[i], dphi[i])))
    crank_os, crank_fes = np.array(crank_os), np.array(crank_fes)
    err = np.max(np.abs(crank_os - crank_fes)) / np.ptp(crank_fes)
    print(f"inverse dynamics on the motion: crank torque within {err:.2e} of its range")
    assert err < 0.02


def test_opensim_inverse_dynamics_on_a_fesmsk_optimise_motion(tmp_path):
    """`fesmsk optimise` (0.3 s horizon) writes motion.mot; OpenSim reads it (Storage, GCV
    splines as its ID tool) and its inverse dynamics, mapped onto the crank (Jᵀτ), equals
    fesmsk's reduced multibody dynamics M_red φ̈ + h_red on the OCP's own states (φ and the
    cadence state of trajectory.csv, φ̈ by central differences of the cadence) within 2 % of
    the range (issue 22). The model is rebuilt from the subject and the default seat; the
    .mot's leg angles equal its closed-form loop angles (the same geometry)."""
    import csv

    from fesmsk.cli import main
    from fesmsk.ergometers.dynamics import ReducedCycleDynamics
    out = tmp_path / "opt"
    assert main(["optimise", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--duration-s", "0.3", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "trajectory.csv").open()))
    t, phi, w = (np.array([float(r[k]) for r in rows])
                 for k in ("time_s", "crank_rad", "cadence_rad_s"))
    table = segment_table(Subject(1.75, 70.0, "male"))
    am = build_cycle_model(table, default_cycle_geometry(table))
    q = am.q_from_reduced(phi[-1])
    mot = np.loadtxt(out / "motion.mot", skiprows=7)
    labels = (out / "motion.mot").read_text().splitlines()[6].split("\t")
    assert mot[-1, labels.index("knee_angle_r")] == pytest.approx(
        -np.degrees(q[am.joint_q_index("knee_flexion_r")]), abs=1e-6)
    path = write_osim(am, tmp_path / "subject.osim", muscles=False)
    ts = t[2:-2]                                    # away from the spline ends
    res = _probe({"model": str(path), "inverse_dynamics": {"motion": str(out / "motion.mot"),
                                                          "times": ts.tolist()}})
    m = am.model
    by_name = {coordinate_name(m.names[j])[0]: j for j in range(1, m.njoints)}
    rd = ReducedCycleDynamics(am)
    M_red, h_red = rd.M(), rd.h()
    acc = np.gradient(w, t)
    crank_os, crank_fes = [], []
    for k, tau in zip(range(2, t.size - 2), res["inverse_dynamics"]):
        v = np.zeros(m.nv)
        for n, val in zip(res["coordinates"], tau):
            if n in by_name:
                v[m.joints[by_name[n]].idx_v] = coordinate_name(m.names[by_name[n]])[1] * val
        crank_os.append(float(am.dq_dx(phi[k]) @ v))
        crank_fes.append(float(M_red(phi[k])) * acc[k] + float(h_red(phi[k], w[k])))
    crank_os, crank_fes = np.array(crank_os), np.array(crank_fes)
    err = np.max(np.abs(crank_os - crank_fes)) / np.ptp(crank_fes)
    print(f"inverse dynamics on the optimise motion: {err:.2e} of the crank-torque range "
          f"({np.ptp(crank_fes):.2f} N m)")
    assert err < 0.02
    # the trajectory's own torque columns close the same balance (muscle + passive + load +
    # clutch + the trainer's reflected inertia = M_red φ̈ + h_red): fesmsk's crank torques
    cols = sum(np.array([float(r[k]) for r in rows]) for k in (
        "muscle_torque_Nm", "passive_torque_Nm", "load_torque_Nm", "clutch_torque_Nm",
        "vehicle_inertia_torque_Nm"))[2:-2]
    bal = np.max(np.abs(cols - crank_fes)) / np.ptp(crank_fes)
    print(f"trajectory torque columns against M_red phi'' + h_red: {bal:.2e} of the range")
    assert bal < 0.02
    assert np.max(np.abs(cols - crank_os)) / np.ptp(crank_fes) < 0.02
