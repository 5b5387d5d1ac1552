"""Solving an identification NLP and the confidence intervals of its parameters.

For a least-squares fit with residuals r(θ) (N samples, n parameters), σ̂² = ‖r(θ̂)‖²/(N − n),
two covariance estimates are computed at the optimum θ̂:

    Gauss–Newton (expected information):   C_GN  = σ̂² (JᵀJ)⁻¹,        J = ∂r/∂θ
    observed information (exact Hessian):  C_obs = σ̂² (½ ∇²‖r‖²)⁻¹ = σ̂² (JᵀJ + Σ r_i ∇²r_i)⁻¹

Both use CasADi's exact derivatives of the single-shooting residuals (the multiple-shooting
solution has closed gaps, so both give the same r(θ̂)). GN drops the Σ r_i ∇²r_i term; for
the Ding model that term is *not* negligible along the weakly identified (τ2, K_m) direction
(τ2 and K_m are ~0.85 correlated): GN then understates the K_m uncertainty up to ~3× against
the profile likelihood (docs/identification.md). The reported CI therefore uses C_obs when
∇²‖r‖² is positive definite and falls back to C_GN otherwise (``cov_method`` says which); the
GN standard error is reported alongside. CI: θ̂_i ± t_{1−α/2, N−n} √C_ii (Student t), clipped
to the parameter's bounds (a parameter at a bound is flagged). Valid for white,
homoscedastic noise.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy import stats

from fesmsk.ocp.ipopt import call, checked_status


@dataclass(frozen=True)
class Estimate:
    """One identified parameter: standard error and CI (``Fit.cov_method``), GN se beside."""

    name: str
    unit: str
    value: float
    se: float
    ci_low: float
    ci_high: float
    at_bound: bool = False
    se_gn: float = float("nan")

    def as_dict(self, level: float) -> dict:
        return {"estimate": self.value, "unit": self.unit, "se": self.se,
                f"ci{int(round(level * 100))}": [self.ci_low, self.ci_high],
                "se_gauss_newton": self.se_gn, "at_bound": self.at_bound}


@dataclass(frozen=True)
class Fit:
    """Result of one solved problem: estimates, covariance, residual statistics, solver stats."""

    estimates: list[Estimate]
    cov: np.ndarray
    residuals: np.ndarray
    y: np.ndarray
    status: str
    iterations: int
    sigma: float
    level: float
    cov_method: str = "gauss-newton"
    fixed_names: tuple = ()
    sensitivity: np.ndarray | None = None   # d(free estimates)/d(fixed parameters)
    solution: dict | None = None            # IPOPT's x, lam_x, lam_g (for a warm start)
    fixed_values: tuple = ()                # the values of ``fixed_names``

    @property
    def values(self) -> np.ndarray:
        return np.array([e.value for e in self.estimates])

    def value_of(self, name: str) -> float:
        """The estimate of ``name``, or its value if it was fixed by its bounds."""
        for e in self.estimates:
            if e.name == name:
                return e.value
        return float(dict(zip(self.fixed_names, self.fixed_values))[name])

    def __getitem__(self, name: str) -> Estimate:
        for e in self.estimates:
            if e.name == name:
                return e
        raise KeyError(name)

    @property
    def rmse(self) -> float:
        return float(np.sqrt(np.mean(self.residuals ** 2)))

    @property
    def r2(self) -> float:
        return r_squared(self.y, self.y + self.residuals)


def r_squared(y, y_pred) -> float:
    """Coefficient of determination 1 − SS_res/SS_tot."""
    y, y_pred = np.asarray(y, float), np.asarray(y_pred, float)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum((y - y_pred) ** 2)) / ss_tot if ss_tot > 0 else float("nan")


def solve(problem, y: np.ndarray, level: float = 0.95, what: str = "identification",
          warm: dict | None = None) -> Fit:
    """Solve ``problem`` (a transcription.Problem) with IPOPT; raise SolverError on failure.

    ``warm``: the ``solution`` of an earlier Fit of a problem with the same decision vector
    and constraints (IPOPT starts from its x and multipliers)."""
    kw = {"x0": problem.x0}
    if warm is not None:
        kw = {"x0": warm["x"], "lam_x0": warm["lam_x"], "lam_g0": warm["lam_g"]}
    sol = call(problem.solver, lbx=problem.lbx, ubx=problem.ubx, lbg=0, ubg=0, **kw)
    status, iterations = checked_status(problem.solver, what)
    raw = {"x": np.asarray(sol["x"]).ravel(), "lam_x": np.asarray(sol["lam_x"]).ravel(),
           "lam_g": np.asarray(sol["lam_g"]).ravel()}
    specs = problem.specs
    scale = np.array([s.scale for s in specs])
    theta = np.asarray(sol["x"]).ravel()[: problem.n_params] * scale
    r = np.asarray(problem.residuals(theta)).ravel()
    J = np.asarray(problem.jacobian(theta))
    H = None if problem.hessian is None else 0.5 * np.asarray(problem.hessian(theta))
    free = np.array([sp.lower < sp.upper for sp in specs])
    fit = covariance_fit([sp for sp, f in zip(specs, free) if f], theta[free], r, J[:, free],
                         y, status, iterations, level,
                         None if H is None else H[np.ix_(free, free)])
    fit = dataclasses.replace(fit, solution=raw)
    if free.all():
        return fit
    # parameters fixed by their bounds (e.g. step 1's τ1, τ2, K_m in step 2): sensitivity of
    # the free estimates by the implicit function theorem on the stationarity conditions,
    # d θ_free / d θ_fixed = −M_ff⁻¹ M_fx with the curvature M used for the covariance
    if fit.cov_method == "observed information":
        M_ff, M_fx = H[np.ix_(free, free)], H[np.ix_(free, ~free)]
    else:
        M_ff, M_fx = J[:, free].T @ J[:, free], J[:, free].T @ J[:, ~free]
    sens = -np.linalg.pinv(M_ff) @ M_fx
    return dataclasses.replace(fit, fixed_names=tuple(sp.name for sp, f in zip(specs, free)
                                                      if not f), sensitivity=sens,
                               fixed_values=tuple(float(sp.lower) for sp, f in zip(specs, free)
                                                  if not f))


def covariance_fit(specs, theta, r, J, y, status, iterations, level, half_hessian=None,
                   sigma2=None) -> Fit:
    """Estimates and CIs from residuals ``r``, Jacobian ``J`` and optionally ½∇²‖r‖²."""
    n, p = r.size, theta.size
    dof = max(n - p, 1)
    if sigma2 is None:
        sigma2 = float(r @ r) / dof
    # pseudo-inverse: an unidentifiable direction gives a huge (not a crashing) variance
    cov_gn = sigma2 * np.linalg.pinv(J.T @ J, rcond=1e-12)
    cov, method = cov_gn, "gauss-newton"
    if half_hessian is not None:
        Hs = 0.5 * (half_hessian + half_hessian.T)
        try:
            np.linalg.cholesky(Hs)
            cov, method = sigma2 * np.linalg.inv(Hs), "observed information"
        except np.linalg.LinAlgError:
            pass
    se_gn = np.sqrt(np.clip(np.diag(cov_gn), 0.0, None))
    est = []
    for i, s in enumerate(specs):
        span = s.upper - s.lower
        at_bound = bool(min(theta[i] - s.lower, s.upper - theta[i]) <= 1e-4 * max(span, 1e-12))
        est.append(Estimate(s.name, s.unit, float(theta[i]), 0.0, 0.0, 0.0, at_bound,
                            float(se_gn[i])))
    return with_covariance(Fit(est, cov, r, np.asarray(y, float), status, iterations,
                               float(np.sqrt(sigma2)), level, method), specs, cov)


def with_covariance(fit: Fit, specs, cov) -> Fit:
    """``fit`` with covariance ``cov`` of its estimates (``specs`` in the same order): each
    se = √C_ii and CI θ̂ ± t_{1−α/2, N−n} se clipped to the spec's bounds; the Gauss–Newton
    se and the at-bound flags are kept."""
    cov = np.asarray(cov, float)
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    dof = max(fit.residuals.size - len(fit.estimates), 1)
    t = float(stats.t.ppf(0.5 + fit.level / 2.0, dof))
    est = [dataclasses.replace(e, se=float(se[i]), ci_low=float(max(e.value - t * se[i],
                                                                    s.lower)),
                               ci_high=float(min(e.value + t * se[i], s.upper)))
           for i, (e, s) in enumerate(zip(fit.estimates, specs))]
    return dataclasses.replace(fit, estimates=est, cov=cov)
