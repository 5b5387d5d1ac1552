"""Predictive-OCP results: tables (controls, trajectory), summary dict and the optimal.png figure.

Powers reported (W, means over the horizon or a window):
``mean_viscous_power_W`` = B·mean(θ̇²), the power Coelho 2025 tracks and reports (their
17.53 W at 4.09 ± 0.36 rad/s equals B (mean² + SD²) = 17.50 W); ``mean_load_power_W`` the
whole load (Coulomb + viscous + rolling); ``mean_muscle_power_W`` the muscles' work on the
crank (load + passive damping at steady state).
"""

from __future__ import annotations

import math

import numpy as np

from fesmsk.cadence import ripple_rpm, window_stats

__all__ = ["tables", "summary", "plot", "TOLERANCES", "target_check"]

#: accuracy a "target met" claim needs: mean cadence within 1 %, mean power within 2 %
TOLERANCES = {"cadence_rel": 0.01, "power_rel": 0.02}


def _widths_us(f, sol) -> np.ndarray:
    return 1e6 * f.plant.widths_of_controls(sol.U)


def tables(formulation, sol) -> tuple[dict, dict]:
    """(controls columns, trajectory columns) with units in the names (µs, deg at this edge)."""
    f = formulation
    p = f.plant
    t = sol.t_s
    W = _widths_us(f, sol)
    controls = {"time_s": t[:-1]}
    for i, m in enumerate(p.muscles):
        controls[f"{m}_pulse_width_us"] = W[:, i]
        controls[f"{m}_amplitude"] = sol.U[:, i]
    o = sol.outputs
    traj = {"time_s": t, "crank_rad": sol.states["crank"],
            "crank_deg": np.degrees(sol.states["crank"]),
            "cadence_rad_s": sol.states["crank_dot"],
            "cadence_target_rad_s": np.full(t.size, f.meta["cadence_rad_s"]),
            "muscle_torque_Nm": o["tau_muscles_Nm"], "passive_torque_Nm": o["tau_passive_Nm"],
            "load_torque_Nm": o["tau_load_Nm"],
            # the crank's torque balance: muscle + passive + load + clutch + vehicle inertia
            # = M_red(φ) φ̈ + h_red(φ, φ̇) of the legs and crank (docs/opensim.md)
            "clutch_torque_Nm": o["tau_clutch_Nm"],
            "vehicle_inertia_torque_Nm": -float(p.constants.get("vehicle_inertia_kgm2", 0.0))
            * o["crank_ddot"],
            "muscle_power_W": o["power_muscles_W"],
            "work_muscles_J": sol.states["work_J"],
            "viscous_work_J": sol.states["viscous_work_J"]}
    ang = o["joint_angles_rad"]
    for j, n in enumerate(p.joint_names):
        traj[f"{n}_deg"] = np.degrees(ang[:, j])
    for i, m in enumerate(p.muscles):
        traj[f"{m}_force_N"] = sol.states[f"F_{m}"]
        traj[f"{m}_activation"] = o["activation"][:, i]
        traj[f"{m}_crank_torque_Nm"] = o["tau_crank_per_muscle_Nm"][:, i]
    return controls, traj


def _mean_power(sol, state, t0, t1):
    t, W = sol.t_s, sol.states[state]
    i0, i1 = int(np.argmin(np.abs(t - t0))), int(np.argmin(np.abs(t - t1)))
    return float((W[i1] - W[i0]) / (t[i1] - t[i0])) if t[i1] > t[i0] else math.nan


def _window(f, sol, t0, t1) -> dict:
    t, w = sol.t_s, sol.states["crank_dot"]
    P_load = -sol.outputs["tau_load_Nm"] * w
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    out = window_stats(t, w, f.meta["cadence_rad_s"], t0, t1)
    rip = ripple_rpm(sol.states["crank"][sel], w[sel])
    out.update({"cadence_ripple_rpm": rip["per_revolution_rpm"],
                "cadence_peak_to_peak_rpm": rip["peak_to_peak_rpm"],
                "mean_viscous_power_W": _mean_power(sol, "viscous_work_J", t0, t1),
                "mean_muscle_power_W": _mean_power(sol, "work_J", t0, t1),
                "mean_load_power_W": float(np.trapezoid(P_load[sel], t[sel]) / (t1 - t0)),
                "std_muscle_power_W": float(np.std(sol.outputs["power_muscles_W"][sel])),
                "std_viscous_power_W": float(np.std(
                    f.plant.spec.geometry.load.viscous_Nms_per_rad * w[sel] ** 2))})
    return out


def target_check(formulation, window: dict) -> dict:
    """Achieved vs target in a window, with ``target_met`` per the :data:`TOLERANCES`."""
    f = formulation
    c_t, p_t = f.meta["cadence_rad_s"], f.meta["power_W"]
    c_err = (window["mean_rad_s"] - c_t) / c_t
    p_err = (window["mean_viscous_power_W"] - p_t) / p_t
    power_on = any(g.name == "power" for g in f.goals)
    met = abs(c_err) <= TOLERANCES["cadence_rel"] and (
        abs(p_err) <= TOLERANCES["power_rel"] or not power_on)
    return {"cadence_target_rad_s": c_t, "cadence_achieved_rad_s": window["mean_rad_s"],
            "cadence_error_rel": c_err, "power_target_W": p_t,
            "power_achieved_W": window["mean_viscous_power_W"], "power_error_rel": p_err,
            "power_goal": power_on, "tolerances": dict(TOLERANCES), "target_met": bool(met)}


def summary(formulation, result) -> dict:
    """JSON-ready summary of a :class:`fesmsk.studies.predictive.PredictiveResult`."""
    f, sol = formulation, result.solution
    p = f.plant
    g = p.spec.geometry
    T = f.duration_s
    t0 = 1.0 if T > 2.0 else 0.0     # the start-up transient is left out of long horizons
    whole = _window(f, sol, 0.0, T)
    steady = _window(f, sol, t0, T)
    W = _widths_us(f, sol)
    return {
        "ipopt_status": sol.status, "ipopt_iterations": sol.iterations, "mode": result.mode,
        "windows_solved": list(result.windows), "notes": list(result.notes),
        "guess_s": result.guess_s, "build_s": result.build_s, "solve_s": result.solve_s,
        "method": sol.method, "duration_s": T, "n_intervals": f.n_intervals,
        "frequency_hz": f.meta["frequency_hz"],
        "targets": target_check(f, steady), "metrics_whole_horizon": whole,
        "metrics_steady": steady,
        "revolutions": float((sol.states["crank"][-1] - sol.states["crank"][0]) / (2 * math.pi)),
        "objective": sol.objective, "cost_terms": sol.cost_terms,
        "weights": f.meta["weights"], "power_weight": f.meta["power_weight"],
        "periodic": f.meta["periodic"],
        "mean_pulse_width_us": {m: float(np.mean(W[:, i])) for i, m in enumerate(p.muscles)},
        "plant": {"name": p.name, "actuation": p.spec.actuation, "passive": p.spec.passive,
                  "muscles": list(p.muscles), "fes_strength": p.spec.fes_strength,
                  "source": p.spec.source},
        "load": {"coulomb_Nm": g.load.coulomb_Nm, "viscous_Nms_per_rad":
                 g.load.viscous_Nms_per_rad,
                 "coulomb_smoothing_rad_s": p.spec.coulomb_smoothing_rad_s},
        "geometry": {"name": g.name, "seat_x_m": g.seat_x_m, "seat_y_m": g.seat_y_m,
                     "crank_length_m": g.crank_length_m, "trunk_rad": g.trunk_rad,
                     "flywheel_reflected_inertia_kgm2":
                         g.flywheel.reflected_inertia_kgm2 if g.flywheel else 0.0,
                     "vehicle_reflected_inertia_kgm2":
                         g.vehicle.reflected_inertia_kgm2(p.spec.table.total_mass_kg)
                         if g.vehicle else 0.0,
                     "source": g.source},
        "reference": {"coelho2025_power_W": [17.53, 7.87],
                      "coelho2025_cadence_rad_s": [4.09, 0.36]},
    }


def plot(formulation, sol, path):
    """optimal.png: cadence vs target, pulse widths per muscle vs crank angle, power."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fesmsk.io.atomic import write_png

    f = formulation
    p = f.plant
    t, w = sol.t_s, sol.states["crank_dot"]
    W = _widths_us(f, sol)
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), constrained_layout=True)
    ax[0].plot(t, w, "o-", ms=2, label="optimal")
    ax[0].axhline(f.meta["cadence_rad_s"], color="k", ls="--", label="target")
    ax[0].set(xlabel="time (s)", ylabel="cadence (rad/s)", title="Crank velocity")
    ax[0].legend()
    phi = np.degrees(np.mod(sol.states["crank"][:-1], 2 * math.pi))
    for i, m in enumerate(p.muscles):
        ax[1].plot(phi, W[:, i], ".", ms=5, label=m)
    ax[1].axhline(1e6 * p.ding[0].pd0_s, color="grey", ls=":", label="p_d0 (off at or below)")
    ax[1].set(xlabel="crank angle at the pulse (deg, 0 = right crank up)",
              ylabel="pulse width (µs)", xlim=(0, 360), title="Optimal pulse widths")
    ax[1].legend(ncol=4, fontsize=7)
    ax[2].plot(t, sol.outputs["power_muscles_W"], lw=0.8, label="muscle power at the crank")
    ax[2].plot(t, p.spec.geometry.load.viscous_Nms_per_rad * w ** 2, lw=0.8,
               label="viscous load power B θ̇²")
    ax[2].axhline(f.meta["power_W"], color="k", ls="--", label="power target")
    ax[2].set(xlabel="time (s)", ylabel="power (W)", title="Crank power")
    ax[2].legend(fontsize=8)
    return write_png(fig, path, dpi=110)
