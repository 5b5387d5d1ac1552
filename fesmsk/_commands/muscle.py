"""``fesmsk muscle``: simulate FES force responses (Ding 2003/2007, Riener) and plot the curves."""

from __future__ import annotations

import argparse
from pathlib import Path

from fesmsk._commands._args import input_path, number
from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG

MODELS = ("ding2003", "ding2007", "ding2003-fatigue", "ding2007-fatigue", "riener")

_EPILOG = """examples:
  fesmsk muscle simulate --model ding2007 --frequency-hz 33 --pulse-width-us 400 \\
        --duration-s 1 --out force.csv
  fesmsk muscle simulate --model ding2003-fatigue --frequency-hz 33 --duration-s 60 --out f.csv
  fesmsk muscle simulate --model riener --muscle vasti --frequency-hz 33 \\
        --pulse-width-file schedule.csv --duration-s 20 --out riener.csv
  fesmsk muscle plot --out figures/
A pulse-width file is a CSV with columns time_s,pulse_width_us (piecewise constant from each
time on; the first time must be 0)."""


def register(subparsers) -> None:
    p = subparsers.add_parser("muscle", help="FES muscle models: simulate force, plot curves",
                              description="Muscle activation (Ding 2003/2007, Riener) and "
                                          "contraction curves.",
                              epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="muscle_command", metavar="SUBCOMMAND", required=True)

    s = sub.add_parser("simulate", help="force response to a constant-frequency pulse train",
                       epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("--model", required=True, choices=MODELS)
    s.add_argument("--frequency-hz", type=float, required=True)
    pw = s.add_mutually_exclusive_group()
    pw.add_argument("--pulse-width-us", type=float, help="constant pulse width (µs)")
    pw.add_argument("--pulse-width-file", type=input_path, help="CSV time_s,pulse_width_us (piecewise constant)")
    s.add_argument("--duration-s", type=float, required=True)
    s.add_argument("--params", type=input_path, help="parameter YAML (default: the model's file in models/muscles)")
    s.add_argument("--muscle", default="vasti", choices=("vasti", "rectus_femoris"),
                   help="riener: which Abdulla 2021 Table 1 column (default vasti)")
    s.add_argument("--sample-s", type=float, default=1e-3, help="output time step (default 1 ms)")
    s.add_argument("--out", required=True, help="output CSV (time_s, force_N, states)")
    s.set_defaults(func=run_simulate)

    pl = sub.add_parser("plot", help="PNGs of the muscle curves and a Ding pulse-train response")
    pl.add_argument("--out", required=True, help="output folder")
    pl.add_argument("--moment-arms", action="store_true",
                    help="also plot moment arms and crank torques (muscle geometry area)")
    subj = pl.add_argument_group("subject of the --moment-arms figures (default 1.80 m, 75 kg "
                                 "male, de Leva)")
    subj.add_argument("--height-m", type=number(*HEIGHT_RANGE_M, "m"))
    subj.add_argument("--mass-kg", type=number(*MASS_RANGE_KG, "kg"))
    subj.add_argument("--sex", choices=("male", "female"))
    subj.add_argument("--table", choices=("deleva", "winter"))
    pl.set_defaults(func=run_plot)

    from fesmsk._commands._muscle_geometry import register_muscle_subcommands
    register_muscle_subcommands(sub)          # the geometry area's ``moment-arms``


# ----------------------------------------------------------------------------------- simulate

def read_pulse_width_file(path: str):
    """(times_s, widths_s) of a piecewise-constant schedule CSV; InputError on any defect."""
    import csv

    import numpy as np

    from fesmsk.errors import InputError, check_range
    from fesmsk.muscles.activation.pulses import PULSE_WIDTH_RANGE_US

    p = Path(path)
    if not p.is_file():
        raise InputError("pulse_width_file", path, "file not found")
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError("pulse_width_file", path, f"is not a UTF-8 CSV file ({exc})") from None
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows or [c.strip() for c in rows[0]] != ["time_s", "pulse_width_us"]:
        raise InputError("pulse_width_file", path,
                         "header must be exactly 'time_s,pulse_width_us'", where="row 1")
    if len(rows) < 2:
        raise InputError("pulse_width_file", path, "needs at least one data row")
    t, w = [], []
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != 2:
            raise InputError("pulse_width_file", r, "each row needs 2 values", where=f"row {i}")
        t.append(check_range("time_s", r[0].strip(), 0.0, None, "s", where=f"{path} row {i}"))
        w.append(check_range("pulse_width_us", r[1].strip(), *PULSE_WIDTH_RANGE_US, "µs",
                             where=f"{path} row {i}"))
    t = np.array(t)
    if t[0] != 0.0:
        raise InputError("time_s", t[0], "first time must be 0 s", where=f"{path} row 2")
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0)) + 3
        raise InputError("time_s", float(t[i - 2]), "must be strictly increasing",
                         where=f"{path} row {i}")
    return t, np.array(w) * 1e-6


def _widths_at(times, schedule_t, schedule_w):
    import numpy as np
    return schedule_w[np.searchsorted(schedule_t, times, side="right") - 1]


def run_simulate(args) -> int:
    import numpy as np

    from fesmsk.errors import InputError, check_range
    from fesmsk.io.atomic import write_csv
    from fesmsk.io.outset import check_output_file
    from fesmsk.muscles.activation import ding2003, ding2007, riener
    from fesmsk.muscles.activation.pulses import PULSE_WIDTH_RANGE_US, pulse_train

    check_output_file(args.out)
    freq = check_range("frequency_hz", args.frequency_hz, 1.0, 100.0, "Hz")   # as stimulators
    dt_out = check_range("sample_s", args.sample_s, 1e-5, 0.1, "s")
    dur = check_range("duration_s", args.duration_s, max(1e-3, dt_out), 3600.0,
                      "s (at least one output sample)")
    uses_pw = args.model != "ding2003" and args.model != "ding2003-fatigue"
    if args.pulse_width_us is not None:
        if not uses_pw:
            raise InputError("pulse_width_us", args.pulse_width_us,
                             f"model {args.model} is frequency-only; omit the pulse width")
        pw_us = check_range("pulse_width_us", args.pulse_width_us, *PULSE_WIDTH_RANGE_US, "µs")
        sched_t, sched_w = np.array([0.0]), np.array([pw_us * 1e-6])
    elif args.pulse_width_file is not None:
        if not uses_pw:
            raise InputError("pulse_width_file", args.pulse_width_file,
                             f"model {args.model} is frequency-only; omit the pulse width")
        sched_t, sched_w = read_pulse_width_file(args.pulse_width_file)
    elif uses_pw:
        raise InputError("pulse_width_us", None,
                         f"model {args.model} needs --pulse-width-us or --pulse-width-file")
    if args.params is not None:
        from fesmsk._paths import models_dir
        if not (Path(args.params).is_file() or (models_dir() / args.params).is_file()):
            raise InputError("params", args.params, "parameter file not found (looked as given "
                             "and under models/)")
    t_out = np.arange(0.0, dur + 0.5 * dt_out, dt_out)
    t_out[-1] = min(t_out[-1], dur)

    cols = {}
    if args.model == "riener":
        params = riener.load_params(args.muscle, args.params or "muscles/riener_abdulla2021.yaml")
        widths = _widths_at(t_out, sched_t, sched_w)
        tr = riener.simulate(t_out, widths, freq, params)
        cols["pulse_width_us"] = widths * 1e6
    else:
        pt = pulse_train(freq, dur)
        if pt.size == 0:
            raise InputError("duration_s", dur, f"must hold at least one pulse period "
                             f"(1/f = {1.0 / freq:g} s at {freq:g} Hz)")
        fat = None
        if args.model.startswith("ding2003"):
            params, fat_p = ding2003.load_params(args.params or "muscles/ding2003.yaml")
            fat = fat_p if args.model.endswith("fatigue") else None
            tr = ding2003.simulate(pt, dur, params, fat, t_eval_s=t_out)
        else:
            params = ding2007.load_params(args.params or "muscles/ding2007.yaml")
            if np.all(sched_w <= params.pd0_s):
                raise InputError("pulse_width_us", float(np.max(sched_w)) * 1e6,
                                 f"every pulse is at or below the model's threshold p_d0 = "
                                 f"{params.pd0_s * 1e6:.1f} µs and evokes no force (a ms/µs "
                                 "slip?)")
            if args.model.endswith("fatigue"):
                fat = ding2003.load_params()[1]
            widths = _widths_at(pt, sched_t, sched_w)
            tr = ding2007.simulate(pt, widths, dur, params, fat, t_eval_s=t_out)
            k = np.searchsorted(pt, tr.t, side="right") - 1
            cols["pulse_width_us"] = np.where(k >= 0, widths[np.clip(k, 0, None)], 0.0) * 1e6
    names = {"e": "calcium_drive_e", "c_N": "calcium_c_N", "F_N": None}
    out = {"time_s": tr.t, "force_N": tr.force_N}
    for k, v in tr.states.items():
        if names.get(k, k) is not None:
            out[names.get(k, k)] = v
    out.update(cols)
    path = write_csv(args.out, columns=out)
    i1 = int(np.argmin(np.abs(tr.t - min(1.0, dur))))
    print(f"{args.model}: {len(tr.t)} rows -> {path}; force at t = {tr.t[i1]:.3f} s: "
          f"{tr.force_N[i1]:.2f} N; final {tr.force_N[-1]:.2f} N; peak {tr.force_N.max():.2f} N")
    return 0


# --------------------------------------------------------------------------------------- plot

def _save(fig, path: Path) -> Path:
    from fesmsk.io.atomic import write_png
    return write_png(fig, path, dpi=110, bbox_inches="tight")


def plot_curves(out_dir: Path) -> list[Path]:
    """Anderson, De Groote, Riener curves and passive moments (two PNGs)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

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
    paths = [_save(fig, out_dir / "muscle_curves.png")]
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
    paths = [_save(fig, out_dir / "ding_response_33hz.png")]
    plt.close(fig)
    return paths


def run_plot(args) -> int:
    from fesmsk.io.outset import OutputSet

    outs = OutputSet(args.out, "muscle plot").begin()
    paths = plot_curves(outs.tmp) + plot_ding_response(outs.tmp)
    if args.moment_arms:
        from fesmsk._commands._muscle_geometry import plot_moment_arms
        paths += list(plot_moment_arms(outs.tmp, args))
    out = outs.commit()
    for p in paths:
        print(out / p.name)
    return 0
