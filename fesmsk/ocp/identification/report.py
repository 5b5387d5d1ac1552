"""Identification results as files: params.json (versioned), a summary row, the fit figure."""

from __future__ import annotations

import math

import numpy as np

import fesmsk
from fesmsk.io.atomic import write_json, write_png

RESULT_FORMAT = "fesmsk-identification"
RESULT_VERSION = 2   # 2: quality verdict, provenance, delay / drift / outliers (issue 10)


def _est(e, level):
    return e.as_dict(level)


def covariance_dict(r) -> dict | None:
    """The joint covariance of τ1, τ2, K_m and the a(θ) polynomial (strict JSON; None when the
    result has none), see :func:`fesmsk.ocp.identification.steps.joint_covariance`."""
    if not r.joint_cov:
        return None
    names, S = r.joint_cov
    if not np.all(np.isfinite(S)):
        return None
    return {"names": list(names), "matrix": [list(map(float, row)) for row in S],
            "method": f"{r.step1.cov_method} (step 1) + step 2 at fixed step 1, propagated "
                      "through d a_theta / d(tau1, tau2, km); force scales, offsets, delay "
                      "and drift marginalised",
            "units": ["s", "s", "1"][:len(names) - len(r.poly)] + ["N/s per rad^k"] *
                     len(r.poly)}


def muscle_dict(r) -> dict:
    """JSON-ready identification result of one muscle (see docs/identification.md)."""
    lv = r.step1.level
    key = f"ci{int(round(lv * 100))}"
    params = {n: _est(r.step1[n], lv) for n in ("tau1_s", "tau2_s", "km")}
    for n, why in (("delay_s", "electromechanical delay: torque(t) = force(t - delay)"),
                   ("drift_per_s", "force-scale drift a(t) = a (1 + drift (t_session - "
                                   "t_first)); a(theta) is at the session start")):
        try:
            params[n] = {**_est(r.step1[n], lv), "definition": why}
        except KeyError:    # fixed, not identified
            params[n] = {"estimate": r.step1.value_of(n), "unit": "s" if n == "delay_s"
                         else "1/s", "identified": False, "definition": why,
                         "note": r.drift_note if n == "drift_per_s" else
                         (r.delay_note or "off (configuration)")}
    ci_a = r.a_of_ci(r.knee_rad)
    out = {
        "parameters": params,
        "a_theta": {
            "knee_deg": [math.degrees(k) for k in r.knee_rad],
            "estimate_N_per_s": list(map(float, r.a_theta)),
            "se_N_per_s": list(map(float, r.a_theta_se)),
            "trials": [g.trial_id for g in r.grids2],
            "poly_N_per_s": list(map(float, r.poly)),
            "poly_variable": "knee flexion in rad, ascending powers (Ding2007Params.a_theta_poly)",
            "poly_at_knee_deg_N_per_s": list(map(float, r.a_of(r.knee_rad))),
            f"poly_{key}_halfwidth_N_per_s": list(map(float, ci_a)),
        },
        "covariance": covariance_dict(r),
        "step1_force_scales": {e.name: _est(e, lv) for e in r.step1.estimates
                               if e.name.startswith("a_")},
        "fixed": {"pd0_s": r.base.pd0_s, "pdt_s": r.base.pdt_s, "tauc_s": r.base.tauc_s,
                  "r0": r.base.r0, "knee_moment_arm_m": r.moment_arm_m,
                  "scale_note": "a and the moment arm enter only as a*r: a is identified given r"},
        "fit": {
            "step1": {"status": r.step1.status, "iterations": r.step1.iterations,
                      "rmse_Nm": r.step1.rmse, "r2": r.step1.r2, "sigma_Nm": r.step1.sigma,
                      "cov_method": r.step1.cov_method,
                      "n_samples": int(r.step1.y.size),
                      "rounds": r.rounds.get("step1"),
                      "trials": [g.trial_id for g in r.grids1]},
            "noise": {"pre_stimulus_sigma_Nm": r.noise_sigma_Nm,
                      "n_samples": r.n_samples, "n_outliers_rejected": r.n_outliers,
                      "outlier_rule": "|residual| > 5 x 1.4826 MAD (fesmsk.ocp.identification"
                                      ".robust)"},
            "step2": {"status": r.step2.status, "iterations": r.step2.iterations,
                      "rmse_Nm": r.step2.rmse, "r2": r.step2.r2,
                      "n_samples": int(r.step2.y.size)},
            "holdout": {k: v for k, v in r.holdout.items() if k != "predictions"},
            "cross_check": (None if r.cross is None else
                            {k: v for k, v in r.cross.items() if k != "predictions"}),
        },
        "timings_s": r.timings_s,
    }
    if r.anderson is not None:
        a = r.anderson
        t_max, t_se = r.t_max
        from scipy import stats  # noqa: PLC0415
        z = float(stats.norm.ppf(0.5 + lv / 2))   # the level of the ``key`` it is stored under
        out["anderson"] = {
            "T_MAX_Nm": {"estimate": t_max, "unit": "N·m", "se": t_se,
                         key: [t_max - z * t_se, t_max + z * t_se],
                         "definition": "peak knee torque of the protocol train (800 us, 35 Hz, "
                                       "500 ms) at theta0"},
            "theta0_deg": _deg_est(a["theta0_rad"], key),
            "delta_theta_deg": _deg_est(a["delta_theta_rad"], key),
            "a_max_N_per_s": _est(a["a_max_N_per_s"], lv),
        }
        iso = r.isokinetic
        if iso is None:
            out["anderson"]["omega1_omega2"] = "not identified: the subject has no isokinetic trials"
        else:
            f = iso["fit"]
            for n in ("omega1_rad_per_s", "omega2_rad_per_s"):
                out["anderson"][n] = _est(f[n], lv)
            out["anderson"]["isokinetic_fit"] = {
                "status": f.status, "rmse_Nm": f.rmse, "r2": f.r2, "n_trials": len(iso["grids"]),
                "trials": [g.trial_id for g in iso["grids"]],
                "note": "CIs include the uncertainty of tau1, tau2, K_m and the a(theta) "
                        "polynomial (joint covariance, Gauss-Newton sensitivity of the "
                        "isokinetic fit); conditional on the delay and the drift"}
    return out


def _deg_est(e, key):
    return {"estimate": math.degrees(e.value), "unit": "deg", "se": math.degrees(e.se),
            key: [math.degrees(e.ci_low), math.degrees(e.ci_high)], "at_bound": e.at_bound}


def subject_dict(meta) -> dict:
    """The identified subject (subject.json's person and locked-crank setup), JSON-ready.

    Carried in params.json so that a plant built from the result (``fesmsk.plants``) uses the
    same body and, by default, the same ergometer as the identification's torque map."""
    e = meta.ergometer
    lengths = {k: v for k, v in (("thigh", meta.thigh_m), ("leg", meta.leg_m)) if v is not None}
    return {"height_m": meta.height_m, "mass_kg": meta.mass_kg, "sex": meta.sex, "leg": meta.leg,
            "knee_range_deg": list(meta.knee_range_deg), "segment_lengths_m": lengths,
            "ergometer": {"kind": "cycle", "seat_x_m": e.seat_x_m, "seat_y_m": e.seat_y_m,
                          "crank_length_m": e.crank_length_m, "trunk_rad": e.trunk_rad}}


def params_dict(subject_id: str, results: dict, source: str = "", elapsed_s: float = 0.0,
                subject: dict | None = None, provenance: dict | None = None,
                quality: dict | None = None) -> dict:
    """The whole params.json content of one subject (``subject``: :func:`subject_dict`;
    ``provenance``: :func:`.provenance.provenance`; ``quality``: :func:`.quality.assess_subject`)."""
    import casadi  # noqa: PLC0415
    return {"format": RESULT_FORMAT, "format_version": RESULT_VERSION, "subject_id": subject_id,
            "quality": quality or {"status": "unchecked", "reasons": []},
            "provenance": provenance or {},
            "subject": subject or {},
            "source": source, "fesmsk_version": fesmsk.__version__,
            "casadi_version": casadi.__version__, "solver": "ipopt (exact Hessian)",
            "ci_method": "observed information sigma^2 (Hessian/2)^-1, or Gauss-Newton "
                         "sigma^2 (J^T J)^-1 where that is not positive definite "
                         "(fit.step1.cov_method), Student t; Anderson: a_theta covariance "
                         "propagated, normal quantile",
            "elapsed_s": elapsed_s,
            "muscles": {m: muscle_dict(r) for m, r in results.items()}}


def summary_row(subject_id: str, params: dict | None, status: str | None = None,
                error: str = "", elapsed_s: float | None = None, run: str = "") -> dict:
    """One summary.csv row: status (default: the params' quality verdict) and its reason,
    what this run did (``run``), and per muscle τ1, τ2, K_m, delay, RMSE, R², held-out fit."""
    q = (params or {}).get("quality") or {}
    row = {"subject": subject_id, "status": status or q.get("status", "unchecked"),
           "reason": "; ".join(q.get("reasons") or []), "run": run, "error": error,
           "elapsed_s": elapsed_s if elapsed_s is not None else (params or {}).get("elapsed_s"),
           "source": ((params or {}).get("provenance") or {}).get("source",
                                                                 (params or {}).get("source"))}
    for m, d in ((params or {}).get("muscles") or {}).items():
        p = d["parameters"]
        for n in ("tau1_s", "tau2_s", "km"):
            row[f"{m}_{n}"] = p[n]["estimate"]
        if "delay_s" in p:
            row[f"{m}_delay_s"] = p["delay_s"]["estimate"]
            row[f"{m}_drift_per_s"] = p["drift_per_s"]["estimate"]
        row[f"{m}_rmse_Nm"] = d["fit"]["step1"]["rmse_Nm"]
        row[f"{m}_r2"] = d["fit"]["step1"]["r2"]
        row[f"{m}_holdout_rmse_Nm"] = d["fit"]["holdout"]["rmse_Nm"]
        row[f"{m}_holdout_r2"] = d["fit"]["holdout"]["r2"]
        cross = d["fit"].get("cross_check") or {}
        row[f"{m}_cross_rmse_Nm"] = cross.get("rmse_Nm")
        row[f"{m}_cross_r2"] = cross.get("r2")
        if "anderson" in d:
            row[f"{m}_T_MAX_Nm"] = d["anderson"]["T_MAX_Nm"]["estimate"]
            row[f"{m}_theta0_deg"] = d["anderson"]["theta0_deg"]["estimate"]
            for n in ("omega1_rad_per_s", "omega2_rad_per_s"):
                row[f"{m}_{n}"] = (d["anderson"][n]["estimate"] if n in d["anderson"] else None)
    return row


def fit_figure(subject_id: str, results: dict, truth: dict | None = None):
    """matplotlib Figure: per muscle, step-1 fits, a(θ) with CI, held-out predictions."""
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure  # noqa: PLC0415

    from fesmsk.ocp.identification import transcription as tr  # noqa: PLC0415

    n = len(results)
    n_col = 4 if any(r.isokinetic for r in results.values()) else 3
    W, H = 4.7 * n_col, 3.8 * n
    fig = Figure(figsize=(W, H))
    # a fixed layout (margins in inches for two-line titles and the axis labels) instead of
    # matplotlib's constrained layout: the same picture here, and constrained layout's extra
    # drawing pass was ~25 % of a subject's plot (~0.4 s of ~1.6 s), on every subject
    fig.subplots_adjust(left=0.8 / W, right=1 - 0.12 / W, bottom=0.5 / H, top=1 - 0.52 / H,
                        wspace=0.28, hspace=0.42)
    axes = fig.subplots(n, n_col, squeeze=False)
    for row, (m, r) in enumerate(results.items()):
        ax1, ax2, ax3 = axes[row][:3]
        if n_col == 4:
            ax4 = axes[row][3]
            if r.isokinetic:
                f = r.isokinetic["fit"]
                for g, yp in zip(r.isokinetic["grids"], r.isokinetic["predictions"]):
                    line, = ax4.plot(g.sample_t, yp, lw=1, label=g.trial_id)
                    ax4.plot(g.sample_t, g.y, ".", ms=2, color=line.get_color())
                ax4.legend(fontsize=7)
                ax4.set(title=f"isokinetic: ω1 {f['omega1_rad_per_s'].value:.2f}, ω2 "
                              f"{f['omega2_rad_per_s'].value:.2f} rad/s\nRMSE {f.rmse:.3f} N·m, "
                              f"R² {f.r2:.4f}", xlabel="time (s)", ylabel="crank torque (N·m)")
            else:
                ax4.text(0.5, 0.5, "no isokinetic trials", ha="center", transform=ax4.transAxes)
                ax4.set_axis_off()
        c = r.core()
        groups = r.groups1 or list(range(len(r.grids1)))
        first = [groups.index(k) for k in range(max(groups) + 1)]
        for j, g in enumerate(r.grids1):
            t_f = np.linspace(g.sample_t[0], g.sample_t[-1], 400)
            a_j = r.step1.value_of(f"a_{r.grids1[first[groups[j]]].trial_id}") * \
                r.drift_factor(g.session_s)
            _, F = tr.simulate_grid(g, c["tau1_s"], c["tau2_s"], c["km"], a_j, r.n_sub,
                                    r.base.tauc_s, t_eval=t_f)
            line, = ax1.plot(t_f, g.gain_m * F * (t_f - g.delay_s >= g.node_t[0])
                             + r.step1.value_of(f"offset_{g.trial_id}"), lw=1.2)
            ax1.plot(g.sample_t, g.y, ".", ms=3, color=line.get_color(),
                     label=f"{math.degrees(g.knee_rad):.0f}°" + (
                         f" {1.0 / np.median(np.diff(g.node_t)):.0f} Hz"
                         if groups[j] != j else ""))
        ax1.set(title=f"{subject_id} {m}: step 1 fit (τ1, τ2, K_m shared)\n"
                      f"RMSE {r.step1.rmse:.3f} N·m, R² {r.step1.r2:.4f}, delay "
                      f"{1e3 * c['delay_s']:.1f} ms",
                xlabel="time (s)", ylabel="measured torque (N·m)")
        ax1.legend(fontsize=7, ncol=2, title="knee", title_fontsize=7)
        kd = np.degrees(r.knee_rad)
        th = np.linspace(r.knee_rad.min(), r.knee_rad.max(), 200)
        ci = r.a_of_ci(th)
        ax2.fill_between(np.degrees(th), r.a_of(th) - ci, r.a_of(th) + ci, alpha=0.25,
                         label="5th-degree a(θ) ± 95 % CI")
        ax2.plot(np.degrees(th), r.a_of(th), lw=1.5)
        ax2.errorbar(kd, r.a_theta, yerr=1.96 * r.a_theta_se, fmt="o", ms=4, capsize=3,
                     label="step 2 a_θ ± 95 % CI")
        if r.anderson is not None:
            am, t0, dt = r.anderson.values
            ax2.plot(np.degrees(th), am * np.cos(np.pi * (th - t0) / dt), "--", lw=1,
                     label=f"Anderson fit θ0={math.degrees(t0):.1f}°")
        if truth and m in truth.get("muscles", {}):
            T = truth["muscles"][m]
            t0, dt = math.radians(T["anderson"]["theta0_deg"]), math.radians(
                T["anderson"]["delta_theta_deg"])
            ax2.plot(np.degrees(th), T["a_max_N_per_s"] * np.cos(np.pi * (th - t0) / dt), "k:",
                     lw=1.2, label="truth")
        ax2.set(title="force scale a(θ), step 2\n(CI includes step 1's τ1, τ2, K_m)",
                xlabel="knee flexion (deg)", ylabel="a (N/s)")
        ax2.legend(fontsize=7)
        ho = r.holdout
        if ho["n_trials"]:
            for g, yp in zip(r.grids_holdout, ho["predictions"]):
                line, = ax3.plot(g.sample_t, yp, lw=1)
                ax3.plot(g.sample_t, g.y, ".", ms=2, color=line.get_color())
            ax3.set(title=f"held out: {ho['n_trials']} trials, never fitted\n"
                          f"RMSE {ho['rmse_Nm']:.3f} N·m, R² {ho['r2']:.4f}",
                    xlabel="time (s)", ylabel="torque (N·m)")
        elif r.cross is not None:
            for g, yp in zip(r.grids1, r.cross["predictions"]):
                line, = ax3.plot(g.sample_t, yp, lw=1)
                ax3.plot(g.sample_t, g.y, ".", ms=2, color=line.get_color())
            ax3.set(title=f"cross-check: step-1 trials with a(θ) from step 2\n"
                          f"RMSE {r.cross['rmse_Nm']:.3f} N·m, R² {r.cross['r2']:.4f}",
                    xlabel="time (s)", ylabel="torque (N·m)")
        else:
            ax3.text(0.5, 0.5, "no held-out trials", ha="center", transform=ax3.transAxes)
            ax3.set_axis_off()
    return fig


def write_fit_png(path, subject_id: str, results: dict, truth: dict | None = None):
    """Render :func:`fit_figure` and write it atomically as PNG."""
    fig = fit_figure(subject_id, results, truth)
    return write_png(fig, path, dpi=90)


def write_params(path, params: dict):
    """Atomic params.json write."""
    return write_json(path, params)
