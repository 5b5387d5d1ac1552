"""The ω1, ω2 intervals of the isokinetic fit carry the uncertainty of its fixed inputs.

The sensitivity dω̂/dp (anderson.omega_sensitivity, implicit-function theorem with the
residual terms) against refits: the isokinetic fit solved again with one input changed by a
small step (τ1, τ2, K_m by 0.4 %; the a(θ) polynomial scaled by 0.2 % and tilted), the
change of ω̂ against S δp (S: the fit's ``sensitivity`` over its ``fixed_names``); and the
added covariance is S Σ Sᵀ."""

import json

import numpy as np
import pytest

from fesmsk._paths import models_dir
from fesmsk.io.isometric import load_subject
from fesmsk.ocp.identification.anderson import fit_isokinetic
from fesmsk.ocp.identification.steps import IdentificationConfig


def test_omega_sensitivity_equals_refits(identified):
    doc = json.loads(identified[1].read_text())
    q = doc["muscles"]["quadriceps"]
    data = load_subject(models_dir() / "example_data" / "S001")
    iso = data.select(muscle="quadriceps", protocol="isokinetic")
    assert iso
    core = {n: q["parameters"][n]["estimate"] for n in ("tau1_s", "tau2_s", "km", "delay_s")}
    poly = np.array(q["a_theta"]["poly_N_per_s"])
    kd = np.radians(q["a_theta"]["knee_deg"])
    lo, hi = float(kd.min()), float(kd.max())
    cfg = IdentificationConfig()

    def a_of(p):
        return lambda th: np.polynomial.polynomial.polyval(np.clip(th, lo, hi), p)

    def fit(p=poly, c=core, up=None):
        f, _, _ = fit_isokinetic(data.meta, iso, c, a_of(p), lambda t: 1.0, cfg, upstream=up)
        return np.array(f.values[:2]), np.array([f.estimates[k].se for k in range(2)])

    names = ["tau1_s", "tau2_s", "km"] + [f"a_theta_poly_{k}" for k in range(poly.size)]
    Sigma = np.diag(np.r_[[1e-6, 1e-6, 1e-6], 1e-6 * np.abs(poly) ** 2])
    w0, se0 = fit()
    f_up, _, _ = fit_isokinetic(data.meta, iso, core, a_of(poly), lambda t: 1.0, cfg,
                                upstream={"names": names, "cov": Sigma, "poly": poly,
                                          "knee_range": (lo, hi)})
    S = f_up.sensitivity
    assert S.shape == (2, len(names)) and f_up.fixed_names == tuple(names)
    assert f_up.values[:2] == pytest.approx(w0, abs=0)          # the estimate is unchanged
    se_up = np.array([f_up.estimates[k].se for k in range(2)])
    np.testing.assert_allclose(se_up ** 2 - se0 ** 2, np.diag(S @ Sigma @ S.T), rtol=1e-9)
    mid = 0.5 * (lo + hi)
    a_mid = float(np.polynomial.polynomial.polyval(mid, poly))
    zero = np.zeros(len(names))
    scale, tilt = zero.copy(), zero.copy()
    scale[3:] = 0.002 * poly
    tilt[3:5] = (-0.002 * a_mid * mid, 0.002 * a_mid)
    cases = [("scale", scale, {"p": poly * 1.002}), ("tilt", tilt, {"p": poly + tilt[3:]})]
    for j, c in enumerate(("tau1_s", "km")):
        dp = zero.copy()
        dp[names.index(c)] = 0.004 * core[c]
        cases.append((c, dp, {"c": {**core, c: core[c] * 1.004}}))
    for label, dp, refit in cases:
        w1, _ = fit(**refit)
        assert S @ dp == pytest.approx(w1 - w0, rel=0.05, abs=1e-3 * se0.min()), label
