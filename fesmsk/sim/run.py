"""Event-driven forward simulation of a compiled FES-cycling plant under a controller.

Events: stimulator pulses at ``frequency_hz``, controller samples every ``controller.ts_s``
(zero-order hold) and output samples every ``output_dt_s``, merged on one grid. At a
controller sample the controller reads the true crank angle and velocity (it measures them
through its own sensor chain, :mod:`fesmsk.control.sensors`); at a pulse instant it
returns one width per muscle (:mod:`fesmsk.control.stimulation`): a muscle with width > 0
receives the pulse — its calcium jumps by R_i (Ding 2003 eq. 1, from its own last pulse) and
its held amplitude becomes A_m = ``plant.input``(x, ρ(p))_m (Coelho 2025 eq. 4 at the
pulse's knee angle); a muscle with width 0 receives nothing. Between events the plant's ODE is
integrated by RK4 (:class:`.integrator.PlantStepper`) with the calcium exact from its value
at the last event (``calcium_between_pulses``). The plant is only read, never built here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fesmsk.errors import InputError, SolverError, check_range
from fesmsk.muscles.activation.pulses import r_jump
from fesmsk.muscles.channels import split_side, with_side
from fesmsk.sim.integrator import NumpyFunction, PlantStepper
from fesmsk.sim.metrics import cycling_metrics
from fesmsk.sim.trajectory import PulseLog, Trajectory

__all__ = ["SimulationOptions", "simulate"]


@dataclass(frozen=True)
class SimulationOptions:
    """What to simulate (SI; units in the names).

    ``reference_rad_s``: the cadence the metrics are taken against (the controller has its
    own reference); ``metric_windows_s``: (t0, t1) pairs, default the second half of the run.
    """

    duration_s: float
    frequency_hz: float = 35.0
    #: the plant's coordinate q at t = 0 (``plant.coordinate``: crank angle in rad, rowing
    #: seat position in m; None: its rest value) and its velocity q̇ (rad/s or m/s)
    initial_q: float | None = 0.0
    initial_qdot: float = 0.0
    initial_state: tuple = ()          # a full plant state overriding the two above
    reference_rad_s: float = math.nan
    max_step_s: float = 5e-4
    output_dt_s: float = 0.005
    metric_windows_s: tuple = ()

    def __post_init__(self):
        check_range("duration_s", self.duration_s, 1e-3, 3600.0, "s")
        check_range("frequency_hz", self.frequency_hz, 1.0, 100.0, "Hz")
        check_range("initial_qdot", self.initial_qdot, -25.0, 25.0, "rad/s or m/s")
        if self.initial_q is not None:
            check_range("initial_q", self.initial_q, -1e3, 1e3, "rad or m")
        check_range("max_step_s", self.max_step_s, 1e-6, 5e-3, "s")
        check_range("output_dt_s", self.output_dt_s, 1e-4, 1.0, "s")
        for w in self.metric_windows_s:
            if len(w) != 2 or not (0 <= w[0] < w[1] <= self.duration_s + 1e-12):
                raise InputError("metric_windows_s", w, f"each window (t0, t1) needs "
                                 f"0 <= t0 < t1 <= duration_s = {self.duration_s:g} s")

    @property
    def windows_s(self) -> tuple:
        return tuple(self.metric_windows_s) or ((0.5 * self.duration_s, self.duration_s),)


def _grid(T, step):
    return np.arange(0, int(math.floor(T / step + 1e-9)) + 1) * step


def simulate(plant, controller, options: SimulationOptions, progress: bool = False) -> Trajectory:
    """Simulate ``options.duration_s`` seconds of ``plant`` under ``controller``."""
    o = options
    T, nm = o.duration_s, len(plant.muscles)
    f_ctl = getattr(getattr(controller, "stimulator", None), "frequency_hz", o.frequency_hz)
    if abs(f_ctl - o.frequency_hz) > 1e-9:
        raise InputError("frequency_hz", o.frequency_hz,
                         f"equal to the controller's stimulator frequency {f_ctl:g} Hz")
    pulses = _grid(T, 1.0 / o.frequency_hz)
    ctrl = _grid(T, controller.ts_s)
    outs = _grid(T, o.output_dt_s)
    grid = np.unique(np.round(np.concatenate([pulses, ctrl, outs, [T]]), 12))
    grid = grid[grid <= T + 1e-12]
    is_pulse = np.isin(grid, np.round(pulses, 12))
    is_ctrl = np.isin(grid, np.round(ctrl, 12))
    is_out = np.isin(grid, np.round(outs, 12)) | (grid == grid[-1])

    stepper = PlantStepper(plant, o.max_step_s)
    inp = NumpyFunction(plant.input)             # numpy in, numpy out: no DM conversions
    f_aw = plant.functions.get("amplitude_of_width")
    f_aw = NumpyFunction(f_aw) if f_aw is not None else None
    if o.initial_state:
        x = np.asarray(o.initial_state, float).copy()
        if x.shape != (plant.nx,):
            raise InputError("initial_state", x.shape, f"({plant.nx},): one value per state")
    else:
        x = plant.initial_state(o.initial_q, o.initial_qdot)
    coord = getattr(plant, "coordinate", "crank")      # crank angle, or rowing seat position
    i_q, i_qd = plant.state_index(coord), plant.state_index(f"{coord}_dot")
    observe = getattr(controller, "observe", None)     # programs that read the whole state
    n_extra = plant.nu - nm                          # a controlled clutch's command
    i_f = plant.state_index("flywheel_dot") if "flywheel_dot" in plant.state_names else None
    tauc = np.array([p.tauc_s for p in plant.ding])
    r0 = np.array([p.r0 for p in plant.ding])
    decays = {}                                  # span -> exp(-span/τc), the few grid steps
    e, c, A = np.zeros(nm), np.zeros(nm), np.zeros(nm)
    last = np.full(nm, -np.inf)
    width_now = np.zeros(nm)
    controller.reset(float(x[i_q]), float(x[i_qd]))
    w_meas = x[i_qd]
    rec = {k: [] for k in ("t", "x", "u", "d", "pw", "i", "w")}
    plog = []
    bar = None
    if progress:
        from tqdm import tqdm  # noqa: PLC0415
        bar = tqdm(total=T, unit="sim s", desc="simulate", leave=False,
                   bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s [{elapsed}<{remaining}]")
    is_ctrl, is_pulse, is_out = is_ctrl.tolist(), is_pulse.tolist(), is_out.tolist()
    last_j = grid.size - 1
    for j, t in enumerate(grid):
        if is_ctrl[j]:
            if observe is not None:
                observe(t, x)
            controller.sample(t, x[i_q], x[i_qd],
                              flywheel_rad_s=math.nan if i_f is None else float(x[i_f]))
            w_meas = controller.measured_velocity_rad_s
            if not math.isfinite(w_meas):           # a program that measures nothing
                w_meas = x[i_qd]
        if is_pulse[j] and nm:
            widths = np.asarray(controller.pulse(t, x[i_q], x[i_qd]), float)
            fired = widths > 0
            if np.any(fired):
                e = np.where(fired, e + r_jump(t - last, r0, tauc), e)   # plant.pulse_jump
                last = np.where(fired, t, last)
                rho = widths if f_aw is None else f_aw(widths)[0]   # plant.controls_of_widths
                if plant.np_ > nm:                   # non-pulse controls (rowing arm force)
                    rho = np.concatenate([rho, np.zeros(plant.np_ - nm)])
                A = np.where(fired, inp(x, rho)[0][:nm], A)
                width_now = np.where(fired, widths, width_now)
            plog.append((t, x[i_q], w_meas, controller.intensity, np.where(fired, widths, 0.0)))
        u_now, d_now = _inputs(A, controller, n_extra), np.concatenate([e, c])
        if is_out[j]:
            rec["t"].append(t)
            rec["x"].append(x.copy())
            rec["u"].append(u_now)
            rec["d"].append(d_now)
            rec["pw"].append(width_now.copy())
            rec["i"].append(controller.intensity)
            rec["w"].append(w_meas)
        if j == last_j:
            break
        span = grid[j + 1] - t
        x = stepper.advance(x, u_now, d_now, span)     # copies u_now, d_now: kept as recorded
        if nm:          # calcium_between_pulses, exp(-span/τc) computed once per span
            decay = decays.get(span)
            if decay is None:
                decay = decays[span] = np.exp(-span / tauc)
            e, c = e * decay, (c + e * span / tauc) * decay
        if not all(map(math.isfinite, x.tolist())):
            raise SolverError(f"simulation diverged at t = {t:.4f} s", "non-finite state")
        if bar is not None:
            bar.update(span)
    if bar is not None:
        bar.close()
    return _trajectory(plant, controller, o, rec, plog)


def _trajectory(plant, controller, o, rec, plog) -> Trajectory:
    t = np.array(rec["t"])
    X, U, D = np.array(rec["x"]), np.array(rec["u"]), np.array(rec["d"])
    N = t.size
    vals = plant.outputs.map(N)(X.T, U.T, D.T, np.zeros((1, N)))
    outputs = {}
    for name, v in zip(plant.output_names, vals):
        a = np.array(v)
        outputs[name] = a.ravel() if a.shape[0] == 1 else a.T
    nm = len(plant.muscles)
    pl = PulseLog(np.array([p[0] for p in plog]), np.array([p[1] for p in plog]),
                  np.array([p[2] for p in plog]), np.array([p[3] for p in plog]),
                  np.array([p[4] for p in plog]).reshape(len(plog), nm), plant.muscles)
    channels = getattr(controller, "channel_muscles", None) or {
        with_side(plant.channels[m], split_side(m)[1]): [m] for m in plant.muscles}
    traj = Trajectory(
        t_s=t, states={n: X[:, i] for i, n in enumerate(plant.state_names)}, outputs=outputs,
        pulse_width_s=np.array(rec["pw"]).reshape(N, nm), intensity=np.array(rec["i"]),
        measured_velocity_rad_s=np.array(rec["w"]),
        reference_rad_s=_reference(controller, o, t),
        muscles=plant.muscles, channels=channels, joint_names=plant.joint_names,
        locked_joints=dict(plant.locked_joints), pulses=pl)
    if getattr(plant, "kind", "cycle") == "rowing":
        from fesmsk.sim.rowing_metrics import rowing_metrics  # noqa: PLC0415
        metrics = rowing_metrics(traj, o, controller, plant)
    else:
        metrics = cycling_metrics(traj, o, controller, plant)
    return Trajectory(**{**traj.__dict__, "metrics": metrics})


def _inputs(A, controller, n_extra):
    """Plant inputs: the muscles' held amplitudes, then the clutch command (if any) or the
    program's own non-muscle inputs (``plant_inputs()``, e.g. the rowing arm force)."""
    if not n_extra:
        return A.copy()
    extra = getattr(controller, "plant_inputs", None)
    if extra is not None:
        return np.concatenate([A, np.asarray(extra(), float).reshape(n_extra)])
    return np.concatenate([A, [float(np.clip(getattr(controller, "clutch", 0.0), 0.0, 1.0))]])


def _reference(controller, o, t):
    r = np.asarray(controller.reference_at(t), float)
    return np.where(np.isfinite(r), r, o.reference_rad_s) if r.shape == t.shape \
        else np.full(t.size, o.reference_rad_s)
