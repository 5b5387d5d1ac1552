"""Goals of the predictive OCP: small named, weighted objects with an explicit mode.

Each goal sees the node states X (nx × N+1) and interval controls U (nu × N) of any
transcription through a :class:`GoalContext` and returns, in ``mode='cost'``, one
dimensionless-by-construction scalar J_i (the objective is Σ w_i J_i), or, in
``mode='constraint'``, a residual vector g with bounds (Moco's cost / endpoint-constraint
modes). Normalisations (docs/predictive.md):

- :class:`CadenceGoal` (Coelho 2025 eq. 7, ω1 term): J = (1/N) Σ_{k=0}^{N−1} (θ̇_k − θ̇*)²
  in rad²/s² (the mean over the nodes, so that w keeps its meaning for any horizon);
  constraint: mean node cadence = θ̇*.
- :class:`EffortGoal` (ω2 term): J = 1/(N n_m) Σ_k Σ_m ũ_{k,m}², ũ = (p_d − p_min)/(p_max − p_min)
  the pulse width normalised to its bounds (0 at 86 µs, 1 at 1200 µs); with amplitude
  controls ρ the width is p_d(ρ) = p_d0 − p_dt ln(1 − ρ), so an "off" pulse (ρ = 0) counts
  at p_d0 = 131.4 µs (ũ = 0.041) instead of 86 µs (docs/predictive.md).
- :class:`CoactivationGoal` (ω3 term, c of eq. 7): J = 1/(N n_p) Σ_k Σ_pairs (ũ_{k,m_r} ũ_{k,m_l})²,
  the product of the normalised widths of homologous muscles of the two legs.
- :class:`MeanPowerGoal`: P̄ = (W_N − W_0)/T with W the integrated muscle crank work;
  cost J = ((P̄ − P*)/P*)², constraint P̄ = P*.
- :class:`StateTrackingGoal`: J = (1/N) Σ_k ((x_k − r_k)/scale)², a state against a reference
  per node (the rowing stroke's seat trajectory).
- :class:`PeriodicityGoal` (Moco's MocoPeriodicityGoal): pairs (end state, start state,
  offset): x_end(T) − x_start(0) − offset = 0, e.g. crank +2π, or crank +π with the
  left/right muscle states swapped (half-cycle symmetry); cost mode: mean squared residual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from fesmsk.errors import InputError, check_choice
from fesmsk.muscles.channels import split_side, with_side

__all__ = ["GoalContext", "CadenceGoal", "EffortGoal", "ControlSquaredGoal", "CoactivationGoal",
           "MeanPowerGoal", "StateTrackingGoal",
           "PeriodicityGoal", "full_cycle_pairs", "half_cycle_pairs"]

MODES = ("cost", "constraint")


class GoalContext:
    """Access to node states/controls of a transcribed problem, by exact name."""

    def __init__(self, formulation, X, U):
        self.f, self.X, self.U = formulation, X, U
        self.N = formulation.n_intervals
        self._widths = None

    def state(self, name):
        return self.X[self.f.plant.state_index(name), :]

    def control(self, name):
        return self.U[self.f.plant.control_index(name), :]

    def normalised_control(self, name):
        """The control normalised to [0, 1] over its bounds; for FES amplitude controls the
        pulse width p(ρ) normalised to the problem's pulse-width bounds (Coelho 2025 eq. 7)."""
        i = self.f.plant.control_index(name)
        width = self.f.plant.functions.get("pulse_width")
        if width is not None and "pulse_width_bounds_us" in self.f.meta:
            if self._widths is None:
                self._widths = width(self.U)
            lo, hi = (1e-6 * v for v in self.f.meta["pulse_width_bounds_us"])
            return (self._widths[i, :] - lo) / (hi - lo)
        lo, hi = self.f.u_lower[i], self.f.u_upper[i]
        return (self.U[i, :] - lo) / (hi - lo)


@dataclass(frozen=True)
class _Goal:
    name: str
    weight: float = 1.0
    mode: str = "cost"

    def __post_init__(self):
        check_choice(f"{self.name}.mode", self.mode, MODES)
        if not (np.isfinite(self.weight) and self.weight >= 0):
            raise InputError(f"{self.name}.weight", self.weight, "must be finite and >= 0")

    def cost(self, ctx):               # pragma: no cover - interface
        raise NotImplementedError

    def constraint(self, ctx):         # (g, lb, ub)
        raise InputError(f"{self.name}.mode", "constraint", "this goal is cost-only")


@dataclass(frozen=True)
class CadenceGoal(_Goal):
    """Track a constant crank velocity ``target_rad_s`` (state ``state``)."""

    target_rad_s: float = 4.4
    state: str = "crank_dot"

    def cost(self, ctx):
        w = ctx.state(self.state)[:, :ctx.N]
        return ca.sumsqr(w - self.target_rad_s) / ctx.N

    def constraint(self, ctx):
        w = ctx.state(self.state)[:, :ctx.N]
        return ca.sum2(w) / ctx.N - self.target_rad_s, 0.0, 0.0


@dataclass(frozen=True)
class EffortGoal(_Goal):
    """Mean squared normalised control over ``controls``."""

    controls: tuple = ()

    def cost(self, ctx):
        terms = [ca.sumsqr(ctx.normalised_control(c)) for c in self.controls]
        return sum(terms) / (ctx.N * max(len(self.controls), 1))


@dataclass(frozen=True)
class ControlSquaredGoal(_Goal):
    """∫ Σ_c u_c² dt over piecewise-constant controls (Moco's MocoControlGoal): Σ_k Σ_c
    u_{k,c}² h, over ``controls`` (all when empty)."""

    controls: tuple = ()

    def cost(self, ctx):
        names = self.controls or ctx.f.plant.control_names
        return sum(ca.sumsqr(ctx.control(c)) for c in names) * ctx.f.interval_s


@dataclass(frozen=True)
class CoactivationGoal(_Goal):
    """Mean squared product of the normalised controls of each (right, left) pair."""

    pairs: tuple = ()

    def cost(self, ctx):
        terms = [ca.sumsqr(ctx.normalised_control(a) * ctx.normalised_control(b))
                 for a, b in self.pairs]
        return sum(terms) / (ctx.N * max(len(self.pairs), 1))


@dataclass(frozen=True)
class MeanPowerGoal(_Goal):
    """Mean muscle power (W) over the horizon from the work state ``work_state``."""

    target_W: float = 20.0
    work_state: str = "work_J"

    def __post_init__(self):
        super().__post_init__()
        if not self.target_W > 0:
            raise InputError(f"{self.name}.target_W", self.target_W, "must be > 0 W")

    def mean_power(self, ctx):
        W = ctx.state(self.work_state)
        return (W[:, -1] - W[:, 0]) / ctx.f.duration_s

    def cost(self, ctx):
        return ((self.mean_power(ctx) - self.target_W) / self.target_W) ** 2

    def constraint(self, ctx):
        return self.mean_power(ctx) - self.target_W, 0.0, 0.0


@dataclass(frozen=True)
class StateTrackingGoal(_Goal):
    """Track a reference per node: J = (1/N) Σ_{k<N} ((x_k − r_k)/scale)² (``reference``: N
    or N+1 values; ``scale`` makes J dimensionless, e.g. the rowing stroke's seat travel)."""

    state: str = "seat"
    reference: tuple = ()
    scale: float = 1.0

    def cost(self, ctx):
        r = np.asarray(self.reference, float)[:ctx.N]
        if r.size != ctx.N:
            raise InputError(f"{self.name}.reference", r.size, f"needs >= {ctx.N} values")
        x = ctx.state(self.state)[:, :ctx.N]
        return ca.sumsqr((x - ca.DM(r).T) / self.scale) / ctx.N


@dataclass(frozen=True)
class PeriodicityGoal(_Goal):
    """x_end(T) − x_start(0) − offset = 0 for each (end, start, offset) in ``pairs``."""

    pairs: tuple = ()
    mode: str = "constraint"

    def residual(self, ctx):
        return ca.vertcat(*[ctx.state(a)[:, -1] - ctx.state(b)[:, 0] - off
                            for a, b, off in self.pairs])

    def cost(self, ctx):
        return ca.sumsqr(self.residual(ctx)) / max(len(self.pairs), 1)

    def constraint(self, ctx):
        return self.residual(ctx), 0.0, 0.0


WORK_STATES = ("work_J", "viscous_work_J", "load_work_J")


def full_cycle_pairs(states, crank="crank", skip=WORK_STATES):
    """Periodicity over one revolution: crank +2π, every other state equal."""
    return tuple((s, s, 2 * math.pi if s == crank else 0.0) for s in states if s not in skip)


def half_cycle_pairs(states, crank="crank", skip=WORK_STATES):
    """Half-revolution symmetry: crank +π, '<x>_r' at T = '<x>_l' at 0 and vice versa."""
    out = []
    for s in states:
        if s in skip:
            continue
        if s == crank:
            out.append((s, s, math.pi))
        elif s.endswith(("_r", "_l")):
            base, side = split_side(s, "state")
            out.append((s, with_side(base, "l" if side == "r" else "r"), 0.0))
        else:
            out.append((s, s, 0.0))
    return tuple(out)
