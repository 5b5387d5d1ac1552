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


def plot_seat_draws(uncertainty: dict, nominal, path):
    """The seat study's optimum on each draw of the identified subject against the nominal
    one, per method: hip–crank-centre offsets (l_x, l_y) coloured by crank length, and ψ."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fesmsk.io.atomic import write_png

    summ, draws = uncertainty["summary"], uncertainty["draws"]
    methods = sorted(summ["methods"], key=int)
    fig, axes = plt.subplots(2, len(methods), figsize=(4.6 * len(methods), 7.0),
                             constrained_layout=True, squeeze=False)
    for j, m in enumerate(methods):
        rows = [r for r in draws if str(r["method"]) == m]
        nom = summ["methods"][m]["nominal"]
        ax = axes[0, j]
        sc = ax.scatter([100 * r["l_x_m"] for r in rows], [100 * r["l_y_m"] for r in rows],
                        c=[100 * r["l_cr_m"] for r in rows], s=14, cmap="viridis",
                        label="draws")
        ax.plot(100 * nom["l_x_m"], 100 * nom["l_y_m"], "r+", ms=14, mew=2, label="nominal")
        fig.colorbar(sc, ax=ax, label="crank length l_cr (cm)")
        p = summ["methods"][m]["probability_same_optimum"]
        ax.set_title(f"{nominal.subject}, method {m}: optimum on {len(rows)} draws "
                     f"(seed {summ['seed']})\nP(same grid optimum) = "
                     f"{'n/a' if p is None else f'{p:.2f}'}", fontsize=9)
        for get, set_ in ((ax.get_xlim, ax.set_xlim), (ax.get_ylim, ax.set_ylim)):
            lo, hi = get()                 # at least 1 cm shown: no round-off axis
            if hi - lo < 1.0:
                c = 0.5 * (lo + hi)
                set_(c - 0.5, c + 0.5)
        ax.set_xlabel("l_x, crank centre ahead of the hip (cm)")
        ax.set_ylabel("l_y, crank centre below the hip (cm)")
        ax.legend(fontsize=8)
        ax = axes[1, j]
        psi = np.array([r["psi"] for r in rows], float)
        ax.hist(psi[np.isfinite(psi)], bins=20, color="tab:blue", alpha=0.7)
        ax.axvline(nom["psi"], color="r", lw=1.5, label="nominal")
        ax.set_xlabel("ψ at the optimum (J per revolution)")
        ax.set_ylabel("draws")
        ax.legend(fontsize=8)
    return write_png(fig, path, dpi=110)
