"""Command-line arguments of a closed-loop run (controller, reference, sensor, disturbances),
shared by ``simulate`` and ``tune`` (``_commands/_specs.py`` turns them into a
:class:`~fesmsk.studies.specs.ControllerSpec`).

Disturbances (Ramos 2017 sec. 4.3, ``--disturbance KIND[=VALUE]``, repeatable):
``noise[=5]`` uniform sensor noise ±VALUE° on angle and °/s on velocity; ``load[=3]`` extra
viscous crank damping VALUE N·m·s/rad (Ramos: 1–5); ``fatigue[=ramos2017]`` muscle fatigue
(``ramos2017`` first-order T_f = T_r = 30 s, ``ramos2017-60`` T_r = 60 s, ``riener`` Riener
fitness (Abdulla 2021 eq. 9–11), ``ding2003`` Ding 2003 fatigue of A, τ1, K_m);
``scale[=1.70]`` the subject scaled to VALUE m (mass kept); ``km[=1.3]`` every muscle's Ding
K_m multiplied by VALUE in the plant only, ``strength[=0.7]`` the plant's FES strength (force
scale) multiplied by VALUE (NMPC model mismatches).
"""

from __future__ import annotations

from fesmsk._commands._args import number, input_path
from fesmsk.errors import InputError

__all__ = ["add_controller_args", "parse_disturbances", "load_gains", "DISTURBANCES"]

from fesmsk.studies.specs import DISTURBANCE_KINDS as DISTURBANCES  # noqa: E402


def add_controller_args(p) -> None:
    from fesmsk._commands._args import spec_default
    from fesmsk.studies.specs import ControllerSpec, ReferenceSpec
    c = p.add_argument_group("controller")
    c.add_argument("--controller", choices=("open", "pi", "pid", "fuzzy", "oscillator", "rst",
                                            "nmpc", "constant", "pd", "attractor"),
                   default=spec_default(ControllerSpec, "law"),
                   help="cycling: open, pi (default), pid, fuzzy, oscillator, "
                                      "rst, nmpc (model-predictive, docs/control.md); rowing: "
                                      "constant (default), pd, fuzzy, attractor, nmpc (tracks the "
                                      "stroke OCP's optimum, docs/control.md)")
    c.add_argument("--horizon-s", type=number(0.02, 5.0, "s"), default=None,
                   help="nmpc: prediction horizon (default 0.5 s, one interval per pulse; "
                        "cycling and rowing)")
    c.add_argument("--nmpc-mode", choices=("rti", "full"), default=None,
                   help="nmpc: rti = one SQP iteration per pulse (default, real time), full = "
                        "iterate to convergence")
    c.add_argument("--nmpc-preset", choices=("quad-sparing", "tracking"), default=None,
                   help="nmpc weighting: quad-sparing (quadriceps effort x 20, the default with "
                        "Q, H and G channels) or tracking (the default otherwise)")
    c.add_argument("--no-nmpc-preview", dest="nmpc_preview", action="store_false",
                   default=spec_default(ControllerSpec, "nmpc_preview"),
                   help="nmpc (cycling): hold the reference at its current value over the "
                        "horizon instead of reading the known profile ahead (the seed "
                        "controllers' information)")
    c.add_argument("--model-params", default=None, metavar="PARAMS_JSON", type=input_path,
                   help="nmpc: the identified subject the controller predicts with (default: "
                        "the simulated subject without the run's disturbances)")
    c.add_argument("--controller-base", choices=("verified", "rothe-windows"), default=None,
                   help="what --controller alone gives: verified (default) = the family's "
                        "verified configuration: pi = Ramos 2017's QHG-PI (gains, windows, "
                        "braking), fuzzy = qhg-fuzzy-pi, oscillator = qhg-pi-osc-crank, pid/"
                        "open/rst on Rothe 2001's windows (given gains replace the preset's); "
                        "rothe-windows = the law's Ramos gains on Rothe 2001's windows "
                        "(weaker on Ramos's protocol: pi RMSE 0.153 vs 0.068 rad/s)")
    c.add_argument("--controller-preset", default=None, metavar="NAME",
                   help="a Ramos 2017 controller (qh-manual, qh-pi1, qh-pi2, qhg-pi, qhg-pid, "
                        "qhg-pi-osc, qhg-fuzzy): its law, gains, windows and braking; "
                        "overrides --controller")
    c.add_argument("--gains", default=None, metavar="YAML", type=input_path,
                   help="gains and windows from `fesmsk tune` (best.yaml)")
    c.add_argument("--kp", type=number(0.0, 100.0), default=None,
                   help="K_p per rad/s (default 0.35, Ramos 2017 Table 5.3 QHG-PI)")
    c.add_argument("--ki", type=number(0.0, 100.0), default=None,
                   help="K_i per rad (default 0.31, QHG-PI)")
    c.add_argument("--kd", type=number(0.0, 100.0), default=None,
                   help="K_d (pid; default 0.07, QHG-PID)")
    c.add_argument("--a-c1", type=number(0.0, 100.0, "rad/s"), default=None,
                   help="oscillator coupling a_c1 rad/s (default 1.42, Ramos 2017)")
    c.add_argument("--intensity", type=number(0.0, 1.0), default=spec_default(ControllerSpec, "intensity"),
                   help="open loop: constant intensity in [0, 1] (default 0.6)")
    c.add_argument("--braking-gain", type=number(0.0, 10.0), default=None,
                   help="u < 0 stimulates the braking channels in the opposite leg's window "
                        "with gain*|u| (default 0.59, Ramos 2017 QHG-PI; 0 = no braking)")
    c.add_argument("--anti-windup", choices=("clamp", "back-calculation"),
                   default=spec_default(ControllerSpec, "anti_windup"))
    c.add_argument("--ts-s", type=number(1e-3, 1.0, "s"), default=None,
                   help="controller sample time (default 0.02 s, Ramos 2017; 0.1 s with "
                        "--sensor rothe or --controller rst, Rothe 2001)")
    w = p.add_argument_group("stimulation windows and stimulator")
    w.add_argument("--channels", default=spec_default(ControllerSpec, "channels"), help="channel set Q, QH or QHG (default QHG)")
    w.add_argument("--delay-s", type=number(0.0, 1.0, "s"), default=spec_default(ControllerSpec, "delay_s"),
                   help="stimulation delay compensated by the windows (default 0.2, Rothe 2001)")
    w.add_argument("--frequency-hz", type=number(1.0, 100.0, "Hz"),
                   default=spec_default(ControllerSpec, "frequency_hz"))
    w.add_argument("--max-pulse-width-us", type=number(20.0, 1200.0, "µs"),
                   default=spec_default(ControllerSpec, "max_pulse_width_us"),
                   help="pulse width cap (default 500 µs, Rothe 2001)")
    w.add_argument("--us-per-percent", type=number(0.01, 100.0, "µs/%"),
                   default=spec_default(ControllerSpec, "us_per_percent"),
                   help="pulse width per %% of intensity (default 5 µs, Rothe 2001)")
    w.add_argument("--hill-climb", default=None, metavar="CHANNEL[:on|off]",
                   help="online hill-climbing of one right-leg window edge (Rothe 2001 ch. 5; "
                        "left follows at +180 deg), e.g. quadriceps:on; objective the mean "
                        "cadence under --controller open, else the mean intensity")
    w.add_argument("--hill-climb-step-deg", type=number(0.0, 90.0, "deg", above=None),
                   default=spec_default(ControllerSpec, "hill_climb_step_deg"),
                   help="edge step per crank revolution (default 2 deg, Rothe 2001)")
    r = p.add_argument_group("reference and sensor")
    r.add_argument("--reference-profile", default=spec_default(ReferenceSpec, "profile"),
                   choices=("constant", "ramos2017", "rothe2001-staircase"),
                   help="constant (--cadence-rpm), ramos2017 (30 s, 200 then 300 deg/s) or "
                        "rothe2001-staircase (80 s)")
    r.add_argument("--cadence-rpm", type=number(0.0, 200.0, "rpm"), default=None,
                   help="constant reference")
    r.add_argument("--ramp-s", type=number(0.0, 60.0, "s"), default=spec_default(ReferenceSpec, "ramp_s"),
                   help="ramp between reference levels (Ramos eq. 4.1; default 0 = steps)")
    r.add_argument("--sensor", choices=("ideal", "rothe"), default=spec_default(ControllerSpec, "sensor"),
                   help="ideal (state at T_s) or Rothe 2001's 10-bit encoder chain")
    r.add_argument("--filter-s", type=number(0.0, 10.0, "s"), default=spec_default(ControllerSpec, "filter_s"),
                   help="ideal sensor: first-order cadence filter time constant (default 0)")
    r.add_argument("--disturbance", action="append", default=[], metavar="KIND[=VALUE]",
                   help="noise[=5 deg], load[=3 N m s/rad], fatigue[=ramos2017|ramos2017-60|"
                        "riener|ding2003], scale[=1.70 m], km[=1.3] (plant K_m factor), strength[=0.7] "
                        "(plant force factor); "
                        "repeatable")
    r.add_argument("--seed", type=number(0, 2 ** 32 - 1, integer=True),
                   default=spec_default(ControllerSpec, "seed"),
                   help="noise seed (default 0)")


def parse_disturbances(items) -> dict:
    """{'noise': deg, 'load': N m s/rad, 'fatigue': model, 'scale': m} of the flags."""
    from fesmsk.studies.specs import check_disturbances  # noqa: PLC0415
    return check_disturbances(items, "--disturbance")


def load_gains(path) -> dict:
    """The mapping of a ``fesmsk tune`` best.yaml (controller, gains, windows_deg, ...)."""
    from pathlib import Path  # noqa: PLC0415

    import yaml  # noqa: PLC0415
    try:
        tuned = yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError, UnicodeDecodeError) as exc:
        why = " ".join(str(exc).split())            # the parser's message on one line
        raise InputError("--gains", str(path), f"a readable YAML file ({why})") from None
    if not isinstance(tuned, dict):
        raise InputError("--gains", str(path), "a YAML mapping (fesmsk tune best.yaml)")
    from fesmsk.studies.specs import check_tuned  # noqa: PLC0415
    check_tuned(tuned, f"--gains {path}")        # unknown keys included, one message
    return tuned
