"""Figures of a closed-loop FES-cycling simulation (``fesmsk simulate``: simulation.png)."""

from __future__ import annotations


def plot_simulation(traj, schedule, path, predictions=()):
    """Cadence vs reference, pulse widths per channel over time and crank angle, torque/power.

    ``schedule``: the static windows (None: a program without windows, e.g. the NMPC);
    ``predictions``: (t_s, node times, predicted cadence rad/s) snapshots of a receding-horizon
    controller, drawn over the cadence."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fesmsk.io.atomic import write_png

    t = traj.t_s
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), constrained_layout=True)
    ax[0].plot(t, traj.cadence_rpm, lw=0.8, label="cadence")
    if np.any(traj.measured_velocity_rad_s != traj.crank_velocity_rad_s):
        ax[0].plot(t, traj.measured_velocity_rad_s * 60 / (2 * np.pi), lw=0.8,
                   label="controller input (sampled, filtered)")
    if np.all(np.isfinite(traj.reference_rad_s)):
        ax[0].plot(t, traj.reference_rad_s * 60 / (2 * np.pi), "k--", lw=1, label="reference")
    n = max(1, int(round(1.0 / max(t[1] - t[0], 1e-9))))
    kern = np.ones(n) / n
    if t.size > n:
        ax[0].plot(t[n - 1:], np.convolve(traj.cadence_rpm, kern, "valid"), lw=1.5,
                   label="1 s moving mean")
    for j, (_, tn, wn) in enumerate(predictions):
        ax[0].plot(tn, np.asarray(wn) * 60 / (2 * np.pi), color="tab:red", lw=1.2,
                   label="NMPC predicted horizon" if j == 0 else None)
    ax[0].set_ylabel("cadence (rpm)")
    ax[0].legend(loc="lower right", fontsize=8)
    ax2 = ax[0].twinx()
    ax2.plot(t, traj.intensity, color="0.6", lw=0.6)
    ax2.set_ylabel("intensity u", color="0.4")
    ax2.set_ylim(min(-0.05, float(np.min(traj.intensity)) - 0.05), 1.05)
    chans = list(traj.channels)
    for k, ch in enumerate(chans):
        pw = 1e6 * traj.channel_pulse_width_s(ch)
        ax[1].fill_between(t, k * 1.1, k * 1.1 + pw / 500.0, step="post", lw=0)
    ax[1].set_yticks([k * 1.1 + 0.5 for k in range(len(chans))], chans, fontsize=8)
    ax[1].set_ylabel("pulse width (0-500 µs per row)")
    P = traj.pulses
    deg = np.mod(np.degrees(P.crank_rad), 360.0)
    for k, ch in enumerate(chans):
        w_ch = P.width_s[:, P.muscles.index(traj.channels[ch][0])]
        # widths below 1 µs are the NMPC's "off" pulses (no charge, A = 0)
        on = w_ch > 1e-6
        drive, brake = on & (P.intensity >= 0), on & (P.intensity < 0)
        ax[2].scatter(deg[drive], np.full(drive.sum(), k), s=3,
                      label="drive pulses (u > 0)" if k == 0 else None)
        ax[2].scatter(deg[brake], np.full(brake.sum(), k - 0.2), s=3, c="0.6", marker="x",
                      label="braking pulses (u < 0, other leg's window)" if k == 0 else None)
        base, side = ch.rsplit("_", 1)
        w = None if schedule is None else next(
            (x for x in schedule.windows if x.channel == base), None)
        if w is None:
            continue
        off = schedule.left_offset_rad if side == "l" else 0.0
        a0, a1 = np.degrees(w.on_rad + off) % 360, np.degrees(w.off_rad + off) % 360
        segs = [(a0, a1)] if a0 < a1 else [(a0, 360.0), (0.0, a1)]
        for s0, s1 in segs:
            ax[2].plot([s0, s1], [k + 0.3, k + 0.3], "k-", lw=2,
                       label="static window" if (k == 0 and s0 == segs[0][0]) else None)
    ax[2].legend(loc="upper center", fontsize=7, ncol=3, bbox_to_anchor=(0.5, 1.12))
    ax[2].set_yticks(range(len(chans)), chans, fontsize=8)
    ax[2].set_xlim(0, 360)
    ax[2].set_xlabel("crank angle at the pulse (deg, 0 = right crank up); pulses lead the "
                     "static windows by cadence x delay")
    o = traj.outputs
    ax[3].plot(t, o["tau_muscles_Nm"], lw=0.6, label="muscle crank torque (N·m)")
    ax[3].plot(t, o["tau_passive_Nm"], lw=0.6, label="passive crank torque (N·m)")
    ax[3].plot(t, o["tau_load_Nm"], lw=0.6, label="load torque (N·m)")
    ax[3].plot(t, o["power_muscles_W"], lw=0.6, label="muscle power (W)")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="upper right", fontsize=8)
    for a in (ax[0], ax[1], ax[3]):
        a.set_xlim(t[0], t[-1])
    m = traj.metrics
    fig.suptitle(f"FES cycling: mean {m['mean_rpm']:.1f} rpm, RMSE "
                 f"{m['rmse_rpm']:.1f} rpm, ripple {m['cadence_ripple_rpm']:.1f} rpm, "
                 f"mean muscle power "
                 f"{m['mean_muscle_power_W']:.1f} W (metric window "
                 f"{m['windows'][0]['t0_s']:g}-{m['windows'][0]['t1_s']:g} s)")
    return write_png(fig, path, dpi=110)
