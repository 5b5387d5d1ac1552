"""Figures of an uncertainty propagation (``--uncertainty N``: uncertainty.png)."""

from __future__ import annotations


def plot_run_bands(t_s, u: dict, trajectory, nominal: dict, summary: dict, path):
    """The 2.5–97.5 % bands and medians over the draws of a closed-loop run, with the nominal
    run: cadence (rpm) and its reference, mean muscle power over the trailing 0.5 s (W),
    and each muscle's pulse width (µs)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fesmsk.io.atomic import write_png

    k = 60.0 / (2.0 * np.pi)
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True, constrained_layout=True)
    ax = axes[0]
    b = u["cadence_band"]
    ax.fill_between(t_s, k * b[0], k * b[2], color="tab:blue", alpha=0.25, lw=0,
                    label="95 % band of the draws")
    ax.plot(t_s, k * b[1], color="tab:blue", lw=1, label="median of the draws")
    ax.plot(trajectory.t_s, k * trajectory.crank_velocity_rad_s, color="k", lw=0.6,
            label="nominal (estimates)")
    ref = np.asarray(trajectory.reference_rad_s)
    if np.all(np.isfinite(ref)):
        ax.plot(trajectory.t_s, k * ref, "k--", lw=1, label="reference")
    p = summary.get("probability_target_met")
    half = 0.5 * k * float(np.nanmax(b[2] - b[0])) if len(t_s) else float("nan")
    ax.set_title(f"{summary['draws']} draws of the identified subject (seed {summary['seed']}); "
                 f"P(target met) = {'n/a' if p is None else f'{p:.2f}'}; widest band "
                 f"±{half:.2g} rpm")
    ax.set_ylabel("cadence (rpm)")
    ax.legend(fontsize=8, loc="lower right")
    ax = axes[1]
    b = u["power_band"]
    ax.fill_between(t_s, b[0], b[2], color="tab:orange", alpha=0.3, lw=0,
                    label="95 % band of the draws")
    ax.plot(t_s, b[1], color="tab:orange", lw=1, label="median of the draws")
    ax.plot(t_s, nominal["muscle_power"], color="k", lw=0.6, label="nominal")
    ax.set_ylabel("muscle power,\nmean of the last 0.5 s (W)")
    ax.legend(fontsize=8, loc="lower right")
    ax = axes[2]
    for i, (m, b) in enumerate(u["pulse_width_band_us"].items()):
        c = f"C{i}"
        ax.fill_between(t_s, b[0], b[2], color=c, alpha=0.2, lw=0, step="post")
        ax.step(t_s, b[1], where="post", color=c, lw=1, label=f"{m} (median, band)")
        ax.step(t_s, nominal[f"{m}_pulse_width"], where="post", color=c, lw=0.5, ls=":")
    ax.set_ylabel("pulse width (µs)\n(dotted: nominal)")
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=7, loc="upper right", ncol=2)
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


def plot_stroke_bands(uncertainty: dict, study, path):
    """The optimal stroke replayed on the draws: the seat's 2.5–97.5 % band and median over
    the replayed strokes with the nominal subject's replay and the target travel (above),
    and each draw's stroke travel per stroke (below), against the ±5 % tolerance."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fesmsk.io.atomic import write_png
    from fesmsk.ocp.predictive.rowing import TRAVEL_TOLERANCE_REL

    u, summ = uncertainty, uncertainty["summary"]
    nom = u["nominal"]
    fig, axes = plt.subplots(2, 1, figsize=(9, 7.5), constrained_layout=True)
    ax = axes[0]
    lo, mid, hi = u["seat_band"]
    ax.fill_between(u["t_s"], lo, hi, color="tab:blue", alpha=0.25, lw=0,
                    label="95 % band of the draws")
    ax.plot(u["t_s"], mid, color="tab:blue", lw=1, label="median of the draws")
    if not nom["error"]:
        ax.plot(nom["t_s"], nom["seat_m"], "k", lw=0.6, label="nominal subject")
    p = summ["probability_target_met"]
    ax.set_title(f"optimal stroke replayed open loop on {summ['draws']} draws (seed "
                 f"{summ['seed']}); P(target met) = {'n/a' if p is None else f'{p:.2f}'}",
                 fontsize=10)
    ax.set_ylabel("seat position (m)")
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=8, loc="upper right")
    ax = axes[1]
    ok = [d for d in u["draws"] if not d["error"]]
    tr = np.array([d["travel_m"] for d in ok]) if ok else np.zeros((0, 0))
    x = study.seat_travel_m
    for k in range(tr.shape[1] if tr.size else 0):
        ax.plot(np.full(tr.shape[0], k + 1) + 0.15 * (np.random.default_rng(k).random(
            tr.shape[0]) - 0.5), tr[:, k], ".", color="tab:blue", ms=4,
            label="draws" if k == 0 else None)
    if not nom["error"]:
        ax.plot(np.arange(1, len(nom["travel_m"]) + 1), nom["travel_m"], "k+", ms=12, mew=2,
                label="nominal subject")
    ax.axhspan(x * (1 - TRAVEL_TOLERANCE_REL), x * (1 + TRAVEL_TOLERANCE_REL), color="g",
               alpha=0.12, label=f"target {x:g} m ± {100 * TRAVEL_TOLERANCE_REL:g} %")
    n = tr.shape[1] if tr.size else len(nom.get("travel_m", []))
    ax.set_xticks(range(1, n + 1))
    ax.set_xlabel("replayed stroke")
    ax.set_ylabel("seat travel of the stroke (m)")
    ax.legend(fontsize=8)
    return write_png(fig, path, dpi=110)
