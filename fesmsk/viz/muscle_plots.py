"""Matplotlib figures of muscle geometry: moment arms versus joint angle, crank torque per muscle."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fesmsk.io.atomic import write_png
from fesmsk.muscles.channels import split_side

__all__ = ["plot_moment_arm_curves", "plot_crank_torques"]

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
