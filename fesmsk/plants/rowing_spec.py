"""Rowing plant specification: the frozen description an FES-rowing plant is compiled from.

A :class:`RowingPlantSpec` is the rowing counterpart of
:class:`~fesmsk.plants.spec.CyclingPlantSpec`: subject (segment table), rowing ergometer
(:class:`~fesmsk.ergometers.rowing.RowingGeometry`: rail, stretcher, trunk posture law,
handle height), the stimulated muscles with their Ding 2007 parameters
(:class:`~fesmsk.plants.spec.MuscleDrive`, Hill actuation on the muscle set's paths), the
passive joint model, and the ergometer's force elements
(:mod:`fesmsk.ergometers.rowing_drivetrain`: chain + flywheel, arm link, rail stops).
:func:`fesmsk.plants.compile_plant` turns it into an immutable Plant.

Muscles (Ramos 2017 sec. 6.1.1): quadriceps = rectus femoris + vastus intermedius, hamstrings
= biceps femoris long + short head; in the gait10dof18musc set of fesmsk: ``rect_fem`` +
``vasti`` (lumped vasti) and ``hamstrings`` (path of bifemlh) + ``bifemsh``, both legs
(:data:`RAMOS2017_ROWING_MUSCLES`).

Actuation (as the cycling spec, docs/plants.md): ``hill`` (muscle paths of the muscle set) or
``knee_torque`` — an identified subject's torque map (fesmsk identify: τ_knee = s_m r_m F_m
A_TV, :func:`fesmsk.plants.identified_rowing_spec`), acting on the seat through ∂θ_knee/∂s.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fesmsk.ergometers.rowing_drivetrain import ArmLink, ChainFlywheel, RailStops
from fesmsk.errors import InputError, check_range
from fesmsk.plants.spec import DEFAULT_FES_STRENGTH, check_drive_fields

__all__ = ["RowingPlantSpec", "RAMOS2017_ROWING_MUSCLES", "RAMOS2017_MUSCLE_SCALE", "ROWING_PASSIVE_MODELS"]

#: Ramos 2017 enables rect_fem + vast_int and bifemlh + bifemsh of the Hamner model; the
#: gait10dof18musc set lumps the three vasti (5000 N) and semimem/semiten/bifemlh (2700 N).
#: F_max factors giving Ramos's muscles: vast_int 1365 N / 5000 N, bifemlh 896 N / 2700 N
#: (OpenSim gait2392 maximal isometric forces, inherited by the Hamner 2010 model).
RAMOS2017_MUSCLE_SCALE = (("vasti", 1365.0 / 5000.0), ("hamstrings", 896.0 / 2700.0))
RAMOS2017_ROWING_MUSCLES = tuple(f"{m}_{s}" for s in ("r", "l")
                                 for m in ("rect_fem", "vasti", "hamstrings", "bifemsh"))
ROWING_PASSIVE_MODELS = ("silder2007", "hill", "none")


@dataclass(frozen=True)
class RowingPlantSpec:
    """Everything a rowing plant is compiled from (module docstring; SI units)."""

    table: object                          # fesmsk.anthropometry.SegmentTable
    geometry: object                       # fesmsk.ergometers.rowing.RowingGeometry
    muscles: tuple                         # MuscleDrive, ...
    muscle_set: str = "gait10dof18musc"
    fes_strength: float = DEFAULT_FES_STRENGTH
    reference_frequency_hz: float = 50.0
    reference_pulse_width_s: float = 1200e-6
    passive: str = "silder2007"
    passive_damping_Nms_per_rad: float | None = None     # None: 0.41 (paraplegic knee)
    chain: ChainFlywheel = field(default_factory=ChainFlywheel)
    arm: ArmLink = field(default_factory=ArmLink)
    stops: RailStops = field(default_factory=RailStops)
    handle_stops: RailStops = field(default_factory=RailStops)
    muscle_scale: tuple = ()               # ((muscle base name, F_max factor), ...)
    actuation: str = "hill"                # or "knee_torque" (identified subjects)
    fatigue: object = None                 # Ramos2017FatigueParams (eq. 4.2-4.3) or None
    check_feasibility: bool = True
    name: str = "fes_rowing"
    source: str = ""

    def __post_init__(self):
        check_drive_fields(self, ROWING_PASSIVE_MODELS)
        if self.fatigue is not None:
            from fesmsk.muscles.activation.fatigue import Ramos2017FatigueParams  # noqa: PLC0415
            if not isinstance(self.fatigue, Ramos2017FatigueParams):
                raise InputError("fatigue", type(self.fatigue).__name__, "the rowing plant "
                                 "takes Ramos2017FatigueParams (first-order fatigue) or None")
        scale = tuple((str(k), float(v)) for k, v in dict(self.muscle_scale).items())
        for k, v in scale:
            check_range(f"muscle_scale[{k}]", v, 0.0, 10.0)
        object.__setattr__(self, "muscle_scale", scale)

    @property
    def muscle_names(self) -> tuple:
        return tuple(m.name for m in self.muscles)
