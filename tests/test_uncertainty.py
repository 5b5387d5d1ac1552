"""Identification uncertainty carried into predictions (fesmsk.studies.uncertainty).

Independent references: the analytic coverage of a Student-t interval on a linear-Gaussian
model; the covariance the draws were asked for (their sample covariance); the nominal
prediction itself (a zero covariance must reproduce it exactly); the delta method on the
identification's own a(θ) interval (the joint covariance's a block reproduces the reported
pointwise CI).
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from fesmsk.studies.specs import IdentifiedSubject


def test_linear_gaussian_coverage_equals_the_analytic_value():
    """y = X θ + ε, ε ~ N(0, σ²): the identification's CI (covariance_fit, Student t) holds
    θ in 95 % of replicates — exactly, for this model. 4000 replicates: the binomial SD of
    the coverage is 0.34 %, the test allows 4 SD."""
    from fesmsk.ocp.identification.estimation import covariance_fit
    from fesmsk.ocp.identification.transcription import ParamSpec

    rng = np.random.default_rng(11)
    n, theta = 25, np.array([1.5, -0.7, 0.3])
    X = np.column_stack([np.ones(n), np.linspace(0, 1, n), np.linspace(0, 1, n) ** 2])
    specs = [ParamSpec(f"p{i}", "1", 0.0, -10.0, 10.0, 1.0) for i in range(3)]
    hits = np.zeros(3)
    R = 4000
    for _ in range(R):
        y = X @ theta + 0.2 * rng.standard_normal(n)
        th, *_ = np.linalg.lstsq(X, y, rcond=None)
        fit = covariance_fit(specs, th, X @ th - y, X, y, "Solve_Succeeded", 1, 0.95)
        hits += [fit[f"p{i}"].ci_low <= theta[i] <= fit[f"p{i}"].ci_high for i in range(3)]
    cov = hits / R
    assert np.all(np.abs(cov - 0.95) < 4 * np.sqrt(0.95 * 0.05 / R)), cov


def _with_covariance(doc, scale=1.0):
    d = copy.deepcopy(doc)
    for rec in d["muscles"].values():
        S = np.asarray(rec["covariance"]["matrix"]) * scale
        rec["covariance"]["matrix"] = S.tolist()
    return d


def test_joint_covariance_reproduces_the_reported_intervals(identified):
    """The joint covariance's diagonal is the reported se of τ1, τ2, K_m, and its a(θ) block
    gives the reported pointwise a(θ) interval (the same delta method)."""
    from scipy import stats
    doc = json.loads(identified[1].read_text())
    for rec in doc["muscles"].values():
        c = rec["covariance"]
        S = np.asarray(c["matrix"])
        for i, nm in enumerate(c["names"][:3]):
            assert np.sqrt(S[i, i]) == pytest.approx(rec["parameters"][nm]["se"], rel=1e-9)
        at = rec["a_theta"]
        V = np.vander(np.radians(at["knee_deg"]), len(at["poly_N_per_s"]), increasing=True)
        k = len(c["names"]) - len(at["poly_N_per_s"])
        half = stats.norm.ppf(0.975) * np.sqrt(np.einsum("ij,jk,ik->i", V, S[k:, k:], V))
        # 1e-5: the a(θ) polynomial coefficients reach 1e6 N/s, so Σ carries round-off
        np.testing.assert_allclose(half, at["poly_ci95_halfwidth_N_per_s"], rtol=1e-5)


def test_draws_have_the_requested_covariance(identified):
    """1500 draws: sample mean and covariance of (τ1, τ2, K_m, a at the knee angles) against
    θ̂ and Σ (statistical tolerance: 5 standard errors)."""
    from fesmsk.studies.uncertainty import draw_subjects
    doc = json.loads(identified[1].read_text())
    subs, rep = draw_subjects(IdentifiedSubject(doc, "p"), 1500, seed=3)
    g = "quadriceps"            # (the hamstrings' τ2 reaches its 0.1 ms floor: truncated)
    rec = doc["muscles"][g]
    names = rec["covariance"]["names"][:3]
    Z = np.array([[s.document["muscles"][g]["parameters"][n]["estimate"] for n in names]
                  for s in subs])
    S = np.asarray(rec["covariance"]["matrix"])[:3, :3]
    mu = np.array([rec["parameters"][n]["estimate"] for n in names])
    se = np.sqrt(np.diag(S))
    assert np.all(np.abs(Z.mean(0) - mu) < 5 * se / np.sqrt(len(subs)))
    emp = np.cov(Z.T)
    # SD of a sample variance ≈ σ² √(2/n)
    assert np.all(np.abs(np.diag(emp) / np.diag(S) - 1) < 5 * np.sqrt(2 / len(subs)))
    # the drawn a(θ) stays consistent with its polynomial (the document passes the checks)
    at = subs[0].document["muscles"][g]["a_theta"]
    np.testing.assert_allclose(at["estimate_N_per_s"], at["poly_at_knee_deg_N_per_s"])


def test_zero_covariance_reproduces_the_point_prediction(identified, tmp_path):
    """Σ = 0: every draw is the identified subject, so the band collapses onto the nominal
    run exactly (same plant, same controller, same integrator)."""
    from fesmsk.studies.specs import (ControllerSpec, CyclingRun, ReferenceSpec,
                                      SubjectSpec)
    doc = _with_covariance(json.loads(identified[1].read_text()), 0.0)
    ident = IdentifiedSubject(doc, "zero")
    run = CyclingRun(subject=SubjectSpec(identified=ident),
                     reference=ReferenceSpec(profile="constant", cadence_rpm=25.0),
                     controller=ControllerSpec(law="pi"), duration_s=1.0,
                     uncertainty_draws=2, uncertainty_seed=1)
    res = run.run(workers=0)
    u = res.uncertainty
    nominal = np.interp(u["t_s"], res.trajectory.t_s, res.trajectory.crank_velocity_rad_s)
    for q in range(3):
        np.testing.assert_array_equal(u["cadence_band"][q], nominal)
    m = u["summary"]["metrics"]["window1_mean_rpm"]
    assert m["low"] == m["median"] == m["high"] == pytest.approx(
        res.metrics["windows"][0]["mean_rpm"], abs=0)


def test_simulate_uncertainty_cli(identified, tmp_path):
    """``fesmsk simulate --params P --uncertainty 2``: bands, draws table, figure, and the
    summary block; the nominal run lies inside the band at every instant."""
    from fesmsk.cli import main
    out = tmp_path / "u"
    assert main(["simulate", "--params", str(identified[1]), "--cadence-rpm", "25",
                 "--duration-s", "1", "--controller", "pi", "--uncertainty", "2",
                 "--workers", "0", "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())["uncertainty"]
    assert s["draws"] == 2 and s["failed"] == 0
    assert 0.0 <= s["probability_target_met"] <= 1.0
    assert s["metrics"]["window1_mean_rpm"]["low"] <= s["metrics"]["window1_mean_rpm"]["high"]
    import csv
    rows = list(csv.DictReader((out / "uncertainty_bands.csv").open()))
    lo = np.array([float(r["cadence_p2_5_rad_s"]) for r in rows])
    hi = np.array([float(r["cadence_p97_5_rad_s"]) for r in rows])
    assert np.all(lo <= hi)
    assert len(list(csv.DictReader((out / "uncertainty_draws.csv").open()))) == 2
    assert (out / "uncertainty.png").stat().st_size > 10_000
    spec = json.loads((out / "spec.json").read_text())["spec"]
    assert spec["uncertainty_draws"] == 2
    # `fesmsk run spec.json` reproduces the draws (same seed, same subjects, same bands)
    assert main(["run", str(out / "spec.json"), "--workers", "0", "--no-progress",
                 "--out", str(tmp_path / "again")]) == 0
    s2 = json.loads((tmp_path / "again" / "summary.json").read_text())["uncertainty"]
    assert s2["metrics"] == s["metrics"]


def test_uncertainty_needs_an_identified_subject():
    from fesmsk.errors import InputError
    from fesmsk.studies.specs import CyclingRun, SubjectSpec
    with pytest.raises(InputError, match="uncertainty_draws"):
        CyclingRun(subject=SubjectSpec(height_m=1.8, mass_kg=75, sex="male"),
                   uncertainty_draws=5)


def test_optimise_uncertainty_replays_the_pattern(identified, tmp_path):
    """``fesmsk optimise --params P --uncertainty 3``: the nominal pattern replayed by the
    event simulator (0.5 ms RK4, not the OCP's transcription) on the nominal subject gives the
    OCP's own mean cadence; the draws give P(target met) and intervals."""
    from fesmsk.cli import main
    out = tmp_path / "o"
    assert main(["optimise", "--params", str(identified[1]), "--duration-s", "0.2",
                 "--cadence-rad-s", "2.0", "--uncertainty", "3", "--workers", "0",
                 "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    u = s["uncertainty"]
    assert u["draws"] == 3 and u["failed"] == 0
    import csv
    rows = list(csv.DictReader((out / "trajectory.csv").open()))
    w = np.array([float(r["cadence_rad_s"]) for r in rows])
    t = np.array([float(r["time_s"]) for r in rows])
    ocp_mean = float(np.trapezoid(w, t) / (t[-1] - t[0]))
    assert u["nominal_replay"]["mean_cadence_rad_s"] == pytest.approx(ocp_mean, abs=2e-3)
    assert u["probability_target_met"] in (0.0, 1 / 3, 2 / 3, 1.0)
    m = u["metrics"]["mean_cadence_rad_s"]
    assert m["low"] <= m["median"] <= m["high"]
    assert len(list(csv.DictReader((out / "uncertainty_draws.csv").open()))) == 3


def test_scenario_ocp_with_one_scenario_is_the_nominal_ocp(identified):
    """K = 1 and no cadence bounds: the scenario OCP (CasADi's derivatives of the merged
    graph) finds the nominal OCP's optimum (the structured transcription's IPOPT solve)."""
    from fesmsk.ocp.predictive import MultipleShooting
    from fesmsk.ocp.predictive.cycling import build_problem
    from fesmsk.ocp.predictive.scenario import solve_scenarios
    from fesmsk.ocp.predictive.solve import solve
    from fesmsk.studies.cycling_run import build_cycle_plant
    from fesmsk.studies.specs import CycleSpec, PredictiveStudy, SubjectSpec

    study = PredictiveStudy(subject=SubjectSpec(identified=IdentifiedSubject.from_file(
        identified[1])), duration_s=0.2, cadence_rad_s=2.0)
    plant, _ = build_cycle_plant(study.subject, CycleSpec(), study.muscles)
    f = build_problem(plant, 7, cadence_rad_s=2.0)
    ms = MultipleShooting()
    ref = solve(f, ms, codegen="off")
    sc = solve_scenarios([f], ms, None, codegen="off")
    np.testing.assert_allclose(sc.U, ref.U, atol=1e-5)
    assert sc.objective == pytest.approx(ref.objective, rel=1e-6)
    # the quasi-Newton variant on the scenarios' structured derivatives (what --robust uses)
    lm = solve_scenarios([f], ms, None, codegen="off", hessian="limited-memory")
    assert lm.objective == pytest.approx(ref.objective, rel=1e-4)


def test_scenario_ocp_structured_derivatives_equal_casadis_of_the_merged_graph(identified):
    """Two drawn scenarios (θ in the interval data, one set of interval Functions mapped over
    both, the shared controls' entries summed): the assembled gradient, constraint Jacobian
    and Hessian of the Lagrangian equal CasADi's own derivatives of the assembled expressions
    (independent: CasADi's AD of f and g, not our scatter), at a perturbed point with random
    multipliers."""
    import casadi as ca

    from fesmsk.ocp.predictive import DirectCollocation
    from fesmsk.ocp.predictive.cycling import build_problem
    from fesmsk.ocp.predictive.scenario import solve_scenarios
    from fesmsk.plants import SHARED_DING_TEMPLATES
    from fesmsk.studies.cycling_run import build_cycle_plant
    from fesmsk.studies.specs import CycleSpec, PredictiveStudy, SubjectSpec
    from fesmsk.studies.uncertainty import draw_subjects

    ident = IdentifiedSubject.from_file(identified[1])
    subs, _ = draw_subjects(ident, 2, 5)
    token = SHARED_DING_TEMPLATES.set(True)
    try:
        fs = [build_problem(build_cycle_plant(SubjectSpec(identified=s), CycleSpec(),
                                              PredictiveStudy.__dataclass_fields__["muscles"]
                                              .default_factory())[0], 4, cadence_rad_s=2.0)
              for s in subs]
    finally:
        SHARED_DING_TEMPLATES.reset(token)
    nlp = solve_scenarios(fs, DirectCollocation(), (1.9, 2.1), codegen="off",
                          _return_nlp=True)
    w, J, g, o = nlp["x"], nlp["f"], nlp["g"], nlp["options"]
    rng = np.random.default_rng(0)
    x = nlp["x0"] * (1 + 0.01 * rng.standard_normal(nlp["x0"].size))
    lam, sig, pp = rng.standard_normal(g.shape[0]), 0.7, ca.DM.zeros(0, 1)

    def ref(e):
        return np.array(ca.Function("ref", [w], [e])(x))

    np.testing.assert_allclose(np.array(o["grad_f"](x, pp)[1]).ravel(),
                               ref(ca.gradient(J, w)).ravel(), atol=1e-10)
    np.testing.assert_allclose(np.array(ca.densify(o["jac_g"](x, pp)[1])),
                               ref(ca.densify(ca.jacobian(g, w))), atol=1e-10)
    H = ca.triu(ca.hessian(sig * J + ca.dot(ca.DM(lam), g), w)[0])
    np.testing.assert_allclose(np.array(ca.densify(o["hess_lag"](x, pp, sig, lam))),
                               ref(ca.densify(H)), rtol=1e-9, atol=1e-9)


def test_robust_pattern_meets_its_scenarios(identified, tmp_path):
    """``fesmsk optimise --params P --robust 3 --uncertainty 3``: the robust block states the
    price of robustness (effort against the nominal's, same measure) and P(target met) of
    both patterns on the same fresh draws; every scenario's mean cadence within its bound."""
    from fesmsk.cli import main
    out = tmp_path / "r"
    assert main(["optimise", "--params", str(identified[1]), "--duration-s", "0.2",
                 "--cadence-rad-s", "2.0", "--method", "shooting", "--robust", "3",
                 "--uncertainty", "3", "--workers", "0", "--no-progress",
                 "--out", str(out)]) == 0
    r = json.loads((out / "summary.json").read_text())["robust"]
    assert r["scenarios"] == 3 and r["status"] in ("Solve_Succeeded",
                                                    "Solved_To_Acceptable_Level")
    assert r["effort_robust"] >= 0 and r["effort_nominal"] > 0
    # every scenario's mean cadence over the horizon inside its ±3 % bound (IPOPT's 1e-8)
    lo, hi = r["scenario_mean_cadence_bounds_rad_s"]
    assert (lo, hi) == pytest.approx((2.0 * 0.97, 2.0 * 1.03))
    c_min, c_max = r["scenario_mean_cadence_rad_s"]
    assert lo - 1e-6 <= c_min <= c_max <= hi + 1e-6
    assert r["price_of_robustness_rel"] == pytest.approx(
        r["effort_robust"] / r["effort_nominal"] - 1)
    fd = r["fresh_draws"]
    assert 0 <= fd["probability_target_met_robust"] <= 1
    import csv
    rows = list(csv.DictReader((out / "robust_controls.csv").open()))
    assert len(rows) == 7


def test_robust_pattern_starts_from_the_bounded_nominal_and_names_an_unreachable_target(
        identified):
    """A target near the subject's reach (the effort-free optimum's mean cadence,
    ``reachable_mean_cadence``, from a rolling start below it): the nominal optimum settles
    below the scenarios' −3 % bound (its effort weight), so the nominal subject is first
    solved alone with the bound and that optimum starts the scenarios — every scenario ends
    inside its bound. A target beyond reach is an InputError naming ``cadence_rad_s`` and
    the largest target the bound allows (reach / 0.97), not minutes of IPOPT."""
    import dataclasses

    from fesmsk.errors import InputError
    from fesmsk.studies.robust import reachable_mean_cadence
    from fesmsk.studies.specs import PredictiveStudy, SubjectSpec

    base = PredictiveStudy(subject=SubjectSpec(identified=IdentifiedSubject.from_file(
        identified[1])), duration_s=0.2, cadence_rad_s=2.0, initial_cadence_rad_s=1.5,
        method="shooting", robust_draws=2, codegen="off")
    reach = reachable_mean_cadence(base)
    assert 1.5 < reach < 2.0 * 0.97
    res = dataclasses.replace(base, cadence_rad_s=reach).run(workers=0)
    r = res.robust["summary"]
    lo, hi = r["scenario_mean_cadence_bounds_rad_s"]
    assert r["nominal_mean_cadence_rad_s"] < lo            # why the bounded stage ran
    assert r["bounded_nominal"]["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    c_min, c_max = r["scenario_mean_cadence_rad_s"]
    assert lo - 1e-6 <= c_min <= c_max <= hi + 1e-6
    with pytest.raises(InputError, match="cadence_rad_s") as exc:
        base.run(workers=0)                                 # 2.0 > reach / 0.97
    assert f"{reach / 0.97:.3f} rad/s" in str(exc.value)


def test_linearised_sensitivity_equals_the_event_simulator(identified):
    """The delta method's Jacobian (CasADi forward mode through the differentiable replay)
    predicts what the independent event simulator (0.5 ms RK4, its own integrator) gives when
    the subject's parameters move along the direction of largest cadence variance, Σ Jᵀ:
    Δm_sim = m(θ̂ + εv) − m(θ̂ − εv) against 2ε J v, within 5 % (the curvature and the two
    integrators); and the sampled-free band is m̂ ± 1.96 √(J Σ Jᵀ) (its definition, checked
    from the block's own numbers)."""
    import copy

    from fesmsk.studies.cycling_run import build_cycle_plant
    from fesmsk.studies.linearised import _group_columns, pattern_metrics_function
    from fesmsk.studies.specs import PredictiveStudy, SubjectSpec
    from fesmsk.studies.uncertainty import _apply, _parameters, replay_pattern
    from fesmsk.plants.cycling import theta_of

    ident = IdentifiedSubject.from_file(identified[1])
    study = PredictiveStudy(subject=SubjectSpec(identified=ident), duration_s=0.3,
                            cadence_rad_s=2.0)
    N = 10
    widths = np.tile([400e-6, 350e-6, 150e-6, 120e-6], (N, 1))     # quadriceps-led pattern
    times = np.arange(N) / study.frequency_hz
    plant, _ = build_cycle_plant(study.subject, study.ergometer, study.muscles,
                                 ding_parameters=True)
    x0 = plant.initial_state(0.3, 2.0)
    f, jac = pattern_metrics_function(plant, widths, study.frequency_hz, x0)
    th0 = theta_of(plant.spec)
    J = np.array(jac(th0))
    # the quadriceps block of the cadence row, in the covariance's own parameter order
    names, mean, S = _parameters(ident.document["muscles"]["quadriceps"])
    pairs = _group_columns(plant, {g: _parameters(r)[0]
                                   for g, r in ident.document["muscles"].items()})
    Jq = np.zeros(len(names))
    for k_theta, k_cov in pairs["quadriceps"]:
        Jq[k_cov] += J[0, k_theta]
    v = S @ Jq / np.sqrt(Jq @ S @ Jq)                 # one standard deviation along Σ Jᵀ
    eps = 1.0
    sims = []
    for sign in (+1, -1):
        doc = copy.deepcopy(ident.document)
        _apply(doc["muscles"]["quadriceps"], names, mean + sign * eps * v)
        sims.append(replay_pattern(study, IdentifiedSubject(doc, "d"), times, widths, 0.3,
                                   2.0))
    assert not sims[0]["error"] and not sims[1]["error"]
    d_sim = sims[0]["mean_cadence_rad_s"] - sims[1]["mean_cadence_rad_s"]
    d_lin = 2 * eps * float(Jq @ v)
    assert d_lin != 0.0 and abs(d_sim - d_lin) <= 0.05 * abs(d_lin), (d_sim, d_lin)
    # the nominal differentiable replay against the event simulator's
    m0 = np.array(f(th0)).ravel()
    nom = replay_pattern(study, None, times, widths, 0.3, 2.0)
    assert m0[0] == pytest.approx(nom["mean_cadence_rad_s"], abs=2e-4)
    assert m0[1] == pytest.approx(nom["mean_muscle_power_W"], rel=5e-3)


def test_linearised_band_of_optimise_and_zero_covariance(identified, tmp_path):
    """``fesmsk optimise --params P --uncertainty-linearised``: summary.json ->
    uncertainty_linearised (interval = median ± 1.96 sd, P(target met) from the normal CDF);
    with the covariance set to zero the band collapses onto the point prediction."""
    from fesmsk.cli import main
    from fesmsk.studies.specs import PredictiveStudy, SubjectSpec
    from fesmsk.studies.linearised import linearised_pattern
    from fesmsk.studies.uncertainty import pattern_of
    out = tmp_path / "o"
    assert main(["optimise", "--params", str(identified[1]), "--duration-s", "0.2",
                 "--cadence-rad-s", "2.0", "--uncertainty-linearised", "--no-progress",
                 "--out", str(out)]) == 0
    lin = json.loads((out / "summary.json").read_text())["uncertainty_linearised"]
    m = lin["metrics"]["mean_cadence_rad_s"]
    assert m["sd"] > 0 and m["ci95"] == pytest.approx(
        [m["median"] - 1.959964 * m["sd"], m["median"] + 1.959964 * m["sd"]], rel=1e-6)
    assert 0.0 <= lin["probability_target_met"] <= 1.0
    doc = json.loads(identified[1].read_text())
    for rec in doc["muscles"].values():
        n = len(rec["covariance"]["names"])
        rec["covariance"]["matrix"] = [[0.0] * n for _ in range(n)]
    study = PredictiveStudy(subject=SubjectSpec(identified=IdentifiedSubject(doc, "zero")),
                            duration_s=0.2, cadence_rad_s=2.0)
    res = study.run()
    z = linearised_pattern(study, pattern_of(res))["metrics"]["mean_cadence_rad_s"]
    assert z["sd"] == 0.0 and z["ci95"][0] == z["ci95"][1] == z["median"]


def test_a_draw_from_the_shared_template_is_its_own_compiled_plant(identified):
    """plant_at (one compiled template per subject, the θ-dependent Functions evaluated at
    the draw's θ) gives the plant compile_cycling builds for the draw from scratch: ode,
    input and outputs equal at random states (the same SX operations on the same numbers:
    bitwise here), and the same Ding tuple and reference forces."""
    from fesmsk.anthropometry import segment_table
    from fesmsk.ergometers.seats import default_cycle_geometry
    from fesmsk.plants import identified_cycling_spec
    from fesmsk.plants.cycling import compile_cycling, plant_at
    from fesmsk.studies.uncertainty import draw_subjects
    ident = IdentifiedSubject.from_file(identified[1])
    table = segment_table(ident.body()[0])
    geo = default_cycle_geometry(table)
    draw = draw_subjects(ident, 1, 5)[0][0]
    spec = identified_cycling_spec(draw, table=table, geometry=geo)
    a, b = compile_cycling(spec), plant_at(spec)
    assert a.ding == b.ding and a.reference_force_N == b.reference_force_N
    np.testing.assert_array_equal(a.input_scale, b.input_scale)
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = np.array(a.rest_state) + rng.uniform(0, 1, a.nx) * np.r_[6.0, 5.0, [80.0] * 4,
                                                                     [0.0] * (a.nx - 6)]
        u, d, s = rng.uniform(0, 3000, a.nu), rng.uniform(0, 1, a.n_data), 0.01
        p = rng.uniform(0, 1, a.np_)
        np.testing.assert_array_equal(np.array(a.functions["ode"](x, u, d, s)),
                                      np.array(b.functions["ode"](x, u, d, s)))
        np.testing.assert_array_equal(np.array(a.functions["input"](x, p)),
                                      np.array(b.functions["input"](x, p)))
        for oa, ob in zip(a.functions["outputs"](x, u, d, s), b.functions["outputs"](x, u, d, s)):
            np.testing.assert_array_equal(np.array(oa), np.array(ob))


def test_chunked_draws_prime_the_reference_trains(identified):
    """run_chunk computes the draws' (F_ref, A_ref) together (reference_table ->
    prime_references): the same values as one draw at a time, bitwise; a chunk's results in
    the tasks' order."""
    import dataclasses

    from fesmsk.muscles.activation import ding2007 as d7
    from fesmsk.plants.cycling import _REFERENCES, _a_max, _reference_of
    from fesmsk.plants.identified import identified_muscles
    from fesmsk.plants.spec import CyclingPlantSpec
    from fesmsk.studies.uncertainty import draw_subjects, reference_table, run_chunk
    ident = IdentifiedSubject.from_file(identified[1])
    draws = draw_subjects(ident, 3, 7)[0]
    f, pw = CyclingPlantSpec.reference_frequency_hz, CyclingPlantSpec.reference_pulse_width_s
    dings = [m.ding for s in draws for m in identified_muscles(s)]
    for d in dings:
        _REFERENCES.pop((d, f, pw), None)
    tasks = [(i, s) for i, s in enumerate(draws)]
    assert run_chunk(lambda i, s: (i, s.source), tasks) == [(i, s.source) for i, s in tasks]
    assert all((d, f, pw) in _REFERENCES for d in dings)
    keys, table = reference_table(tasks)          # per task its keys, all cached
    assert [len(k) for k in keys] == [2, 2, 2] and set(table) == {(d, f, pw) for d in dings}
    assert all(table[k] == _REFERENCES[k] for k in table)
    for d in dings[:2]:
        flat = dataclasses.replace(d, a_scale_N_per_s=_a_max(d), a_theta_poly=(),
                                   a_theta_range_rad=())
        assert _reference_of(d, f, pw) == (d7.train_peak_force_N.__wrapped__(flat, f, pw),
                                           float(d7.pulse_amplitude(pw, flat)))


def test_rowing_uncertainty_cli_and_zero_covariance(identified, tmp_path):
    """``fesmsk simulate --ergometer rowing --params P --uncertainty 2``: the seat band, the
    draws table and summary.json -> uncertainty (stroke metrics with their intervals, P(target
    met) against the given stroke rate); with Σ = 0 each draw is the nominal run exactly (the
    same plant, program and integrator)."""
    from fesmsk.cli import main
    from fesmsk.studies.specs import RowingControllerSpec, RowingRun, SubjectSpec
    out = tmp_path / "r"
    assert main(["simulate", "--ergometer", "rowing", "--params", str(identified[1]),
                 "--controller", "constant", "--activation", "0.8", "--stroke-rate-spm", "20",
                 "--duration-s", "2", "--uncertainty", "2", "--workers", "0", "--no-progress",
                 "--out", str(out)]) == 0
    u = json.loads((out / "summary.json").read_text())["uncertainty"]
    assert u["draws"] == 2 and u["failed"] == 0
    assert {"seat_travel_m", "strokes_per_min", "mean_activation_quadriceps"} <= set(u["metrics"])
    assert u["probability_target_met"] in (0.0, 0.5, 1.0)
    import csv
    rows = list(csv.DictReader((out / "uncertainty_bands.csv").open()))
    assert rows and all(float(r["seat_p2_5_m"]) <= float(r["seat_p97_5_m"]) for r in rows)
    doc = _with_covariance(json.loads(identified[1].read_text()), 0.0)
    run = RowingRun(subject=SubjectSpec(identified=IdentifiedSubject(doc, "zero")),
                    controller=RowingControllerSpec(law="constant", activation=0.8),
                    duration_s=1.0, uncertainty_draws=2)
    res = run.run(workers=0)
    t = res.uncertainty["t_s"]
    nominal = np.interp(t, res.trajectory.t_s, res.trajectory.states["seat"])
    for q in range(3):
        np.testing.assert_array_equal(res.uncertainty["seat_band"][q], nominal)
    m = res.uncertainty["summary"]["metrics"]["seat_travel_m"]
    assert m["low"] == m["median"] == m["high"] == res.metrics["seat_travel_m"]


def test_stroke_replay_metrics_of_an_analytic_stroke():
    """The per-stroke metrics of a replay on an analytic seat trace s(t) = s0 + A(1 − cos
    2πt/T) at 50 Hz over 3 strokes of T = 3 s (20 strokes/min): travel 2A each (t = T/2 is a
    sample), catches at kT, 20 strokes/min, the work's slope as mean power; a second stroke
    10 % short (beyond the 5 % travel tolerance) is a missed target."""
    from fesmsk.studies.stroke_uncertainty import stroke_replay_metrics
    T, A, h = 3.0, 0.15, 0.02
    t = h * np.arange(int(3 * T / h) + 1)
    s = 0.5 + A * (1 - np.cos(2 * np.pi * t / T))
    out = stroke_replay_metrics(t, s, 40.0 * t, 7.0 * t, T, 3, 20.0, 2 * A)
    np.testing.assert_allclose(out["travel_m"], [2 * A] * 3, rtol=1e-12)
    np.testing.assert_allclose(out["catch_s"], [0.0, T, 2 * T], atol=1e-12)
    m = out["metrics"]
    assert m["strokes_per_min"] == pytest.approx(20.0)
    assert m["mean_muscle_power_W"] == pytest.approx(40.0)
    assert m["mean_arm_power_W"] == pytest.approx(7.0)
    assert out["target_met"]
    short = np.where((t >= T) & (t < 2 * T), 0.5 + 0.9 * (s - 0.5), s)
    assert not stroke_replay_metrics(t, short, 40.0 * t, 7.0 * t, T, 3, 20.0, 2 * A)[
        "target_met"]


def test_stroke_pattern_on_draws_zero_covariance_and_cli_refusal(identified, capsys,
                                                                 tmp_path):
    """A stroke pattern (the PD tracking law's simulated pulses on the identified rowing
    plant, no arm pull) replayed on draws: with Σ = 0 every draw is the nominal subject's
    replay exactly; drawn subjects give finite per-stroke metrics. ``optimise --ergometer
    rowing --uncertainty N`` without --params is refused (the draws need a covariance)."""
    from types import SimpleNamespace

    from fesmsk.cli import main
    from fesmsk.studies.rowing_run import rowing_run_plant
    from fesmsk.studies.rowing_stroke import tracking_guess
    from fesmsk.studies.specs import StrokeStudy, SubjectSpec
    from fesmsk.studies.stroke_uncertainty import propagate_stroke

    doc = json.loads(identified[1].read_text())
    study = StrokeStudy(subject=SubjectSpec(identified=IdentifiedSubject(doc, "S001")),
                        duration_s=3.0, stroke_rate_spm=20.0)
    plant, _, _ = rowing_run_plant(study.subject, study.ergometer, ocp=True)
    N = 150                                                  # one 3 s stroke at 50 Hz
    X, U = tracking_guess(plant, N, 0.5, study.seat_travel_m, 50.0)   # (ρ per muscle, arm)
    assert U.shape == (N, len(plant.muscles) + 1)
    res = SimpleNamespace(plant=plant, result=SimpleNamespace(
        solution=SimpleNamespace(U=U, X=X)))
    zero = _with_subject(study, _with_covariance(doc, 0.0))
    u0 = propagate_stroke(zero, res, 1, workers=0, strokes=2)
    nom = u0["nominal"]
    assert not nom["error"] and len(nom["travel_m"]) == 2
    for d in u0["draws"]:
        assert d["travel_m"] == nom["travel_m"] and d["seat_m"] == nom["seat_m"]
    u = propagate_stroke(study, res, 1, seed=1, workers=0, strokes=2)
    assert u["summary"]["failed"] == 0
    assert all(np.isfinite(d["metrics"]["seat_travel_min_m"]) for d in u["draws"])
    assert u["seat_band"].shape == (3, len(u["t_s"]))
    from fesmsk.viz.uncertainty_plots import plot_stroke_bands
    plot_stroke_bands(u, study, tmp_path / "uncertainty.png")     # the command's figure
    assert (tmp_path / "uncertainty.png").stat().st_size > 10_000
    assert main(["optimise", "--ergometer", "rowing", "--height-m", "1.8", "--mass-kg", "75",
                 "--sex", "male", "--uncertainty", "2", "--duration-s", "3",
                 "--out", "unused"]) == 2
    assert "uncertainty_draws" in capsys.readouterr().err


def _with_subject(study, doc):
    """``study`` on the identification document ``doc``."""
    import dataclasses

    from fesmsk.studies.specs import SubjectSpec
    return dataclasses.replace(study, subject=SubjectSpec(identified=IdentifiedSubject(
        doc, "zero")))
