"""The rowing run figure in the layout of Ramos 2017 Fig. 6.3 / 6.10.

Left column (a, the seat): quadriceps and hamstrings activation (both legs superimposed, the
commanded activation and the muscles' Ding force activation F/F_ref), stroke angle θ (eq.
6.2, deg, 0 = Catch, 180 = Handle Pull), seat position and seat velocity. Right column (b,
the handle): the arm force (the voluntary pull) and the arm tension, handle position (chain
drawn out) and handle velocity; the stroke states shade every panel.
"""

from __future__ import annotations

import numpy as np

from fesmsk.muscles.channels import muscles_of, with_side

__all__ = ["plot_rowing"]

_STATE_COLOURS = {"catch": "#e8e8e8", "drive": "#dcebf7", "handle_pull": "#fde9d4",
                  "recovery": "#e3f2e1"}


def _shade(ax, t, states):
    edges = np.nonzero(states[1:] != states[:-1])[0] + 1
    starts = np.r_[0, edges]
    ends = np.r_[edges, len(states) - 1]
    for a, b in zip(starts, ends):
        ax.axvspan(t[a], t[b], color=_STATE_COLOURS.get(states[a], "white"), lw=0, zorder=0)


def plot_rowing(columns: dict, metrics: dict, path, title: str = "FES rowing"):
    """Write the two-column figure of a rowing run's table (``rowing_columns``) to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fesmsk.io.atomic import write_png

    c = columns
    t = c["time_s"]
    st = np.asarray(c["state"])
    fig, ax = plt.subplots(5, 2, figsize=(12, 11), sharex=True, constrained_layout=True)
    a, b = ax[:, 0], ax[:, 1]
    for k, g in enumerate(("quadriceps", "hamstrings")):
        a[k].plot(t, c[f"{g}_activation_cmd"], lw=1.2, label="commanded (both legs)")
        right = [with_side(base, "r") for base in muscles_of(g)]   # the right leg's muscles
        forces = [f"{m}_activation" for m in right if f"{m}_activation" in c]
        for m in forces:
            a[k].plot(t, c[m], lw=0.7, ls="--", label=f"{m[:-len('_activation')]} F/F_ref")
        a[k].set_ylabel(f"{g}\nactivation")
        a[k].set_ylim(-0.03, 1.03)
        a[k].legend(loc="upper right", fontsize=7)
    a[2].plot(t, c["stroke_angle_deg"], lw=1.0)
    a[2].set_ylabel("stroke angle θ (deg)")
    a[2].set_yticks([0, 90, 180, 270, 360])
    a[3].plot(t, c["seat_m"], lw=1.0)
    a[3].set_ylabel("seat position (m)")
    a[4].plot(t, c["seat_velocity_m_s"], lw=1.0)
    a[4].set_ylabel("seat velocity (m/s)")
    a[4].set_xlabel("time (s)")
    b[0].plot(t, c["arm_force_N"], lw=1.2, label="arm pull (actuator)")
    b[0].plot(t, c["arm_tension_N"], lw=0.7, label="arm tension (pull + stops)")
    b[0].set_ylabel("arm force (N)")
    b[0].legend(loc="upper right", fontsize=7)
    b[1].plot(t, c["chain_tension_N"], lw=0.8)
    b[1].set_ylabel("chain tension (N)")
    b[2].plot(t, c["flywheel_rad_s"], lw=0.8)
    b[2].set_ylabel("flywheel (rad/s)")
    b[3].plot(t, c["handle_m"], lw=1.0)
    b[3].set_ylabel("handle position\n(chain out, m)")
    b[4].plot(t, c["handle_velocity_m_s"], lw=1.0)
    b[4].set_ylabel("handle velocity (m/s)")
    b[4].set_xlabel("time (s)")
    for x in ax.ravel():
        _shade(x, t, st)
        x.set_xlim(t[0], t[-1])
    handles = [matplotlib.patches.Patch(color=v, label=k.replace("_", " "))
               for k, v in _STATE_COLOURS.items()]
    m = metrics
    fig.suptitle(f"{title}: {m['strokes_per_min']:.1f} strokes/min, max seat velocity "
                 f"{m['max_seat_velocity_m_s']:.2f} m/s, seat travel {m['seat_travel_m']:.2f} m, "
                 f"handle travel {m['handle_travel_m']:.2f} m\n(a) seat   (b) handle",
                 fontsize=10)
    # the stroke-state legend in its own row below the panels (at the top it hid the title);
    # "outside" makes constrained_layout reserve the room
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    return write_png(fig, path, dpi=100)
