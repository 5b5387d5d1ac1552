"""Plants: frozen specifications compiled once into immutable CasADi plants (spec → compile).

The one meeting point of simulation and optimal control (DESIGN.md): a
:class:`~.spec.CyclingPlantSpec` (subject, ergometer, stimulated muscles with their FES
parameters, actuation, passive model, load) is compiled by :func:`compile_plant` into a
:class:`~.plant.Plant` owning every named Function the simulator (``fesmsk.sim``) and the
OCPs (``fesmsk.ocp``) need. :func:`nominal_cycling_spec` builds the nominal subject
(Coelho 2025's six muscles on Hill paths, Ding 2007 averages), :func:`identified_cycling_spec`
a subject identified by ``fesmsk identify``. ``torque_crank_plant`` is the 1-DOF analytic
test plant. docs/plants.md has the equations and decisions.
"""

from __future__ import annotations

import contextvars
import dataclasses

from fesmsk.plants.plant import Plant
from fesmsk.plants.rowing_spec import RAMOS2017_ROWING_MUSCLES, RowingPlantSpec
from fesmsk.plants.spec import (ACTUATIONS, CHANNELS, COELHO_MUSCLES, DEFAULT_FES_STRENGTH,
                                PASSIVE_MODELS, CyclingPlantSpec, MuscleDrive)

__all__ = ["Plant", "CyclingPlantSpec", "MuscleDrive", "compile_plant", "nominal_cycling_spec",
           "identified_cycling_spec", "identified_rowing_spec", "torque_crank_plant", "COELHO_MUSCLES",
           "RowingPlantSpec", "RAMOS2017_ROWING_MUSCLES", "nominal_rowing_spec",
           "DEFAULT_FES_STRENGTH", "PASSIVE_MODELS", "ACTUATIONS", "CHANNELS", "muscle_channel"]

def muscle_channel(muscle: str) -> str:
    """Stimulation channel of a muscle-set muscle ``'<name>_<side>'`` (InputError if none;
    the mapping is models/muscles/channels.yaml, :mod:`fesmsk.muscles.channels`)."""
    from fesmsk.muscles.channels import channel_of, split_side  # noqa: PLC0415
    return channel_of(split_side(muscle)[0])


#: in this context, identified cycling plants are built from one compiled template per
#: subject (:func:`fesmsk.plants.cycling.plant_at`): uncertainty draws set it
SHARED_DING_TEMPLATES = contextvars.ContextVar("fesmsk_shared_ding_templates", default=False)


def compile_plant(spec) -> Plant:
    """Compile ``spec`` (cached per spec: a second call returns the same immutable plant;
    with :data:`SHARED_DING_TEMPLATES` set, an identified subject's variants share one)."""
    from fesmsk.errors import InputError  # noqa: PLC0415

    if isinstance(spec, CyclingPlantSpec):
        from fesmsk.plants.cycling import compile_cycling, plant_at, shares_template  # noqa
        if SHARED_DING_TEMPLATES.get() and shares_template(spec):
            return plant_at(spec)
        return compile_cycling(spec)
    if isinstance(spec, RowingPlantSpec):
        from fesmsk.plants.rowing import compile_rowing  # noqa: PLC0415
        return compile_rowing(spec)
    raise InputError("spec", type(spec).__name__, "must be a CyclingPlantSpec or RowingPlantSpec")


def nominal_cycling_spec(table, geometry, muscles=COELHO_MUSCLES, ding=None,
                         **spec_kwargs) -> CyclingPlantSpec:
    """Hill-actuated spec of nominal muscles: every muscle with the same Ding parameters
    (default Coelho 2025: R0 = 5, τc = 11 ms, Ding 2007 averages)."""
    from fesmsk.muscles.activation.ding2007 import COELHO2025  # noqa: PLC0415

    ding = COELHO2025 if ding is None else ding
    drives = tuple(MuscleDrive(m, muscle_channel(m), ding, source=ding.source) for m in muscles)
    return CyclingPlantSpec(table, geometry, drives, actuation="hill",
                            source=f"nominal: {ding.source}", **spec_kwargs)


def nominal_rowing_spec(table, geometry, muscles=RAMOS2017_ROWING_MUSCLES, ding=None,
                        **spec_kwargs) -> RowingPlantSpec:
    """Rowing spec of nominal muscles (Ramos 2017's quadriceps and hamstrings, both legs),
    every muscle with the same Ding parameters (default Coelho 2025)."""
    from fesmsk.muscles.activation.ding2007 import COELHO2025  # noqa: PLC0415

    ding = COELHO2025 if ding is None else ding
    drives = tuple(MuscleDrive(m, muscle_channel(m), ding, source=ding.source) for m in muscles)
    return RowingPlantSpec(table, geometry, drives, source=f"nominal: {ding.source}",
                           **spec_kwargs)


def identified_rowing_spec(params, table, geometry, sides=("r", "l"),
                           torque_velocity: bool = True, **spec_kwargs) -> RowingPlantSpec:
    """Knee-torque rowing spec of an identification result (an IdentifiedSubject, a params.json
    path or its loaded dict): the identified quadriceps/hamstrings torque map of each leg (the left leg takes the
    identified leg's parameters) on the rowing ergometer ``geometry`` of the subject's segment
    ``table`` (:func:`fesmsk.studies.rowing.rowing_plant` builds both from the identified
    subject). Ramos's F_max scaling does not apply: the identified strength is the subject's."""
    from fesmsk.plants.identified import as_identified, identified_muscles  # noqa: PLC0415

    ident = as_identified(params)
    drives = identified_muscles(ident, sides, torque_velocity)
    spec_kwargs.pop("muscle_scale", None)
    return RowingPlantSpec(table, geometry, drives, actuation="knee_torque",
                           name=f"identified_rowing_{ident.subject_id or 'subject'}",
                           source=f"identified: {ident.where}", **spec_kwargs)


def identified_cycling_spec(params, table=None, geometry=None, sides=("r", "l"),
                            torque_velocity: bool = True, **spec_kwargs) -> CyclingPlantSpec:
    """Knee-torque spec of an identification result (an IdentifiedSubject, a params.json path or its
    loaded dict).

    ``table`` default: the identified subject's (height, mass, sex, measured segment lengths);
    ``geometry`` default: the identification's locked-crank ergometer (add load/flywheel with
    ``dataclasses.replace`` or pass a seat)."""
    from fesmsk.anthropometry import segment_table  # noqa: PLC0415
    from fesmsk.errors import InputError  # noqa: PLC0415
    from fesmsk.plants.identified import as_identified, identified_muscles  # noqa: PLC0415

    ident = as_identified(params)
    if table is None or geometry is None:
        subject, g_id = ident.body()
        table = segment_table(subject) if table is None else table
        if geometry is None:
            if g_id is None:
                raise InputError("geometry", None, "the identification records no ergometer; "
                                 "give a seat")
            geometry = g_id
    drives = identified_muscles(ident, sides, torque_velocity)
    return CyclingPlantSpec(table, geometry, drives, actuation="knee_torque",
                            name=f"identified_{ident.subject_id or 'subject'}",
                            source=f"identified: {ident.where}", **spec_kwargs)


def torque_crank_plant(*args, **kwargs) -> Plant:
    """The 1-DOF torque-driven crank test plant (:mod:`.torque_crank`)."""
    from fesmsk.plants.torque_crank import torque_crank_plant as _t  # noqa: PLC0415
    return _t(*args, **kwargs)


def replace(spec, **changes):
    """A new spec with some fields changed (compile it again; plants never change)."""
    return dataclasses.replace(spec, **changes)
