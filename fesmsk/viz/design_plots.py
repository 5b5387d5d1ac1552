"""Figures of the Abdulla 2021 design study (pareto.png, positions.png, gears.png)."""

from __future__ import annotations


def plot_results(results: dict, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fesmsk.io.atomic import write_png

    paths = []
    if results.get("pareto"):
        fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
        ev = [e for e in results.get("evaluations", []) if max(e["objective_1"], e["objective_2"]) < 1e9]
        if ev:
            ax.scatter([e["objective_1"] for e in ev], [100.0 / e["objective_2"] for e in ev],
                       s=8, c="0.7", label="evaluated designs")
        pr = results["pareto"]
        ax.plot([r["cadence_error_pct"] for r in pr], [r["efficiency_pct"] for r in pr], "o-",
                c="C3", label="Pareto front (NSGA-II)")
        ax.set_xlabel("cadence error, Abdulla eq. 20 (%)")
        ax.set_ylabel("efficiency (%)")
        ax.set_xscale("log")
        ax.legend()
        ax.set_title("Abdulla 2021 design study on fesmsk's model")
        paths.append(write_png(fig, out / "pareto.png", dpi=110))
    if results.get("positions"):
        rows = results["positions"]
        xs = sorted({r["seat_x_m"] for r in rows})
        vs = sorted({r["vertical_m"] for r in rows})
        fig, ax = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
        for a, key, lab in ((ax[0], "cadence_error_pct", "cadence error (%)"),
                            (ax[1], "efficiency_pct", "efficiency (%)")):
            Z = np.full((len(vs), len(xs)), np.nan)
            for r in rows:
                Z[vs.index(r["vertical_m"]), xs.index(r["seat_x_m"])] = r.get(key, np.nan)
            im = a.imshow(Z, origin="lower", extent=(xs[0] - .025, xs[-1] + .025,
                                                     vs[0] - .025, vs[-1] + .025))
            fig.colorbar(im, ax=a, label=lab)
            a.set_xlabel("crank horizontal from hip (m)")
            a.set_ylabel("crank vertical from hip (m, Abdulla's sign)")
        fig.suptitle("25 crank positions, Table 3 controller")
        paths.append(write_png(fig, out / "positions.png", dpi=110))
    if results.get("gears"):
        rows = results["gears"]
        fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
        g = [r["gear_ratio"] for r in rows]
        ax[0].plot(g, [r.get("cadence_error_pct", np.nan) for r in rows], "o-")
        ax[0].set_ylabel("cadence error (%)")
        ax[1].plot(g, [r.get("efficiency_pct", np.nan) for r in rows], "o-")
        ax[1].set_ylabel("efficiency (%)")
        for a in ax:
            a.set_xlabel("gear ratio R (crank / flywheel speed)")
            a.set_xscale("log")
        fig.suptitle("17 gear ratios, crank at (0.70, 0.0) m, Table 3 controller")
        paths.append(write_png(fig, out / "gears.png", dpi=110))
    return paths
