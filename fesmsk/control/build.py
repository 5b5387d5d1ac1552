"""Assemble closed-loop stimulation programs for a compiled cycling plant.

- :func:`rothe_windows` — Rothe 2001's windows of the plant's channels, in fesmsk crank
  angles on the plant's own seat (the Rothe zero at maximum right hip flexion).
- :func:`schedule_from_degrees` — a window schedule from {channel: [on, off]} in degrees.
- :func:`closed_loop` — sensor → law on the window layer → stimulator, as a
  :class:`~fesmsk.control.stimulation.ClosedLoop` the simulator runs.
- :func:`ramos2017_preset` — one of Ramos 2017's controllers (models/controllers/
  ramos2017_cycling.yaml: gains, windows, braking) as law + layer.
"""

from __future__ import annotations

import math

from fesmsk.control.fsc import FiniteStateLayer, WindowedController
from fesmsk.control.pid import RAMOS2017_GAINS, PIDGains
from fesmsk.control.sensors import IdealSensor
from fesmsk.control.stimulation import ClosedLoop
from fesmsk.control.stimulator import Stimulator
from fesmsk.control.windows import (ROTHE2001_DELAY_S, StimulationWindow, WindowSchedule,
                                    rothe2001_schedule, rothe_zero_rad)
from fesmsk.errors import InputError, check_choice

__all__ = ["rothe_windows", "rothe_zero_of", "schedule_from_degrees", "closed_loop",
           "ramos2017_presets", "ramos2017_preset", "make_law", "LAWS"]

LAWS = ("open", "pi", "pid", "fuzzy", "oscillator", "rst")


def plant_channels(plant) -> tuple:
    """The plant's base channels in Rothe's order (quadriceps, hamstrings, gluteals)."""
    have = set(plant.channels.values())
    return tuple(c for c in ("quadriceps", "hamstrings", "gluteals") if c in have)


def rothe_zero_of(plant) -> float:
    """The Rothe encoder zero (fesmsk crank angle of maximum right hip flexion) on the plant."""
    L, g = plant.assembled.leg, plant.spec.geometry
    return rothe_zero_rad(L.thigh_m, L.leg_m, g, L.leg_angle0 - L.thigh_angle0)


def rothe_windows(plant, delay_s: float = ROTHE2001_DELAY_S, channels=None) -> WindowSchedule:
    """Rothe 2001 App. C windows of the plant's channels (or ``channels``) on its seat."""
    return rothe2001_schedule(rothe_zero_of(plant), delay_s=delay_s,
                              channels=tuple(channels or plant_channels(plant)))


def schedule_from_degrees(windows_deg: dict, delay_s: float = 0.0, source: str = "user",
                          channels=None) -> WindowSchedule:
    """{channel: [on_deg, off_deg]} (fesmsk angles, right leg) → schedule; ``channels``
    keeps only those (a preset's gluteal window on a plant without gluteals is dropped)."""
    wins = []
    for ch, (on, off) in windows_deg.items():
        if channels is not None and ch not in channels:
            continue
        wins.append(StimulationWindow(ch, math.radians(float(on)) % (2 * math.pi),
                                      math.radians(float(off)) % (2 * math.pi)))
    if not wins:
        raise InputError("windows_deg", sorted(windows_deg), f"none of the channels {channels}")
    return WindowSchedule(tuple(wins), delay_s=delay_s, source=source)


def closed_loop(plant, law, schedule: WindowSchedule, reference, *, braking_gain: float = 0.0,
                braking_channels=None, sensor=None, stimulator: Stimulator | None = None,
                clutch=None, clutch_start_s: float = 0.0, supervisor=None) -> ClosedLoop:
    """The simulator's program: ``sensor`` (default ideal at the law's T_s) → ``law`` on the
    windows (+ braking) → ``stimulator`` (default Rothe's 5 µs/%, 500 µs, 35 Hz); ``clutch``:
    a flywheel-clutch law Measurement → [0, 1] active from ``clutch_start_s``;
    ``supervisor``: an online window optimiser (:class:`~fesmsk.control.fsc.WindowedController`)."""
    chans = tuple(c for c in (braking_channels or ()) if c in schedule.channels) or None
    layer = FiniteStateLayer(schedule, braking_gain, chans)
    return ClosedLoop(plant.muscles, plant.channels, WindowedController(law, layer, supervisor),
                      sensor or IdealSensor(law.ts_s), stimulator or Stimulator(), reference,
                      clutch=clutch, clutch_start_s=clutch_start_s)


def make_law(kind: str, ts_s: float = 0.02, **p):
    """A law by name (:data:`LAWS`) from keyword parameters (kp, ki, kd, intensity, a_c1_rad_s,
    braking; fuzzy: fuzzy_preset, g_e, g_de, incremental, output_gain; rst: model, damping, rise_time_s)."""
    kind = check_choice("controller", kind, LAWS)
    if kind == "open":
        from fesmsk.control.laws import OpenLaw  # noqa: PLC0415
        return OpenLaw(p.get("intensity", 0.6), ts_s)
    default = RAMOS2017_GAINS["qhg-pi"]           # the law's default gains: Table 5.3 QHG-PI
    gains = PIDGains(p.get("kp", default.kp), p.get("ki", default.ki),
                     p.get("kd", 0.0) if kind == "pid" else 0.0, p.get("source", "user"))
    if kind in ("pi", "pid"):
        from fesmsk.control.laws import PIDLaw  # noqa: PLC0415
        return PIDLaw(gains, ts_s, braking=p.get("braking", False),
                      anti_windup=p.get("anti_windup", "clamp"))
    if kind == "oscillator":
        from fesmsk.control.oscillator import RAMOS2017_A_C1, OscillatorPILaw  # noqa: PLC0415
        return OscillatorPILaw(gains, p.get("a_c1_rad_s", RAMOS2017_A_C1), ts_s,
                               braking=p.get("braking", True),
                               c2_start=p.get("c2_start", "zero"),
                               fsc_phase=p.get("fsc_phase", "oscillator"))
    if kind == "fuzzy":
        from fesmsk.control.fuzzy import FuzzyPDLaw  # noqa: PLC0415
        import dataclasses  # noqa: PLC0415
        kw = {k: v for k, v in p.items() if k in ("g_e", "g_de", "incremental")}
        law = FuzzyPDLaw.preset(p.get("fuzzy_preset", "ramos2017"), ts_s=ts_s, **kw)
        if "output_gain" not in p:
            return law
        # the preset's inference (rules, sets) with another output gain (crisp output gain · y)
        pd = dataclasses.replace(law.pd, gain=float(p["output_gain"]))
        return FuzzyPDLaw.preset(p.get("fuzzy_preset", "ramos2017"), ts_s=ts_s, pd=pd, **kw)
    from fesmsk.control.rst import RSTLaw  # noqa: PLC0415
    model = p.get("model")
    if model is None:
        raise InputError("rst model", None, "an identified ARX model (fesmsk.control.arx)")
    from fesmsk.control.rst import design_rst  # noqa: PLC0415
    return RSTLaw(design_rst(model, p.get("damping", 0.9), p.get("rise_time_s", 1.0)))


def ramos2017_presets() -> dict:
    """{name: preset dict} of models/controllers/ramos2017_cycling.yaml (Ramos's printed
    controllers) followed by models/controllers/fesmsk_cycling.yaml (fesmsk's readings and
    ``fesmsk tune`` results on fesmsk's model; names must not collide)."""
    from fesmsk.params import load_yaml  # noqa: PLC0415
    out = dict(load_yaml("controllers/ramos2017_cycling.yaml")["controllers"])
    ours = dict(load_yaml("controllers/fesmsk_cycling.yaml")["controllers"])
    clash = sorted(set(out) & set(ours))
    if clash:
        raise InputError("models/controllers/fesmsk_cycling.yaml", clash,
                         "names not used by ramos2017_cycling.yaml")
    return {**out, **ours}


def ramos2017_preset(name: str, plant, reference, *, ts_s: float = 0.02,
                     delay_s: float = 0.0, sensor=None, stimulator=None) -> ClosedLoop:
    """A Ramos 2017 controller on ``plant`` (its windows as printed, fesmsk angles; optional
    delay compensation ``delay_s``, 0 as Ramos's OpenSim excitations have no FES delay)."""
    presets = ramos2017_presets()
    p = presets.get(name)
    if p is None:
        raise InputError("preset", name, f"one of {', '.join(presets)}")
    chans = plant_channels(plant)
    sched = schedule_from_degrees(p["windows_deg"], delay_s, f"Ramos 2017 {p['source']}",
                                  channels=chans)
    braking = float(p.get("braking_gain", 0.0))
    kw = {k: p[k] for k in ("kp", "ki", "kd", "a_c1_rad_s", "g_e", "g_de", "incremental",
                            "output_gain", "fsc_phase", "c2_start") if k in p}
    law = make_law(p["law"], ts_s, braking=braking > 0, source=f"Ramos 2017 {p['source']}",
                   **kw)
    return closed_loop(plant, law, sched, reference, braking_gain=braking,
                       braking_channels=p.get("braking_channels"), sensor=sensor,
                       stimulator=stimulator)
