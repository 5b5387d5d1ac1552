"""Figures of an uncertainty propagation (``--uncertainty N``: uncertainty.png)."""

from __future__ import annotations


def plot_cadence_band(t_s, band, trajectory, summary: dict, path):
    """The cadence's 2.5–97.5 % band and median over the draws, the nominal run and the
    reference (rpm)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fesmsk.io.atomic import write_png

    k = 60.0 / (2.0 * np.pi)
    fig, ax = plt.subplots(figsize=(9, 3.8), constrained_layout=True)
    ax.fill_between(t_s, k * band[0], k * band[2], color="tab:blue", alpha=0.25, lw=0,
                    label="95 % band of the draws")
    ax.plot(t_s, k * band[1], color="tab:blue", lw=1, label="median of the draws")
    ax.plot(trajectory.t_s, k * trajectory.crank_velocity_rad_s, color="k", lw=0.6,
            label="nominal (estimates)")
    ref = np.asarray(trajectory.reference_rad_s)
    if np.all(np.isfinite(ref)):
        ax.plot(trajectory.t_s, k * ref, "k--", lw=1, label="reference")
    p = summary.get("probability_target_met")
    ax.set_title(f"{summary['draws']} draws of the identified subject (seed {summary['seed']}); "
                 f"P(target met) = {'n/a' if p is None else f'{p:.2f}'}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("cadence (rpm)")
    ax.legend(fontsize=8, loc="lower right")
    return write_png(fig, path, dpi=110)
