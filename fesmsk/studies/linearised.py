"""Linearised propagation of identification uncertainty (the fast path of
:mod:`fesmsk.studies.uncertainty`): a pulse pattern's mean cadence and mean muscle power as
differentiable functions of the identified Ding parameters, their CasADi Jacobian, and the
delta-method band.

For an open-loop pattern (the optimal widths of ``fesmsk optimise``, every muscle pulsed at
every period) the metrics m(θ) are smooth in θ = (τ1, τ2, K_m, a(θ) coefficients) of each
muscle group. The plant is compiled with θ as an input (``CyclingPlantSpec.ding_parameters``:
``ode_theta``, ``input_theta``); the replay is one CasADi graph — per pulse the amplitude
``input_theta(x, p_k, θ)``, then RK4 over the period with the exact calcium of the pulse
train (the same interval as the OCP's shooting, :data:`SUBSTEPS` substeps) — chained with
``mapaccum``; m = ((φ_T − φ_0)/T, (W_T − W_0)/T) from the crank angle and the muscle-work
state, so both are exact means of the rollout. ∂m/∂θ is CasADi's forward-mode Jacobian, the
two sides of a group share its parameters (their columns add), and with the groups' joint
covariances Σ_g (params.json, :func:`fesmsk.studies.uncertainty._parameters`)

    Var m = Σ_g J_g Σ_g J_gᵀ,   band = m̂ ± z_{0.975} σ,
    P(target met) = Φ((hi − m̂)/σ) − Φ((lo − m̂)/σ)

(hi, lo the cadence tolerance of :data:`~fesmsk.studies.uncertainty.PATTERN_TOLERANCE_REL`).
It ignores the curvature of m(θ) and the truncation of the draws, so it is checked against the
sampled propagation (tests/test_uncertainty.py; docs/uncertainty.md). Closed-loop runs are not
linearised: their controllers' windows and thresholds make m(θ) piecewise.
"""

from __future__ import annotations

import math
import time

import numpy as np

from fesmsk.errors import InputError

__all__ = ["linearised_pattern", "pattern_metrics_function", "SUBSTEPS"]

#: RK4 substeps per pulse period of the differentiable replay (the event simulator uses
#: 0.5 ms steps; 4 substeps at 35 Hz are 7 ms, whose mean cadence differs by < 1e-4 rad/s)
SUBSTEPS = 4
_Z975 = 1.959963984540054


def pattern_metrics_function(plant, widths_s, frequency_hz: float, x0):
    """A CasADi Function θ -> (mean cadence rad/s, mean muscle power W) of the pattern
    ``widths_s`` (N, n_muscles) replayed from state ``x0`` on a plant compiled with
    ``ding_parameters`` (module doc), and its Jacobian Function."""
    import casadi as ca  # noqa: PLC0415

    from fesmsk.numerics import rk4_steps  # noqa: PLC0415
    if "ode_theta" not in plant.functions:
        raise InputError("plant", plant.name, "compiled with ding_parameters=True")
    W = np.asarray(widths_s, float)
    N, period = W.shape[0], 1.0 / float(frequency_hz)
    P = plant.controls_of_widths(W)                       # (N, n_muscles) amplitudes
    D = plant.calcium_after_pulses(period * np.arange(N))
    ode, inp = plant.functions["ode_theta"], plant.functions["input_theta"]
    nth = ode.size1_in(4)
    x, p = ca.SX.sym("x", plant.nx), ca.SX.sym("p", plant.np_)
    d, th = ca.SX.sym("d", plant.n_data), ca.SX.sym("theta", nth)
    u = inp(x, p, th)
    if plant.nu > u.shape[0]:                              # a clutch input: engaged (0)
        u = ca.vertcat(u, ca.SX.zeros(plant.nu - u.shape[0]))
    x1 = rk4_steps(lambda s, y: ode(y, u, d, s, th), 0.0, x, period, SUBSTEPS)
    step = ca.Function("pattern_step", [x, p, d, th], [x1])
    roll = step.mapaccum("pattern_replay", N)
    theta = ca.MX.sym("theta", nth)
    X = roll(ca.DM(np.asarray(x0, float)), ca.DM(P.T), ca.DM(D.T), ca.repmat(theta, 1, N))
    xT = X[:, -1]
    T = N * period
    i_q, i_w = plant.state_index("crank"), plant.state_index("work_J")
    m = ca.vertcat((xT[i_q] - float(x0[i_q])) / T, (xT[i_w] - float(x0[i_w])) / T)
    f = ca.Function("pattern_metrics", [theta], [m])
    return f, ca.Function("pattern_metrics_jacobian", [theta], [ca.jacobian(m, theta)])


def _group_columns(plant, cov_names: dict) -> dict:
    """{group: (θ indices, cov-name indices)} mapping each group's covariance entries to the
    plant's θ entries of every muscle (both sides) of the group."""
    from fesmsk.muscles.channels import split_side  # noqa: PLC0415
    out, k = {}, 0
    for m, ding in zip(plant.muscles, plant.ding):
        n = 3 + len(ding.a_theta_poly)
        group = split_side(m)[0]
        names = ["tau1_s", "tau2_s", "km"] + [f"a_theta_poly_{j}" for j in range(n - 3)]
        cn = cov_names.get(group)
        if cn is None:
            raise InputError("muscles", group, "has no covariance in params.json")
        for j, nm in enumerate(names):
            if nm in cn:
                out.setdefault(group, []).append((k + j, cn.index(nm)))
        k += n
    return out


def linearised_pattern(study, pattern) -> dict:
    """The ``uncertainty_linearised`` block of a :class:`~fesmsk.studies.specs.PredictiveStudy`
    for ``pattern`` = (times, widths, (crank, cadence) at t = 0): mean cadence and power with
    their 95 % intervals and P(target met) by the delta method (module doc)."""
    from fesmsk.studies.cycling_run import build_cycle_plant  # noqa: PLC0415
    from fesmsk.studies.uncertainty import PATTERN_TOLERANCE_REL, _parameters  # noqa: PLC0415
    from fesmsk.plants.cycling import theta_of  # noqa: PLC0415

    ident = study.subject.identified
    if ident is None:
        raise InputError("uncertainty_linearised", True, "needs an identified subject "
                         "(--params)")
    t0 = time.perf_counter()
    _times, widths, (q0, w0) = pattern
    plant, _ = build_cycle_plant(study.subject, study.ergometer, study.muscles,
                                 ding_parameters=True)
    x0 = plant.initial_state(q0, w0)
    f, jac = pattern_metrics_function(plant, widths, study.frequency_hz, x0)
    th0 = theta_of(plant.spec)
    m0 = np.array(f(th0)).ravel()
    J = np.array(jac(th0))
    cov_names, covs = {}, {}
    for g, rec in ident.document["muscles"].items():
        names, _mean, S = _parameters(rec)
        cov_names[g], covs[g] = names, S
    V = np.zeros((2, 2))
    for g, pairs in _group_columns(plant, cov_names).items():
        Jg = np.zeros((2, len(cov_names[g])))
        for k_theta, k_cov in pairs:
            Jg[:, k_cov] += J[:, k_theta]
        V += Jg @ covs[g] @ Jg.T
    sd = np.sqrt(np.clip(np.diag(V), 0.0, None))
    target = float(study.cadence_rad_s)
    lo, hi = (1 - PATTERN_TOLERANCE_REL) * target, (1 + PATTERN_TOLERANCE_REL) * target
    if sd[0] > 0:
        phi = [0.5 * (1.0 + math.erf((v - m0[0]) / (sd[0] * math.sqrt(2.0)))) for v in (lo, hi)]
        p_met = phi[1] - phi[0]
    else:
        p_met = float(lo <= m0[0] <= hi)

    def iv(k):
        return {"median": float(m0[k]), "ci95": [float(m0[k] - _Z975 * sd[k]),
                                                 float(m0[k] + _Z975 * sd[k])],
                "sd": float(sd[k])}

    return {"method": "delta method: CasADi Jacobian of the differentiable replay "
                      f"(RK4, {SUBSTEPS} substeps per pulse) times each group's covariance",
            "metrics": {"mean_cadence_rad_s": iv(0), "mean_muscle_power_W": iv(1)},
            "correlation": float(V[0, 1] / (sd[0] * sd[1])) if sd[0] * sd[1] > 0 else 0.0,
            "probability_target_met": float(p_met), "target_rad_s": target,
            "tolerance_rel": PATTERN_TOLERANCE_REL, "wall_s": time.perf_counter() - t0}
