"""Plant specifications: the frozen description a cycling plant is compiled from.

A :class:`CyclingPlantSpec` says everything the coupled model needs and nothing about how it
is used: the subject (segment table), the ergometer (seat, crank, load, flywheel, optional
moving tricycle), the stimulated muscles with their own FES activation parameters
(:class:`MuscleDrive`), how muscle force reaches the crank, the FES strength, the passive
model and the Coulomb smoothing. :func:`fesmsk.plants.compile_plant` turns it into an
immutable :class:`~fesmsk.plants.plant.Plant`; editing a spec (``dataclasses.replace``)
and compiling again is the only way to change a plant (STYLE.md item 2).

Two actuation models (docs/plants.md):

- ``'hill'``: Ding 2007 force F_m drives a Hill-type muscle-tendon unit on the muscle set's
  path (De Groote 2016 curves, rigid tendon) with activation a_m = s_FES F_m / F_ref,m;
  F_ref,m the Ding force of the strongest train (``reference_pulse_width_s`` at
  ``reference_frequency_hz``), s_FES (``fes_strength``, ASSUMED 0.25) the fraction of F_max
  that surface FES recruits.
- ``'knee_torque'``: the identification's own torque map (``fesmsk.ocp.identification.
  torque_map``): knee torque s_m r_m F_m with constant moment arm r_m and sign s_m, crank
  torque J_k(θ) s_m r_m F_m; a(θ) of eq. 4 evaluated at the knee angle of each pulse; an
  optional Anderson 2007 torque–velocity factor from identified ω1, ω2 (1 at rest, so the
  isometric torque is the identification's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fesmsk.errors import InputError, check_choice, check_range
from fesmsk.muscles.activation.ding2007 import Ding2007Params

__all__ = ["MuscleDrive", "CyclingPlantSpec", "DEFAULT_FES_STRENGTH", "PASSIVE_MODELS",
           "ACTUATIONS", "COELHO_MUSCLES", "CHANNELS"]

#: Fraction of a muscle's maximal isometric force that surface FES recruits at the maximum
#: pulse width. ASSUMED (SCI quadriceps evoke a fraction of able-bodied force;
#: docs/simulation.md for the choice and its effect).
DEFAULT_FES_STRENGTH = 0.25
#: ``silder2007``: conservative tissue-potential joint moments fitted to Silder et al. 2007
#: (``fesmsk.muscles.curves.silder2007_passive_moments``) + linear joint damping (default);
#: ``riener1999``: Riener & Edrich 1999 double exponentials + damping (Abdulla 2021's choice;
#: not conservative: +5…+11 J of net passive work per crank revolution, docs/plants.md);
#: ``hill``: the muscles' own passive fibre force (Hill plants only); ``none``.
PASSIVE_MODELS = ("silder2007", "riener1999", "hill", "none")
ACTUATIONS = ("hill", "knee_torque")
#: Stimulation channels (surface electrode sites) a muscle may belong to.
CHANNELS = ("quadriceps", "hamstrings", "gluteals")
#: Coelho 2025's six muscles -> the gait10dof18musc set: biceps femoris long head -> the
#: lumped biarticular 'hamstrings' (path of bifemlh), vastus medialis -> lumped 'vasti',
#: rectus femoris -> 'rect_fem'; right and left legs.
COELHO_MUSCLES = tuple(f"{m}_{s}" for s in ("r", "l") for m in ("hamstrings", "vasti", "rect_fem"))


@dataclass(frozen=True)
class MuscleDrive:
    """One stimulated muscle (or muscle group) of a plant: its name, channel and FES model.

    ``name``: ``'<muscle>_<side>'`` (a path of the muscle set for Hill actuation, a group such
    as ``quadriceps_r`` for knee-torque actuation); ``ding``: its Ding 2007 parameters (incl.
    a(θ) for identified muscles). Knee-torque actuation only: ``knee_sign`` (−1 extensor,
    +1 flexor), ``knee_moment_arm_m``, and optionally ``omega1_rad_s``/``omega2_rad_s``
    (Anderson 2007 torque–velocity, NaN = none).
    """

    name: str
    channel: str
    ding: Ding2007Params
    knee_sign: int = 0
    knee_moment_arm_m: float = 0.0
    omega1_rad_s: float = math.nan
    omega2_rad_s: float = math.nan
    source: str = ""

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name[-2:] in ("_r", "_l")):
            raise InputError("MuscleDrive.name", self.name, "must be '<muscle>_r' or '<muscle>_l'")
        check_choice("MuscleDrive.channel", self.channel, CHANNELS)

    @property
    def side(self) -> str:
        from fesmsk.muscles.channels import split_side  # noqa: PLC0415
        return split_side(self.name)[1]

    @property
    def base(self) -> str:
        from fesmsk.muscles.channels import split_side  # noqa: PLC0415
        return split_side(self.name)[0]


def check_drive_fields(spec, passive_models) -> None:
    """Check the fields every plant spec shares (cycling and rowing): actuation and passive
    model (``passive_models`` the spec's allowed ones), the muscle drives (at least one, unique
    names, knee sign and moment arm for knee-torque actuation; stored as a tuple), FES
    strength, reference train and joint damping. InputError names the field."""
    check_choice("actuation", spec.actuation, ACTUATIONS)
    check_choice("passive", spec.passive, passive_models)
    if spec.passive == "hill" and spec.actuation != "hill":
        alt = [f"'{p}'" for p in passive_models if p != "hill"]
        raise InputError("passive", spec.passive, "'hill' needs Hill actuation (muscle "
                         f"paths); use {', '.join(alt[:-1])} or {alt[-1]}")
    ms = tuple(spec.muscles)
    if not ms or not all(isinstance(m, MuscleDrive) for m in ms):
        raise InputError("muscles", ms, "needs at least one MuscleDrive")
    names = [m.name for m in ms]
    if len(set(names)) != len(names):
        raise InputError("muscles", names, "muscle names must be unique")
    if spec.actuation == "knee_torque":
        for m in ms:
            if m.knee_sign not in (-1, 1) or not m.knee_moment_arm_m > 0:
                raise InputError(f"muscles[{m.name}]", (m.knee_sign, m.knee_moment_arm_m),
                                 "knee-torque actuation needs knee_sign ±1 and a moment "
                                 "arm > 0 m")
    object.__setattr__(spec, "muscles", ms)
    check_range("fes_strength", spec.fes_strength, 0.0, 1.0)
    check_range("reference_frequency_hz", spec.reference_frequency_hz, 1.0, 100.0, "Hz")
    check_range("reference_pulse_width_s", spec.reference_pulse_width_s, 1e-6, 2e-3, "s")
    if spec.passive_damping_Nms_per_rad is not None:
        check_range("passive_damping_Nms_per_rad", spec.passive_damping_Nms_per_rad, 0.0,
                    50.0, "N·m·s/rad")


@dataclass(frozen=True)
class CyclingPlantSpec:
    """Everything a cycling plant is compiled from (see module docstring; SI units)."""

    table: object                      # fesmsk.anthropometry.SegmentTable
    geometry: object                   # fesmsk.ergometers.cycle.CycleGeometry
    muscles: tuple                     # MuscleDrive, ...
    actuation: str = "hill"
    muscle_set: str = "gait10dof18musc"
    fes_strength: float = DEFAULT_FES_STRENGTH
    reference_frequency_hz: float = 35.0
    reference_pulse_width_s: float = 1200e-6
    passive: str = "silder2007"
    passive_damping_Nms_per_rad: float | None = None     # None: 0.41 (paraplegic knee)
    coulomb_smoothing_rad_s: float = 0.1
    fatigue: object = None             # Ramos2017FatigueParams or None
    check_feasibility: bool = True     # False: skip the revolution's joint-limit checks
    #: also build ``ode_theta(x, u, d, s, theta)`` and ``input_theta(x, p, theta)`` with each
    #: muscle's Ding τ1, τ2, K_m and a(θ) coefficients as the input ``theta``
    #: (:data:`fesmsk.plants.cycling.THETA_LAYOUT`; sensitivities, the linearised uncertainty)
    ding_parameters: bool = False

    name: str = "fes_cycling"
    source: str = ""

    def __post_init__(self):
        check_drive_fields(self, PASSIVE_MODELS)
        check_range("coulomb_smoothing_rad_s", self.coulomb_smoothing_rad_s, 1e-4, 10.0, "rad/s")

    @property
    def muscle_names(self) -> tuple:
        return tuple(m.name for m in self.muscles)

    def muscle(self, name: str) -> MuscleDrive:
        for m in self.muscles:
            if m.name == name:
                return m
        raise InputError("muscle", name, f"unknown; muscles: {', '.join(self.muscle_names)}")
