"""What real torque recordings add to the textbook fit: a delay, spikes, and a noise level.

* **Electromechanical delay** d (the torque at t is the force at t − d): identified as a
  parameter of step 1. A grid locates the samples for a reference delay; :func:`refine`
  re-grids at the newly estimated d and re-solves, warm-started, until no sample changes its
  interval (then every prediction of the last solve was exact; :mod:`.transcription`).
* **Spikes**: after each solve the residuals of *all* samples are recomputed and those beyond
  :data:`OUTLIER_Z` robust standard deviations (1.4826·MAD) are dropped, previously dropped
  ones re-admitted if they now fit; the loop ends when the set no longer changes. Gaussian
  noise puts a sample beyond 5 σ with probability 6e-7, so clean data lose none; a spike of
  ≥ 5 σ is removed instead of pulling the least-squares fit (the CIs then describe the inliers).
* **Noise level** σ₀ from the pre-stimulus samples alone (:func:`pre_stimulus_sigma`), an
  estimate independent of the model, for the quality gates (:mod:`.quality`).
"""

from __future__ import annotations

import math

import numpy as np

#: samples farther than this many robust standard deviations from the fit are outliers
OUTLIER_Z = 5.0
#: most solve / re-grid rounds (a delay estimate moves by less than one sample period after
#: the first round; clean data converge in 2)
MAX_ROUNDS = 6


def robust_sigma(r) -> float:
    """1.4826 × the median absolute deviation: σ of Gaussian data, insensitive to spikes."""
    r = np.asarray(r, float)
    if r.size == 0:
        return math.nan
    return float(1.4826 * np.median(np.abs(r - np.median(r))))


def pre_stimulus_sigma(trials) -> float:
    """σ₀: robust σ of the torque samples before each trial's first pulse (trial median
    removed), pooled over ``trials``."""
    res = []
    for t in trials:
        pre = np.asarray(t.torque_Nm)[np.asarray(t.time_s) < t.pulse_times_s[0]]
        if pre.size >= 2:
            res.append(pre - np.median(pre))
    return robust_sigma(np.concatenate(res)) if res else math.nan


def response_over_noise(trial, sigma0: float) -> float:
    """Largest evoked torque change of ``trial`` over the pre-stimulus noise σ₀."""
    t, y = np.asarray(trial.time_s), np.asarray(trial.torque_Nm)
    pre = y[t < trial.pulse_times_s[0]]
    base = float(np.median(pre)) if pre.size else 0.0
    peak = float(np.max(np.abs(y[t >= trial.pulse_times_s[0]] - base))) if y.size else 0.0
    return peak / sigma0 if sigma0 > 0 else (math.inf if peak > 0 else 0.0)


def refine(make_grids, fit_once, predict_all, delay0: float, fit_delay: bool,
           reject: bool = True, warm0: dict | None = None, keep0=None):
    """Solve, re-grid at the estimated delay, reject outliers; repeat to a fixed point.

    ``make_grids(delay, keep)`` -> grids (``keep``: per-trial boolean masks or None);
    ``fit_once(grids, warm)`` -> Fit; ``predict_all(fit, delay)`` -> per-trial residuals of
    every sample at the fitted parameters. ``warm0`` / ``keep0``: a start for the first
    round (the solution and inlier masks of a related fit; the loop still runs to its own
    fixed point). Returns (fit, grids, keep, rounds).
    """
    delay, keep, warm = float(delay0), keep0, warm0
    full0 = make_grids(delay, None)
    for rounds in range(1, MAX_ROUNDS + 1):
        grids = make_grids(delay, keep)
        fit = fit_once(grids, warm)
        new_delay = float(fit["delay_s"].value) if fit_delay else delay
        full = make_grids(new_delay, None)
        same_grid = all(np.array_equal(a.sample_k, b.sample_k) for a, b in zip(full, full0))
        new_keep = keep
        if reject:
            res = predict_all(fit, new_delay)
            s = robust_sigma(np.concatenate(res))
            new_keep = [np.abs(r) <= OUTLIER_Z * s for r in res]
            if all(k.all() for k in new_keep):
                new_keep = None
        same_keep = (keep is None and new_keep is None) or (
            keep is not None and new_keep is not None
            and all(np.array_equal(a, b) for a, b in zip(keep, new_keep)))
        if same_grid and same_keep:
            return fit, grids, keep, rounds
        delay, keep, full0, warm = new_delay, new_keep, full, fit.solution
    return fit, grids, keep, rounds
