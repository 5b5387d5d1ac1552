"""Run specs: every study as frozen, versioned, JSON-serialisable data (docs/architecture.md).

A spec describes a study completely; ``spec.run()`` computes it in this process and returns a
result whose ``write(dir)`` writes the tables, figures and ``spec.json``; the codec is
:mod:`fesmsk.io.specs`. A variant is ``dataclasses.replace(spec, field=value)`` (a GA candidate,
an uncertainty draw, a population member) or an edited field of a spec.json run by
``fesmsk run``. Each default lives here, once, on its field; the command line fills only the
fields the user gave.

The building blocks:

* :class:`SubjectSpec` - anthropometry (height, mass, sex, table) or an
  :class:`IdentifiedSubject` (the params.json of ``fesmsk identify``, embedded, so a spec does
  not depend on a file that may change);
* :class:`CycleSpec` - the cycle ergometer and plant model (preset or Rothe's standard seat,
  seat/load overrides, flywheel, vehicle, passive joints, FES strength);
* :class:`ControllerSpec` - the closed-loop law, gains, windows, channels, sensor, stimulator;
* :class:`ReferenceSpec` - the cadence reference profile.

Top-level specs (registered with :func:`fesmsk.io.specs.spec_type`): :class:`CyclingRun`
(``fesmsk simulate``), :class:`PredictiveStudy` (``fesmsk optimise``), :class:`RowingRun`
(``fesmsk simulate --ergometer rowing``), :class:`StrokeStudy` (``fesmsk optimise
--ergometer rowing``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Literal

from fesmsk.errors import InputError, check_range
from fesmsk.io.specs import spec_type

__all__ = ["FAMILY_PRESETS", "SubjectSpec", "IdentifiedSubject", "IdentifiedMuscle",
           "CycleSpec", "ControllerSpec", "ReferenceSpec", "CyclingRun", "PredictiveStudy",
           "RowingSpec", "RowingControllerSpec", "RowingRun", "StrokeStudy", "TuningStudy",
           "SeatStudy", "DesignStudy", "IdentificationJob", "ModelBuild", "MuscleSimulation",
           "MusclePlot", "MomentArmTable", "DataSynthesis", "ModelView", "OsimImport",
           "CONTROLLER_LAWS",
           "ROWING_LAWS", "DISTURBANCE_KINDS"]

CONTROLLER_LAWS = ("open", "pi", "pid", "fuzzy", "oscillator", "rst", "nmpc")
#: keys of a tuned controller mapping (a ``fesmsk tune`` best.yaml, a preset's entries)
TUNED_KEYS = ("controller", "kp", "ki", "kd", "a_c1_rad_s", "g_e", "g_de", "incremental",
              "output_gain", "fsc_phase", "c2_start", "braking_gain", "braking_channels",
              "windows_deg", "intensity", "damping", "rise_time_s", "source", "fitness_rad",
              "command")
#: the verified configuration of each law family (models/controllers/): what a run that names
#: only the law gets (``ControllerSpec.base = "verified"``). Measured on Ramos 2017's protocol
#: (1.80 m / 75 kg, RMSE in the 200 and 300 deg/s windows, docs/control.md):
#: pi on Rothe's windows 0.153 / 0.093 -> qhg-pi 0.068 / 0.062; fuzzy 0.290 / 0.339 ->
#: qhg-fuzzy-pi 0.061 / 0.066; oscillator 1.76 / 5.11 -> qhg-pi-osc-crank 0.072 / 0.402;
#: pid on Rothe's windows 0.089 / 0.071 is better than Ramos's qhg-pid (0.036 / 0.238): none
FAMILY_PRESETS = {"pi": "qhg-pi", "fuzzy": "qhg-fuzzy-pi", "oscillator": "qhg-pi-osc-crank"}
#: disturbance kind -> default value (Ramos 2017 sec. 4.3)
DISTURBANCE_KINDS = {"noise": 5.0, "load": 3.0, "fatigue": "ramos2017", "scale": 1.70, "km": 1.3,
                     "strength": 0.7}


#: accepted ranges of the cycle seat fields (SI; the geometry's own feasibility check follows);
#: the command line's seat flags use the same table
SEAT_RANGES = {"seat_x_m": (0.0, 2.0, "m"), "seat_y_m": (-1.0, 2.0, "m"),
               "crank_length_m": (0.05, 0.4, "m"), "trunk_rad": (0.0, 3.1416, "rad")}


#: numeric keys of a tuned controller and their ranges (those of the flags and the GA space)
TUNED_NUMBERS = {"kp": (0.0, 100.0), "ki": (0.0, 100.0), "kd": (0.0, 100.0),
                 "a_c1_rad_s": (0.0, 100.0), "g_e": (0.0, 1e3), "g_de": (0.0, 1e3),
                 "output_gain": (0.0, 10.0), "braking_gain": (0.0, 1.0),
                 "intensity": (0.0, 1.0), "damping": (0.05, 10.0),
                 "rise_time_s": (0.1, 100.0), "fitness_rad": (0.0, None)}


def check_tuned(tuned, field: str = "tuned") -> None:
    """A tuned controller mapping (a ``fesmsk tune`` best.yaml): known keys, numbers finite
    and in range, windows ``{channel: [on_deg, off_deg]}``, braking channels by name
    (InputError naming ``field.key``)."""
    if not isinstance(tuned, dict):
        raise InputError(field, tuned, "must be a mapping")
    unknown = sorted(set(map(str, tuned)) - set(TUNED_KEYS))
    if unknown:
        raise InputError(field, unknown[0], f"unknown key (keys of a fesmsk tune best.yaml: "
                         f"{', '.join(TUNED_KEYS)})")
    for k, (lo, hi) in TUNED_NUMBERS.items():
        if k in tuned:
            v = tuned[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(f"{field}.{k}", v, "must be a number")
            check_range(f"{field}.{k}", v, lo, hi)
    if "controller" in tuned and tuned["controller"] not in CONTROLLER_LAWS:
        raise InputError(f"{field}.controller", tuned["controller"],
                         f"one of {', '.join(CONTROLLER_LAWS)}")
    if "incremental" in tuned and not isinstance(tuned["incremental"], bool):
        raise InputError(f"{field}.incremental", tuned["incremental"], "must be true or false")
    if "fsc_phase" in tuned and tuned["fsc_phase"] not in ("oscillator", "crank"):
        raise InputError(f"{field}.fsc_phase", tuned["fsc_phase"], "oscillator or crank")
    if "c2_start" in tuned and tuned["c2_start"] not in ("zero", "measured"):
        raise InputError(f"{field}.c2_start", tuned["c2_start"], "zero or measured")
    for k in ("source", "command"):
        if k in tuned and not isinstance(tuned[k], str):
            raise InputError(f"{field}.{k}", tuned[k], "must be text")
    from fesmsk.muscles.channels import channel_map  # noqa: PLC0415
    chans = tuple(channel_map()["channels"])
    if "windows_deg" in tuned:
        w = tuned["windows_deg"]
        if not isinstance(w, dict) or not w:
            raise InputError(f"{field}.windows_deg", w, "must map channels to [on_deg, off_deg]")
        for ch, edges in w.items():
            if ch not in chans:
                raise InputError(f"{field}.windows_deg", ch, f"a channel: {', '.join(chans)}")
            if not isinstance(edges, (list, tuple)) or len(edges) != 2 or any(
                    isinstance(e, bool) or not isinstance(e, (int, float)) for e in edges):
                raise InputError(f"{field}.windows_deg.{ch}", edges, "must be [on_deg, off_deg]")
            for e in edges:
                check_range(f"{field}.windows_deg.{ch}", e, -720.0, 720.0, "deg")
    if "braking_channels" in tuned:
        b = tuned["braking_channels"]
        if not isinstance(b, (list, tuple)) or any(c not in chans for c in b):
            raise InputError(f"{field}.braking_channels", b, f"a list of {', '.join(chans)}")


def _opt_range(name, value, lo, hi, unit=""):
    if value is not None:
        check_range(name, value, lo, hi, unit)


# the typed params.json lives with its one reader (plants/ may not import studies/)
from fesmsk.plants.identified import IdentifiedMuscle, IdentifiedSubject  # noqa: E402,F401


@dataclass(frozen=True)
class SubjectSpec:
    """A person: anthropometry (measured ``segment_lengths_m`` replace the table's: thigh,
    shank, foot, trunk, ankle_height), or an identified subject whose own body is used for any
    of height, mass and sex not given."""

    height_m: float | None = None
    mass_kg: float | None = None
    sex: Literal["male", "female"] | None = None
    table: Literal["winter", "deleva"] = "deleva"
    identified: IdentifiedSubject | None = None
    segment_lengths_m: dict[str, float] = field(default_factory=dict)
    name: str = "subject"

    def __post_init__(self):
        from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG  # noqa: PLC0415
        _opt_range("height_m", self.height_m, *HEIGHT_RANGE_M, "m")
        for k, v in self.segment_lengths_m.items():
            check_range(f"segment_lengths_m.{k}", v, 0.01, 1.5, "m")
        _opt_range("mass_kg", self.mass_kg, *MASS_RANGE_KG, "kg")
        if self.identified is None:
            missing = [n for n in ("height_m", "mass_kg", "sex") if getattr(self, n) is None]
            if missing:
                raise InputError(", ".join(missing), None, "required without an identified "
                                 "subject (give the subject, or an identification result)")

    def resolve(self):
        """(:class:`~fesmsk.anthropometry.Subject`, :class:`IdentifiedSubject` or None)."""
        from fesmsk.anthropometry import Subject  # noqa: PLC0415
        if self.identified is None:
            return Subject(height_m=self.height_m, mass_kg=self.mass_kg, sex=self.sex,
                           table=self.table, segment_lengths_m=dict(self.segment_lengths_m),
                           name=self.name), None
        ident = self.identified
        subj, _ = ident.body()
        over = {k: v for k, v in (("height_m", self.height_m), ("mass_kg", self.mass_kg),
                                  ("sex", self.sex)) if v is not None}
        if over:
            subj = Subject(**{"height_m": subj.height_m, "mass_kg": subj.mass_kg,
                              "sex": subj.sex, "table": self.table, "name": subj.name,
                              "segment_lengths_m": subj.segment_lengths_m, **over})
        return subj, ident


@dataclass(frozen=True)
class CycleSpec:
    """The cycle ergometer and the plant model (fesmsk.ergometers.seats.default_cycle_geometry:
    a shipped ``preset`` or Rothe 2001's standard seat, then each given override)."""

    preset: str | None = None
    seat_x_m: float | None = None
    seat_y_m: float | None = None
    crank_length_m: float | None = None
    trunk_rad: float | None = None
    coulomb_Nm: float | None = None
    viscous_Nms_per_rad: float | None = None
    flywheel: bool = True
    vehicle: Literal["none", "trainer", "road"] = "trainer"
    passive: Literal["silder2007", "riener1999", "hill", "none"] = "silder2007"
    fes_strength: float | None = None

    def __post_init__(self):
        for n, (lo, hi, unit) in SEAT_RANGES.items():
            _opt_range(n, getattr(self, n), lo, hi, unit)
        _opt_range("coulomb_Nm", self.coulomb_Nm, 0.0, 50.0, "N·m")
        _opt_range("viscous_Nms_per_rad", self.viscous_Nms_per_rad, 0.0, 100.0, "N·m·s/rad")
        if self.fes_strength is not None and not 0.0 < self.fes_strength <= 1.0:
            raise InputError("fes_strength", self.fes_strength, "must be in (0, 1]")


@dataclass(frozen=True)
class ReferenceSpec:
    """The cadence reference: constant (``cadence_rpm``), Ramos 2017's 30 s protocol or Rothe
    2001's 80 s staircase; ``ramp_s`` between levels (Ramos eq. 4.1; 0 = steps)."""

    profile: Literal["constant", "ramos2017", "rothe2001-staircase"] = "constant"
    cadence_rpm: float | None = None
    ramp_s: float = 0.0

    def __post_init__(self):
        _opt_range("cadence_rpm", self.cadence_rpm, 0.0, 200.0, "rpm")
        check_range("ramp_s", self.ramp_s, 0.0, 60.0, "s")
        if self.profile == "constant" and self.cadence_rpm is None:
            raise InputError("reference.cadence_rpm", None, "needed with the constant profile")

    def build(self, duration_s: float | None):
        from fesmsk.control.profiles import reference_profile  # noqa: PLC0415
        if self.profile == "constant" and duration_s is None:
            raise InputError("duration_s", None, "needed with the constant reference profile")
        return reference_profile(self.profile, self.cadence_rpm, duration_s, self.ramp_s)


@dataclass(frozen=True)
class ControllerSpec:
    """A closed-loop cadence controller on stimulation windows (docs/control.md).

    ``law`` alone gives the family's verified configuration (``base="verified"``,
    :data:`FAMILY_PRESETS`: pi = Ramos's QHG-PI gains, windows and braking; fuzzy =
    qhg-fuzzy-pi; oscillator = qhg-pi-osc-crank; pid, open, rst on Rothe 2001's windows; a
    plant without the presets' gluteal channel, e.g. an identified subject, also runs on
    Rothe's windows for its own geometry), with any gain given here (kp, ki, kd, a_c1_rad_s, braking_gain) replacing the preset's;
    ``base="rothe-windows"``: the law's default gains (QHG-PI kp 0.35, ki 0.31; pid kd 0.07)
    on Rothe 2001's windows for ``delay_s`` (fesmsk's earlier default, weaker on Ramos's
    protocol). A named ``preset`` (models/controllers: its law, gains, windows and braking)
    overrides ``law``; ``tuned`` (the content of a ``fesmsk tune`` best.yaml: gains and
    windows) replaces the fields. ``ts_s`` None: 0.1 s with Rothe's sensor or RST, else 0.02 s.
    ``braking_gain`` None: 0.59 (QHG-PI). Windows: Rothe 2001's for ``delay_s``, left = right
    + 180°. Stimulator: ``frequency_hz``, ``max_pulse_width_us``, ``us_per_percent``.
    ``law="nmpc"`` (:mod:`fesmsk.control.nmpc`): receding horizon ``horizon_s``, ``nmpc_mode``
    rti (one SQP iteration per pulse) or full; ``nmpc_preset`` its weighting (None: quad-sparing
    on a plant with quadriceps, hamstrings and gluteals, else tracking); ``model`` the identified subject the controller
    predicts with (None: the simulated subject without the run's disturbances);
    ``nmpc_preview`` reads the reference ahead over the horizon (False: holds its current
    value, as the seed controllers see it); windows and gains do not apply; it samples at
    every pulse, and ``ts_s`` is only the sample time of Rothe's sensor (``sensor="rothe"``,
    default 0.1 s), whose angle its observer reads at that rate."""

    law: Literal["open", "pi", "pid", "fuzzy", "oscillator", "rst", "nmpc"] = "pi"
    base: Literal["verified", "rothe-windows"] = "verified"
    preset: str | None = None
    tuned: dict[str, Any] | None = None
    kp: float | None = None
    ki: float | None = None
    kd: float | None = None
    a_c1_rad_s: float | None = None
    intensity: float = 0.6
    braking_gain: float | None = None
    anti_windup: Literal["clamp", "back-calculation"] = "clamp"
    ts_s: float | None = None
    channels: str = "QHG"
    delay_s: float = 0.2
    frequency_hz: float = 35.0
    max_pulse_width_us: float = 500.0
    us_per_percent: float = 5.0
    hill_climb: str | None = None
    hill_climb_step_deg: float = 2.0
    sensor: Literal["ideal", "rothe"] = "ideal"
    filter_s: float = 0.0
    seed: int = 0
    horizon_s: float = 0.5
    nmpc_mode: Literal["rti", "full"] = "rti"
    nmpc_preset: Literal["quad-sparing", "tracking"] | None = None
    nmpc_preview: bool = True
    model: IdentifiedSubject | None = None

    def __post_init__(self):
        check_range("horizon_s", self.horizon_s, 0.02, 5.0, "s")
        if not isinstance(self.nmpc_preview, bool):
            raise InputError("nmpc_preview", self.nmpc_preview, "true or false")
        if self.nmpc_mode not in ("rti", "full"):
            raise InputError("nmpc_mode", self.nmpc_mode, "rti or full")
        if self.nmpc_preset not in (None, "quad-sparing", "tracking"):
            raise InputError("nmpc_preset", self.nmpc_preset, "quad-sparing or tracking")
        for n in ("kp", "ki", "kd"):
            _opt_range(n, getattr(self, n), 0.0, 100.0)
        _opt_range("a_c1_rad_s", self.a_c1_rad_s, 0.0, 100.0, "rad/s")
        check_range("intensity", self.intensity, 0.0, 1.0)
        _opt_range("braking_gain", self.braking_gain, 0.0, 10.0)
        _opt_range("ts_s", self.ts_s, 1e-3, 1.0, "s")
        check_range("delay_s", self.delay_s, 0.0, 1.0, "s")
        check_range("frequency_hz", self.frequency_hz, 1.0, 100.0, "Hz")
        check_range("max_pulse_width_us", self.max_pulse_width_us, 20.0, 1200.0, "µs")
        check_range("us_per_percent", self.us_per_percent, 0.01, 100.0, "µs/%")
        check_range("hill_climb_step_deg", self.hill_climb_step_deg, 0.0, 90.0, "deg")
        check_range("filter_s", self.filter_s, 0.0, 10.0, "s")
        check_range("seed", self.seed, 0, 2 ** 32 - 1)
        if self.tuned is not None:
            check_tuned(self.tuned)
        if self.tuned is not None and self.tuned.get("controller", self.law) not in \
                CONTROLLER_LAWS:
            raise InputError("tuned.controller", self.tuned.get("controller"),
                             f"one of {', '.join(CONTROLLER_LAWS)}")

    @property
    def kind(self) -> str:
        """The law that runs (a tuned file's controller wins)."""
        return (self.tuned or {}).get("controller", self.law)

    @property
    def family_preset(self) -> str | None:
        """The verified preset this spec starts from (None: a preset, tuned gains, the
        rothe-windows base, or a law without one)."""
        if self.preset is not None or self.tuned is not None or self.base != "verified":
            return None
        return FAMILY_PRESETS.get(self.law)


def _check_uncertainty(spec) -> None:
    """The ``uncertainty_draws`` / ``uncertainty_seed`` (and ``robust_draws``) fields of a
    study spec."""
    check_range("uncertainty_draws", spec.uncertainty_draws, 0, 100000)
    check_range("uncertainty_seed", spec.uncertainty_seed, 0, 2 ** 32 - 1)
    check_range("robust_draws", getattr(spec, "robust_draws", 0), 0, 200)
    subject = getattr(spec, "subject", None)
    identified = subject.identified if subject is not None else spec.identified
    for name in ("uncertainty_draws", "robust_draws"):
        if getattr(spec, name, 0) and identified is None:
            raise InputError(name, getattr(spec, name), "0 without an identified subject "
                             "(the draws come from its params.json covariance)")


def check_disturbances(items, field: str = "disturbances") -> dict:
    """{'noise': deg, 'load': N m s/rad, 'fatigue': model, 'scale': m, 'km': factor} of
    ``KIND[=VALUE]`` items (Ramos 2017 sec. 4.3; ``km``: every muscle's Ding K_m in the plant
    multiplied by VALUE, ``strength``: the plant's FES strength (the force scale a(θ) of every
    muscle) multiplied by VALUE — model mismatches for the NMPC, whose model keeps the
    nominal values; InputError naming the item and the allowed values)."""
    out: dict = {}
    for it in items:
        kind, _, val = str(it).partition("=")
        kind = kind.strip().lower()
        if kind not in DISTURBANCE_KINDS:
            raise InputError(field, it, f"KIND[=VALUE] with KIND one of "
                             f"{', '.join(DISTURBANCE_KINDS)}")
        if kind == "fatigue":
            from fesmsk.muscles.activation.fatigue import FATIGUE_MODELS  # noqa: PLC0415
            v = val or DISTURBANCE_KINDS[kind]
            if v not in FATIGUE_MODELS:
                raise InputError(f"{field} fatigue", v, f"one of {', '.join(FATIGUE_MODELS)}")
        else:
            try:
                v = float(val) if val else float(DISTURBANCE_KINDS[kind])
            except ValueError:
                raise InputError(f"{field} {kind}", val, "a number") from None
        out[kind] = v
    if "noise" in out:
        check_range(f"{field} noise", out["noise"], 0.0, 90.0, "deg")
    if "load" in out:
        check_range(f"{field} load", out["load"], 0.0, 50.0, "N m s/rad")
    if "scale" in out:
        check_range(f"{field} scale", out["scale"], 1.0, 2.3, "m")
    for k in ("km", "strength"):
        if k in out:
            check_range(f"{field} {k}", out[k], 0.2, 5.0)
    return out


@spec_type("cycling-run")
@dataclass(frozen=True)
class CyclingRun:
    """A closed-loop FES-cycling simulation (``fesmsk simulate``): subject on a cycle plant,
    a controller, a reference profile, Ramos 2017 disturbances (``noise[=deg]``,
    ``load[=N m s/rad]``, ``fatigue[=model]``, ``scale[=m]``) and integration options.

    ``duration_s`` None: the reference profile's; ``initial_cadence_rpm`` None: the first
    reference level (a rolling start as with Rothe 2001's start-up motor).
    ``uncertainty_draws`` N > 0 (an identified subject): also run N draws of the subject from
    its params.json covariance (``uncertainty_seed``; :mod:`fesmsk.studies.uncertainty`)."""

    subject: SubjectSpec
    reference: ReferenceSpec = field(default_factory=lambda: ReferenceSpec(profile="ramos2017"))
    ergometer: CycleSpec = field(default_factory=CycleSpec)
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    disturbances: tuple[str, ...] = ()
    duration_s: float | None = None
    initial_cadence_rpm: float | None = None
    max_step_s: float = 5e-4
    muscles: tuple[str, ...] = tuple(f"{m}_{s}" for s in ("r", "l") for m in (
        "rect_fem", "vasti", "hamstrings", "bifemsh", "glut_max"))
    uncertainty_draws: int = 0
    uncertainty_seed: int = 0

    def __post_init__(self):
        check_disturbances(self.disturbances)
        _check_uncertainty(self)
        _opt_range("duration_s", self.duration_s, 1e-3, 3600.0, "s")
        _opt_range("initial_cadence_rpm", self.initial_cadence_rpm, -200.0, 200.0, "rpm")
        check_range("max_step_s", self.max_step_s, 1e-6, 5e-3, "s")
        if not self.muscles:
            raise InputError("muscles", self.muscles, "at least one muscle")

    def resolved(self) -> "CyclingRun":
        """The same run with the duration filled in from the reference profile."""
        if self.duration_s is not None:
            return self
        return dataclasses.replace(self, duration_s=float(self.reference.build(None)
                                                          .duration_s))

    def build(self):
        """(plant, subject summary, program, options, disturbances) - the parts of the run."""
        from fesmsk.studies.cycling_run import build_cycling_run  # noqa: PLC0415
        return build_cycling_run(self)

    def run(self, progress: bool = False, workers=None, scheduler=None):
        """Simulate (and its ``uncertainty_draws`` on ``workers`` / a Dask ``scheduler``); the
        :class:`~fesmsk.studies.cycling_run.CyclingResult`."""
        from fesmsk.studies.cycling_run import run_cycling  # noqa: PLC0415
        return run_cycling(self, progress=progress, workers=workers, scheduler=scheduler)


def _coelho_muscles():
    from fesmsk.plants.spec import COELHO_MUSCLES  # noqa: PLC0415
    return tuple(COELHO_MUSCLES)


@spec_type("predictive-study")
@dataclass(frozen=True)
class PredictiveStudy:
    """The optimal FES-cycling stimulation pattern (``fesmsk optimise``, Coelho 2025 eq. 7):
    pulse widths per pulse and muscle over ``duration_s`` minimising cadence error, effort and
    co-activation (+ ``power_weight`` x the power error) on the subject's cycle plant.

    ``periodic``: ``full`` (crank + 2π) or ``half`` (+ π with left/right swap), else a rolling
    start at ``initial_cadence_rad_s`` (None: the target). ``mode``: ``auto`` = one NLP up to
    10 s, a receding horizon of 1 s windows beyond or when the direct solve fails.
    ``codegen``: the interval derivatives as compiled C (:mod:`fesmsk.codegen`; ``auto``:
    compiled and cached on disk when a C compiler is found, else CasADi's VM)."""

    subject: SubjectSpec
    duration_s: float
    ergometer: CycleSpec = field(default_factory=CycleSpec)
    cadence_rad_s: float = 4.4
    power_W: float = 20.0
    power_weight: float = 0.0
    frequency_hz: float = 35.0
    initial_cadence_rad_s: float | None = None
    periodic: Literal["full", "half"] | None = None
    method: Literal["collocation", "shooting"] = "collocation"
    mode: Literal["auto", "direct", "receding"] = "auto"
    max_iter: int = 1000
    muscles: tuple[str, ...] = field(default_factory=_coelho_muscles)
    codegen: Literal["off", "on", "cached", "auto"] = "auto"
    uncertainty_draws: int = 0
    uncertainty_seed: int = 0
    robust_draws: int = 0
    #: also the delta-method band of the optimal pattern (:mod:`fesmsk.studies.linearised`)
    uncertainty_linearised: bool = False

    def __post_init__(self):
        _check_uncertainty(self)
        if self.uncertainty_linearised and self.subject.identified is None:
            raise InputError("uncertainty_linearised", True, "needs an identified subject "
                             "(its params.json covariance)")
        if not 0.0 < self.duration_s <= 600.0:
            raise InputError("duration_s", self.duration_s, "must be in (0, 600] s")
        check_range("cadence_rad_s", self.cadence_rad_s, 0.0, 30.0, "rad/s")
        check_range("power_W", self.power_W, 0.0, 2000.0, "W")
        check_range("power_weight", self.power_weight, 0.0, 1e6)
        check_range("frequency_hz", self.frequency_hz, 1.0, 100.0, "Hz")
        _opt_range("initial_cadence_rad_s", self.initial_cadence_rad_s, -30.0, 30.0, "rad/s")
        check_range("max_iter", self.max_iter, 1, 100000)
        if not self.muscles:
            raise InputError("muscles", self.muscles, "at least one muscle")

    def run(self, progress: bool = False, workers=None, scheduler=None):
        """Solve; the :class:`~fesmsk.studies.predictive.PredictiveStudyResult` (a failed
        solve raises :class:`~fesmsk.errors.SolverError` with IPOPT's status); with
        ``uncertainty_draws`` the pattern is also replayed on draws of the identified subject
        (:func:`fesmsk.studies.uncertainty.propagate_pattern`); ``robust_draws`` K > 0 also
        optimises one pattern over K drawn subjects (:mod:`fesmsk.studies.robust`)."""
        from fesmsk.studies.predictive import run_predictive_study  # noqa: PLC0415
        res = run_predictive_study(self, progress=progress)
        if self.uncertainty_linearised:
            from fesmsk.studies.linearised import linearised_pattern  # noqa: PLC0415
            from fesmsk.studies.uncertainty import pattern_of  # noqa: PLC0415
            res.linearised = linearised_pattern(self, pattern_of(res))
        if self.robust_draws:
            from fesmsk.studies.robust import ROBUST_SEED_OFFSET, robust_pattern  # noqa: PLC0415
            res.robust = robust_pattern(self, res, self.robust_draws,
                                        self.uncertainty_seed + ROBUST_SEED_OFFSET, progress)
        if self.uncertainty_draws:
            from fesmsk.studies.uncertainty import propagate_pattern  # noqa: PLC0415
            res.uncertainty = propagate_pattern(self, res, self.uncertainty_draws,
                                                self.uncertainty_seed, workers, scheduler,
                                                progress)
            if self.robust_draws:
                ru = propagate_pattern(self, res, self.uncertainty_draws,
                                       self.uncertainty_seed, workers, scheduler, progress,
                                       pattern=res.robust["pattern"])
                res.robust["summary"]["fresh_draws"] = {
                    "draws": self.uncertainty_draws, "seed": self.uncertainty_seed,
                    "probability_target_met_nominal":
                        res.uncertainty["summary"]["probability_target_met"],
                    "probability_target_met_robust": ru["summary"]["probability_target_met"],
                    "mean_cadence_rad_s_robust": ru["summary"]["metrics"]["mean_cadence_rad_s"]}
        return res


@dataclass(frozen=True)
class RowingSpec:
    """The rowing ergometer and plant model (Ramos 2017 ch. 6; docs/rowing.md): a shipped
    ``preset``, FES strength (fraction of F_max at the largest pulse), passive joints, Ramos
    2017 first-order fatigue (eq. 4.2-4.3) and ``fit_stretcher`` (the foot stretcher moved so
    that the catch is at Ramos's 113.461° knee flexion)."""

    preset: str = "ramos2017_rowing"
    fes_strength: float = 1.0
    passive: Literal["silder2007", "riener1999", "hill", "none"] = "silder2007"
    fatigue: bool = False
    fit_stretcher: bool = False

    def __post_init__(self):
        if not 0.0 < self.fes_strength <= 1.0:
            raise InputError("fes_strength", self.fes_strength, "must be in (0, 1]")


ROWING_LAWS = ("constant", "pd", "fuzzy", "attractor", "nmpc")


@dataclass(frozen=True)
class RowingControllerSpec:
    """An FES-rowing controller (Ramos 2017 ch. 6) on the Catch -> Drive -> Handle Pull ->
    Recovery state machine: ``constant`` activation, ``pd`` (Davoodi & Andrews 2003),
    per-phase ``fuzzy``, or ``attractor`` dynamics.

    The attractor family's default is the variant verified on fesmsk's plant: ``att_osc``
    with the gains re-tuned by GA on it (``attractor_gains`` None = ``fesmsk`` for the
    re-tuned variants att and att_osc, else ``ramos2017``; att_osc re-tuned rows 24.0
    strokes/min without a stall, docs/rowing.md); Ramos's printed Table 6.3 is the named
    preset ``attractor_gains="ramos2017"`` (on fesmsk's plant ATT rows 13.4 strokes/min and
    ATT+OSC stalls). ``stroke_rate_spm``: constant/pd pacing, or the attractor's Hopf frequency,
    or the NMPC's target rate (None: 24 strokes/min).

    ``law="nmpc"`` (:mod:`fesmsk.control.nmpc.rowing`): model-predictive stimulation tracking
    the periodic stroke OCP's optimum at ``stroke_rate_spm``, receding horizon ``horizon_s``,
    ``nmpc_mode`` rti (one SQP iteration per pulse) or full; the arm pull as the other laws'."""

    law: Literal["constant", "pd", "fuzzy", "attractor", "nmpc"] = "constant"
    activation: float = 0.5
    stroke_rate_spm: float | None = None
    attractor_variant: Literal["att", "att_amp", "att_osc", "att_osc_amp"] = "att_osc"
    attractor_gains: Literal["ramos2017", "fesmsk"] | None = None
    arm_peak_force_N: float = 150.0
    arm_pull_s: float = 0.6
    horizon_s: float = 0.5
    nmpc_mode: Literal["rti", "full"] = "rti"

    def __post_init__(self):
        check_range("activation", self.activation, 0.0, 1.0)
        _opt_range("stroke_rate_spm", self.stroke_rate_spm, 1.0, 60.0, "strokes/min")
        check_range("arm_peak_force_N", self.arm_peak_force_N, 0.0, 2000.0, "N")
        check_range("arm_pull_s", self.arm_pull_s, 0.05, 10.0, "s")
        check_range("horizon_s", self.horizon_s, 0.02, 5.0, "s")
        if self.nmpc_mode not in ("rti", "full"):
            raise InputError("nmpc_mode", self.nmpc_mode, "rti or full")
        if self.law == "nmpc":          # the stroke OCP's range (its reference)
            _opt_range("stroke_rate_spm", self.stroke_rate_spm, 5.0, 40.0, "strokes/min")


@spec_type("rowing-run")
@dataclass(frozen=True)
class RowingRun:
    """A closed-loop FES-rowing simulation (``fesmsk simulate --ergometer rowing``)."""

    subject: SubjectSpec
    ergometer: RowingSpec = field(default_factory=RowingSpec)
    controller: RowingControllerSpec = field(default_factory=RowingControllerSpec)
    duration_s: float = 10.0
    max_step_s: float = 5e-4
    #: N > 0 (an identified subject): also run N draws of the subject from its params.json
    #: covariance (:func:`fesmsk.studies.uncertainty.propagate_rowing`)
    uncertainty_draws: int = 0
    uncertainty_seed: int = 0

    def __post_init__(self):
        check_range("duration_s", self.duration_s, 0.1, 3600.0, "s")
        check_range("max_step_s", self.max_step_s, 1e-6, 5e-3, "s")
        _check_uncertainty(self)

    def run(self, progress: bool = False, workers=None, scheduler=None):
        """Simulate (and its ``uncertainty_draws`` on ``workers`` / a Dask ``scheduler``)."""
        from fesmsk.studies.rowing_run import run_rowing_spec  # noqa: PLC0415
        res = run_rowing_spec(self, progress=progress)
        if self.uncertainty_draws:
            from fesmsk.studies.uncertainty import propagate_rowing  # noqa: PLC0415
            res.uncertainty = propagate_rowing(
                dataclasses.replace(self, uncertainty_draws=0), self.uncertainty_draws,
                self.uncertainty_seed, workers, scheduler, progress)
        return res


@spec_type("stroke-study")
@dataclass(frozen=True)
class StrokeStudy:
    """The periodic FES-rowing stroke OCP (``fesmsk optimise --ergometer rowing``): one stroke
    at ``stroke_rate_spm`` with ``seat_travel_m`` of seat travel, minimising seat tracking +
    effort (+ fatigue with the plant's fatigue) + ``arm_weight`` x arm effort, one amplitude per
    pulse at ``stim_frequency_hz``; the optimum repeated over ``duration_s``."""

    subject: SubjectSpec
    duration_s: float
    ergometer: RowingSpec = field(default_factory=RowingSpec)
    stroke_rate_spm: float = 24.0
    seat_travel_m: float = 0.30
    stim_frequency_hz: float = 50.0
    catch_offset_m: float = 0.02
    arm_weight: float = 10.0
    max_iter: int = 1000
    codegen: Literal["off", "on", "cached", "auto"] = "auto"
    #: N > 0 (an identified subject): also replay the optimal stroke on N draws of the
    #: subject from its params.json covariance (:mod:`fesmsk.studies.stroke_uncertainty`)
    uncertainty_draws: int = 0
    uncertainty_seed: int = 0

    def __post_init__(self):
        _check_uncertainty(self)
        check_range("stroke_rate_spm", self.stroke_rate_spm, 5.0, 40.0, "strokes/min")
        check_range("seat_travel_m", self.seat_travel_m, 0.05, 0.5, "m")
        check_range("stim_frequency_hz", self.stim_frequency_hz, 10.0, 100.0, "Hz")
        check_range("catch_offset_m", self.catch_offset_m, 0.0, 0.3, "m")
        check_range("arm_weight", self.arm_weight, 0.0, 1e3)
        check_range("max_iter", self.max_iter, 1, 100000)
        period = 60.0 / self.stroke_rate_spm
        check_range("duration_s", self.duration_s, period - 0.5 / self.stim_frequency_hz,
                    3600.0, "s (at least one stroke)")

    def run(self, progress: bool = False, workers=None, scheduler=None):
        """Solve (a failed solve raises SolverError with IPOPT's status); with
        ``uncertainty_draws`` the optimum is also replayed on the draws (``workers`` / a
        Dask ``scheduler``)."""
        from fesmsk.studies.rowing_run import run_stroke_study  # noqa: PLC0415
        res = run_stroke_study(self, progress=progress)
        if self.uncertainty_draws:
            from fesmsk.studies.stroke_uncertainty import propagate_stroke  # noqa: PLC0415
            res.uncertainty = propagate_stroke(self, res, self.uncertainty_draws,
                                               self.uncertainty_seed, workers, scheduler,
                                               progress)
        return res


@spec_type("tuning-study")
@dataclass(frozen=True)
class TuningStudy:
    """GA tuning of a cycling controller's gains, braking gain and windows (``fesmsk tune``,
    Ramos 2017 sec. 4.4: population 10, 10 generations, crossover 0.8, mutation 0.15,
    roulette selection with elitism; fitness ∫|ω_ref − ω| dt of the evaluation run).

    ``evaluation`` is the evaluation run; each candidate is ``replace(evaluation,
    controller=replace(evaluation.controller, tuned=decoded))``. ``preset``: a Ramos 2017 preset of the same law
    seeds the GA (its gains and windows) and fixes its non-tuned options; otherwise the run's
    own controller seeds it (``seed_current``). ``windows``: tune the windows too."""

    evaluation: CyclingRun
    population: int = 10
    generations: int = 10
    crossover: float = 0.8
    mutation: float = 0.15
    ga_seed: int = 0
    windows: bool = True
    seed_current: bool = True
    preset: str | None = None

    def __post_init__(self):
        check_range("population", self.population, 2, 1000)
        check_range("generations", self.generations, 1, 1000)
        check_range("crossover", self.crossover, 0.0, 1.0)
        check_range("mutation", self.mutation, 0.0, 1.0)
        check_range("ga_seed", self.ga_seed, 0, 2 ** 32 - 1)
        c = self.evaluation.controller
        if c.tuned is not None or c.preset is not None:
            raise InputError("evaluation.controller", "tuned/preset", "must be a plain law (the GA "
                             "writes the tuned gains; give a preset as TuningStudy.preset)")

    def run(self, progress: bool = False, workers: int | None = None,
            scheduler: str | None = None, tls: dict | None = None):
        """Run the GA (``workers`` local processes, or a Dask ``scheduler``) and simulate the
        best controller: a :class:`~fesmsk.studies.tuning_run.TuningStudyResult`."""
        from fesmsk.studies.tuning_run import run_tuning  # noqa: PLC0415
        return run_tuning(self, progress=progress, workers=workers, scheduler=scheduler,
                          tls=tls)


from fesmsk.design.seat.grid import GridSpec  # noqa: E402  (the seat study's own types)
from fesmsk.design.seat.subjects import SeatSubject  # noqa: E402


@spec_type("seat-study")
@dataclass(frozen=True)
class SeatStudy:
    """The Jafari 2022 seat study (``fesmsk seat-study``): grid search + continuous
    refinement of l_x, l_y, l_cr, q_tr per subject for Method 1 (torque-angle x
    torque-velocity at the cadence) and Method 2 (isometric), docs/seat_study.md. The
    subjects are resolved (segment lengths and Anderson groups, from a subject file, one
    person's anthropometry or an identification), so the spec does not re-read a file."""

    subjects: tuple[SeatSubject, ...]
    grid: GridSpec = field(default_factory=GridSpec)
    methods: tuple[int, ...] = (1, 2)
    refine: bool = True
    figures: bool = True
    muscle_model: Literal["anderson", "hill", "anderson-layer"] = "anderson"
    muscles: tuple[str, ...] | None = None
    sensitivity: bool = True
    #: the identification the one subject's groups came from (``--params params.json``):
    #: needed for ``uncertainty_draws`` N > 0, the study on N draws of it
    #: (:mod:`fesmsk.studies.seat_uncertainty`, seed ``uncertainty_seed``)
    identified: IdentifiedSubject | None = None
    uncertainty_draws: int = 0
    uncertainty_seed: int = 0

    def __post_init__(self):
        if not self.subjects:
            raise InputError("subjects", self.subjects, "at least one subject")
        names = [s.name for s in self.subjects]
        if len(set(names)) != len(names):
            raise InputError("subjects", names, "distinct names")
        if not self.methods or any(m not in (1, 2) for m in self.methods):
            raise InputError("methods", self.methods, "1 and/or 2")
        self.grid.check()
        _check_uncertainty(self)
        if self.uncertainty_draws and (self.identified is None or len(self.subjects) != 1):
            raise InputError("uncertainty_draws", self.uncertainty_draws,
                             "needs one subject with its identification (--params "
                             "params.json)")
        if self.uncertainty_draws and self.muscle_model != "anderson":
            raise InputError("muscle_model", self.muscle_model, "anderson with "
                             "uncertainty_draws (the identification's Anderson blocks)")

    def run(self, progress: bool = False, workers: int = 2, scheduler: str | None = None):
        """Compute (``workers`` processes, or the draws on a Dask ``scheduler``); a
        :class:`~fesmsk.studies.seat_run.SeatResult`."""
        from fesmsk.studies.seat_run import run_seat  # noqa: PLC0415
        return run_seat(self, progress=progress, workers=workers, scheduler=scheduler)


from fesmsk.design.flywheel_study import StudySetup  # noqa: E402


@spec_type("design-study")
@dataclass(frozen=True)
class DesignStudy:
    """Abdulla 2021's design study (``fesmsk design-study``): NSGA-II over the 11 parameters
    of Table 3 (minimise the cadence error eq. 20 and 1/efficiency eq. 21; Abdulla ran
    40 x 100) and/or the sweeps of 25 crank positions and 17 gear ratios, on ``setup``
    (quadriceps-only FES at 33 Hz, clutched flywheel, 35 rpm, 10 s runs, 1.80 m / 70 kg)."""

    setup: StudySetup = field(default_factory=StudySetup)
    study: Literal["all", "nsga2", "sweeps"] = "all"
    population: int = 16
    generations: int = 8
    seed: int = 0

    def __post_init__(self):
        s = self.setup
        from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG  # noqa: PLC0415
        check_range("setup.height_m", s.height_m, *HEIGHT_RANGE_M, "m")
        check_range("setup.mass_kg", s.mass_kg, *MASS_RANGE_KG, "kg")
        check_range("setup.cadence_rpm", s.cadence_rpm, 5.0, 120.0, "rpm")
        check_range("setup.duration_s", s.duration_s, 2.0, 600.0, "s")
        if s.sex not in ("male", "female"):
            raise InputError("setup.sex", s.sex, "male or female")
        if s.table not in ("winter", "deleva"):
            raise InputError("setup.table", s.table, "winter or deleva")
        check_range("population", self.population, 4, 1000)   # NSGA-II needs 4
        check_range("generations", self.generations, 1, 10000)
        check_range("seed", self.seed, 0, 2 ** 32 - 1)

    def run(self, progress: bool = False, workers: int | None = None,
            scheduler: str | None = None, tls: dict | None = None):
        from fesmsk.studies.design_run import run_design  # noqa: PLC0415
        return run_design(self, progress=progress, workers=workers, scheduler=scheduler,
                          tls=tls)


@spec_type("identification-job")
@dataclass(frozen=True)
class IdentificationJob:
    """Batch identification (``fesmsk identify``): Coelho-Magalhães 2025 steps 1-2 (τ1, τ2,
    K_m; a(θ)) with the delay, drift and outlier options, and Anderson torque generators, for
    every subject folder under ``data`` (paths as given, relative to the folder the job runs
    in). Unlike the other specs its run writes as it goes (``OUT/<subject>/`` one output set
    each, ``OUT/summary.csv``, ``OUT/spec.json``), so a batch interrupted or with a failing
    subject keeps the others."""

    data: tuple[str, ...]
    frequency_series: bool = True
    delay: bool = True
    drift: bool = True
    reject_outliers: bool = True
    plot: bool = True
    #: the fit's step functions as compiled C, cached on disk (:mod:`fesmsk.codegen`; ``auto``:
    #: ``FESMSK_CODEGEN`` if set, else compiled when a C compiler is found) — speed only
    codegen: Literal["off", "on", "cached", "auto"] = "auto"
    #: IPOPT's Hessian in every fit: ``auto`` = Gauss–Newton, the exact one when GN does not
    #: converge (:data:`~fesmsk.ocp.identification.steps.GAUSS_NEWTON_MAX_ITER`)
    hessian: Literal["auto", "gauss-newton", "exact"] = "auto"

    def __post_init__(self):
        if not self.data:
            raise InputError("data", self.data, "at least one data folder")

    def config(self) -> dict:
        """Keyword overrides of :class:`~fesmsk.ocp.identification.steps.IdentificationConfig`
        (only the options that differ from its defaults, so a default job's provenance key
        is the same as before these fields existed)."""
        from fesmsk.ocp.identification.steps import IdentificationConfig  # noqa: PLC0415
        base = IdentificationConfig()
        return {k: getattr(self, k) for k in ("frequency_series", "delay", "drift",
                                              "reject_outliers", "codegen", "hessian")
                if getattr(self, k) != getattr(base, k)}

    def run(self, out, progress: bool = False, workers: int | None = None,
            scheduler: str | None = None, tls: dict | None = None, force: bool = False):
        """Identify into folder ``out`` (the rows of summary.csv, with ``interrupted_by``)."""
        from fesmsk.io.specs import SPEC_FILE  # noqa: PLC0415
        from fesmsk.ocp.identification.batch import run_batch  # noqa: PLC0415
        from pathlib import Path  # noqa: PLC0415
        rows = run_batch(list(self.data), out, workers=workers, scheduler=scheduler,
                         force=force, progress=progress, plot=self.plot,
                         config=self.config() or None, tls=tls)
        write_spec(Path(out) / SPEC_FILE, self)
        return rows


from fesmsk.ergometers.cycle import CycleGeometry  # noqa: E402
from fesmsk.ergometers.rowing import RowingGeometry  # noqa: E402


@spec_type("model-build")
@dataclass(frozen=True)
class ModelBuild:
    """A subject's scaled model on an ergometer (``fesmsk model build``): the URDF, the
    assembly description (model.json, read by ``fesmsk view``) and a stick figure, after the
    geometry's feasibility check, and with ``osim`` the OpenSim model (``fesmsk model
    export-osim``). Exactly one of ``cycle`` and ``rowing``."""

    subject: SubjectSpec
    cycle: CycleGeometry | None = None
    rowing: RowingGeometry | None = None
    #: also write subject.osim, the OpenSim 4 model (:mod:`fesmsk.io.osim_export`)
    osim: bool = False

    def __post_init__(self):
        if (self.cycle is None) == (self.rowing is None):
            raise InputError("cycle/rowing", None, "exactly one ergometer geometry")
        if self.subject.identified is not None:
            raise InputError("subject.identified", "params.json", "model build takes "
                             "anthropometry (height, mass, sex, measured lengths)")

    @property
    def ergometer(self) -> str:
        return "cycle" if self.cycle is not None else "rowing"

    def run(self, progress: bool = False):
        from fesmsk.studies.model_run import run_model_build  # noqa: PLC0415
        return run_model_build(self)


# the tool commands' specs (muscle, data synth, view, import-osim), registered here too
from fesmsk.studies.tool_specs import (DataSynthesis, ModelView, MomentArmTable,  # noqa: E402,F401
                                       MusclePlot, MuscleSimulation, OsimImport)

# the codec, with every kind above registered (import from here to read any study spec)
from fesmsk.io.specs import (dumps, from_json, loads, read_spec, to_json,  # noqa: E402,F401
                             write_spec)
