"""Specs of the tool commands: ``fesmsk muscle simulate | plot | moment-arms``, ``fesmsk data
synth``, ``fesmsk view --html`` and ``fesmsk model import-osim`` (registered with the study
specs: :mod:`fesmsk.studies.specs` imports this module, so ``read_spec`` knows them).

Like every spec they are frozen, checked on construction (an InputError names the field and
its range) and written as ``spec.json`` beside their result; a command whose result is one
file (``--out F.csv``, ``--html F.html``) writes ``F.spec.json`` beside it. ``fesmsk run`` of
any of them writes a folder: the result under its default name and spec.json.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from fesmsk.errors import InputError, check_range
from fesmsk.io.specs import spec_type

__all__ = ["MuscleSimulation", "MusclePlot", "MomentArmTable", "DataSynthesis", "ModelView",
           "OsimImport", "MUSCLE_MODELS"]

MUSCLE_MODELS = ("ding2003", "ding2007", "ding2003-fatigue", "ding2007-fatigue", "riener")


def _subject_ranges(height_m, mass_kg, sex, table, where=""):
    from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG  # noqa: PLC0415
    check_range(f"{where}height_m", height_m, *HEIGHT_RANGE_M, "m")
    check_range(f"{where}mass_kg", mass_kg, *MASS_RANGE_KG, "kg")
    if sex not in ("male", "female"):
        raise InputError(f"{where}sex", sex, "male or female")
    if table not in ("winter", "deleva"):
        raise InputError(f"{where}table", table, "winter or deleva")


@spec_type("muscle-simulation")
@dataclass(frozen=True)
class MuscleSimulation:
    """A FES force response (``fesmsk muscle simulate``): ``model`` driven by a
    constant-frequency train over ``duration_s``; ``pulse_widths_us`` the piecewise-constant
    schedule as (time_s, pulse_width_us) pairs from t = 0 (empty for the frequency-only Ding
    2003 models); ``params`` a parameter YAML (None: the model's file in models/muscles);
    ``muscle`` Riener's Abdulla 2021 Table 1 column; the output sampled every ``sample_s``."""

    model: Literal["ding2003", "ding2007", "ding2003-fatigue", "ding2007-fatigue", "riener"]
    frequency_hz: float
    duration_s: float
    pulse_widths_us: tuple[tuple[float, float], ...] = ()
    params: str | None = None
    muscle: Literal["vasti", "rectus_femoris"] = "vasti"
    sample_s: float = 1e-3

    @property
    def uses_pulse_width(self) -> bool:
        return not self.model.startswith("ding2003")

    def __post_init__(self):
        import numpy as np  # noqa: PLC0415

        from fesmsk.muscles.activation.pulses import PULSE_WIDTH_RANGE_US  # noqa: PLC0415
        check_range("frequency_hz", self.frequency_hz, 1.0, 100.0, "Hz")  # as stimulators
        check_range("sample_s", self.sample_s, 1e-5, 0.1, "s")
        check_range("duration_s", self.duration_s, max(1e-3, self.sample_s), 3600.0,
                    "s (at least one output sample)")
        sched = self.pulse_widths_us
        if sched and not self.uses_pulse_width:
            raise InputError("pulse_widths_us", sched[0][1], f"model {self.model} is "
                             "frequency-only; omit the pulse width")
        if not sched and self.uses_pulse_width:
            raise InputError("pulse_widths_us", None, f"model {self.model} needs "
                             "--pulse-width-us or --pulse-width-file (a pulse width)")
        for i, (t, w) in enumerate(sched):
            check_range(f"pulse_widths_us[{i}].time_s", t, 0.0, None, "s")
            check_range(f"pulse_widths_us[{i}].pulse_width_us", w, *PULSE_WIDTH_RANGE_US, "µs")
        if sched:
            t = np.array([p[0] for p in sched])
            if t[0] != 0.0:
                raise InputError("pulse_widths_us[0].time_s", t[0], "first time must be 0 s")
            if np.any(np.diff(t) <= 0):
                i = int(np.argmax(np.diff(t) <= 0)) + 1
                raise InputError(f"pulse_widths_us[{i}].time_s", float(t[i]),
                                 "must be strictly increasing")
        if self.params is not None:
            from fesmsk._paths import models_dir  # noqa: PLC0415
            if not (Path(self.params).is_file() or (models_dir() / self.params).is_file()):
                raise InputError("params", self.params, "parameter file not found (looked as "
                                 "given and under models/)")

    def run(self, progress: bool = False):
        from fesmsk.studies.muscle_run import run_muscle_simulation  # noqa: PLC0415
        return run_muscle_simulation(self)


@spec_type("muscle-plot")
@dataclass(frozen=True)
class MusclePlot:
    """The muscle-curve figures (``fesmsk muscle plot``): Anderson, De Groote and Riener curves
    and Ding 2003/2007 pulse-train responses; with ``moment_arms`` also the moment arms of
    ``muscle_set`` and its crank torques on this subject's body (default 1.80 m, 75 kg male,
    de Leva)."""

    moment_arms: bool = False
    height_m: float = 1.80
    mass_kg: float = 75.0
    sex: Literal["male", "female"] = "male"
    table: Literal["winter", "deleva"] = "deleva"
    muscle_set: str = "gait10dof18musc"

    def __post_init__(self):
        _subject_ranges(self.height_m, self.mass_kg, self.sex, self.table)

    def run(self, progress: bool = False):
        from fesmsk.studies.muscle_run import run_muscle_plot  # noqa: PLC0415
        return run_muscle_plot(self)


@spec_type("moment-arm-table")
@dataclass(frozen=True)
class MomentArmTable:
    """MTU lengths and hip/knee moment arms of ``muscle_set`` on the subject's scaled body, on
    the hip × knee grid of :mod:`fesmsk.muscles.geometry_table` (``fesmsk muscle
    moment-arms``)."""

    height_m: float
    mass_kg: float
    sex: Literal["male", "female"]
    table: Literal["winter", "deleva"] = "deleva"
    muscle_set: str = "gait10dof18musc"
    side: Literal["r", "l"] = "r"

    def __post_init__(self):
        _subject_ranges(self.height_m, self.mass_kg, self.sex, self.table)

    def run(self, progress: bool = False):
        from fesmsk.studies.muscle_run import run_moment_arms  # noqa: PLC0415
        return run_moment_arms(self)


@spec_type("data-synthesis")
@dataclass(frozen=True)
class DataSynthesis:
    """Virtual subjects measured by the Coelho-Magalhães 2025 protocol (``fesmsk data synth``,
    :func:`fesmsk.ocp.identification.synthetic.synthesize`): ``subjects`` folders S001… in the
    fesmsk-isometric v1 format with a truth.json each, reproducible from ``seed``."""

    subjects: int
    seed: int
    noise_Nm: float = 0.05
    protocol: Literal["coelho2025", "coelho2025+frequency"] = "coelho2025"

    def __post_init__(self):
        check_range("subjects", self.subjects, 1, 10000)
        check_range("seed", self.seed, 0, 2 ** 32 - 1)
        check_range("noise_Nm", self.noise_Nm, 0.0, 10.0, "N·m")

    def run(self, progress: bool = False):
        from fesmsk.studies.data_run import run_synthesis  # noqa: PLC0415
        return run_synthesis(self)


@spec_type("model-view")
@dataclass(frozen=True)
class ModelView:
    """A static meshcat snapshot (``fesmsk view DIR --html F``) of a folder written by ``fesmsk
    model build`` (the model; ``animate``: one revolution or stroke in ``frames`` frames,
    posed at ``crank_angle_rad``) or by ``simulate`` / ``optimise`` (the computed motion,
    muscle paths coloured by activation). ``source`` is the folder as given."""

    source: str
    animate: bool = False
    frames: int = 60
    crank_angle_rad: float = 0.0

    def __post_init__(self):
        check_range("frames", self.frames, 2, 2000)
        check_range("crank_angle_rad", self.crank_angle_rad, -100.0, 100.0, "rad")
        if not str(self.source).strip():
            raise InputError("source", self.source, "a result or model folder")

    def run(self, progress: bool = False):
        from fesmsk.studies.view_run import run_view  # noqa: PLC0415
        return run_view(self)


@spec_type("osim-import")
@dataclass(frozen=True)
class OsimImport:
    """An OpenSim leg model brought in (``fesmsk model import-osim``, planar-leg subset,
    :mod:`fesmsk.io.osim_import`): ``file`` the .osim (as given), ``name`` the muscle set's
    (None: the model's), the body's stature, mass and sex (segment masses and inertias from
    fesmsk's table; the femur and tibia lengths are the model's)."""

    file: str
    name: str | None = None
    height_m: float = 1.80
    mass_kg: float = 75.0
    sex: Literal["male", "female"] = "male"

    def __post_init__(self):
        _subject_ranges(self.height_m, self.mass_kg, self.sex, "deleva")

    def run(self, progress: bool = False):
        from fesmsk.studies.model_run import run_osim_import  # noqa: PLC0415
        return run_osim_import(self)
