"""The FES-cycling stimulation-pattern OCP of Coelho-Magalhães 2025 (eq. 5 and 7) on a plant.

Find pulse widths p_d ∈ [86, 1200] µs, one per pulse interval at the stimulation frequency,
for every muscle of a compiled cycling plant (:mod:`fesmsk.plants`) that make the subject
pedal at the target cadence against the crank load. The decision variables are the plant's
amplitude controls ρ = 1 − exp(−(p_d − p_d0)/p_dt) (eq. 4; widths ≤ p_d0 are all ρ = 0),
bounded by the widths' bounds, and the widths are reported as p_d(ρ). Minimise (eq. 7)

    w1 J_cadence + w2 J_effort + w3 J_coactivation   (w = 5e2, 1e3, 1e3; goals in .goals)

subject to the plant's dynamics and x(0) = x0 (eq. 5d): crank at ``initial_crank_rad``,
velocity ``initial_cadence_rad_s`` (default: the target — a rolling start), zero muscle
force. An explicit :class:`.goals.MeanPowerGoal` is added when ``power_weight`` > 0 or
``power_mode='constraint'``. ``periodic='full'|'half'`` adds a :class:`.goals.PeriodicityGoal`
(crank +2π, or +π with left/right muscle states swapped) with the calcium in its periodic
steady state (a 60-pulse pre-roll). Bounds and scales are set by state name through the
plant's layout.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from fesmsk.errors import InputError, check_choice, check_range
from fesmsk.muscles.channels import split_side, with_side
from fesmsk.ocp.predictive import goals as G
from fesmsk.ocp.predictive.formulation import Formulation
from fesmsk.ocp.predictive.transcription import rollout

__all__ = ["build_problem", "COELHO2025_WEIGHTS", "PULSE_WIDTH_BOUNDS_US", "state_bounds"]

#: Coelho 2025 eq. 7: ω1 (cadence), ω2 (activation/pulse effort), ω3 (co-activation).
COELHO2025_WEIGHTS = {"cadence": 5e2, "effort": 1e3, "coactivation": 1e3}
#: Coelho 2025: pulse duration piecewise constant within 86–1200 µs.
PULSE_WIDTH_BOUNDS_US = (86.0, 1200.0)
#: pulses of pre-roll that put the calcium into its periodic steady state
PREROLL_PULSES = 60
#: the power Coelho 2025 tracks and reports: the viscous load's B θ̇² (their B was chosen so
#: that B θ̇*² = 20.1 W at 4.4 rad/s; their 17.53 W at 4.09 ± 0.36 rad/s equals
#: B (mean² + SD²) = 17.50 W, not the 18.3 W with the Coulomb part; docs/predictive.md)
POWER_STATE = "viscous_work_J"


def state_bounds(plant, duration_s: float, power_W: float):
    """(lower, upper, scale) per state, by name (SI)."""
    lo, hi, sc = (np.zeros(plant.nx) for _ in range(3))
    for i, n in enumerate(plant.state_names):
        if n == "crank":
            lo[i], hi[i], sc[i] = -1e4, 1e4, 1.0
        elif n == "crank_dot":
            lo[i], hi[i], sc[i] = -20.0, 20.0, 4.0
        elif n.startswith("F_"):
            lo[i], hi[i], sc[i] = 0.0, 5e3, 100.0
        elif n in ("work_J", "viscous_work_J"):
            lo[i], hi[i], sc[i] = -1e5, 1e5, 100.0
        elif n.startswith("fatigue_"):
            lo[i], hi[i], sc[i] = 0.0, 1.0, 1.0
        else:
            raise InputError("plant state", n, "has no bounds in the cycling OCP")
    return lo, hi, sc


def build_problem(plant, n_intervals: int, *, cadence_rad_s: float = 4.4,
                  power_W: float = 20.0, frequency_hz: float = 35.0,
                  weights: dict | None = None, power_weight: float = 0.0,
                  power_mode: str = "cost", periodic: str | None = None,
                  initial_crank_rad: float = 0.0, initial_cadence_rad_s: float | None = None,
                  initial_forces_N=None, pulse_width_bounds_us=PULSE_WIDTH_BOUNDS_US,
                  guess_pulse_width_us: float = 300.0, guess=None,
                  calcium_data=None) -> Formulation:
    """Formulation of the FES-cycling OCP on ``n_intervals`` pulse intervals (1/f each).

    ``guess``: (X (N+1, nx), P (N, n_controls) amplitude controls), e.g. from a forward
    simulation (:mod:`fesmsk.studies.predictive`); default: a rollout of constant
    ``guess_pulse_width_us`` pulses for the forces, the crank at the target cadence.
    ``initial_forces_N`` (receding horizon): muscle forces at t = 0 instead of 0;
    ``calcium_data`` (N, n_data): the calcium schedule instead of a train from rest.
    """
    n = int(n_intervals)
    if n < 1:
        raise InputError("n_intervals", n_intervals, "must be >= 1")
    f_hz = check_range("frequency_hz", frequency_hz, 1.0, 100.0, "Hz")
    target = check_range("cadence_rad_s", cadence_rad_s, 0.1, 20.0, "rad/s")
    check_range("power_W", power_W, 0.1, 500.0, "W")
    check_range("power_weight", power_weight, 0.0, 1e9)
    check_choice("power_mode", power_mode, G.MODES)
    if periodic is not None:
        check_choice("periodic", periodic, ("full", "half"))
    lo_us, hi_us = (float(v) for v in pulse_width_bounds_us)
    p_max_us = 1e6 * plant.spec.reference_pulse_width_s
    if not 0 <= lo_us < hi_us <= p_max_us + 1e-9:
        raise InputError("pulse_width_bounds_us", pulse_width_bounds_us,
                         f"need 0 <= lower < upper <= {p_max_us:g} µs (the plant's largest "
                         "pulse)")
    check_range("guess_pulse_width_us", guess_pulse_width_us, lo_us, hi_us, "µs")
    w = dict(COELHO2025_WEIGHTS)
    for k, v in (weights or {}).items():
        if k not in w:
            raise InputError("weights", k, f"keys: {', '.join(w)}")
        w[k] = check_range(f"weights[{k}]", v, 0.0, None)
    muscles = tuple(plant.muscles)
    nm = len(muscles)
    if plant.nu != nm:
        raise InputError("plant", plant.input_names, "muscle inputs only: the predictive OCP "
                         "does not switch a controlled clutch (use a fixed flywheel)")
    if not plant.exact_states:
        raise InputError("plant.spec.fatigue", type(plant.spec.fatigue).__name__,
                         "no Ding 2003 fatigue in the predictive OCP (its force dynamics "
                         "change with the fatigue states)")
    period = 1.0 / f_hz
    T = n * period
    if calcium_data is not None:
        data = np.asarray(calcium_data, float).reshape(n, plant.n_data)
    elif periodic is not None:
        data = plant.calcium_after_pulses(period * np.arange(PREROLL_PULSES + n))[PREROLL_PULSES:]
    else:
        data = plant.calcium_after_pulses(period * np.arange(n))

    controls = plant.control_names
    pairs = tuple((f"amplitude_{m}", f"amplitude_{with_side(split_side(m)[0], 'l')}")
                  for m in muscles if split_side(m)[1] == "r"
                  and with_side(split_side(m)[0], "l") in muscles)
    goals = [G.CadenceGoal("cadence", w["cadence"], target_rad_s=target),
             G.EffortGoal("effort", w["effort"], controls=controls),
             G.CoactivationGoal("coactivation", w["coactivation"], pairs=pairs)]
    if power_weight > 0 or power_mode == "constraint":
        goals.append(G.MeanPowerGoal("power", power_weight if power_weight > 0 else 1.0,
                                     power_mode, target_W=power_W, work_state=POWER_STATE))
    if periodic is not None:
        pp = (G.full_cycle_pairs if periodic == "full" else G.half_cycle_pairs)(plant.state_names)
        goals.append(G.PeriodicityGoal("periodicity", 1.0, "constraint", pairs=pp))

    w0 = target if initial_cadence_rad_s is None else check_range(
        "initial_cadence_rad_s", initial_cadence_rad_s, -20.0, 20.0, "rad/s")
    x0 = plant.rest_state.copy()
    x0[plant.state_index("crank")], x0[plant.state_index("crank_dot")] = initial_crank_rad, w0
    F0 = np.zeros(nm) if initial_forces_N is None else np.asarray(initial_forces_N, float)
    for i, m in enumerate(muscles):
        x0[plant.state_index(f"F_{m}")] = F0[i]
    initial = {"crank": initial_crank_rad, "work_J": 0.0, "viscous_work_J": 0.0}
    if periodic is None:
        initial["crank_dot"] = w0
        initial.update({f"F_{m}": float(F0[i]) for i, m in enumerate(muscles)})
    x_lo, x_hi, x_sc = state_bounds(plant, T, power_W)
    if guess is not None:
        Xg, Pg = (np.asarray(a, float) for a in guess)
        if Xg.shape != (n + 1, plant.nx) or Pg.shape != (n, plant.np_):
            raise InputError("guess", (Xg.shape, Pg.shape),
                             f"needs X ({n + 1}, {plant.nx}) and P ({n}, {plant.np_})")
    else:
        Pg = plant.controls_of_widths(np.full((n, nm), guess_pulse_width_us * 1e-6))
        Xg = rollout(plant, x0, Pg, period, data)     # muscle forces of the guessed pulses
        t = np.arange(n + 1) * period
        Xg[:, plant.state_index("crank")] = initial_crank_rad + target * t
        Xg[:, plant.state_index("crank_dot")] = target
        Xg[:, plant.state_index("work_J")] = power_W * t
        Xg[:, plant.state_index("viscous_work_J")] = power_W * t
    meta = {"muscles": muscles, "cadence_rad_s": target, "power_W": float(power_W),
            "frequency_hz": f_hz, "weights": w, "power_weight": float(power_weight),
            "power_mode": power_mode, "periodic": periodic,
            "pulse_width_bounds_us": (lo_us, hi_us), "revolution_s": 2 * math.pi / target,
            "initial_cadence_rad_s": w0}
    c_lo = plant.controls_of_widths(np.full(nm, lo_us * 1e-6))
    c_hi = plant.controls_of_widths(np.full(nm, hi_us * 1e-6))
    return Formulation(plant, n, period, data, x_lo, x_hi, x_sc, c_lo, c_hi, np.ones(nm),
                       initial, tuple(goals), Xg, np.clip(Pg, c_lo, c_hi), meta)


def with_guess(formulation: Formulation, X, P) -> Formulation:
    """The same problem with another initial guess (physical units)."""
    return dataclasses.replace(formulation, x_guess=np.asarray(X, float),
                               u_guess=np.asarray(P, float))
