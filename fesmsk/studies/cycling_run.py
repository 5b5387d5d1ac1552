"""A :class:`~fesmsk.studies.specs.CyclingRun` built and run: plant, program, simulation, result.

:func:`build_cycle_plant` turns a subject and a cycle spec into a compiled plant;
:func:`build_program` a controller spec into the :class:`~fesmsk.control.ClosedLoop` on it;
:func:`build_cycling_run` applies Ramos 2017's disturbances (sec. 4.3.2: ``load`` adds crank
damping, ``fatigue`` a fatigue model, ``scale`` rescales the subject, ``noise`` the sensor);
:func:`run_cycling` simulates and returns a :class:`CyclingResult`, whose ``write(dir)`` writes
trajectory.csv, summary.json, motion.mot (OpenSim coordinates), activations.sto,
simulation.png (fuzzy: fuzzy_surface.png) and spec.json. No argparse here: the command line
(``fesmsk simulate``) only turns flags into the spec.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from fesmsk.errors import InputError, check_range

#: evaluation period of the window hill-climber (s); its first half settles
HILL_CLIMB_PERIOD_S = 4.0
#: a run's mean cadence within 10 % of the reference's mean in each metric window meets its
#: target (the summary's ``targets`` block; ``fesmsk simulate`` warns otherwise)
TARGET_TOLERANCE_REL = 0.10
#: Ramos 2017 QHG-PI braking gain (Table 5.3), the default of ``ControllerSpec.braking_gain``
DEFAULT_BRAKING_GAIN = 0.59
#: Ramos 2017 QHG-PID derivative gain, the default of ``kd`` for the pid law
DEFAULT_KD = 0.07


def controller_ts(ctrl) -> float:
    """The controller sample time: ``ts_s``, else 0.1 s with Rothe's sensor or RST (Rothe
    2001), else 0.02 s (Ramos 2017)."""
    if ctrl.ts_s is not None:
        return float(ctrl.ts_s)
    return 0.1 if (ctrl.sensor == "rothe" or ctrl.kind == "rst") else 0.02


def build_cycle_plant(subject, cycle, muscles, ding_parameters: bool = False):
    """(plant, subject summary) of a :class:`SubjectSpec` and :class:`CycleSpec`; ``muscles``
    are the nominal Hill muscles (an identified subject brings its own); ``ding_parameters``:
    an identified subject's plant with its Ding parameters as an input too
    (:mod:`fesmsk.studies.linearised`)."""
    from fesmsk.anthropometry import segment_table  # noqa: PLC0415
    from fesmsk.ergometers.drivetrain import Tricycle  # noqa: PLC0415
    from fesmsk.ergometers.seats import default_cycle_geometry  # noqa: PLC0415
    from fesmsk.plants import (compile_plant, identified_cycling_spec,  # noqa: PLC0415
                               nominal_cycling_spec)

    person, ident = subject.resolve()
    table = segment_table(person)
    geometry = default_cycle_geometry(
        table, cycle.preset, seat_x_m=cycle.seat_x_m, seat_y_m=cycle.seat_y_m,
        crank_length_m=cycle.crank_length_m, trunk_rad=cycle.trunk_rad,
        coulomb_Nm=cycle.coulomb_Nm, viscous_Nms_per_rad=cycle.viscous_Nms_per_rad,
        flywheel=None if cycle.flywheel else False,
        vehicle={"none": None, "trainer": Tricycle(rolling_coefficient=0.0,
                                                    source="smart trainer (road inertia)"),
                 "road": Tricycle()}[cycle.vehicle])
    extra = {"passive": cycle.passive}
    if cycle.fes_strength is not None:
        extra["fes_strength"] = cycle.fes_strength
    if ident is not None:
        spec = identified_cycling_spec(ident, table=table, geometry=geometry,
                                       ding_parameters=ding_parameters, **extra)
    else:
        spec = nominal_cycling_spec(table, geometry, muscles=tuple(muscles), **extra)
    plant = compile_plant(spec)          # InfeasibleError -> exit 2 (cli.py)
    summ = {"height_m": person.height_m, "mass_kg": person.mass_kg, "sex": person.sex,
            "table": person.table, "segment_lengths_m": dict(person.segment_lengths_m),
            "params": subject.identified.source if subject.identified else None,
            "muscles": list(plant.muscles), "actuation": spec.actuation,
            "passive": spec.passive}
    return plant, summ


def hill_climber(ctrl, channels: tuple):
    """The :class:`~fesmsk.control.hill_climbing.HillClimbingWindow` of ``ctrl.hill_climb``
    (``CHANNEL[:on|off]``; None without it)."""
    if ctrl.hill_climb is None:
        return None
    from fesmsk.control.hill_climbing import HillClimbingWindow  # noqa: PLC0415
    ch, _, edge = str(ctrl.hill_climb).partition(":")
    if ch not in channels:
        raise InputError("hill_climb", ctrl.hill_climb, f"CHANNEL[:on|off] with CHANNEL one of "
                         f"{', '.join(channels)}")
    if edge not in ("", "on", "off"):
        raise InputError("hill_climb", ctrl.hill_climb, "CHANNEL[:on|off]")
    step = check_range("hill_climb_step_deg", ctrl.hill_climb_step_deg, 0.01, 45.0, "deg")
    # evaluation period 4 s, the first 2 s after a move discarded as the crank-flywheel
    # response settles (Rothe's App. C routine compares means over 2 s of velocity; a
    # one-revolution period without settling follows the inertial transient of the last
    # move and walks the edge the wrong way, docs/control.md)
    n = max(2, int(round(HILL_CLIMB_PERIOD_S / controller_ts(ctrl))))
    return HillClimbingWindow(ch, math.radians(step), edge=edge or "on", period_samples=n,
                              settle_samples=n // 2,
                              objective="cadence" if ctrl.kind == "open" else "intensity")


def family_preset_for(ctrl, plant) -> dict | None:
    """The verified preset mapping a controller spec starts from on ``plant``, or None.

    The family presets (QHG-PI and its relatives) were tuned for the three channels
    quadriceps, hamstrings and gluteals; on a plant without one of their channels (an
    identified knee-torque subject has quadriceps and hamstrings only) their windows and
    braking channels do not transfer, and the law runs on Rothe 2001's windows computed for
    that plant instead (measured: the identified S001 at 30 rpm, README)."""
    if ctrl.family_preset is None:
        return None
    from fesmsk.control.build import plant_channels, ramos2017_presets  # noqa: PLC0415
    fam = dict(ramos2017_presets()[ctrl.family_preset])
    if not set(fam.get("windows_deg", {})) <= set(plant_channels(plant)):
        return None
    return fam


def build_nmpc(ctrl, plant, profile, disturbances: dict, model=None, subject=None,
               cycle=None, muscles=()):
    """The :class:`~fesmsk.control.nmpc.NMPCProgram` of a ``law="nmpc"`` spec: its model is
    ``ctrl.model`` (an identified subject on the same cycle), else ``model`` (the run's plant
    before its disturbances), else ``plant``."""
    from fesmsk.control.nmpc import (NMPC_PRESETS, NMPCOptions, NMPCProgram,  # noqa: PLC0415
                                     preset_for)
    from fesmsk.control.build import plant_channels  # noqa: PLC0415
    from fesmsk.control.stimulator import Stimulator, channel_set  # noqa: PLC0415

    if ctrl.hill_climb is not None:
        raise InputError("hill_climb", ctrl.hill_climb, "not with the nmpc controller")
    if ctrl.model is not None:
        model, _ = build_cycle_plant(dataclasses.replace(subject, identified=ctrl.model),
                                     cycle, muscles)
    elif model is None:
        model = plant
    stim = Stimulator(ctrl.max_pulse_width_us, ctrl.us_per_percent, ctrl.frequency_hz)
    # the ideal sensor at every pulse; Rothe's chain at its own rate (0.1 s or ``ts_s``): the
    # NMPC's EKF predicts at every pulse and updates when a measurement arrives
    sensor = sensor_of(ctrl, plant, controller_ts(ctrl) if ctrl.sensor == "rothe"
                       else 1.0 / ctrl.frequency_hz, disturbances)
    chans = tuple(f"{c}_{s}" for s in ("r", "l") for c in channel_set(ctrl.channels)
                  if c in plant_channels(model))
    preset = ctrl.nmpc_preset or preset_for({c.rsplit("_", 1)[0] for c in chans})
    return NMPCProgram(model, chans, sensor, stim, profile,
                       NMPCOptions(horizon_s=ctrl.horizon_s, mode=ctrl.nmpc_mode,
                                   preset=preset, preview=ctrl.nmpc_preview,
                                   **NMPC_PRESETS[preset]))


def sensor_of(ctrl, plant, ts_s: float, disturbances: dict):
    """The sensor chain of a controller spec sampled every ``ts_s``: Rothe's encoder or the
    ideal sensor (``filter_s``), under Ramos's noise when the run has it."""
    from fesmsk.control.build import rothe_zero_of  # noqa: PLC0415
    from fesmsk.control.sensors import IdealSensor, NoisySensor, RotheEncoder  # noqa: PLC0415

    sensor = (RotheEncoder(rothe_zero_of(plant), ts_s=ts_s) if ctrl.sensor == "rothe"
              else IdealSensor(ts_s, ctrl.filter_s))
    if "noise" in disturbances:
        sensor = NoisySensor(sensor, disturbances["noise"], seed=ctrl.seed)
    return sensor


def build_program(ctrl, plant, profile, disturbances: dict):
    """The :class:`~fesmsk.control.stimulation.ClosedLoop` of a :class:`ControllerSpec` on
    ``plant`` (its ``tuned`` gains and windows override the fields)."""
    from fesmsk.control.build import (closed_loop, make_law, plant_channels,  # noqa: PLC0415
                                      ramos2017_preset, rothe_windows, schedule_from_degrees)
    from fesmsk.control.stimulator import Stimulator, channel_set  # noqa: PLC0415

    tuned = ctrl.tuned or {}
    given = {k: v for k, v in (("kp", ctrl.kp), ("ki", ctrl.ki), ("kd", ctrl.kd),
                               ("a_c1_rad_s", ctrl.a_c1_rad_s),
                               ("braking_gain", ctrl.braking_gain)) if v is not None}
    fam = family_preset_for(ctrl, plant)
    if fam is not None:                    # the verified configuration, given gains on top
        tuned = {**fam, "controller": fam.pop("law"), **given,
                 "source": f"{fam.get('source', ctrl.family_preset)} (the verified "
                           f"{ctrl.law} default)"}
    kind = ctrl.kind
    ts = check_range("ts_s", controller_ts(ctrl), 1e-3, 1.0, "s")
    stim = Stimulator(ctrl.max_pulse_width_us, ctrl.us_per_percent, ctrl.frequency_hz)
    sensor = sensor_of(ctrl, plant, ts, disturbances)
    chans = tuple(c for c in channel_set(ctrl.channels) if c in plant_channels(plant))
    if not chans:
        raise InputError("channels", ctrl.channels,
                         f"a set with channels of the plant ({', '.join(plant_channels(plant))})")
    if ctrl.preset is not None:
        if ctrl.hill_climb is not None:
            raise InputError("hill_climb", ctrl.hill_climb, "not with a controller preset "
                             "(give the controller by its law or tuned gains)")
        return ramos2017_preset(ctrl.preset, plant, profile, ts_s=ts, delay_s=ctrl.delay_s,
                                sensor=sensor, stimulator=stim)
    par = {k: v for k, v in (("kp", ctrl.kp), ("ki", ctrl.ki), ("kd", ctrl.kd),
                             ("a_c1_rad_s", ctrl.a_c1_rad_s)) if v is not None}
    par = {**par, **{k: tuned[k] for k in ("kp", "ki", "kd", "a_c1_rad_s", "g_e", "g_de",
                                           "incremental", "output_gain", "fsc_phase", "c2_start")
                     if k in tuned}}
    if kind == "pid":
        par.setdefault("kd", DEFAULT_KD)
    braking = float(tuned["braking_gain"]) if "braking_gain" in tuned else (
        ctrl.braking_gain if ctrl.braking_gain is not None else DEFAULT_BRAKING_GAIN)
    check_range("braking_gain", braking, 0.0, 1.0)
    if kind == "rst":
        from fesmsk.studies.rst_design import rst_law_for_plant  # noqa: PLC0415
        law = rst_law_for_plant(plant, ts_s=ts, **{k: float(tuned[k]) for k in
                                                    ("damping", "rise_time_s") if k in tuned})
    else:
        law = make_law(kind, ts, intensity=float(tuned.get("intensity", ctrl.intensity)),
                       braking=braking > 0, anti_windup=ctrl.anti_windup,
                       source=str(tuned.get("source", "fesmsk tune")) if tuned
                       else "user/Ramos 2017 defaults", **par)
    if "windows_deg" in tuned:
        sched = schedule_from_degrees(tuned["windows_deg"], ctrl.delay_s,
                                      str(tuned.get("source", "fesmsk tune")), channels=chans)
    else:
        sched = rothe_windows(plant, ctrl.delay_s, chans)
    return closed_loop(plant, law, sched, profile, braking_gain=braking,
                       braking_channels=tuned.get("braking_channels"), sensor=sensor,
                       stimulator=stim, supervisor=hill_climber(ctrl, chans))


def build_cycling_run(run):
    """(plant, subject summary, program, options, disturbances) of a :class:`CyclingRun`."""
    from fesmsk.muscles.activation.fatigue import fatigue_model  # noqa: PLC0415
    from fesmsk.plants import compile_plant  # noqa: PLC0415
    from fesmsk.sim import SimulationOptions  # noqa: PLC0415
    from fesmsk.studies.specs import check_disturbances  # noqa: PLC0415
    from fesmsk.units import RPM_TO_RAD_S  # noqa: PLC0415

    dist = check_disturbances(run.disturbances)
    profile = run.reference.build(run.duration_s)
    duration = run.duration_s if run.duration_s is not None else profile.duration_s
    check_range("duration_s", duration, 1e-3, 3600.0, "s")
    subject = run.subject
    if "scale" in dist:
        subject = dataclasses.replace(subject, height_m=dist["scale"])
    plant, subj = build_cycle_plant(subject, run.ergometer, run.muscles)
    base = plant
    spec = plant.spec
    if "km" in dist:                       # plant-only K_m mismatch (the NMPC model keeps it)
        spec = dataclasses.replace(spec, muscles=tuple(
            dataclasses.replace(m, ding=dataclasses.replace(m.ding, km=m.ding.km * dist["km"]))
            for m in spec.muscles))
    if "strength" in dist:                 # plant-only force-scale mismatch
        spec = dataclasses.replace(spec, fes_strength=min(1.0, spec.fes_strength
                                                          * dist["strength"]))
    if dist.get("load"):                   # Ramos 2017 sec. 4.3.2: extra crank damping
        g = spec.geometry
        load = dataclasses.replace(g.load, viscous_Nms_per_rad=g.load.viscous_Nms_per_rad
                                   + dist["load"],
                                   source=f"{g.load.source} + {dist['load']:g} N m s/rad "
                                          "damping (Ramos 2017 load disturbance)")
        spec = dataclasses.replace(spec, geometry=dataclasses.replace(g, load=load))
    if "fatigue" in dist:
        spec = dataclasses.replace(spec, fatigue=fatigue_model(dist["fatigue"]))
    if spec is not plant.spec:
        plant = compile_plant(spec)
    if run.controller.kind == "nmpc":
        program = build_nmpc(run.controller, plant, profile, dist, base, subject,
                             run.ergometer, run.muscles)
    else:
        program = build_program(run.controller, plant, profile, dist)
    w0 = (profile(0.0) if run.initial_cadence_rpm is None
          else run.initial_cadence_rpm * RPM_TO_RAD_S)
    opts = SimulationOptions(duration_s=duration, frequency_hz=run.controller.frequency_hz,
                             initial_qdot=w0, reference_rad_s=profile(0.0),
                             max_step_s=run.max_step_s)
    return plant, subj, program, opts, dist


def geometry_summary(plant) -> dict:
    """The seat, load and inertias of a cycle plant, JSON-ready (also read by fesmsk view)."""
    g = plant.spec.geometry
    return {"seat_x_m": g.seat_x_m, "seat_y_m": g.seat_y_m, "crank_length_m": g.crank_length_m,
            "trunk_rad": g.trunk_rad, "name": g.name, "source": g.source,
            "coulomb_Nm": g.load.coulomb_Nm, "viscous_Nms_per_rad": g.load.viscous_Nms_per_rad,
            "flywheel_reflected_inertia_kgm2":
                g.flywheel.reflected_inertia_kgm2 if g.flywheel else 0.0,
            "vehicle_reflected_inertia_kgm2":
                g.vehicle.reflected_inertia_kgm2(plant.spec.table.total_mass_kg) if g.vehicle
                else 0.0}


@dataclass
class CyclingResult:
    """A simulated :class:`CyclingRun`: the (resolved) spec, plant, program and trajectory."""

    spec: object
    plant: object
    program: object
    trajectory: object
    subject: dict
    disturbances: dict
    uncertainty: dict | None = None          # propagate_cycling's result (draws)

    @property
    def metrics(self) -> dict:
        return self.trajectory.metrics

    def targets(self) -> dict:
        """Per metric window: mean reference and mean cadence (rpm), relative error, and
        ``target_met`` (within :data:`TARGET_TOLERANCE_REL`); a window whose reference is 0
        (or not finite) has no target."""
        import numpy as np  # noqa: PLC0415

        from fesmsk.units import RPM_TO_RAD_S  # noqa: PLC0415
        tr = self.trajectory
        out = []
        for w in tr.metrics["windows"]:
            sel = (tr.t_s >= w["t0_s"]) & (tr.t_s <= w["t1_s"])
            ref = float(np.mean(tr.reference_rad_s[sel])) / RPM_TO_RAD_S if sel.any() else 0.0
            got = float(w["mean_rpm"])
            if not np.isfinite(ref) or ref <= 0.0:
                continue
            err = (got - ref) / ref
            out.append({"t0_s": w["t0_s"], "t1_s": w["t1_s"], "reference_rpm": ref,
                        "mean_rpm": got, "error_rel": err,
                        "target_met": bool(abs(err) <= TARGET_TOLERANCE_REL)})
        return {"tolerance_rel": TARGET_TOLERANCE_REL, "windows": out,
                "target_met": all(x["target_met"] for x in out)}

    def summary(self) -> dict:
        d = self.program.describe()
        c = self.spec.controller
        return {"subject": self.subject, "geometry": geometry_summary(self.plant),
                "controller": d["controller"], "sensor": d["sensor"],
                "stimulator": d["stimulator"], "reference": d["reference"],
                "disturbances": self.disturbances,
                "stimulation": {"frequency_hz": c.frequency_hz,
                                "max_pulse_width_us": c.max_pulse_width_us,
                                "fes_strength": self.plant.spec.fes_strength,
                                "delay_s": c.delay_s,
                                "windows_deg": d["controller"]["windows_deg"],
                                "fatigue": self.disturbances.get("fatigue")},
                "metrics": self.trajectory.metrics,
                "targets": self.targets(),
                **({"nmpc": self.program.solve_statistics()}
                   if hasattr(self.program, "solve_statistics") else {}),
                **({"uncertainty": self.uncertainty["summary"]} if self.uncertainty else {})}

    def write(self, out) -> Path:
        """Write the result's files into folder ``out`` (an output set's temporary folder)."""
        import numpy as np  # noqa: PLC0415

        from fesmsk.io.atomic import write_csv, write_json  # noqa: PLC0415
        from fesmsk.io.opensim import muscle_paths, write_mot, write_sto  # noqa: PLC0415
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.viz.cycling_plots import plot_simulation  # noqa: PLC0415

        out = Path(out)
        traj, plant = self.trajectory, self.plant
        write_csv(out / "trajectory.csv", columns=traj.columns())
        angles = traj.joint_angles_rad
        write_mot(out / "motion.mot", traj.t_s, {"crank": traj.crank_rad, **angles},
                  angular=["crank", *angles], name="fesmsk_simulate")
        write_sto(out / "activations.sto", traj.t_s,
                  dict(zip(muscle_paths(plant.muscles, "/activation"),
                           np.asarray(traj.outputs["activation"]).T)),
                  name="fesmsk_simulate_activations")
        write_json(out / "summary.json", self.summary())
        ctl = getattr(self.program, "controller", None)
        plot_simulation(traj, ctl.layer.schedule if ctl is not None else None,
                        out / "simulation.png", getattr(self.program, "predictions", ()))
        if getattr(getattr(ctl, "law", None), "name", "") == "fuzzy":
            from fesmsk.control.fuzzy import plot_surface  # noqa: PLC0415
            plot_surface(self.program.controller.law, out / "fuzzy_surface.png")
        if self.uncertainty:
            write_uncertainty(self, out)
        write_spec(out / SPEC_FILE, self.spec)
        return out


def write_uncertainty(res, out) -> None:
    """uncertainty_bands.csv (t, cadence 2.5/50/97.5 %, the nominal run), uncertainty_draws.csv
    (one row per draw) and uncertainty.png."""
    import numpy as np  # noqa: PLC0415

    from fesmsk.io.atomic import write_csv  # noqa: PLC0415
    from fesmsk.studies.uncertainty import applied_widths_us, windowed_power  # noqa: PLC0415
    from fesmsk.viz.uncertainty_plots import plot_run_bands  # noqa: PLC0415
    u, tr = res.uncertainty, res.trajectory
    t = u["t_s"]
    if t.size:
        nominal = {"cadence": (u["cadence_band"], "rad_s",
                               np.interp(t, tr.t_s, tr.crank_velocity_rad_s)),
                   "muscle_power": (u["power_band"], "W", windowed_power(tr, t))}
        for m, w in applied_widths_us(tr, t).items():
            if m in u["pulse_width_band_us"]:
                nominal[f"{m}_pulse_width"] = (u["pulse_width_band_us"][m], "us",
                                               np.asarray(w))
        cols = {"t_s": t}
        for k, (b, unit, nom) in nominal.items():
            cols.update({f"{k}_p2_5_{unit}": b[0], f"{k}_p50_{unit}": b[1],
                         f"{k}_p97_5_{unit}": b[2], f"{k}_nominal_{unit}": nom})
        write_csv(out / "uncertainty_bands.csv", columns=cols)
        plot_run_bands(t, u, tr, {k: v[2] for k, v in nominal.items()},
                       res.uncertainty["summary"], out / "uncertainty.png")
    rows = []
    for i, d in enumerate(u["draws"]):
        row = {"draw": i, "error": d["error"], "target_met": d.get("target_met")}
        for j, w in enumerate(d.get("windows", ())):
            for k in ("mean_rpm", "rmse_rad_s", "mean_muscle_power_W"):
                row[f"window{j + 1}_{k}"] = w[k]
        rows.append(row)
    write_csv(out / "uncertainty_draws.csv", rows)


def filled_controller(ctrl, program):
    """``ctrl`` with the values the run actually used written into its unset fields: the
    sample time, the braking gain and, for a PI / PID / oscillator law built from the
    family's verified configuration or the law's defaults, kp, ki (kd, a_c1). Running the
    filled spec builds the same controller (given gains replace the preset's, and they are
    the preset's); a named ``preset`` or ``tuned`` gains stay as they were (they already
    name their values)."""
    if not hasattr(program, "controller"):      # the NMPC: its options are the spec's
        return ctrl
    law = program.controller.law
    fill = {}
    if ctrl.ts_s is None and getattr(law, "ts_s", None) is not None:
        fill["ts_s"] = float(law.ts_s)
    if ctrl.preset is None and ctrl.tuned is None:
        layer = getattr(program.controller, "layer", None)
        if ctrl.braking_gain is None and layer is not None:
            fill["braking_gain"] = float(layer.braking_gain)
        gains = getattr(law, "gains", None)
        if gains is not None and ctrl.kind in ("pi", "pid", "oscillator"):
            for k in ("kp", "ki") + (("kd",) if ctrl.kind == "pid" else ()):
                if getattr(ctrl, k) is None:
                    fill[k] = float(getattr(gains, k))
            if ctrl.kind == "oscillator" and ctrl.a_c1_rad_s is None:
                fill["a_c1_rad_s"] = float(law.a_c1)
    return dataclasses.replace(ctrl, **fill) if fill else ctrl


def run_cycling(run, progress: bool = False, workers=None, scheduler=None) -> CyclingResult:
    """Simulate a :class:`CyclingRun`; the result's spec is resolved: its duration and the
    controller's effective gains, sample time and braking gain filled in
    (:func:`filled_controller`)."""
    from fesmsk.sim import simulate  # noqa: PLC0415
    run = run.resolved()
    plant, subj, program, opts, dist = build_cycling_run(run)
    traj = simulate(plant, program, opts, progress=progress)
    unc = None
    if run.uncertainty_draws:
        from fesmsk.studies.uncertainty import propagate_cycling  # noqa: PLC0415
        unc = propagate_cycling(dataclasses.replace(run, uncertainty_draws=0),
                                run.uncertainty_draws, run.uncertainty_seed, workers,
                                scheduler, progress)
    run = dataclasses.replace(run, controller=filled_controller(run.controller, program))
    return CyclingResult(run, plant, program, traj, subj, dist, unc)
