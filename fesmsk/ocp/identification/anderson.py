"""The Anderson (Jafari 2022) torque generator of an identified Ding muscle: θ0, Δθ, T_MAX, ω1, ω2.

* :func:`fit_anderson` — a_θ ≈ a_max cos(π(θ − θ0)/Δθ) (Jafari eq. 1 shape) by weighted least
  squares (weights 1/se²) → θ0, Δθ with the a_θ covariance propagated;
* :func:`peak_force_per_a` — F₁ = max_t F(t) per unit a under the protocol train, so that
  T_MAX = r a_max F₁;
* :func:`fit_isokinetic` — ω1, ω2 of the torque-velocity factor (Jafari eq. 2) from
  isokinetic trials, with the *identified* a(θ) (:func:`identified_a`: the step-2 polynomial),
  the identified delay and drift: a cosine a(θ) held fixed here biased ω1/ω2 by up to 8 %
  when the muscle's a(θ) is not a cosine (issue 10).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.ocp.identification import transcription as tr
from fesmsk.ocp.identification.estimation import solve, with_covariance
from fesmsk.ocp.identification.robust import OUTLIER_Z, robust_sigma
from fesmsk.ocp.identification.torque_map import KNEE_MOMENT_ARMS_M
from fesmsk.ocp.ipopt import QUIET_OPTIONS


def baseline(grid: tr.ContractionGrid) -> float:
    """Mean torque of the samples before the force starts (the trial's offset guess)."""
    pre = grid.y[grid.sample_k < 0]
    return float(np.mean(pre)) if pre.size else 0.0


def fit_anderson(knee_rad, a, cov_a, level):
    """Weighted LS of a_θ = a_max cos(π(θ − θ0)/Δθ) (Jafari 2022 eq. 1 shape) by IPOPT.

    Weights 1/se²; covariance L C_a Lᵀ with L = ∂(a_max, θ0, Δθ)/∂a_θ = J_w⁺ diag(w), so
    correlated a_θ errors (from step 1's τ1, τ2, K_m) are propagated. Returns (Fit, L).
    """
    a_se = np.sqrt(np.diag(cov_a))
    import casadi as ca  # noqa: PLC0415
    from fesmsk.muscles.curves import anderson_torque_angle  # noqa: PLC0415

    i = int(np.argmax(a))
    specs = [tr.ParamSpec("a_max_N_per_s", "N/s", float(a[i]) * 1.02, 1.0, 1e5, float(a[i])),
             tr.ParamSpec("theta0_rad", "rad", float(knee_rad[i]), 0.0, math.pi, 1.0),
             tr.ParamSpec("delta_theta_rad", "rad", 3.0, 0.5, 2 * math.pi, 1.0)]
    z = ca.SX.sym("z", 3)
    th = z * ca.DM([s.scale for s in specs])
    w = 1.0 / np.asarray(a_se)
    res = (th[0] * anderson_torque_angle(ca.DM(knee_rad), th[1], th[2]) - a) * w
    solver = ca.nlpsol("anderson", "ipopt", {"x": z, "f": ca.sumsqr(res)}, QUIET_OPTIONS)
    t = ca.SX.sym("t", 3)
    rt = (t[0] * anderson_torque_angle(ca.DM(knee_rad), t[1], t[2]) - a) * w
    prob = tr.Problem(specs, solver, np.array([s.guess / s.scale for s in specs]),
                      np.array([s.lower / s.scale for s in specs]),
                      np.array([s.upper / s.scale for s in specs]), 3,
                      ca.Function("r", [t], [rt]), ca.Function("J", [t], [ca.jacobian(rt, t)]),
                      len(a))
    fit = solve(prob, np.zeros(len(a)), level, "Anderson torque-angle fit")
    # known a_θ covariance (not σ̂): propagate it linearly through the fit
    J = np.asarray(prob.jacobian(fit.values))
    L = np.linalg.pinv(J) @ np.diag(w)
    cov = L @ cov_a @ L.T
    from scipy import stats  # noqa: PLC0415
    zq = float(stats.norm.ppf(0.5 + level / 2))   # known covariance: normal quantile of level
    return dataclasses.replace(fit, cov=cov, estimates=[dataclasses.replace(
        e, se=float(np.sqrt(cov[k, k])),
        ci_low=max(e.value - zq * np.sqrt(cov[k, k]), specs[k].lower),
        ci_high=min(e.value + zq * np.sqrt(cov[k, k]), specs[k].upper))
        for k, e in enumerate(fit.estimates)]), L


def peak_force_per_a(tau1, tau2, km, cfg, pulse_width_s=800e-6, frequency_hz=35.0,
                     train_s=0.5):
    """max_t F(t) for a = 1 under the protocol train (F is linear in a), on a 0.5 ms grid."""
    from types import SimpleNamespace  # noqa: PLC0415
    from fesmsk.muscles.activation.pulses import pulse_train  # noqa: PLC0415
    tp = pulse_train(frequency_hz, train_s)
    t_eval = np.arange(0.0, train_s + 0.1, 5e-4)
    train = SimpleNamespace(trial_id="protocol", pulse_times_s=tp,
                            pulse_widths_s=np.full(tp.size, pulse_width_s), time_s=t_eval,
                            torque_Nm=np.zeros_like(t_eval))
    grid = tr.make_grid(train, 1.0, 0.0, cfg.base)
    _, F = tr.simulate_grid(grid, tau1, tau2, km, 1.0, cfg.n_sub, cfg.base.tauc_s)
    return float(np.max(F))


def fit_isokinetic(meta, trials, core: dict, a_of_knee, drift_factor, cfg,
                   upstream: dict | None = None):
    """ω1, ω2 of the Anderson torque-velocity factor (Jafari eq. 2) from isokinetic trials.

    ``core``: the step-1 values {tau1_s, tau2_s, km, delay_s}; ``a_of_knee(θ)``: the
    identified a(θ) (N/s); ``drift_factor(trial)``: the trial's force-scale drift factor. The
    force of each trial is then parameter-free: Ding 2007 with a(θ) held per interval at the
    knee angle of the interval's middle (when that force acts: pulse time + delay), with
    θ(t) = θ_knee(φ0 + ω_c t). The crank torque is J_k s r A_TV(s J_k ω_c; ω1, ω2) F(t − d)
    + offset; ω1, ω2 and one offset per trial are fitted by IPOPT (least squares), CIs as in
    :mod:`.estimation` (conditional on the fixed parameters). ``upstream`` ({names, cov,
    poly, knee_range}: the joint covariance of τ1, τ2, K_m and the a(θ) polynomial,
    :func:`.steps.joint_covariance`) adds their uncertainty to the ω intervals,
    Cov += S Σ Sᵀ with S = dω̂/dp (:func:`omega_sensitivity`; the Fit's ``sensitivity``,
    over ``fixed_names``). Returns (Fit, grids, predictions).
    """
    from fesmsk.muscles.curves import anderson_torque_velocity  # noqa: PLC0415
    from fesmsk.ocp.identification.torque_map import knee_kinematics  # noqa: PLC0415

    tau1, tau2, km, delay = (core[n] for n in ("tau1_s", "tau2_s", "km", "delay_s"))
    grids, data, parts = [], [], []
    for t in trials:
        sign, r = KNEE_MOMENT_ARMS_M[t.muscle]
        g = tr.make_grid(t, 1.0, math.nan, cfg.base, delay)
        t_mid = 0.5 * (g.node_t[:-1] + g.node_t[1:]) + delay
        knee_mid, _ = knee_kinematics(meta, t.crank_rad + t.crank_velocity_rad_s * t_mid, t.side)
        a_int = np.asarray(a_of_knee(knee_mid), float) * drift_factor(t)
        _, F = tr.simulate_grid(g, tau1, tau2, km, a_int, cfg.n_sub, cfg.base.tauc_s)
        _, J = knee_kinematics(meta, t.crank_rad + t.crank_velocity_rad_s * g.sample_t, t.side)
        grids.append(g)
        data.append((J * sign * r * F, sign * J * t.crank_velocity_rad_s, g.y))
        parts.append((g, J * sign * r, np.asarray(knee_mid, float), drift_factor(t)))
    specs = [tr.ParamSpec("omega1_rad_per_s", "rad/s", 1.5, 0.2, 10.0, 1.0),
             tr.ParamSpec("omega2_rad_per_s", "rad/s", 3.5, 0.3, 20.0, 1.0)]
    specs += [tr.ParamSpec(f"offset_{g.trial_id}", "N·m", baseline(g), -50.0, 50.0, 1.0)
              for g in grids]
    keep = [np.ones(d[2].size, bool) for d in data]
    for _ in range(3):   # least squares, then without the outliers (fesmsk...robust)
        kept = [tuple(x[k] for x in d) for d, k in zip(data, keep)]
        fit = _isokinetic_solve(specs, kept, cfg)
        preds = [d[0] * anderson_torque_velocity(d[1], fit.values[0], fit.values[1])
                 + fit.values[2 + j] for j, d in enumerate(data)]
        res = [p - d[2] for p, d in zip(preds, data)]
        s = robust_sigma(np.concatenate(res))
        new = [np.abs(r) <= OUTLIER_Z * s for r in res]
        if all(np.array_equal(a, b) for a, b in zip(new, keep)):
            break
        keep = new
    if upstream is not None:
        S = omega_sensitivity(fit, [tuple(x[k] for x in d) for d, k in zip(data, keep)],
                              [d[k] for d, k in zip(
                                  _force_derivatives(parts, core, a_of_knee, upstream, cfg),
                                  keep)])
        cov = np.array(fit.cov, float)
        cov[:2, :2] += S @ np.asarray(upstream["cov"], float) @ S.T
        fit = dataclasses.replace(
            with_covariance(fit, specs, cov), sensitivity=S, fixed_names=tuple(upstream["names"]),
            fixed_values=tuple(_upstream_values(upstream, core)))
    return fit, grids, preds


def _upstream_values(upstream, core) -> list:
    poly = np.asarray(upstream["poly"], float)
    return [float(poly[int(n.rsplit("_", 1)[1])]) if n.startswith("a_theta_poly_")
            else float(core[n]) for n in upstream["names"]]


def _force_derivatives(parts, core, a_of_knee, upstream, cfg) -> list:
    """Per trial, ∂(gain · F)/∂p at its samples (n_samples, len(names)) for the upstream
    parameters p (``upstream['names']``: τ1_s, τ2_s, km by forward differences, relative
    step 1e-4; a_theta_poly_k exactly, the force being linear in a). a(θ) =
    poly(edge(θ)) · ratio(θ) (:func:`identified_a`: ratio 1 inside the step-2 range, the
    Anderson shape's outside), so ∂a/∂poly_k = edge(θ)^k · ratio(θ)."""
    names, poly = list(upstream["names"]), np.asarray(upstream["poly"], float)
    lo, hi = upstream["knee_range"]
    tau = [core["tau1_s"], core["tau2_s"], core["km"]]
    out = []
    for g, gain, knee_mid, drift in parts:
        edge = np.clip(knee_mid, lo, hi)
        a_nom = np.asarray(a_of_knee(knee_mid), float)
        ratio = a_nom / np.polynomial.polynomial.polyval(edge, poly)
        rows_t, rows_a, steps = [list(tau)], [a_nom * drift], []
        for nm in names:
            if nm.startswith("a_theta_poly_"):
                rows_t.append(list(tau))
                rows_a.append(edge ** int(nm.rsplit("_", 1)[1]) * ratio * drift)
                steps.append(None)
            else:
                i = ("tau1_s", "tau2_s", "km").index(nm)
                t = list(tau)
                h = 1e-4 * abs(t[i])
                t[i] += h
                rows_t.append(t)
                rows_a.append(a_nom * drift)
                steps.append(h)
        T = np.array(rows_t)
        F = tr.simulate_grid_batch(g, T[:, 0], T[:, 1], T[:, 2], np.array(rows_a), cfg.n_sub,
                                   cfg.base.tauc_s)
        D = np.column_stack([F[1 + j] if h is None else (F[1 + j] - F[0]) / h
                             for j, h in enumerate(steps)])
        out.append(np.asarray(gain, float)[:, None] * D)
    return out


def omega_sensitivity(fit, data, dbase) -> np.ndarray:
    """S = dω̂/dp (2 × n_p) of the isokinetic fit ``fit`` on its kept samples ``data`` =
    [(base, shortening velocity ω, y)] per trial, with ``dbase`` = [∂base/∂p (n_samples, n_p)]
    per trial, by the implicit-function theorem on the fit's stationarity ∇_z ‖r‖² = 0:
    S = −[H_zz⁻¹ H_zp]_ω with z = (ω1, ω2, offsets), r_i = base_i A_TV(ω_i; ω1, ω2) + off − y_i,

        H_zz = J_zᵀJ_z + Σ r_i ∇²_z r_i,   H_zp = J_zᵀG + Σ r_i ∂²r_i/∂z∂p,
        G = ∂r/∂p = A_TV ∂base/∂p,   ∂²r_i/∂ω_k∂p = ∂A_TV/∂ω_k ∂base_i/∂p

    (the residual terms are kept: the Gauss–Newton form alone was 20–60 % off for ω2 against
    refits). A_TV's derivatives in ω1, ω2 by central differences of its closed form.
    Checked against refits (tests/test_identification_omega.py)."""
    from fesmsk.muscles.curves import anderson_torque_velocity as atv  # noqa: PLC0415

    w = np.asarray(fit.values[:2], float)
    n_tr = len(data)
    base = [np.asarray(d[0], float) for d in data]
    vel = [np.asarray(d[1], float) for d in data]
    y = np.concatenate([np.asarray(d[2], float) for d in data])
    off = np.concatenate([np.full(b.size, fit.values[2 + j]) for j, b in enumerate(base)])

    def A(ww):
        return np.concatenate([np.asarray(atv(v, ww[0], ww[1]), float) for v in vel])

    h = 1e-5 * np.maximum(np.abs(w), 1.0)
    e = np.eye(2)
    A0 = A(w)
    dA = [(A(w + h[k] * e[k]) - A(w - h[k] * e[k])) / (2 * h[k]) for k in range(2)]
    d2A = np.zeros((2, 2, A0.size))
    for k in range(2):
        for m in range(2):
            d2A[k, m] = (A(w + h[k] * e[k] + h[m] * e[m]) - A(w + h[k] * e[k] - h[m] * e[m])
                         - A(w - h[k] * e[k] + h[m] * e[m])
                         + A(w - h[k] * e[k] - h[m] * e[m])) / (4 * h[k] * h[m])
    B = np.concatenate(base)
    r = B * A0 + off - y
    sizes = [b.size for b in base]
    Jz = np.column_stack([B * dA[0], B * dA[1]] + [
        np.concatenate([np.full(n, 1.0 if i == j else 0.0) for i, n in enumerate(sizes)])
        for j in range(n_tr)])
    D = np.vstack([np.asarray(d, float) for d in dbase])
    G = A0[:, None] * D
    Hzz = Jz.T @ Jz
    Hzz[:2, :2] += np.einsum("i,kmi->km", r * B, d2A)
    Hzp = Jz.T @ G
    Hzp[:2] += np.stack([(r * dA[k]) @ D for k in range(2)])
    return -np.linalg.solve(Hzz, Hzp)[:2]


def _isokinetic_solve(specs, data, cfg):
    import casadi as ca  # noqa: PLC0415

    from fesmsk.muscles.curves import anderson_torque_velocity  # noqa: PLC0415

    def residual(th):
        return ca.vertcat(*[ca.DM(base) * anderson_torque_velocity(ca.DM(ws), th[0], th[1])
                            + th[2 + j] - ca.DM(y) for j, (base, ws, y) in enumerate(data)])

    z = ca.MX.sym("z", len(specs))
    rz = residual(z)
    y_all = np.concatenate([d[2] for d in data])
    f = ca.sumsqr(rz) / (y_all.size * (float(np.var(y_all)) or 1.0))
    solver = ca.nlpsol("isokinetic", "ipopt", {"x": z, "f": f},
                       {**QUIET_OPTIONS, "ipopt.max_iter": cfg.max_iter})
    prob = tr.Problem(specs, solver, np.array([s.guess for s in specs]),
                      np.array([s.lower for s in specs]), np.array([s.upper for s in specs]),
                      len(specs), ca.Function("r", [z], [rz]),
                      ca.Function("J", [z], [ca.jacobian(rz, z)]), int(y_all.size),
                      ca.Function("H", [z], [ca.hessian(ca.sumsqr(rz), z)[0]]))
    return solve(prob, y_all, cfg.level, "isokinetic (omega1, omega2)")


def identified_a(poly, lo: float, hi: float, anderson: "object | None" = None):
    """a(θ) (N/s) as identified: the step-2 polynomial on [lo, hi]; outside, where the data say
    nothing, the polynomial's end value carried on by the shape of the fitted Anderson cosine
    (a(θ) = a_poly(edge) A(θ)/A(edge), continuous at the edge), or held at the end value
    without an Anderson fit. A 5th-degree fit must not be extrapolated (as
    ``Ding2007Params.a_theta_range_rad``)."""
    from fesmsk.muscles.curves import anderson_torque_angle  # noqa: PLC0415

    def a(knee):
        th = np.asarray(knee, float)
        edge = np.clip(th, lo, hi)
        out = d7.a_of_theta(edge, poly)
        if anderson is not None:
            _, th0, dth = anderson.values
            shape = anderson_torque_angle(th, th0, dth)
            ref = anderson_torque_angle(edge, th0, dth)
            out = np.where(ref > 1e-9, out * shape / np.maximum(ref, 1e-9), out)
        return out
    return a
