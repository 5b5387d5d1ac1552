"""Flags -> run specs (:mod:`fesmsk.studies.specs`): the one place argv becomes data.

Each function reads an argparse namespace and returns a spec; nothing else in fesmsk sees a
namespace. A flag left at None takes the spec field's default.
"""

from __future__ import annotations

from fesmsk.errors import InputError


def _given(args, *names, rename: dict | None = None) -> dict:
    rename = rename or {}
    out = {}
    for n in names:
        v = getattr(args, n, None)
        if v is not None:
            out[rename.get(n, n)] = v
    return out


def subject_spec(args):
    """:class:`SubjectSpec` of --height-m/--mass-kg/--sex/--table or --params."""
    from fesmsk.studies.specs import IdentifiedSubject, SubjectSpec  # noqa: PLC0415
    ident = None
    params = getattr(args, "params", None)
    if params is not None:
        ident = IdentifiedSubject.from_file(params)
    else:
        missing = [f"--{n.replace('_', '-')}" for n in ("height_m", "mass_kg", "sex")
                   if getattr(args, n, None) is None]
        if missing:
            raise InputError(", ".join(missing), None, "required without --params (give the "
                             "subject, or an identification result)")
    return SubjectSpec(identified=ident, **_given(args, "height_m", "mass_kg", "sex", "table"))


def cycle_spec(args):
    """:class:`CycleSpec` of the ergometer and model flags (``add_plant_args``)."""
    from fesmsk.studies.specs import CycleSpec  # noqa: PLC0415
    kw = _given(args, "preset", "seat_x_m", "seat_y_m", "crank_length_m", "trunk_rad",
                "coulomb_nm", "viscous_nms_per_rad", "vehicle", "passive", "fes_strength",
                rename={"coulomb_nm": "coulomb_Nm", "viscous_nms_per_rad": "viscous_Nms_per_rad"})
    return CycleSpec(flywheel=not getattr(args, "no_flywheel", False), **kw)


def controller_spec(args, tuned: dict | None = None):
    """:class:`ControllerSpec` of the controller flags; ``tuned``: a best.yaml's mapping
    (default: the file of ``--gains``, read here and embedded in the spec)."""
    from fesmsk.studies.specs import ControllerSpec  # noqa: PLC0415
    if tuned is None and getattr(args, "gains", None) is not None:
        from fesmsk._commands._controller import load_gains  # noqa: PLC0415
        tuned = load_gains(args.gains)
    kw = _given(args, "controller", "controller_base", "controller_preset", "kp", "ki", "kd", "a_c1", "intensity",
                "braking_gain", "anti_windup", "ts_s", "channels", "delay_s", "frequency_hz",
                "max_pulse_width_us", "us_per_percent", "hill_climb", "hill_climb_step_deg",
                "sensor", "filter_s", "seed", "horizon_s", "nmpc_mode", "nmpc_preset",
                "nmpc_preview", rename={"controller": "law", "controller_base": "base",
                        "controller_preset": "preset",
                        "a_c1": "a_c1_rad_s"})
    if getattr(args, "model_params", None) is not None:
        from fesmsk.studies.specs import IdentifiedSubject  # noqa: PLC0415
        kw["model"] = IdentifiedSubject.from_file(args.model_params)
    return ControllerSpec(tuned=dict(tuned) if tuned else None, **kw)


def reference_spec(args):
    from fesmsk.studies.specs import ReferenceSpec  # noqa: PLC0415
    return ReferenceSpec(**_given(args, "reference_profile", "cadence_rpm", "ramp_s",
                                  rename={"reference_profile": "profile"}))


def _draw_fields(args, robust: bool = False) -> dict:
    """``uncertainty_draws`` / ``uncertainty_seed`` (and ``robust_draws``) of --uncertainty,
    --uncertainty-seed (and --robust); empty when no draws are asked for."""
    kw = {}
    if getattr(args, "uncertainty", None):
        kw["uncertainty_draws"] = int(args.uncertainty)
    if robust and getattr(args, "robust", None):
        kw["robust_draws"] = int(args.robust)
    if robust and getattr(args, "uncertainty_linearised", False):
        kw["uncertainty_linearised"] = True
    if kw:
        kw["uncertainty_seed"] = int(getattr(args, "uncertainty_seed", 0) or 0)
    return kw


def cycling_run(args, tuned: dict | None = None, muscles=None):
    """:class:`CyclingRun` of ``fesmsk simulate``'s flags (``--fatigue`` = fatigue=ramos2017)."""
    from fesmsk.studies.specs import CyclingRun  # noqa: PLC0415
    refuse_other_ergometer(args, ROWING_ONLY_FLAGS, "cycle")
    dist = list(getattr(args, "disturbance", None) or [])
    if getattr(args, "fatigue", False) and not any(str(d).startswith("fatigue") for d in dist):
        dist.append("fatigue=ramos2017")
    if getattr(args, "reference_profile", "constant") == "constant" and (
            getattr(args, "cadence_rpm", None) is None or getattr(args, "duration_s", None)
            is None):
        raise InputError("--cadence-rpm/--duration-s", (getattr(args, "cadence_rpm", None),
                                                        getattr(args, "duration_s", None)),
                         "both needed with --reference-profile constant")
    from fesmsk._commands._controller import parse_disturbances  # noqa: PLC0415
    parse_disturbances(dist)                        # errors name the flag
    kw = _given(args, "duration_s", "initial_cadence_rpm", "max_step_s")
    if muscles is not None:
        kw["muscles"] = tuple(muscles)
    kw.update(_draw_fields(args))
    return CyclingRun(subject=subject_spec(args), reference=reference_spec(args),
                      ergometer=cycle_spec(args), controller=controller_spec(args, tuned),
                      disturbances=tuple(dist), **kw)


def predictive_study(args):
    """:class:`PredictiveStudy` of ``fesmsk optimise``'s (cycling) flags."""
    from fesmsk.studies.specs import PredictiveStudy  # noqa: PLC0415
    refuse_other_ergometer(args, {**ROWING_ONLY_FLAGS, "fatigue": "--fatigue"}, "cycle")
    kw = _given(args, "cadence_rad_s", "power_w", "power_weight", "frequency_hz",
                "initial_cadence_rad_s", "periodic", "method", "mode", "max_iter", "codegen",
                rename={"power_w": "power_W"})
    kw.update(_draw_fields(args, robust=True))
    return PredictiveStudy(subject=subject_spec(args), duration_s=args.duration_s,
                           ergometer=cycle_spec(args), **kw)


#: flags of one ergometer (dest -> flag); given with the other ergometer they are refused
CYCLING_ONLY = {"cadence_rpm": "--cadence-rpm", "reference_profile": "--reference-profile",
                "controller_base": "--controller-base",
                "controller_preset": "--controller-preset", "gains": "--gains", "kp": "--kp",
                "ki": "--ki", "kd": "--kd", "a_c1": "--a-c1", "braking_gain": "--braking-gain",
                "hill_climb": "--hill-climb", "initial_cadence_rpm": "--initial-cadence-rpm",
                "seat_x_m": "--seat-x-m", "seat_y_m": "--seat-y-m",
                "crank_length_m": "--crank-length-m", "trunk_rad": "--trunk-rad",
                "coulomb_nm": "--coulomb-nm", "viscous_nms_per_rad": "--viscous-nms-per-rad",
                "cadence_rad_s": "--cadence-rad-s", "power_w": "--power-w",
                "power_weight": "--power-weight", "periodic": "--periodic",
                "initial_cadence_rad_s": "--initial-cadence-rad-s", "disturbance": "--disturbance",
                "robust": "--robust", "uncertainty_linearised": "--uncertainty-linearised",
                "nmpc_preset": "--nmpc-preset", "model_params": "--model-params"}
ROWING_ONLY_FLAGS = {"activation": "--activation", "stroke_rate_spm": "--stroke-rate-spm",
                     "attractor_variant": "--attractor-variant",
                     "attractor_gains": "--attractor-gains", "fit_stretcher": "--fit-stretcher",
                     "arm_peak_force_n": "--arm-peak-force-n", "arm_pull_s": "--arm-pull-s",
                     "seat_travel_m": "--seat-travel-m", "stim_frequency_hz": "--stim-frequency-hz",
                     "catch_offset_m": "--catch-offset-m", "arm_weight": "--arm-weight"}


def refuse_other_ergometer(args, flags: dict, ergometer: str) -> None:
    """InputError naming the first flag of ``flags`` that was given (not None/False/[])."""
    for dest, flag in flags.items():
        v = getattr(args, dest, None)
        if v not in (None, False, []) and not (dest == "reference_profile" and v == "constant"):
            other = "cycle" if ergometer == "rowing" else "rowing"
            raise InputError(flag, v, f"applies to --ergometer {other} only, not {ergometer}")


def rowing_spec(args):
    from fesmsk.studies.specs import RowingSpec  # noqa: PLC0415
    kw = _given(args, "preset", "fes_strength", "passive")
    return RowingSpec(fatigue=bool(getattr(args, "fatigue", False)),
                      fit_stretcher=bool(getattr(args, "fit_stretcher", False)), **kw)


def rowing_run(args):
    """:class:`RowingRun` of ``fesmsk simulate --ergometer rowing``'s flags."""
    from fesmsk.studies.specs import ROWING_LAWS, RowingControllerSpec, RowingRun  # noqa
    refuse_other_ergometer(args, CYCLING_ONLY, "rowing")
    if getattr(args, "nmpc_preview", True) is False:
        raise InputError("--no-nmpc-preview", True, "applies to --ergometer cycle only, not "
                         "rowing (the rowing NMPC tracks its periodic stroke reference)")
    law = getattr(args, "controller", None) or "constant"
    if law not in ROWING_LAWS:
        raise InputError("--controller", law, f"for rowing one of {', '.join(ROWING_LAWS)}")
    ctrl = RowingControllerSpec(law=law, **_given(
        args, "activation", "stroke_rate_spm", "attractor_variant", "attractor_gains",
        "arm_peak_force_n", "arm_pull_s", "horizon_s", "nmpc_mode",
        rename={"arm_peak_force_n": "arm_peak_force_N"}))
    return RowingRun(subject=subject_spec(args), ergometer=rowing_spec(args), controller=ctrl,
                     **_given(args, "duration_s", "max_step_s"), **_draw_fields(args))


def stroke_study(args):
    """:class:`StrokeStudy` of ``fesmsk optimise --ergometer rowing``'s flags."""
    from fesmsk.studies.specs import StrokeStudy  # noqa: PLC0415
    refuse_other_ergometer(args, CYCLING_ONLY, "rowing")
    return StrokeStudy(subject=subject_spec(args), duration_s=args.duration_s,
                       ergometer=rowing_spec(args), **_given(
                           args, "stroke_rate_spm", "seat_travel_m", "stim_frequency_hz",
                           "catch_offset_m", "arm_weight", "max_iter", "codegen"),
                       **_draw_fields(args))


def tuning_study(args):
    """:class:`TuningStudy` of ``fesmsk tune``'s flags (the evaluation run is the
    ``fesmsk simulate`` run of the same flags, without a preset or gains)."""
    import argparse  # noqa: PLC0415

    from fesmsk.studies.specs import TuningStudy  # noqa: PLC0415
    if getattr(args, "gains", None) is not None:
        raise InputError("--gains", args.gains, "not with tune (it writes them)")
    if args.controller_preset is not None:          # before the run's own checks
        from fesmsk.control.build import ramos2017_presets  # noqa: PLC0415
        presets = ramos2017_presets()
        preset = presets.get(args.controller_preset)
        if preset is None:
            raise InputError("--controller-preset", args.controller_preset,
                             f"one of {', '.join(presets)}")
        law = args.controller or "pi"
        if preset["law"] != law:
            raise InputError("--controller-preset", args.controller_preset,
                             f"a preset of --controller {law} (it is a {preset['law']} preset)")
    plain = argparse.Namespace(**{**vars(args), "controller_preset": None})
    return TuningStudy(evaluation=cycling_run(plain), preset=args.controller_preset,
                       windows=not args.no_windows, seed_current=not args.no_seed_current,
                       **_given(args, "population", "generations", "crossover", "mutation",
                                "ga_seed"))
