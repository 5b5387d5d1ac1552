"""Attractor-dynamics rowing controllers (Ramos 2017 sec. 2.3 and 6.2.2–6.2.4).

**Timing layer** (Schöner & Santos 2001; Ramos eq. 2.22–2.23): two point attractors (the
initial state x_i, Catch, and the target state x_t, Handle Pull) and a Hopf oscillator,

    ẋ = −a|u_i|(x − x_i) + |u_h|(b(m − r²)x − ωy) − a|u_t|(x − x_t),
    ẏ = −a|u_i|y         + |u_h|(b(m − r²)y + ωx) − a|u_t|y,          r² = x² + y²

(eq. 2.23 is printed with −a|u_i|y twice; the second term is the target attractor's, by
symmetry with eq. 2.22). x is the activation: x > 0 stimulates the quadriceps, x < 0 the
hamstrings (sec. 6.2.2); the attractors are at x_i = −0.1 and x_t = +0.1 ("to keep a low
activation during the discrete movements").

**Control layer** — Matsuoka neurons (Table 6.2), t_r ẋ_k = −x_k − β v_k + S_k (the Hopf
neuron also − w u_i − w u_t), u_k = max(0, x_k), t_a v̇_k = −v_k + u_k, with S_h = 1, w = 1,
t_r = 0.1 s, t_a = 20 s, β = 0.009. Inputs (the normalised forms eq. 6.15–6.18, also for the
controllers whose eq. 6.5–6.8 lost their decimal points, SEEDS.md): towards the Handle Pull
(Drive and Handle Pull states) S_i = 0, S_t = 1 − (tanh(10(s_n + 0.7)) + 1)/2; towards the
Catch (Recovery and Catch) S_i = 1 − (tanh(10(0.7 − s_n)) + 1)/2, S_t = 0.

**Frequency and amplitude** (variants, :data:`VARIANTS`):

- ``att`` (eq. 6.9): ω = (1 − q e x) ω_ref, e the distance left to the phase's target in
  Ramos's coordinate (s − s_hp in the Drive, s − s_c in the Recovery; in fesmsk's seat
  coordinate e = s_hp − s and s_c − s), m = 1;
- ``att_amp`` (eq. 6.10–6.12): + m = max(1 − (θ̇_m − ω_ref)|1 − x|, 0), θ̇_m the stroke
  angle's rate (eq. 6.2, by differencing the samples);
- ``att_osc`` (eq. 6.13–6.14): coupled oscillators, ω = ω_ref + a_c1 sin(θ_m − θ_c1),
  θ_c1 = atan2(y, x) (θ_c1 = π at the Catch attractor and 0 at the Handle Pull one, i.e.
  θ_m + π: the coupling slows the oscillator when the motion leads, as Ramos describes);
- ``att_osc_amp``: both.

Parameters: Table 6.3 (GA-tuned by Ramos): attractors a = 8.32, b = 1.34, q = 2.32,
ω_ref = 2.33 rad/s; with oscillators a = 8.32, b = 1.34, a_c1 = 3.50, ω_ref = 2.30 rad/s.
The layers are integrated by RK4 (``substeps`` per sample) with the measurement held.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fesmsk.control.rowing_stroke import DRIVE, HANDLE_PULL, normalised_seat
from fesmsk.errors import check_choice, check_range
from fesmsk.numerics import rk4_step

__all__ = ["AttractorParams", "MatsuokaParams", "AttractorRowingLaw", "VARIANTS",
           "RAMOS2017_TABLE_6_3", "FESMSK_RETUNED", "timing_rhs", "matsuoka_rhs"]

VARIANTS = ("att", "att_amp", "att_osc", "att_osc_amp")


@dataclass(frozen=True)
class AttractorParams:
    """Timing-layer gains and feedback (Table 6.3; SI)."""

    a: float = 8.32
    b: float = 1.34
    q_per_m: float = 2.32
    a_c1_rad_s: float = 3.50
    omega_ref_rad_s: float = 2.33
    x_initial: float = -0.1
    x_target: float = 0.1
    source: str = "Ramos 2017 Table 6.3"


#: Table 6.3: "Attractors" (att, att_amp) and "Attractors + Oscillators" (att_osc, att_osc_amp)
RAMOS2017_TABLE_6_3 = {"att": AttractorParams(), "att_amp": AttractorParams(),
                       "att_osc": AttractorParams(omega_ref_rad_s=2.30),
                       "att_osc_amp": AttractorParams(omega_ref_rad_s=2.30)}


#: Table 6.3 re-tuned by GA on fesmsk's rowing plant (pipelines/ramos2017_rowing/retune.py:
#: population 10, 10 generations, seed 2017, assumed fitness |spm − 24|/24 + stalls + 0.5 mean
#: activation; docs/rowing.md), rounded to 3 decimals. 1.80 m / 75 kg, 10 s: ATT+OSC 24.0
#: strokes/min, no stall (Table 6.3: 1 stroke, 2 stalls); ATT 18.95 (Table 6.3: 13.4).
FESMSK_RETUNED = {
    "att": AttractorParams(a=3.638, b=2.869, q_per_m=1.463, omega_ref_rad_s=3.561,
                           source="fesmsk GA re-tuning of Ramos 2017 Table 6.3 (docs/rowing.md)"),
    "att_osc": AttractorParams(a=2.497, b=4.114, a_c1_rad_s=3.315, omega_ref_rad_s=1.779,
                               source="fesmsk GA re-tuning of Ramos 2017 Table 6.3 "
                                      "(docs/rowing.md)")}


@dataclass(frozen=True)
class MatsuokaParams:
    """Control-layer neurons (Table 6.2 and sec. 6.2.2)."""

    t_r_s: float = 0.1
    t_a_s: float = 20.0
    beta: float = 0.009
    w: float = 1.0
    s_h: float = 1.0


def matsuoka_rhs(n, s_i, s_t, p: MatsuokaParams):
    """d/dt of n = (x_i, x_h, x_t, v_i, v_h, v_t) (Table 6.2)."""
    xi, xh, xt, vi, vh, vt = n
    ui, uh, ut = max(0.0, xi), max(0.0, xh), max(0.0, xt)
    return np.array([(-xi - p.beta * vi + s_i) / p.t_r_s,
                     (-xh - p.w * ui - p.w * ut - p.beta * vh + p.s_h) / p.t_r_s,
                     (-xt - p.beta * vt + s_t) / p.t_r_s,
                     (-vi + ui) / p.t_a_s, (-vh + uh) / p.t_a_s, (-vt + ut) / p.t_a_s])


def timing_rhs(z, u, omega, m, p: AttractorParams):
    """d/dt of z = (x, y) (eq. 2.22–2.23 / 6.11–6.12) for neuron activities u = (u_i, u_h, u_t)."""
    x, y = z
    ui, uh, ut = (abs(v) for v in u)
    r2 = x * x + y * y
    return np.array([-p.a * ui * (x - p.x_initial) + uh * (p.b * (m - r2) * x - omega * y)
                     - p.a * ut * (x - p.x_target),
                     -p.a * ui * y + uh * (p.b * (m - r2) * y + omega * x) - p.a * ut * y])


class AttractorRowingLaw:
    """Ramos's attractor controllers on the stroke state machine (module docstring)."""

    def __init__(self, variant: str = "att", params: AttractorParams | None = None,
                 neurons: MatsuokaParams | None = None, ts_s: float = 0.02, substeps: int = 10):
        self.variant = check_choice("variant", variant, VARIANTS)
        self.p = params if params is not None else RAMOS2017_TABLE_6_3[variant]
        self.n_p = neurons if neurons is not None else MatsuokaParams()
        self.ts_s = float(ts_s)
        self.substeps = int(check_range("substeps", substeps, 1, 1000))
        self.name = variant
        self.reset()

    def reset(self) -> None:
        # start at the Catch: [S_i, S_t] = [1, 0] settled (Fig. 6.7's initial inputs)
        self.neurons = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        self.z = np.array([self.p.x_initial, 0.0])
        self._theta_prev = None
        self.omega = self.p.omega_ref_rad_s
        self.m = 1.0
        self.inputs = (1.0, 0.0)

    def _inputs(self, state, s_n):
        if state in (DRIVE, HANDLE_PULL):         # towards the Handle Pull, eq. 6.15–6.16
            return 0.0, 1.0 - (math.tanh(10.0 * (s_n + 0.7)) + 1.0) / 2.0
        return 1.0 - (math.tanh(10.0 * (0.7 - s_n)) + 1.0) / 2.0, 0.0    # eq. 6.17–6.18

    def update(self, meas) -> tuple[float, float]:
        p = self.p
        s_n = float(normalised_seat(meas.seat_m, meas.catch_m, meas.handle_pull_m))
        s_i, s_t = self._inputs(meas.state, s_n)
        self.inputs = (s_i, s_t)
        th = meas.stroke_angle_rad
        if self._theta_prev is None:
            th_dot = 0.0
        else:
            d = (th - self._theta_prev + math.pi) % (2 * math.pi) - math.pi
            th_dot = d / self.ts_s
        self._theta_prev = th
        osc = self.variant in ("att_osc", "att_osc_amp")
        amp = self.variant in ("att_amp", "att_osc_amp")
        if meas.state in (DRIVE, HANDLE_PULL):
            e = meas.handle_pull_m - meas.seat_m
        else:
            e = meas.catch_m - meas.seat_m
        h = self.ts_s / self.substeps
        for _ in range(self.substeps):
            self.neurons = rk4_step(lambda _t, n: matsuoka_rhs(n, s_i, s_t, self.n_p), 0.0,
                                    self.neurons, h)
            u = np.maximum(self.neurons[:3], 0.0)

            def rhs(_t, z):
                x, y = z
                if osc:                                   # eq. 6.13–6.14
                    omega = p.omega_ref_rad_s + p.a_c1_rad_s * math.sin(th - math.atan2(y, x))
                else:                                     # eq. 6.9
                    omega = (1.0 - p.q_per_m * e * x) * p.omega_ref_rad_s
                m = max(1.0 - (th_dot - p.omega_ref_rad_s) * abs(1.0 - x), 0.0) if amp else 1.0
                return timing_rhs(z, u, omega, m, p)      # eq. 2.22–2.23 / 6.11–6.12

            self.z = rk4_step(rhs, 0.0, self.z, h)
        x, y = self.z
        self.omega = (p.omega_ref_rad_s + p.a_c1_rad_s * math.sin(th - math.atan2(y, x)) if osc
                      else (1.0 - p.q_per_m * e * x) * p.omega_ref_rad_s)
        self.m = max(1.0 - (th_dot - p.omega_ref_rad_s) * abs(1.0 - x), 0.0) if amp else 1.0
        return float(np.clip(x, 0.0, 1.0)), float(np.clip(-x, 0.0, 1.0))

    @property
    def oscillator_angle_rad(self) -> float:
        """θ_c1 = atan2(y, x) (eq. 6.13), wrapped to [0, 2π)."""
        return float(math.atan2(self.z[1], self.z[0]) % (2 * math.pi))

    def describe(self) -> dict:
        return {"kind": "attractor", "variant": self.variant, "ts_s": self.ts_s,
                "params": dict(self.p.__dict__), "neurons": dict(self.n_p.__dict__),
                "source": "Ramos 2017 eq. 2.22-2.23, 6.9-6.18, Tables 6.2-6.3"}

