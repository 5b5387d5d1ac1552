"""FES-rowing specs run: :class:`~fesmsk.studies.specs.RowingRun` (closed loop) and
:class:`~fesmsk.studies.specs.StrokeStudy` (the periodic-stroke OCP), and their files.

A rowing run writes trajectory.csv, motion.mot (OpenSim coordinates), summary.json (with the
``subject``/``ergometer``/``geometry`` blocks ``fesmsk view`` rebuilds the rower from),
simulation.png and spec.json; a stroke study the same with optimal.png. No argparse here.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from fesmsk.errors import InfeasibleError, InputError


def summary_blocks(plant, subject, preset: str, params_source: str | None,
                   fit_stretcher: bool) -> dict:
    """summary.json's ``subject``, ``ergometer`` and ``geometry`` blocks of a rowing run (what
    `fesmsk view` rebuilds the rower from)."""
    g = plant.spec.geometry
    return {"subject": {"height_m": subject.height_m, "mass_kg": subject.mass_kg,
                        "sex": subject.sex, "table": subject.table,
                        "segment_lengths_m": dict(subject.segment_lengths_m),
                        "muscles": list(plant.muscles), "passive": plant.spec.passive,
                        "actuation": plant.spec.actuation,
                        "params": params_source},
            "ergometer": "rowing",
            "geometry": {"kind": "rowing", "preset": preset,
                         "fit_stretcher": bool(fit_stretcher), **{
                             k: getattr(g, k) for k in (
                                 "hip_height_m", "seat_min_m", "seat_max_m", "rail_slope_rad",
                                 "foot_angle_rad", "trunk_rad", "trunk_rad_per_m",
                                 "trunk_rad_per_m2", "knee_extension_limit_deg",
                                 "handle_height_m", "seat_mass_kg", "handle_mass_kg", "name",
                                 "source")},
                         "chain": dict(plant.spec.chain.__dict__),
                         "constants": dict(plant.constants)}}


def _fatigue(erg):
    """Ramos 2017's first-order fatigue (eq. 4.2-4.3, T_f = T_r = 30 s), or None."""
    if not erg.fatigue:
        return None
    from fesmsk.muscles.activation.fatigue import RAMOS2017  # noqa: PLC0415
    return RAMOS2017


def _plant(make, erg):
    """``make()`` (a rowing plant); an infeasible preset fit names ``fit_stretcher``."""
    try:
        return make()
    except InfeasibleError as exc:
        if erg.fit_stretcher:
            raise
        raise InfeasibleError(exc.field, exc.value, f"{exc.allowed} (the preset's stops are "
                              "set for a 1.80 m rower: try --fit-stretcher)", exc.where) from None


def rowing_run_plant(subject_spec, erg, ocp: bool = False):
    """(plant, Subject, identification or None) of a subject on a :class:`RowingSpec`;
    ``ocp``: the OCP's smoothed plant (stops and clutch softened, docs/rowing.md)."""
    from fesmsk.studies.rowing import rowing_plant  # noqa: PLC0415
    subject, ident = subject_spec.resolve()
    kw = dict(preset=erg.preset, fes_strength=erg.fes_strength, passive=erg.passive,
              params=ident, fatigue=_fatigue(erg), fit_stretcher=erg.fit_stretcher)
    if ocp:
        from fesmsk.studies.rowing_stroke import stroke_ocp_plant  # noqa: PLC0415
        return _plant(lambda: stroke_ocp_plant(subject, **kw), erg), subject, ident
    return _plant(lambda: rowing_plant(subject, **kw), erg), subject, ident


def attractor_params(ctrl):
    """(variant, parameters) of an attractor :class:`RowingControllerSpec` (Table 6.3, or
    fesmsk's re-tuned gains; ``stroke_rate_spm`` sets the Hopf frequency)."""
    from fesmsk.control.rowing_attractor import (FESMSK_RETUNED,  # noqa: PLC0415
                                                 RAMOS2017_TABLE_6_3)
    kind = ctrl.attractor_variant
    gains = ctrl.attractor_gains or ("fesmsk" if kind in FESMSK_RETUNED else "ramos2017")
    if gains == "fesmsk" and kind not in FESMSK_RETUNED:
        raise InputError("attractor_gains", "fesmsk", f"re-tuned for "
                         f"{', '.join(FESMSK_RETUNED)} only, not {kind}")
    par = (FESMSK_RETUNED if gains == "fesmsk" else RAMOS2017_TABLE_6_3)[kind]
    if ctrl.stroke_rate_spm is not None:
        par = dataclasses.replace(par, omega_ref_rad_s=2 * math.pi * ctrl.stroke_rate_spm / 60)
    return kind, par, gains


def rowing_run_program(plant, ctrl):
    """The rowing program of a :class:`RowingControllerSpec` on ``plant``; (program, kind,
    attractor gains or None)."""
    from fesmsk.control.rowing_loop import ArmPullProfile  # noqa: PLC0415
    from fesmsk.studies.rowing import rowing_program  # noqa: PLC0415
    arm = ArmPullProfile(peak_force_N=ctrl.arm_peak_force_N, duration_s=ctrl.arm_pull_s)
    extra = {"hold_level": ctrl.activation} if ctrl.law in ("pd", "fuzzy") else {}
    kind, rate, gains = ctrl.law, ctrl.stroke_rate_spm, None
    if kind == "attractor":
        kind, extra["params"], gains = attractor_params(ctrl)
        rate = None
    program = rowing_program(plant, kind, activation=ctrl.activation, stroke_rate_spm=rate,
                             arm=arm, **extra)
    return program, kind, gains


#: the NMPC's default target stroke rate (the issue's 24 strokes/min, Davoodi 2002's low end
#: of real FES rowing)
NMPC_STROKE_RATE_SPM = 24.0


@lru_cache(maxsize=8)
def nmpc_reference(model, stroke_rate_spm: float, frequency_hz: float, catch_seat_m: float):
    """The rowing NMPC's :class:`~fesmsk.control.nmpc.rowing.StrokeReference`: the periodic
    stroke OCP's optimum (:func:`fesmsk.studies.rowing_stroke.solve_stroke` on ``model``, the
    OCP's plant) at ``stroke_rate_spm``, its seat and seat velocity at the pulse instants. The
    stroke spans ``REFERENCE_MARGIN_M`` inside the state machine's Catch threshold
    (``catch_seat_m``) to the same margin before the back stop (module docstring of
    :mod:`fesmsk.control.nmpc.rowing`); cached per (model, rate, frequency, threshold)."""
    import numpy as np  # noqa: PLC0415

    from fesmsk.control.nmpc.rowing import REFERENCE_MARGIN_M, StrokeReference  # noqa: PLC0415
    from fesmsk.studies.rowing_stroke import solve_stroke  # noqa: PLC0415
    c = model.constants
    catch = float(catch_seat_m) - REFERENCE_MARGIN_M
    travel = c["seat_max_m"] - REFERENCE_MARGIN_M - catch
    res = solve_stroke(model, float(stroke_rate_spm), travel,
                       catch_offset_m=catch - c["seat_min_m"], frequency_hz=float(frequency_hz))
    st = res.solution.states
    seat, v = np.asarray(st["seat"], float), np.asarray(st["seat_dot"], float)
    return StrokeReference(1.0 / float(frequency_hz), tuple(seat[:-1]), tuple(v[:-1]),
                           source=f"periodic stroke OCP ({res.solution.status}, "
                                  f"{stroke_rate_spm:g} strokes/min, target travel "
                                  f"{travel:.3f} m, catch {catch:.3f} m)")


def rowing_nmpc_program(plant, subject_spec, erg, ctrl):
    """The :class:`~fesmsk.control.nmpc.rowing.RowingNMPCProgram` of a ``law="nmpc"``
    :class:`RowingControllerSpec` on the simulated ``plant``: its model is the OCP's smoothed
    plant of the same subject and ergometer, its reference the stroke OCP's optimum."""
    from fesmsk.control.nmpc.rowing import RowingNMPCOptions, RowingNMPCProgram  # noqa
    from fesmsk.control.rowing_loop import ArmPullProfile  # noqa: PLC0415
    from fesmsk.control.rowing_stroke import thresholds_of_plant  # noqa: PLC0415
    from fesmsk.control.stimulator import DingLinearStimulator  # noqa: PLC0415

    model, _, _ = rowing_run_plant(subject_spec, erg, ocp=True)
    stim = DingLinearStimulator()
    th = thresholds_of_plant(plant)
    rate = NMPC_STROKE_RATE_SPM if ctrl.stroke_rate_spm is None else ctrl.stroke_rate_spm
    ref = nmpc_reference(model, float(rate), float(stim.frequency_hz), float(th.catch_seat_m))
    arm = ArmPullProfile(peak_force_N=ctrl.arm_peak_force_N, duration_s=ctrl.arm_pull_s)
    return RowingNMPCProgram(plant, model, stim, th, ref, arm,
                             RowingNMPCOptions(horizon_s=ctrl.horizon_s, mode=ctrl.nmpc_mode))


@dataclass
class RowingResult:
    spec: object
    plant: object
    program: object
    trajectory: object
    subject: object
    kind: str
    attractor_gains: str | None
    uncertainty: dict | None = None          # propagate_rowing's result (draws)

    @property
    def metrics(self) -> dict:
        return self.trajectory.metrics

    def write(self, out) -> Path:
        from fesmsk.io.atomic import write_csv, write_json  # noqa: PLC0415
        from fesmsk.io.opensim import write_mot  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.studies.rowing import rowing_columns  # noqa: PLC0415
        from fesmsk.viz.rowing_plots import plot_rowing  # noqa: PLC0415
        from fesmsk.studies.uncertainty import ROWING_DRAW_METRICS  # noqa: PLC0415
        import numpy as np  # noqa: PLC0415

        out, traj, plant, program = Path(out), self.trajectory, self.plant, self.program
        s, erg, ctrl = self.spec, self.spec.ergometer, self.spec.controller
        cols = rowing_columns(traj, program)
        write_csv(out / "trajectory.csv", columns=cols)
        q = traj.outputs["joint_angles_rad"]
        names = list(traj.joint_names)
        ang = {n: q[:, j] for j, n in enumerate(names)}
        write_mot(out / "motion.mot", traj.t_s, {**ang, "handle_slide": traj.states["handle"]},
                  angular=[n for n in names if n != "seat_slide"],
                  name="fesmsk_simulate_rowing")
        src = s.subject.identified.source if s.subject.identified else None
        summary = {**summary_blocks(plant, self.subject, erg.preset, src, erg.fit_stretcher),
                   "program": program.describe(),
                   "attractor_gains": self.attractor_gains,
                   "stimulation": {"frequency_hz": program.stimulator.frequency_hz,
                                   "fes_strength": plant.spec.fes_strength,
                                   "muscle_scale": dict(plant.spec.muscle_scale),
                                   "ts_s": program.ts_s},
                   "metrics": traj.metrics}
        if hasattr(program, "solve_statistics"):      # the NMPC's solve-time statistics
            summary["nmpc"] = program.solve_statistics()
        if self.uncertainty:
            summary["uncertainty"] = self.uncertainty["summary"]
            u = self.uncertainty
            if u["t_s"].size:
                write_seat_band(out / "uncertainty_bands.csv", u, np.interp(
                    u["t_s"], traj.t_s, traj.states["seat"]))
            write_csv(out / "uncertainty_draws.csv",
                      [{"draw": i, "error": d["error"],
                        **{k: d.get("metrics", {}).get(k) for k in ROWING_DRAW_METRICS}}
                       for i, d in enumerate(u["draws"])])
        write_json(out / "summary.json", summary)
        plot_rowing(cols, traj.metrics, out / "simulation.png",
                    title=f"FES rowing, {self.kind}"
                          + (f" {ctrl.activation:g}" if ctrl.law == "constant" else ""))
        write_spec(out / SPEC_FILE, s)
        return out


def run_rowing_spec(run, progress: bool = False) -> RowingResult:
    """Simulate a :class:`~fesmsk.studies.specs.RowingRun`."""
    from fesmsk.studies.rowing import run_rowing  # noqa: PLC0415
    plant, subject, _ = rowing_run_plant(run.subject, run.ergometer)
    if run.controller.law == "nmpc":
        program, kind, gains = rowing_nmpc_program(plant, run.subject, run.ergometer,
                                                   run.controller), "nmpc", None
    else:
        program, kind, gains = rowing_run_program(plant, run.controller)
    traj = run_rowing(plant, program, run.duration_s, max_step_s=run.max_step_s,
                      progress=progress)
    return RowingResult(run, plant, program, traj, subject, kind, gains)


def optimise_columns(plant, f, sol, duration_s: float) -> dict:
    """Table columns of the optimal stroke repeated over ``duration_s`` (the stroke is
    periodic, so stroke j is the optimum shifted by j T; work states accumulate)."""
    import numpy as np  # noqa: PLC0415

    from fesmsk.control.rowing_stroke import stroke_angle_rad  # noqa: PLC0415
    from fesmsk.ocp.predictive.rowing import WORK, group_activation  # noqa: PLC0415

    N, h = f.n_intervals, f.interval_s
    n_str = int(np.ceil(duration_s / f.duration_s - 1e-9))
    k = np.arange(n_str * N + 1)
    k = k[k * h <= duration_s + 1e-9]
    node = np.where((k % N == 0) & (k > 0), N, k % N)      # node index within the stroke
    node[0] = 0
    stroke = np.minimum((k - 1) // N, n_str - 1)
    stroke[0] = 0
    t = k * h
    st, o = sol.states, sol.outputs
    ref = np.asarray(f.meta["seat_reference_m"])
    seat, seat_dot = st["seat"][node], st["seat_dot"][node]
    out = {"time_s": t, "stroke": stroke + 1, "seat_m": seat, "seat_reference_m": ref[node],
           "seat_velocity_m_s": seat_dot, "handle_m": st["handle"][node],
           "handle_velocity_m_s": st["handle_dot"][node],
           "flywheel_rad_s": st["flywheel_dot"][node],
           "stroke_angle_deg": np.degrees(stroke_angle_rad(
               seat, seat_dot, float(st["seat"].min()), float(st["seat"].max()))),
           "state": np.where(seat_dot >= 0.0, "drive", "recovery")}
    ki = np.minimum(node, N - 1)                  # the interval a node starts (the last: N-1)
    out["arm_force_N"] = sol.controls["arm_force_N"][ki]
    for name in ("arm_tension_N", "chain_tension_N", "seat_force_muscles_N",
                 "seat_force_passive_N", "seat_force_stops_N", "flywheel_power_W"):
        out[name] = np.asarray(o[name])[node]
    for w in WORK:
        step = st[w][-1] - st[w][0]
        out[w] = st[w][node] + step * stroke
    act = np.asarray(o["activation"])
    for g, a in group_activation(plant, act).items():
        out[f"{g}_activation_cmd"] = a.mean(axis=1)[node]
    q = np.asarray(o["joint_angles_rad"])
    for j, n in enumerate(plant.joint_names):
        out[f"{n}_m" if n == "seat_slide" else f"{n}_deg"] = (
            q[node, j] if n == "seat_slide" else np.degrees(q[node, j]))
    widths = plant.widths_of_controls(sol.U[:, :len(plant.muscles)])
    for i, m in enumerate(plant.muscles):
        out[f"{m}_amplitude"] = sol.controls[f"amplitude_{m}"][ki]
        out[f"{m}_pulse_width_us"] = 1e6 * widths[ki, i]
        out[f"{m}_force_N"] = st[f"F_{m}"][node]
        out[f"{m}_activation"] = act[node, i]
        if f"fatigue_{m}" in st:                 # periodic, so the node index repeats
            out[f"{m}_fatigue"] = st[f"fatigue_{m}"][node]
    return out


@dataclass
class StrokeStudyResult:
    spec: object
    plant: object
    result: object               # fesmsk.ocp.predictive.rowing.StrokeResult
    subject: object
    replay_deviation: dict
    uncertainty: dict | None = None          # stroke_uncertainty.propagate_stroke's result

    @property
    def metrics(self) -> dict:
        return self.result.metrics

    def summary(self, cols) -> dict:
        from fesmsk.codegen import codegen_mode  # noqa: PLC0415
        from fesmsk.studies.rowing_stroke import OCP_SMOOTHING  # noqa: PLC0415
        s, erg = self.spec, self.spec.ergometer
        f, sol, m = self.result.formulation, self.result.solution, self.result.metrics
        handle = sol.states["handle"]
        src = s.subject.identified.source if s.subject.identified else None
        return {**summary_blocks(self.plant, self.subject, erg.preset, src, erg.fit_stretcher),
                "problem": "periodic stroke OCP",
                "ipopt_status": sol.status, "iterations": sol.iterations,
                "method": sol.method, "objective": sol.objective, "cost_terms": sol.cost_terms,
                "formulation_s": self.result.formulation_s, "build_s": self.result.build_s,
                "solve_s": self.result.solve_s,
                "preset": erg.preset, "fatigue": bool(erg.fatigue),
                "codegen": {"option": s.codegen, "used": codegen_mode(s.codegen)},
                "ocp_smoothing": dict(OCP_SMOOTHING),
                "frequency_hz": f.meta["frequency_hz"], "weights": f.meta["weights"],
                "duration_s": s.duration_s, "strokes_written": int(max(cols["stroke"])),
                "targets": {**m["targets"], **{f"{k}_achieved": v for k, v in
                                               m["achieved"].items()},
                            "errors_rel": m["errors_rel"], "tolerances_rel": m["tolerances_rel"],
                            "target_met": m["target_met"]},
                "metrics": {k: v for k, v in m.items()
                            if k not in ("targets", "achieved", "errors_rel", "tolerances_rel",
                                         "target_met")}
                | {"handle_travel_m": float(handle.max() - handle.min())},
                "forward_replay": {"what": "optimal pulses and arm force replayed by fesmsk.sim."
                                           "simulate (RK4 <= 0.5 ms, calcium from zero) from "
                                           "x(0)", **self.replay_deviation}} | (
            {"uncertainty": self.uncertainty["summary"]} if self.uncertainty else {})

    def write(self, out) -> Path:
        import numpy as np  # noqa: PLC0415

        from fesmsk.io.atomic import write_csv, write_json  # noqa: PLC0415
        from fesmsk.io.opensim import write_mot  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.viz.rowing_plots import plot_rowing  # noqa: PLC0415

        out, plant = Path(out), self.plant
        f, sol, m = self.result.formulation, self.result.solution, self.result.metrics
        cols = optimise_columns(plant, f, sol, self.spec.duration_s)
        write_csv(out / "trajectory.csv", columns=cols)
        names = list(plant.joint_names)
        q = np.asarray(sol.outputs["joint_angles_rad"])
        N = f.n_intervals
        node = [int(round(t / f.interval_s)) for t in cols["time_s"]]
        node = [0 if j == 0 else (N if j % N == 0 else j % N) for j in node]
        ang = {n: q[node, j] for j, n in enumerate(names)}
        write_mot(out / "motion.mot", cols["time_s"], {**ang, "handle_slide": cols["handle_m"]},
                  angular=[n for n in names if n != "seat_slide"],
                  name="fesmsk_optimise_rowing")
        write_json(out / "summary.json", self.summary(cols))
        handle = sol.states["handle"]
        pm = {"strokes_per_min": m["achieved"]["stroke_rate_spm"],
              "max_seat_velocity_m_s": m["max_seat_velocity_m_s"],
              "seat_travel_m": m["achieved"]["seat_travel_m"],
              "handle_travel_m": float(handle.max() - handle.min())}
        plot_rowing(cols, pm, out / "optimal.png",
                    title=f"FES rowing, optimal stroke ({sol.status})")
        if self.uncertainty:
            self._write_uncertainty(out)
        write_spec(out / SPEC_FILE, self.spec)
        return out

    def _write_uncertainty(self, out) -> None:
        """uncertainty_bands.csv (the seat's band over the replayed strokes and the nominal
        subject's replay), uncertainty_draws.csv and uncertainty.png."""
        import numpy as np  # noqa: PLC0415

        from fesmsk.io.atomic import write_csv  # noqa: PLC0415
        from fesmsk.studies.stroke_uncertainty import STROKE_DRAW_METRICS  # noqa: PLC0415
        from fesmsk.viz.uncertainty_plots import plot_stroke_bands  # noqa: PLC0415
        u = self.uncertainty
        nom = u["nominal"]
        if u["t_s"].size:
            write_seat_band(out / "uncertainty_bands.csv", u, np.interp(
                u["t_s"], nom["t_s"], nom["seat_m"]) if not nom["error"]
                else np.full(u["t_s"].size, np.nan))
            plot_stroke_bands(u, self.spec, out / "uncertainty.png")
        write_csv(out / "uncertainty_draws.csv",
                  [{"draw": i, "error": d["error"], "target_met": d.get("target_met"),
                    **{k: d.get("metrics", {}).get(k) for k in STROKE_DRAW_METRICS}}
                   for i, d in enumerate(u["draws"])])


def write_seat_band(path, uncertainty: dict, seat_nominal_m) -> None:
    """uncertainty_bands.csv of a rowing propagation: the seat's 2.5 / 50 / 97.5 % over the
    draws at ``uncertainty['t_s']`` and the nominal subject's seat there."""
    from fesmsk.io.atomic import write_csv  # noqa: PLC0415
    lo, mid, hi = uncertainty["seat_band"]
    write_csv(path, columns={"time_s": uncertainty["t_s"], "seat_p2_5_m": lo,
                             "seat_p50_m": mid, "seat_p97_5_m": hi,
                             "seat_nominal_m": seat_nominal_m})


def run_stroke_study(study, progress: bool = False) -> StrokeStudyResult:
    """Solve a :class:`~fesmsk.studies.specs.StrokeStudy` (a failed IPOPT solve raises
    :class:`~fesmsk.errors.SolverError` with its status) and replay the optimum forward."""
    import numpy as np  # noqa: PLC0415

    from fesmsk.studies.rowing_stroke import replay_stroke, solve_stroke  # noqa: PLC0415
    plant, subject, _ = rowing_run_plant(study.subject, study.ergometer, ocp=True)
    res = solve_stroke(plant, study.stroke_rate_spm, study.seat_travel_m,
                       frequency_hz=study.stim_frequency_hz, max_iter=study.max_iter,
                       catch_offset_m=study.catch_offset_m,
                       weights={"arm": study.arm_weight}, progress=progress,
                       codegen=study.codegen)
    f, sol = res.formulation, res.solution
    rep = replay_stroke(plant, f, sol, strokes=1)
    dev = {f"max_abs_{n}": float(np.max(np.abs(rep.states[n] - sol.states[n])))
           for n in ("seat", "seat_dot", "handle", "flywheel_dot")}
    return StrokeStudyResult(study, plant, res, subject, dev)
