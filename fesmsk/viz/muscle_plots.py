"""Matplotlib figures of muscle geometry: moment arms versus joint angle, crank torque per muscle."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fesmsk.io.atomic import write_png
from fesmsk.muscles.channels import split_side

__all__ = ["plot_moment_arm_curves", "plot_crank_torques", "plot_curves", "plot_ding_response",
           "plot_moment_arms"]

_KNEE_MUSCLES = ("vasti", "rect_fem", "hamstrings", "bifemsh", "gastroc")
_HIP_MUSCLES = ("glut_max", "hamstrings", "iliopsoas", "rect_fem")


def plot_moment_arm_curves(geometry, out_dir, side: str = "r", title: str = "") -> list[Path]:
    """Two PNGs: knee moment arms vs knee flexion, hip moment arms vs hip flexion (cm)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fesmsk.muscles.geometry import abdulla2021_moment_arms

    out_dir = Path(out_dir)
    deg = np.arange(-10.0, 120.01, 1.0)
    paths = []
    cols = {c: i for i, c in enumerate(geometry.coordinates)}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, hip in zip(axes, (10.0, 80.0)):
        Q = geometry.q_from_angles(side, np.radians(hip), np.radians(np.clip(deg, 0, None)), 0.0)
        R = geometry.moment_arms(Q)
        for m in _KNEE_MUSCLES:
            name = f"{m}_{side}"
            if name in geometry.names:
                ax.plot(np.clip(deg, 0, None), 100 * R[:, geometry.names.index(name),
                                                      cols[f"knee_flexion_{side}"]], label=m)
        kn = np.radians(np.clip(deg, 0, None))
        _, rf, vs = abdulla2021_moment_arms(0.0, kn)
        ax.plot(np.degrees(kn), 100 * rf, "k--", lw=1, label="rect_fem, Abdulla eq. 17")
        ax.plot(np.degrees(kn), 100 * vs, "k:", lw=1, label="vasti, Abdulla eq. 18")
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set(title=f"knee moment arm (hip {hip:.0f} deg)", xlabel="knee flexion (deg)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("moment arm (cm), + = flexion")
    axes[1].legend(fontsize=8, loc="lower right")
    fig.suptitle(title or "gait10dof18musc paths on the scaled body")
    fig.tight_layout()
    paths.append(write_png(fig, out_dir / "moment_arms_knee.png", dpi=110))

    hip_deg = np.arange(-10.0, 100.01, 1.0)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, knee in zip(axes, (20.0, 90.0)):
        Q = geometry.q_from_angles(side, np.radians(hip_deg), np.radians(knee), 0.0)
        R = geometry.moment_arms(Q)
        for m in _HIP_MUSCLES:
            name = f"{m}_{side}"
            if name in geometry.names:
                ax.plot(hip_deg, 100 * R[:, geometry.names.index(name),
                                         cols[f"hip_flexion_{side}"]], label=m)
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set(title=f"hip moment arm (knee {knee:.0f} deg)", xlabel="hip flexion (deg)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("moment arm (cm), + = flexion")
    axes[1].legend(fontsize=8)
    fig.suptitle(title or "gait10dof18musc paths on the scaled body")
    fig.tight_layout()
    paths.append(write_png(fig, out_dir / "moment_arms_hip.png", dpi=110))
    return paths


def plot_crank_torques(crank_torques, path, title: str = "") -> Path:
    """Crank torque of each right-leg muscle (N·m) versus crank angle (deg)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.2))
    phi = np.degrees(crank_torques.crank_angle)
    for m, tau in crank_torques.items():
        if m.endswith("_r") and np.max(np.abs(tau)) > 1e-6:
            ax.plot(phi, tau, label=split_side(m)[0])
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set(xlabel="crank angle (deg, 0 = right crank up)", ylabel="crank torque (N m)")
    ax.set_title(title or f"crank torque per muscle, {crank_torques.cadence_rpm:g} rpm",
                 fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    return write_png(fig, path, dpi=110)


# ------------------------------------------------------ curves and Ding responses (muscle plot)

def plot_curves(out_dir: Path) -> list[Path]:
    """Anderson, De Groote, Riener curves and passive moments (two PNGs)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from fesmsk.muscles import curves as C

    fig, ax = plt.subplots(2, 3, figsize=(13, 7))
    th = np.linspace(-1.5, 3.5, 500)
    ax[0, 0].plot(th, C.anderson_torque_angle(th, 1.133, np.pi / 1.258))
    ax[0, 0].set(title="Anderson A_TA (Jafari eq. 1), S1 knee ext.", xlabel="θ (rad)")
    w = np.linspace(-1, 8, 901)
    w1, w2 = 1.517, 3.952
    ax[0, 1].plot(w, C.anderson_torque_velocity(w, w1, w2), label="resolved (used)")
    printed = C.anderson_torque_velocity_as_printed(w, w1, w2)
    ax[0, 1].plot(w, np.where(np.abs(printed) < 3, printed, np.nan), "--", label="as printed")
    ax[0, 1].plot([w1, w2], [0.75, 0.5], "ko")
    ax[0, 1].set(title="Anderson A_TV (eq. 2), S1 knee ext.", xlabel="ω shortening (rad/s)",
                 ylim=(-1.5, 2.5))
    ax[0, 1].legend()
    l = np.linspace(0.3, 1.8, 300)
    ax[0, 2].plot(l, C.active_force_length(l), label="active (De Groote)")
    ax[0, 2].plot(l, np.maximum(C.passive_force_length(l), 0), label="passive (De Groote)")
    ax[0, 2].plot(l, C.riener_force_length(l, 0.45), ":", label="Riener ε = 0.45")
    ax[0, 2].set(title="force-length", xlabel="l / l_opt", ylim=(0, 1.6))
    ax[0, 2].legend()
    v = np.linspace(-1, 1, 300)
    ax[1, 0].plot(v, C.force_velocity(v), label="De Groote (+ = lengthening)")
    ax[1, 0].plot(v, C.riener_force_velocity(v), ":", label="Riener (− = shortening)")
    ax[1, 0].set(title="force-velocity", xlabel="v / v_max")
    ax[1, 0].legend()
    lt = np.linspace(0.99, 1.06, 200)
    ax[1, 1].plot(lt, C.tendon_force_length(lt))
    ax[1, 1].axvline(1.049, ls=":")
    ax[1, 1].set(title="tendon force-length (De Groote)", xlabel="l_T / l_slack")
    kn = np.radians(np.linspace(0, 130, 200))
    for hip in (0, 45, 90):
        ax[1, 2].plot(np.degrees(kn), C.riener_passive_moments(np.radians(hip), kn, 0.0)[1],
                      label=f"hip {hip}°")
    ax[1, 2].set(title="passive knee moment (Riener & Edrich 1999)",
                 xlabel="knee flexion (°)", ylabel="N·m", ylim=(-30, 30))
    ax[1, 2].legend()
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.tight_layout()
    paths = [write_png(fig, Path(out_dir) / "muscle_curves.png", dpi=110, bbox_inches="tight")]
    plt.close(fig)
    return paths


def plot_ding_response(out_dir: Path) -> list[Path]:
    """Ding 2003 / 2007 force and calcium for a 1 s, 33 Hz train (and 2007 with fatigue)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fesmsk.muscles.activation import ding2003, ding2007
    from fesmsk.muscles.activation.pulses import pulse_train

    pt = pulse_train(33.0, 1.0)
    fig, ax = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    tr = ding2003.simulate(pt, 1.5)
    ax[0].plot(tr.t, tr.force_N, "k", label="Ding 2003")
    ax[1].plot(tr.t, tr.states["c_N"], "k", lw=0.8, label="Ding 2003")
    for us in (200, 300, 400, 600):
        tr = ding2007.simulate(pt, us * 1e-6, 1.5)
        ax[0].plot(tr.t, tr.force_N, label=f"Ding 2007, {us} µs")
        if us == 400:
            ax[1].plot(tr.t, tr.states["c_N"], lw=0.8, label="Ding 2007 (τc = 11 ms)")
    ax[0].set(ylabel="force (N)", title="33 Hz train, 1 s (pulses as events, exact calcium)")
    ax[1].set(ylabel="c_N (–)", xlabel="time (s)")
    for a in ax:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    fig.tight_layout()
    paths = [write_png(fig, Path(out_dir) / "ding_response_33hz.png", dpi=110,
                       bbox_inches="tight")]
    plt.close(fig)
    return paths


def plot_moment_arms(out_dir, height_m: float = 1.80, mass_kg: float = 75.0, sex: str = "male",
                     table: str = "deleva", muscle_set: str = "gait10dof18musc") -> list[Path]:
    """PNGs of moment arms versus angle of ``muscle_set`` on this subject's body, plus the
    crank torque of each muscle over a revolution (35 rpm, full activation) on a reference
    recumbent geometry (l_x 0.70, l_y 0.10, l_cr 0.15 m, q_tr 1.2 rad)."""
    from fesmsk.ergometers.cycle import CycleGeometry
    from fesmsk.muscles.geometry_table import subject_geometry
    from fesmsk.muscles.layer import MuscleLayer

    g = subject_geometry(height_m, mass_kg, sex, table, muscle_set)
    who = f"{height_m:g} m, {mass_kg:g} kg {sex} ({table}), {muscle_set}"
    paths = plot_moment_arm_curves(g, out_dir, "r", title=who)
    layer = MuscleLayer(g.model, g.muscle_set, muscles=g.names)
    geom = CycleGeometry(seat_x_m=0.70, seat_y_m=0.10, crank_length_m=0.15, trunk_rad=1.2)
    ct = layer.crank_torque_per_muscle(35.0, geom, activation=1.0, n=180)
    paths.append(plot_crank_torques(ct, Path(out_dir) / "crank_torque_per_muscle.png",
                                    title=f"crank torque per muscle, 35 rpm, a = 1\n{who}; "
                                          "l_x 0.70, l_y 0.10, l_cr 0.15 m, q_tr 1.2 rad"))
    return paths
