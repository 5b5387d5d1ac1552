"""The identification steps of one subject: Coelho 2025 steps 1–2, a(θ) polynomial, Anderson.

Per stimulated muscle of the subject (Coelho-Magalhães 2025, "Model Personalization"):

* step 1 — τ1, τ2, K_m shared by the first contraction at each knee angle (six contractions),
  with one force scale A_j and one torque offset per contraction (A varies with θ, so a single
  A over six angles would bias τ1, τ2, K_m; the offsets are the power meter's zero and the
  leg's passive weight). R0, τc, p_d0, p_dt fixed (Coelho: 5, 11 ms, Ding 2007 averages);
* step 2 — τ1, τ2, K_m fixed; a_θ (and an offset) at each knee angle from the *second*
  contraction there (independent of step 1's data), then the 5th-degree polynomial a(θ)
  through the six a_θ (knee flexion in rad, ascending powers, as ``Ding2007Params.a_theta_poly``)
  with its pointwise CI propagated from the a_θ covariance;
* Anderson (Jafari 2022 eq. 1) — a_θ ≈ a_max cos(π(θ − θ0)/Δθ) by weighted least squares
  (weights 1/se²) → θ0, Δθ; T_MAX = r a_max max_t F₁(t), the peak knee torque of the
  protocol train at θ0 (F₁: force per unit a). ω1, ω2 (eq. 2) from isokinetic trials when
  the subject has them (:func:`fit_isokinetic`), else reported as not identified;
* held-out check — every contraction used by neither step (the pulse-width series, extra
  contractions) is predicted with the identified τ1, τ2, K_m and a(θ) at its knee angle, the
  offset taken from its own pre-stimulus samples: RMSE and R² of that prediction;
* cross-check — the step-1 contractions predicted with the a(θ) of step 2 (fitted on the
  other contractions): the only out-of-sample check for muscles without a pulse-width series.

What real recordings add (issue 10; :mod:`.robust`): an electromechanical delay d identified
in step 1 (with its CI; fixed in everything after; when its 95 % CI reaches 0 the delay is not
resolved and step 1 is redone with d = 0), a slow drift of the force scale over the
session, a(t) = a (1 + β (t_session − t_first)), identified in step 1 when the data can tell it
from K_m (session times in trials.csv and trains sharing a force scale at different times:
the frequency trains), and outlier rejection of spikes in every fit. The quality verdict is
:mod:`.quality`'s.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from fesmsk.errors import InputError, SolverError
from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.ocp.identification import kernel
from fesmsk.ocp.identification import transcription as tr
from fesmsk.ocp.identification.anderson import (baseline, fit_anderson, fit_isokinetic,
                                                identified_a, peak_force_per_a)
from fesmsk.ocp.identification.estimation import Fit, r_squared, solve
from fesmsk.ocp.identification.robust import (OUTLIER_Z, pre_stimulus_sigma, refine,
                                              response_over_noise, robust_sigma)
from fesmsk.ocp.identification.torque_map import KNEE_MOMENT_ARMS_M, trial_map

POLY_DEGREE = 5


@dataclass(frozen=True)
class IdentificationConfig:
    """Choices of the identification (defaults: Coelho 2025 as resolved in the module doc)."""

    base: d7.Ding2007Params = d7.COELHO2025
    step1_contraction: int = 1
    step2_contraction: int = 2
    n_sub: int = tr.N_SUB_DEFAULT
    level: float = 0.95
    poly_degree: int = POLY_DEGREE
    max_iter: int = 300              # IPOPT iteration limit (a solve that hits it fails)
    #: use ``frequency_series`` trials (protocol coelho2025+frequency) in step 1, sharing the a
    #: of the 35 Hz contraction at their knee angle; False ignores them (Coelho 2025 analysis)
    frequency_series: bool = True
    #: identify the electromechanical delay (False: d = 0, the Coelho 2025 model)
    delay: bool = True
    delay_guess_s: float = 0.010
    #: identify a slow force drift when the data can (session times + shared force scales)
    drift: bool = True
    #: drop samples beyond :data:`.robust.OUTLIER_Z` robust σ from every fit
    reject_outliers: bool = True
    #: C code generation of the fit's step functions (:mod:`fesmsk.codegen`: off, on, cached,
    #: auto); the compiled library is cached on disk, compiled once per machine (a few s)
    codegen: str = "auto"
    #: IPOPT's Hessian: "auto" (Gauss–Newton, the exact one when GN does not converge within
    #: :data:`GAUSS_NEWTON_MAX_ITER` iterations), "gauss-newton" or "exact"
    hessian: str = "auto"


#: iterations a Gauss–Newton solve gets before the exact Hessian takes over (S001 and the
#: independent generator's subjects converge in 2–25 when GN works)
GAUSS_NEWTON_MAX_ITER = 40

#: bounds of the delay and drift parameters (a delay beyond 100 ms or a drift of more than
#: 50 %/100 s is not a muscle; the quality gates' plausible ranges are narrower)
DELAY_BOUNDS_S = (0.0, 0.10)
DRIFT_BOUNDS_PER_S = (-5e-3, 5e-3)
CORE = ("tau1_s", "tau2_s", "km", "delay_s", "drift_per_s")


@dataclass
class MuscleResult:
    """Everything identified for one muscle, plus what the report and the plot need."""

    muscle: str
    moment_arm_m: float
    step1: Fit
    step2: Fit
    knee_rad: np.ndarray                   # the knee angles of step 2
    a_theta: np.ndarray                    # a at each knee angle (N/s), at the session start
    a_theta_se: np.ndarray
    poly: np.ndarray                       # ascending powers of knee flexion (rad)
    poly_cov: np.ndarray
    anderson: Fit | None
    t_max: tuple[float, float] | None      # (T_MAX, se) in N·m
    peak_force_per_a_s: float
    holdout: dict
    cross: dict | None = None               # + "predictions" (per step-1 grid) for the plot
    isokinetic: dict | None = None          # {"fit": Fit of ω1, ω2, offsets; grids; predictions}
    grids1: list = field(repr=False, default_factory=list)
    grids2: list = field(repr=False, default_factory=list)
    grids_holdout: list = field(repr=False, default_factory=list)
    timings_s: dict = field(default_factory=dict)
    base: d7.Ding2007Params = d7.COELHO2025  # the fixed parameters (R0, τc, p_d0, p_dt)
    groups1: list = field(default_factory=list)  # force-scale index of each step-1 grid
    n_sub: int = tr.N_SUB_DEFAULT                # RK4 substeps the fits used (for the plot)
    noise_sigma_Nm: float = math.nan             # σ₀ from the pre-stimulus samples
    residuals_by_trial: list = field(repr=False, default_factory=list)   # step 1, inliers
    n_samples: int = 0                           # step-1 and step-2 samples before rejection
    n_outliers: int = 0                          # of them rejected as outliers
    response_over_noise: dict = field(default_factory=dict)   # trial -> peak change / σ₀
    drift_note: str = ""                         # why the drift was not identified, if not
    session0_s: float = math.nan                 # session time the drift is counted from
    rounds: dict = field(default_factory=dict)   # solve / re-grid rounds per step
    delay_note: str = ""                         # why the delay was not identified, if not
    joint_cov: tuple = ()                        # (names, matrix): τ1, τ2, K_m, a(θ) poly

    @property
    def outlier_fraction(self) -> float:
        return self.n_outliers / self.n_samples if self.n_samples else 0.0

    def a_of(self, knee_rad):
        """a(θ) from the polynomial (N/s)."""
        return d7.a_of_theta(np.asarray(knee_rad, float), self.poly)

    def a_of_ci(self, knee_rad):
        """Pointwise half-width of the a(θ) confidence interval (normal quantile)."""
        from scipy import stats  # noqa: PLC0415
        th = np.atleast_1d(np.asarray(knee_rad, float))
        V = np.vander(th, self.poly.size, increasing=True)
        var = np.einsum("ij,jk,ik->i", V, self.poly_cov, V)
        return float(stats.norm.ppf(0.5 + self.step2.level / 2)) * np.sqrt(np.clip(var, 0, None))

    def core(self) -> dict:
        """{τ1, τ2, K_m, delay, drift}: the step-1 values every later prediction uses."""
        return {n: self.step1.value_of(n) for n in CORE}

    def drift_factor(self, session_s: float) -> float:
        """Force-scale factor 1 + β (t_session − t_first) of a trial (1 without a session time)."""
        if not math.isfinite(session_s) or not math.isfinite(self.session0_s):
            return 1.0
        return 1.0 + self.step1.value_of("drift_per_s") * (session_s - self.session0_s)


def _maps(meta, trials):
    return [trial_map(meta, t) for t in trials]


def _grids(meta, trials, base, delay_s=0.0, keep=None, maps=None):
    maps = _maps(meta, trials) if maps is None else maps
    return [tr.make_grid(t, m.gain_m, m.knee_rad, base, delay_s,
                         None if keep is None else keep[j])
            for j, (t, m) in enumerate(zip(trials, maps))]


def _a_guess(grid, base, cfg):
    """Force scale a reproducing the peak measured torque with the nominal τ1, τ2, K_m."""
    F1 = kernel.predict_numeric(grid, base.tau1_s, base.tau2_s, base.km, 1.0, 0.0, cfg.n_sub,
                                base.tauc_s, gain_m=1.0, codegen=cfg.codegen)
    dy = grid.y - baseline(grid)
    peak = float(np.max(np.abs(dy)))
    return max(peak / (abs(grid.gain_m) * max(float(np.max(F1)), 1e-9)), 10.0)


def _fixed(name, value, scale):
    return tr.ParamSpec(name, "", value, value, value, scale)


def _fit_contractions(grids, core_specs, base, cfg: IdentificationConfig, label: str,
                      groups=None, ds=None, warm=None) -> Fit:
    """Shared transcription of steps 1 and 2: ``core_specs`` (τ1, τ2, K_m, delay, drift) plus
    a force scale and a torque offset_j per contraction, fitted to all samples of ``grids``.

    ``groups[j]`` is the force-scale index of contraction j (default: one per contraction);
    contractions at the same knee angle and pulse width share a(θ), so trains at several
    frequencies there share one a (that is what makes their force ratio inform K_m).
    ``ds[j]``: session time of contraction j since the first trial (drift), default 0.
    """
    n = len(grids)
    groups = list(range(n)) if groups is None else [int(k) for k in groups]
    ds = np.zeros(n) if ds is None else np.asarray(ds, float)
    ng = max(groups) + 1
    first = [groups.index(k) for k in range(ng)]
    a0 = [_a_guess(grids[j], base, cfg) for j in first]
    specs = list(core_specs)
    nc = len(specs)
    specs += [tr.ParamSpec(f"a_{grids[j].trial_id}", "N/s", a0[k], 1.0, 1e5, a0[k])
              for k, j in enumerate(first)]
    specs += [tr.ParamSpec(f"offset_{g.trial_id}", "N·m", baseline(g), -50.0, 50.0, 1.0)
              for g in grids]

    def param_of(j, th):
        return (th[0], th[1], th[2], th[nc + groups[j]] * (1.0 + th[4] * ds[j]),
                th[nc + ng + j], th[3])

    opts = {"ipopt.max_iter": cfg.max_iter}
    if warm is not None:   # a re-grid or outlier round: start from the previous optimum
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-5,
                     "ipopt.warm_start_bound_push": 1e-9,
                     "ipopt.warm_start_mult_bound_push": 1e-9})
    y = np.concatenate([g.y for g in grids])

    def attempt(hessian, max_iter):
        prob = kernel.build_problem(grids, specs, param_of, cfg.n_sub, base.tauc_s,
                                    ipopt_options={**opts, "ipopt.max_iter": max_iter},
                                    codegen=cfg.codegen, hessian=hessian)
        return solve(prob, y, cfg.level, label, warm=warm)

    if cfg.hessian != "auto":
        return attempt(cfg.hessian, cfg.max_iter)
    try:   # Gauss-Newton first: a quarter of the exact Hessian's cost per iteration
        return attempt("gauss-newton", min(cfg.max_iter, GAUSS_NEWTON_MAX_ITER))
    except SolverError:
        pass
    try:
        # GN stalls where the residuals' curvature matters (tiny steps along a weakly
        # identified direction, e.g. 2 of the 8 independent-generator subjects): the exact
        # Hessian (second-order sensitivities) with IPOPT's inertia correction converges
        return attempt("exact", cfg.max_iter)
    except SolverError:
        # and where the exact Hessian stalls instead, GN given every iteration does (1 of
        # 580 subjects of the population campaign: hamstrings step 1 of P00273, seed 1)
        if cfg.max_iter <= GAUSS_NEWTON_MAX_ITER:
            raise
        return attempt("gauss-newton", cfg.max_iter)


def step1(grids, cfg: IdentificationConfig, groups=None, *, delay: bool = False,
          drift: bool = False, ds=None, warm=None) -> Fit:
    """τ1, τ2, K_m shared, a_j and offset_j per contraction (Coelho step 1, eq. 6).

    ``groups``: force-scale index per contraction (see :func:`_fit_contractions`); the
    ``coelho2025+frequency`` protocol's extra trains share the a of their knee angle.
    ``delay``: also fit the electromechanical delay (from the grids' reference delay; the
    caller re-grids, :func:`.robust.refine`); ``drift`` with ``ds``: also fit the drift rate.
    """
    b = cfg.base
    d_ref = grids[0].delay_s if grids else 0.0
    core = [tr.ParamSpec("tau1_s", "s", b.tau1_s, 0.005, 0.5, 0.1),
            tr.ParamSpec("tau2_s", "s", max(b.tau2_s, 0.01), 0.0, 0.5, 0.1),
            tr.ParamSpec("km", "1", b.km, 0.005, 5.0, 0.1),
            (tr.ParamSpec("delay_s", "s", d_ref, *DELAY_BOUNDS_S, 0.01) if delay
             else _fixed("delay_s", d_ref, 0.01)),
            (tr.ParamSpec("drift_per_s", "1/s", 0.0, *DRIFT_BOUNDS_PER_S, 1e-4) if drift
             else _fixed("drift_per_s", 0.0, 1e-4))]
    return _fit_contractions(grids, core, b, cfg, "step 1 (tau1, tau2, km)", groups, ds, warm)


def step2(grids, core_values: dict, cfg: IdentificationConfig, ds=None, warm=None) -> Fit:
    """a_θ and offset per contraction with τ1, τ2, K_m, delay and drift fixed (Coelho step 2).

    They enter as parameters fixed by their bounds, so the returned Fit carries the
    sensitivity d(a, offsets)/d(core) used to propagate step 1's uncertainty.
    """
    b = dataclasses.replace(cfg.base, tau1_s=core_values["tau1_s"],
                            tau2_s=core_values["tau2_s"], km=core_values["km"])
    core = [_fixed(n, float(core_values[n]), s) for n, s in zip(CORE, (0.1, 0.1, 0.1, 0.01,
                                                                       1e-4))]
    return _fit_contractions(grids, core, b, cfg, "step 2 (a at each angle)", None, ds, warm)


def joint_covariance(fit1, fit2, knee_rad, C_core, poly_cov, degree) -> tuple:
    """(names, Σ) of the joint covariance of τ1, τ2, K_m (those step 1 identified) and the
    a(θ) polynomial coefficients: step 2's a_θ = â + S (core − ĉore) at fixed core, so
    Cov(poly, core) = P S C_core with P the polynomial fit's linear map, and
    Cov(poly) = P (C_a|core + S C_core Sᵀ) Pᵀ (the ``poly_cov`` the report already carries).
    The other step-1 parameters (force scales, offsets, delay, drift) are marginalised out."""
    names = [nm for nm in ("tau1_s", "tau2_s", "km") if nm in fit2.fixed_names
             and nm in {e.name for e in fit1.estimates}]
    jc = [fit2.fixed_names.index(nm) for nm in names]
    n = len(knee_rad)
    S = fit2.sensitivity[:n, :]
    P = polynomial_map(knee_rad, degree)
    C11 = C_core[np.ix_(jc, jc)]
    C21 = P @ S @ C_core[:, jc]
    top = np.hstack([C11, C21.T])
    bottom = np.hstack([C21, poly_cov])
    names += [f"a_theta_poly_{k}" for k in range(degree + 1)]
    Sig = np.vstack([top, bottom])
    return tuple(names), 0.5 * (Sig + Sig.T)


def polynomial_map(knee_rad, degree) -> np.ndarray:
    """P: the least-squares polynomial coefficients (ascending powers) of values at
    ``knee_rad`` are P @ values."""
    return np.linalg.pinv(np.vander(knee_rad, degree + 1, increasing=True))


def fit_polynomial(knee_rad, a, cov_a, degree):
    """Least-squares polynomial (ascending powers) through (θ, a) and its covariance P C Pᵀ."""
    P = polynomial_map(knee_rad, degree)
    return P @ a, P @ cov_a @ P.T


def predict(grid, tau1, tau2, km, a, offset, cfg):
    """Predicted torque at the grid's samples (the grid's delay; :mod:`.kernel`, the model
    the fits use)."""
    return kernel.predict_numeric(grid, tau1, tau2, km, a, offset, cfg.n_sub, cfg.base.tauc_s,
                                  codegen=cfg.codegen)


def _refined(meta, trials, fit_once, groups, cfg, delay0, fit_delay, a_names, ds,
             warm0=None, keep0=None):
    """:func:`.robust.refine` of one step over ``trials`` (see there)."""
    maps = _maps(meta, trials)

    full: dict = {}                          # the all-sample grids per delay (reused)

    def make(d, keep):
        if keep is None:
            if d not in full:
                full[d] = _grids(meta, trials, cfg.base, d, None, maps)
            return full[d]
        return _grids(meta, trials, cfg.base, d, keep, maps)

    def residuals(fit, d):
        v = {n: fit.value_of(n) for n in CORE}
        out = []
        for j, g in enumerate(make(d, None)):
            a = fit.value_of(a_names[groups[j]]) * (1.0 + v["drift_per_s"] * ds[j])
            off = fit.value_of(f"offset_{g.trial_id}")
            p = predict(g, v["tau1_s"], v["tau2_s"], v["km"], a, off, cfg)
            out.append(p - g.y)
        return out

    return refine(make, fit_once, residuals, delay0, fit_delay, cfg.reject_outliers, warm0,
                  keep0)


def _session_offsets(trials, t0):
    return np.array([(t.session_time_s - t0) if math.isfinite(t.session_time_s) else 0.0
                     for t in trials])


def _drift_identifiable(c1, groups) -> str:
    """'' if step 1 can identify a drift, else why not."""
    if not all(math.isfinite(t.session_time_s) for t in c1):
        return "not identified: trials.csv has no session_time_s"
    times: dict[int, set] = {}
    for t, k in zip(c1, groups):
        times.setdefault(k, set()).add(round(t.session_time_s, 3))
    if not any(len(v) > 1 for v in times.values()):
        return ("not identifiable: no force scale is shared by trials at different session "
                "times (the frequency trains provide them)")
    return ""


def _outside(y, p):
    """Boolean mask of samples of a prediction that are outliers (robust, OUTLIER_Z)."""
    r = np.asarray(y) - np.asarray(p)
    return np.abs(r) > OUTLIER_Z * robust_sigma(r)


def _out_of_sample(grids, pred, knee):
    """RMSE and R² of predictions ``pred`` of ``grids`` (outliers dropped), per trial too."""
    ys, ps, per, n_out = [], [], [], 0
    for g, yp in zip(grids, pred):
        bad = _outside(g.y, yp)
        n_out += int(bad.sum())
        ys.append(g.y[~bad])
        ps.append(yp[~bad])
        per.append({"trial_id": g.trial_id,
                    "rmse_Nm": float(np.sqrt(np.mean((g.y[~bad] - yp[~bad]) ** 2))),
                    "knee_deg": math.degrees(g.knee_rad) if math.isfinite(g.knee_rad) else None,
                    "extrapolated": bool(not knee.min() - 1e-9 <= g.knee_rad
                                         <= knee.max() + 1e-9)})
    y, p = np.concatenate(ys), np.concatenate(ps)
    return {"rmse_Nm": float(np.sqrt(np.mean((y - p) ** 2))), "r2": r_squared(y, p),
            "n_outliers": n_out, "trials": per}


def identify_muscle(data, muscle: str, cfg: IdentificationConfig = IdentificationConfig()
                    ) -> MuscleResult:
    """Steps 1, 2, polynomial, Anderson and held-out check for one muscle of ``data``."""
    tt = {}
    t0 = time.perf_counter()
    angle = data.select(muscle=muscle, protocol="knee_angle")
    c1 = sorted((t for t in angle if t.contraction == cfg.step1_contraction),
                key=lambda t: t.knee_rad)
    if len(c1) < 2:
        raise InputError("trials", len(c1), f"step 1 of {muscle!r} needs knee-angle trials with "
                         f"contraction {cfg.step1_contraction} at two or more angles")
    c2 = {round(t.knee_rad, 6): t for t in angle if t.contraction == cfg.step2_contraction}
    s2 = [c2.get(round(t.knee_rad, 6), t) for t in c1]   # fall back to step 1's contraction
    # frequency trains at a knee angle of step 1 share its force scale a(θ) (same pulse width)
    angle_index = {round(t.knee_rad, 6): j for j, t in enumerate(c1)}
    freq = [t for t in data.select(muscle=muscle, protocol="frequency_series")
            if round(t.knee_rad, 6) in angle_index] if cfg.frequency_series else []
    groups = list(range(len(c1))) + [angle_index[round(t.knee_rad, 6)] for t in freq]
    c1 = c1 + freq
    used = {t.trial_id for t in c1} | {t.trial_id for t in s2}
    held = [t for t in data.select(muscle=muscle) if t.trial_id not in used
            and t.protocol not in ("isokinetic", "frequency_series")]
    iso_trials = data.select(muscle=muscle, protocol="isokinetic")
    b = cfg.base
    # noise level and evoked responses, from the data alone
    used_trials = list({t.trial_id: t for t in c1 + s2}.values())
    sigma0 = pre_stimulus_sigma(used_trials)
    snr = {t.trial_id: response_over_noise(t, sigma0) for t in used_trials}
    if max(snr.values()) < 5.0:
        raise InputError("torque_Nm", f"largest evoked change {max(snr.values()):.3g} σ0",
                         f"the {muscle} trials show no response to the stimulation above the "
                         f"pre-stimulus noise (σ0 = {sigma0:.3g} N·m): wrong channel or file?")
    times = [t.session_time_s for t in data.trials if math.isfinite(t.session_time_s)]
    session0 = min(times) if times else math.nan
    drift_note = _drift_identifiable(c1, groups) if cfg.drift else "off (configuration)"
    fit_drift = cfg.drift and not drift_note
    ds1, ds2 = _session_offsets(c1, session0), _session_offsets(s2, session0)
    a1 = [f"a_{c1[groups.index(k)].trial_id}" for k in range(max(groups) + 1)]

    def fit_step1(with_delay: bool, warm0=None, keep0=None):
        return _refined(
            data.meta, c1, lambda g, w: step1(g, cfg, groups, delay=with_delay,
                                              drift=fit_drift, ds=ds1, warm=w),
            groups, cfg, cfg.delay_guess_s if with_delay else 0.0, with_delay, a1, ds1,
            warm0, keep0)

    fit1, g1, keep1, r1 = fit_step1(cfg.delay)
    delay_note = "" if cfg.delay else "off (configuration)"
    if cfg.delay and fit1["delay_s"].ci_low <= DELAY_BOUNDS_S[0]:
        # the 95 % CI reaches d = 0 (a Wald test at 5 % does not reject "no delay"): the
        # delay is not resolved, and leaving it free next to its bound biases K_m through
        # their correlation (docs/identification.md §9), so the no-delay model is kept
        e = fit1["delay_s"]
        delay_note = (f"not significant: estimate {1e3 * e.value:.2g} ms with a 95 % CI "
                      f"reaching 0; fixed at 0 (Coelho 2025 model)")
        # warm start from the delay fit (same decision vector, the delay now fixed at 0)
        w = {k: np.array(v, float) for k, v in fit1.solution.items()}
        i_d = CORE.index("delay_s")               # decision vector: CORE first (step1)
        w["x"][i_d], w["lam_x"][i_d] = 0.0, 0.0
        fit1, g1, keep1, r1 = fit_step1(False, w, keep1)
    tt["step1"] = time.perf_counter() - t0
    core = {n: fit1.value_of(n) for n in CORE}
    fit2, g2, keep2, r2 = _refined(
        data.meta, s2, lambda g, w: step2(g, core, cfg, ds2, w), list(range(len(s2))), cfg,
        core["delay_s"], False, [f"a_{t.trial_id}" for t in s2], ds2)
    tt["step2"] = time.perf_counter() - t0 - tt["step1"]
    knee = np.array([g.knee_rad for g in g2])
    n = len(g2)
    a = fit2.values[:n]
    # a_θ covariance: step 2's (core fixed) plus step 1's τ1, τ2, K_m, delay, drift uncertainty
    # through the sensitivity S = d a_θ / d(core):  C_a = C_a|core + S C_core Sᵀ
    S = fit2.sensitivity[:n, :]
    idx1 = {e.name: i for i, e in enumerate(fit1.estimates)}
    C_core = np.zeros((len(fit2.fixed_names),) * 2)
    for i, ni in enumerate(fit2.fixed_names):
        for j, nj in enumerate(fit2.fixed_names):
            if ni in idx1 and nj in idx1:
                C_core[i, j] = fit1.cov[idx1[ni], idx1[nj]]
    cov_a_cond = fit2.cov[:n, :n]
    cov_a = cov_a_cond + S @ C_core @ S.T
    a_se = np.sqrt(np.diag(cov_a))
    deg = min(cfg.poly_degree, n - 1)
    poly, poly_cov = fit_polynomial(knee, a, cov_a, deg)
    joint = joint_covariance(fit1, fit2, knee, C_core, poly_cov, deg)
    tau1, tau2, km = core["tau1_s"], core["tau2_s"], core["km"]
    f1 = peak_force_per_a(tau1, tau2, km, cfg)
    r_m = KNEE_MOMENT_ARMS_M[muscle][1]   # the moment arm every grid's gain_m was built with
    anderson, t_max = None, None
    if n >= 4:
        anderson, L = fit_anderson(knee, a, cov_a, cfg.level)
        a_max = anderson.estimates[0].value
        # delta method: T = r a_max(core) F1(τ); F1's gradient by central differences (it
        # does not depend on the delay or drift), a_max's through the Anderson fit (L) and
        # step 2's sensitivity (S)
        grad = []
        for k, v in enumerate((tau1, tau2, km)):
            h = max(1e-4 * abs(v), 1e-7)
            args = [tau1, tau2, km]
            args[k] = v + h
            fp = peak_force_per_a(*args, cfg)
            args[k] = v - h
            fm = peak_force_per_a(*args, cfg)
            grad.append((fp - fm) / (2 * h))
        grad_core = np.array([dict(zip(CORE, grad)).get(nm, 0.0) for nm in fit2.fixed_names])
        g_core = r_m * (f1 * (L[0] @ S) + a_max * grad_core)
        var_t = (r_m * f1) ** 2 * float(L[0] @ cov_a_cond @ L[0]) + float(g_core @ C_core
                                                                           @ g_core)
        t_max = (r_m * a_max * f1, math.sqrt(var_t))
    res = MuscleResult(muscle, r_m, fit1, fit2, knee, a, a_se, poly, poly_cov, anderson, t_max,
                       f1, {}, None, None, g1, g2, [], tt, cfg.base, groups, cfg.n_sub,
                       sigma0, [], 0, 0, snr, drift_note, session0, {"step1": r1, "step2": r2},
                       delay_note=delay_note, joint_cov=joint)
    a_fun = identified_a(poly, float(knee.min()), float(knee.max()), anderson)
    by_id = {t.trial_id: t for t in data.trials}

    def pred(g):
        return predict(g, tau1, tau2, km, float(a_fun(g.knee_rad))
                       * res.drift_factor(by_id[g.trial_id].session_time_s), baseline(g), cfg)

    if iso_trials and anderson is not None:
        upstream = None
        if joint is not None and np.all(np.isfinite(joint[1])):
            upstream = {"names": list(joint[0]), "cov": joint[1], "poly": poly,
                        "knee_range": (float(knee.min()), float(knee.max()))}
        fit_iso, g_iso, p_iso = fit_isokinetic(
            data.meta, iso_trials, core, a_fun, lambda t: res.drift_factor(t.session_time_s),
            cfg, upstream=upstream)
        res.isokinetic = {"fit": fit_iso, "grids": g_iso, "predictions": p_iso}
    # held-out prediction with the complete model
    gh = _grids(data.meta, held, b, core["delay_s"])
    ph = [pred(g) for g in gh]
    res.grids_holdout = gh
    res.holdout = ({"n_trials": len(gh), **_out_of_sample(gh, ph, knee), "predictions": ph}
                   if gh else {"n_trials": 0, "rmse_Nm": None, "r2": None, "trials": [],
                               "predictions": []})
    # cross-check: step-1 contractions predicted with a(θ) from step 2 (other contractions)
    if {g.trial_id for g in g1} != {g.trial_id for g in g2}:
        yc = [pred(g) for g in g1]
        res.cross = {**_out_of_sample(g1, yc, knee), "n_trials": len(g1),
                     "what": "step-1 contractions predicted with a(theta) fitted in step 2 on "
                             "the other contractions, offsets from their pre-stimulus samples",
                     "predictions": yc}
        res.cross.pop("trials")
    sizes = np.cumsum([g.y.size for g in g1])[:-1]
    res.residuals_by_trial = np.split(fit1.residuals, sizes)
    res.n_samples = sum(t.time_s.size for t in c1) + sum(t.time_s.size for t in s2)
    res.n_outliers = sum(int((~k).sum()) for k in (keep1 or [])) + sum(
        int((~k).sum()) for k in (keep2 or []))
    tt["total"] = time.perf_counter() - t0
    return res


def identify_subject(data, cfg: IdentificationConfig = IdentificationConfig(),
                     muscles=None) -> dict[str, MuscleResult]:
    """:func:`identify_muscle` for every muscle with knee-angle trials (or ``muscles``)."""
    names = muscles or [m for m in data.muscles if data.select(muscle=m, protocol="knee_angle")]
    if not names:
        raise InputError("trials", 0, "the subject has no knee-angle trials to identify from")
    return {m: identify_muscle(data, m, cfg) for m in names}
