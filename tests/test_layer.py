"""Muscle layer: Hill forces vs hand-computed De Groote 2016, virtual work, crank-torque conservation."""

import casadi as ca
import numpy as np
import pytest

from fesmsk.anthropometry import Subject, segment_table
from fesmsk.body import build_urdf, load_body
from fesmsk.ergometers.cycle import CycleGeometry, leg_kinematics, leg_lengths
from fesmsk.errors import InputError
from fesmsk.muscles.layer import AndersonTorqueLayer, MuscleLayer

GEOM = CycleGeometry(seat_x_m=0.70, seat_y_m=0.10, crank_length_m=0.15, trunk_rad=1.2)


@pytest.fixture(scope="module")
def body():
    return load_body(build_urdf(segment_table(Subject(1.80, 75.0, "male"))))


@pytest.fixture(scope="module")
def layer(body):
    return MuscleLayer(body)


def _degroote(l_n, v_n, paper=False):
    """De Groote et al. 2016 eq. S2-S4 written out by hand. Default: the constants of OpenSim
    4.6's DeGrooteFregly2016Muscle.h (fesmsk's default set: full-precision b with b11 set for
    f_L(1) = 1, d1/d4 refitted, passive zero at l~ = 0.2); ``paper``: the supplement's printed
    3-decimal constants (SEEDS.md), passive zero at l~ = 1."""
    if paper:
        b = [(0.815, 1.055, 0.162, 0.063), (0.433, 0.717, -0.030, 0.200),
             (0.100, 1.000, 0.354, 0.0)]
        d1, d4, l0 = -0.318, 0.886, 1.0
    else:
        b = [(0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
             (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
             (0.1, 1.0, 0.353553390593274, 0.0)]
        d1, d4, l0 = -0.3211346127989808, 0.8825327733249912, 0.2
    fl = sum(b1 * np.exp(-0.5 * (l_n - b2) ** 2 / (b3 + b4 * l_n) ** 2) for b1, b2, b3, b4 in b)
    x = -8.149 * v_n - 0.374
    fv = d1 * np.log(x + np.sqrt(x * x + 1)) + d4
    c = np.exp(4 * (l0 - 1) / 0.6)
    fp = max((np.exp(4 * (l_n - 1) / 0.6) - c) / (np.exp(4) - c), 0.0)
    return fl, fv, fp


@pytest.mark.parametrize("paper", [False, True])
def test_forces_match_hand_computed_hill_model(layer, body, paper):
    if paper:
        layer = MuscleLayer(body, curve_constants="degroote2016-paper")
    g = layer.geometry
    q = g.q_from_angles("r", 0.6, 1.1, 0.1)[0]
    qd = np.zeros(layer.nv)
    qd[g.v_index["knee_flexion_r"]] = -3.0
    qd[g.v_index["hip_flexion_r"]] = 1.0
    F = layer.muscle_forces(q, qd, 0.6)
    l_mt, r = g.lengths(q), g.moment_arms(q)
    v_mt = -(r @ qd[[g.v_index[c] for c in g.coordinates]])
    L0 = g.lengths(g.q0)                     # free body: q0 is the default pose
    for i, m in enumerate(layer.muscle_names):
        spec = g.muscle_set.lookup(m)[0].mtu
        k = L0[i] / g.muscle_set.default_length_m(m[:-2])     # OpenSim Scale: l_opt, l_ts × k
        l_opt, l_ts = k * spec.l_opt_m, k * spec.l_ts_m
        h = l_opt * np.sin(spec.pennation_rad)
        l_m = np.hypot(h, l_mt[i] - l_ts)
        cos_a = (l_mt[i] - l_ts) / l_m
        v_n = np.clip(v_mt[i] * cos_a / (spec.v_max_lopt_per_s * l_opt), -1, 1)
        fl, fv, fp = _degroote(l_m / l_opt, v_n, paper)
        assert F[i] == pytest.approx(spec.f_max_N * (0.6 * fl * fv + fp) * cos_a, rel=1e-10), m


def test_scaling_keeps_the_generic_fibre_lengths_at_the_default_pose(layer):
    # OpenSim's Scale tool scales l_opt and l_ts with the MTU length at the default pose, so
    # the scaled subject's normalised fibre length there is the generic model's. The scaled
    # default length from the segment scale factors equals the path length of the free body
    # at q = 0 (Pinocchio kinematics); generic lengths by hand for the one-joint glut_max
    # (pelvis -> femur points of the YAML):
    import yaml

    from fesmsk._paths import model_file

    g = layer.geometry
    raw = yaml.safe_load(model_file("muscles", "gait10dof18musc.yaml").read_text())
    fr = raw["frames"] if "frames" in raw else raw
    pts = raw["muscles"]["glut_max"]["path"]
    hip = np.array(fr["hip_in_pelvis_m"])
    xyz = [np.array(p["location_m"]) + (hip if p["body"] == "femur" else 0.0) for p in pts]
    by_hand = float(np.sum(np.linalg.norm(np.diff(np.array(xyz), axis=0), axis=1)))
    assert g.muscle_set.default_length_m("glut_max") == pytest.approx(by_hand, rel=1e-12)
    L0 = g.lengths(g.q0)
    for i, m in enumerate(layer.muscle_names):
        spec = g.muscle_set.lookup(m)[0].mtu
        assert g.muscle_set.default_length_m(m[:-2], g.scales[m[-1]]) == pytest.approx(
            L0[i], rel=1e-9), m
        generic = (g.muscle_set.default_length_m(m[:-2]) - spec.l_ts_m) / spec.l_opt_m
        assert (L0[i] - layer.l_ts[i]) / layer.l_opt[i] == pytest.approx(generic, rel=1e-12)
        assert layer.l_ts[i] / layer.l_opt[i] == pytest.approx(spec.l_ts_m / spec.l_opt_m)


def test_joint_torques_do_virtual_work_of_path_shortening(layer):
    # τ_j = −F ∂l/∂q_j: finite differences of the path lengths (independent of the Jacobians).
    g = layer.geometry
    q = g.q_from_angles("r", 0.9, 0.7, -0.1)[0]
    a = np.linspace(0.1, 1.0, len(layer.muscle_names))
    F = layer.muscle_forces(q, np.zeros(layer.nv), a)
    tau = layer.joint_torques(q, np.zeros(layer.nv), a)
    for c in g.coordinates:
        qp, qm = q.copy(), q.copy()
        qp[g.q_index[c]] += 1e-6
        qm[g.q_index[c]] -= 1e-6
        dl = (g.lengths(qp) - g.lengths(qm)) / 2e-6
        assert tau[g.v_index[c]] == pytest.approx(-(dl @ F), rel=1e-6, abs=1e-6)


def test_casadi_joint_torques_match_numpy(layer):
    g = layer.geometry
    q = g.q_from_angles("l", 1.2, 1.5, 0.0)[0]
    qd = np.linspace(-2, 2, layer.nv)
    a = np.full(len(layer.muscle_names), 0.8)
    f = layer.functions()["joint_torques"]
    assert np.allclose(np.array(f(q, qd, a)).ravel(), layer.joint_torques(q, qd, a), atol=1e-9)
    qs = ca.SX.sym("q", g.model.nq)
    assert isinstance(layer.joint_torques(qs, ca.SX(qd), ca.SX(a)), ca.SX)


def test_isometric_crank_work_over_a_revolution_is_zero(layer):
    # Cadence 0, constant activation, rigid tendon: F depends on l_mt only, so the crank work
    # ∮ τ_crank dφ = −∮ F dl = 0 for every muscle (conservative force, closed path).
    # rect_fem is excluded: its OpenSim ConditionalPathPoint makes l jump by ~0.3 mm when it
    # switches at knee 83.6 deg with the hip at ~119 deg (docs/muscle_geometry.md).
    ct = layer.crank_torque_per_muscle(0.0, GEOM, activation=1.0, n=720)
    dphi = 2 * np.pi / 720
    checked = 0
    for m, tau in ct.items():
        scale = np.abs(tau).sum() * dphi
        if scale > 1e-3 and not m.startswith("rect_fem"):
            assert abs(tau.sum() * dphi) < 2e-3 * scale, m
            checked += 1
    assert checked >= 10


def test_crank_torque_is_jacobian_transpose_of_joint_torques(layer):
    # τ_crank = J_h τ_h + J_k τ_k with J from finite differences of the closed-chain angles.
    phi = np.array([0.3, 2.0, 4.0])
    ct = layer.crank_torque_per_muscle(35.0, GEOM, activation=0.5, crank_angle=phi)
    g = layer.geometry
    thigh, leg, delta = leg_lengths({"thigh_m": g.scales["r"]["thigh_m"],
                                     "shank_m": g.scales["r"]["shank_m"],
                                     "ankle_height_m": 0.0702}, GEOM)
    kin = lambda p: leg_kinematics(p, thigh, leg, 0.15, 0.70, 0.10, 1.2, delta)
    h = 1e-6
    jh = (kin(phi + h).hip_flexion - kin(phi - h).hip_flexion) / (2 * h)
    jk = (kin(phi + h).knee_flexion - kin(phi - h).knee_flexion) / (2 * h)
    k = kin(phi)
    omega = 35 * 2 * np.pi / 60
    Q = g.q_from_angles("r", k.hip_flexion, k.knee_flexion, 0.0)
    Qd = np.zeros((3, layer.nv))
    Qd[:, g.v_index["hip_flexion_r"]] = jh * omega
    Qd[:, g.v_index["knee_flexion_r"]] = jk * omega
    i = layer.index("vasti_r")
    a = np.zeros(len(layer.muscle_names)); a[i] = 0.5
    tau = layer.joint_torques(Q, Qd, a) - layer.joint_torques(Q, Qd, np.zeros_like(a))
    expected = jh * tau[:, g.v_index["hip_flexion_r"]] + jk * tau[:, g.v_index["knee_flexion_r"]]
    F_pas = layer.muscle_forces(Q, Qd, np.zeros_like(a))[:, i]
    r = g.moment_arms(Q)[:, i, :]
    passive = F_pas * (jh * r[:, 0] + jk * r[:, 1])
    assert np.allclose(ct["vasti_r"], expected + passive, rtol=1e-6, atol=1e-6)


def test_names_are_exact(layer, body):
    with pytest.raises(InputError, match="known: hamstrings_r"):
        layer.index("vast")
    with pytest.raises(InputError):
        layer.muscle_forces(layer.geometry.q0, np.zeros(layer.nv), {"vasti": 1.0})
    with pytest.raises(InputError):
        layer.muscle_forces(layer.geometry.q0, np.zeros(layer.nv), 1.5)


def test_compliant_tendon_equilibrium_and_relaxation(body):
    lay = MuscleLayer(body, tendon="compliant")
    q = lay.geometry.q_from_angles("r", 0.8, 1.2, 0.0)[0]
    ft = lay.equilibrium_tendon_force(q, 0.5)
    zero = np.zeros(lay.nv)
    assert np.allclose(lay.tendon_force_rate(q, zero, 0.5, ft), 0.0, atol=1e-9)
    # Above equilibrium the isometric tendon force must fall (fibre lengthens), below rise.
    assert np.all(lay.tendon_force_rate(q, zero, 0.5, ft + 0.05) < 0)
    assert np.all(lay.tendon_force_rate(q, zero, 0.5, np.maximum(ft - 0.05, 0.01)) > 0)
    # Short tendons (l_ts < l_opt: bifemsh, glut_max) stretch little, so the equilibrium force
    # is close to the rigid-tendon isometric force.
    rigid = MuscleLayer(body).muscle_forces(q, zero, 0.5)
    short = [lay.index(m) for m in ("bifemsh_r", "glut_max_r")]
    assert np.allclose(lay.muscle_forces(q, zero, 0.5, ft)[short], rigid[short], rtol=0.05)


def test_anderson_layer_at_optimum_gives_t_max(body):
    # Jafari 2022 eq. 1-2 at θ = θ0 and θ̇ = 0: T = T_max (A_TA = A_TV = 1); quad extends.
    lay = AndersonTorqueLayer.from_jafari2022(body, "S1")
    quad = next(g for g in lay.generators if g.name == "quad")
    m = lay._geom.model
    q = np.zeros(m.nq)
    q[m.joints[m.getJointId("knee_flexion_r")].idx_q] = quad.theta0_rad
    tau = lay.joint_torques(q, np.zeros(m.nv), 1.0)
    # T_max = 0.163 m g H for S1 (Table II): 0.163 * 72.8 * 9.81 * 1.748
    expected = -0.163 * 72.8 * 9.81 * 1.748
    iv = m.joints[m.getJointId("knee_flexion_r")].idx_v
    hams = next(g for g in lay.generators if g.name == "hams")
    from fesmsk.muscles.curves import anderson_torque_angle
    hams_tau = hams.t_max_Nm * anderson_torque_angle(quad.theta0_rad, hams.theta0_rad, hams.delta_theta_rad)
    assert tau[iv] == pytest.approx(expected + hams_tau, rel=1e-9)


def test_assembled_cycle_with_locked_ankles_matches_free_body(body):
    # The cycle assembly merges the feet into the shanks at the orthosis angle; the same
    # posture on the free body (ankle joint set to that angle) must give the same torques.
    from fesmsk.ergometers import build_cycle_model
    table = segment_table(Subject(1.80, 75.0, "male"))
    geom = CycleGeometry(seat_x_m=0.70, seat_y_m=0.10, crank_length_m=0.15, trunk_rad=1.2,
                         ankle_dorsiflexion_rad=0.2)
    am = build_cycle_model(table, geom)
    on_cycle, free = MuscleLayer(am), MuscleLayer(body)
    assert "ankle_dorsiflexion_r" not in on_cycle.geometry.coordinates
    q = am.q_from_reduced(0.7)
    qb = free.geometry.q0.copy()
    for k, v in am.body_angles(q).items():
        qb[free.geometry.q_index[k]] = v
    ta = on_cycle.joint_torques(q, np.zeros(am.model.nv), 1.0)
    tb = free.joint_torques(qb, np.zeros(free.nv), 1.0)
    for c in on_cycle.geometry.coordinates:
        assert ta[on_cycle.geometry.v_index[c]] == pytest.approx(tb[free.geometry.v_index[c]], rel=1e-9)
    ca_, cb = (x.crank_torque_per_muscle(35, geom, n=8) for x in (on_cycle, free))
    assert all(np.allclose(ca_[m], cb[m], atol=1e-9) for m in ca_)


def test_rowing_model_joint_torques_match_free_body(body):
    # Rowing assembly (pelvis tilt joint, sliding seat): same posture, same muscle torques.
    from fesmsk.ergometers import build_rowing_model
    from fesmsk.ergometers.rowing import RowingGeometry
    am = build_rowing_model(segment_table(Subject(1.80, 75.0, "male")), RowingGeometry(seat_min_m=0.4))
    on_rower, free = MuscleLayer(am), MuscleLayer(body)
    q = am.q_from_reduced(0.6)
    qb = free.geometry.q0.copy()
    for k, v in am.body_angles(q).items():
        qb[free.geometry.q_index[k]] = v
    ta = on_rower.joint_torques(q, np.zeros(am.model.nv), 0.7)
    tb = free.joint_torques(qb, np.zeros(free.nv), 0.7)
    for c in free.geometry.coordinates:
        assert ta[on_rower.geometry.v_index[c]] == pytest.approx(tb[free.geometry.v_index[c]], rel=1e-9)


def test_mx_inputs_and_grid_shaped_crank_angles(layer):
    # MX (Opti-style) inputs build an expression equal to the numeric torques.
    g = layer.geometry
    q, qd = ca.MX.sym("q", g.model.nq), ca.MX.sym("qd", layer.nv)
    a = ca.MX.sym("a", len(layer.muscle_names))
    f = ca.Function("tau_mx", [q, qd, a], [layer.joint_torques(q, qd, a)])
    q0 = g.q_from_angles("r", 0.8, 1.0, 0.0)[0]
    qd0 = np.linspace(-1, 1, layer.nv)
    a0 = np.full(len(layer.muscle_names), 0.4)
    assert np.allclose(np.array(f(q0, qd0, a0)).ravel(), layer.joint_torques(q0, qd0, a0), atol=1e-9)
    # A 2-D grid of crank angles keeps its shape and equals the flat evaluation.
    phi = np.linspace(0, 2 * np.pi, 6, endpoint=False).reshape(2, 3)
    grid = layer.crank_torque_per_muscle(35.0, GEOM, crank_angle=phi)
    flat = layer.crank_torque_per_muscle(35.0, GEOM, crank_angle=phi.ravel())
    assert grid["vasti_r"].shape == (2, 3) and np.allclose(grid["vasti_r"].ravel(), flat["vasti_r"])


def test_casadi_numeric_backend_matches_pinocchio_route(body, layer):
    fast = MuscleLayer(body, numeric_backend="casadi")
    a, b = (x.crank_torque_per_muscle(35.0, GEOM, activation=0.7, n=24) for x in (layer, fast))
    assert all(np.allclose(a[m], b[m], atol=1e-9) for m in a)
    with pytest.raises(InputError):
        MuscleLayer(body, numeric_backend="jax")


def test_unreachable_seat_raises_infeasible(layer):
    # Crank centre 1.5 m ahead of the hip: beyond thigh + leg (~0.97 m) at every crank angle.
    from fesmsk.errors import InfeasibleError
    with pytest.raises(InfeasibleError):
        layer.crank_torque_per_muscle(35.0, CycleGeometry(seat_x_m=1.5, seat_y_m=0.1,
                                                          crank_length_m=0.15), n=8)
    with pytest.raises(InputError):
        layer.crank_torque_per_muscle(-5.0, GEOM)
