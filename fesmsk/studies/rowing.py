"""FES-rowing runs as Ramos 2017 ch. 6 sets them up: plant, program, 10 s at T_s = 0.02 s.

:func:`rowing_plant` compiles the rowing plant of a subject on a rowing preset (default
``ramos2017_rowing``: fixed trunk, 0.36 m of seat travel) with Ramos's four muscles per leg
(:data:`fesmsk.plants.rowing_spec.RAMOS2017_ROWING_MUSCLES`, F_max scaled to his
vast_int/bifemlh) and s_FES = 1 (Ramos excites OpenSim muscles directly; docs/rowing.md);
:func:`rowing_program` assembles the state machine, a law and the Ding-linear stimulator;
:func:`run_rowing` simulates; :func:`rowing_columns` is the trajectory table. The study of
Fig. 6.5 (constant activation 0.25 / 0.50 / 0.75) is :func:`ramos2017_constant_study`.
"""

from __future__ import annotations

import numpy as np

from fesmsk.errors import InputError, check_choice, check_range

__all__ = ["rowing_plant", "rowing_program", "run_rowing", "rowing_columns",
           "ramos2017_constant_study", "ROWING_CONTROLLERS", "RAMOS2017_TS_S",
           "RAMOS2017_DURATION_S"]

ROWING_CONTROLLERS = ("constant", "pd", "fuzzy", "att", "att_amp", "att_osc", "att_osc_amp")
RAMOS2017_TS_S = 0.02
RAMOS2017_DURATION_S = 10.0
#: Ramos 2017 Fig. 6.5 / sec. 6.2.1 (the numbers printed in the text)
RAMOS2017_FIG65 = {0.25: {"max_seat_velocity_m_s": 0.26}, 0.75: {"max_seat_velocity_m_s": 0.88,
                                                                 "strokes_per_min": 23.86}}


def rowing_plant(subject, preset: str = "ramos2017_rowing", fes_strength: float = 1.0,
                 ramos_muscles: bool = True, params=None, fit_stretcher: bool = False,
                 **spec_kwargs):
    """The compiled rowing plant of ``subject`` (a fesmsk.anthropometry.Subject).

    ``params``: an identification result (params.json path or loaded dict): the subject's
    identified quadriceps/hamstrings knee-torque map replaces Ramos's Hill muscles
    (:func:`fesmsk.plants.identified_rowing_spec`; ``fes_strength`` and Ramos's F_max scaling
    do not apply). ``fit_stretcher``: move the preset's foot stretcher for this subject so that
    the catch is at Ramos's knee flexion (113.461°, Table 6.1), the stops' distance kept
    (:func:`fesmsk.ergometers.rowing.fit_stretcher`); the presets' stops are absolute
    positions set for a 1.80 m rower."""
    from fesmsk.anthropometry import segment_table  # noqa: PLC0415
    from fesmsk.ergometers import load_rowing_preset  # noqa: PLC0415
    from fesmsk.plants import (compile_plant, identified_rowing_spec,  # noqa: PLC0415
                               nominal_rowing_spec)
    from fesmsk.plants.rowing_spec import RAMOS2017_MUSCLE_SCALE  # noqa: PLC0415

    table, geometry = segment_table(subject), load_rowing_preset(preset)
    if fit_stretcher:
        from fesmsk.ergometers.assembly import rowing_leg_lengths  # noqa: PLC0415
        from fesmsk.ergometers.rowing import fit_stretcher as _fit  # noqa: PLC0415
        geometry = _fit(geometry, *rowing_leg_lengths(table))
    if params is not None:
        return compile_plant(identified_rowing_spec(params, table, geometry, **spec_kwargs))
    if ramos_muscles:
        spec_kwargs.setdefault("muscle_scale", RAMOS2017_MUSCLE_SCALE)
    spec = nominal_rowing_spec(table, geometry, fes_strength=fes_strength, **spec_kwargs)
    return compile_plant(spec)


def rowing_program(plant, controller: str = "constant", activation: float = 0.5,
                   stroke_rate_spm: float | None = None, ts_s: float = RAMOS2017_TS_S,
                   arm=None, frequency_hz: float = 50.0, **law_kwargs):
    """A :class:`~fesmsk.control.rowing_loop.RowingClosedLoop` on ``plant``.

    ``controller``: ``constant`` (FSC with ``activation``), ``pd`` (Davoodi & Andrews 2003,
    ``law_kwargs`` its gains), ``fuzzy`` (per-phase Mamdani FLC) or an attractor variant ``att``, ``att_amp``, ``att_osc``,
    ``att_osc_amp`` (:mod:`fesmsk.control.rowing_attractor`); ``stroke_rate_spm`` paces the Catch (None: no pacing)."""
    from fesmsk.control.rowing_laws import ConstantRowingLaw, PDRowingLaw  # noqa: PLC0415
    from fesmsk.control.rowing_loop import RowingClosedLoop  # noqa: PLC0415
    from fesmsk.control.rowing_stroke import thresholds_of_plant  # noqa: PLC0415
    from fesmsk.control.stimulator import DingLinearStimulator  # noqa: PLC0415

    check_choice("controller", controller, ROWING_CONTROLLERS)
    if controller == "constant":
        law = ConstantRowingLaw(activation, ts_s=ts_s)
    elif controller == "pd":
        law = PDRowingLaw(ts_s=ts_s, **law_kwargs)
    elif controller == "fuzzy":
        from fesmsk.control.rowing_fuzzy import FuzzyRowingLaw  # noqa: PLC0415
        law = FuzzyRowingLaw(ts_s=ts_s, **law_kwargs)
    else:                                   # Ramos 2017 sec. 6.2.2-6.2.4
        from fesmsk.control.rowing_attractor import AttractorRowingLaw  # noqa: PLC0415
        law = AttractorRowingLaw(controller, ts_s=ts_s, **law_kwargs)
    pace = None
    if stroke_rate_spm is not None:
        pace = 60.0 / check_range("stroke_rate_spm", stroke_rate_spm, 1.0, 60.0,
                                  "strokes/min")
    return RowingClosedLoop(plant, law, DingLinearStimulator(frequency_hz=frequency_hz),
                            thresholds_of_plant(plant), arm=arm, pace_period_s=pace)


def run_rowing(plant, program, duration_s: float = RAMOS2017_DURATION_S,
               max_step_s: float = 5e-4, output_dt_s: float = 0.01, progress: bool = False,
               initial_state=None):
    """Simulate ``duration_s`` from rest at the catch (the plant's rest state) or from
    ``initial_state``."""
    from fesmsk.sim import SimulationOptions, simulate  # noqa: PLC0415

    if getattr(plant, "kind", "") != "rowing":
        raise InputError("plant.kind", getattr(plant, "kind", None), "must be 'rowing'")
    opts = SimulationOptions(duration_s=duration_s, frequency_hz=program.stimulator.frequency_hz,
                             initial_q=None, max_step_s=max_step_s,
                             output_dt_s=output_dt_s,
                             initial_state=None if initial_state is None
                             else tuple(float(v) for v in initial_state))
    return simulate(plant, program, opts, progress=progress)


def rowing_columns(traj, program) -> dict:
    """Table columns (units in the names) of a rowing run: seat, handle, flywheel, stroke
    angle (deg), state, commanded group activations, arm force, forces and joint angles."""
    from fesmsk.control.rowing_stroke import STATES, stroke_angle_rad  # noqa: PLC0415

    t = traj.t_s
    st, o = traj.states, traj.outputs
    log = program.log_arrays()
    k = np.clip(np.searchsorted(log["t_s"], t + 1e-9, side="right") - 1, 0, log["t_s"].size - 1)
    th = stroke_angle_rad(st["seat"], st["seat_dot"], program.th.catch_m, program.th.handle_pull_m)
    out = {"time_s": t, "seat_m": st["seat"], "seat_velocity_m_s": st["seat_dot"],
           "handle_m": st["handle"], "handle_velocity_m_s": st["handle_dot"],
           "flywheel_rad_s": st["flywheel_dot"], "stroke_angle_deg": np.degrees(th),
           "state": np.array([STATES[int(i)] for i in log["state"][k]]),
           "quadriceps_activation_cmd": log["u_quadriceps"][k],
           "hamstrings_activation_cmd": log["u_hamstrings"][k],
           "arm_force_N": log["arm_force_N"][k],
           "arm_tension_N": o["arm_tension_N"], "chain_tension_N": o["chain_tension_N"],
           "seat_force_muscles_N": o["seat_force_muscles_N"],
           "seat_force_passive_N": o["seat_force_passive_N"],
           "seat_force_stops_N": o["seat_force_stops_N"],
           "flywheel_power_W": o["flywheel_power_W"], "work_muscle_J": st["work_J"]}
    q = np.asarray(o["joint_angles_rad"])
    for j, n in enumerate(traj.joint_names):
        out[f"{n}_m" if n == "seat_slide" else f"{n}_deg"] = (q[:, j] if n == "seat_slide"
                                                              else np.degrees(q[:, j]))
    for i, m in enumerate(traj.muscles):
        out[f"{m}_pulse_width_us"] = 1e6 * traj.pulse_width_s[:, i]
        out[f"{m}_force_N"] = st[f"F_{m}"]
        out[f"{m}_activation"] = o["activation"][:, i]
        if f"fatigue_{m}" in st:                     # Ramos 2017 eq. 4.2 (spec.fatigue)
            out[f"{m}_fatigue"] = st[f"fatigue_{m}"]
    return out


def ramos2017_constant_study(subject, levels=(0.25, 0.50, 0.75),
                             duration_s: float = RAMOS2017_DURATION_S, **plant_kwargs) -> list:
    """Fig. 6.5: one 10 s run per constant activation; rows of the table in docs/rowing.md."""
    plant = rowing_plant(subject, **plant_kwargs)
    rows = []
    for a in levels:
        prog = rowing_program(plant, "constant", activation=a)
        m = run_rowing(plant, prog, duration_s).metrics
        rows.append({"activation": a, **{k: m[k] for k in (
            "max_seat_velocity_m_s", "strokes_per_min", "strokes", "seat_travel_m",
            "handle_travel_m", "metabolic_energy_J", "efficiency_pct")},
            "mean_activation_quadriceps": m["mean_activation"]["quadriceps"],
            "mean_activation_hamstrings": m["mean_activation"]["hamstrings"]})
    return rows
