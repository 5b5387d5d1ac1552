"""Rothe 2001's controller design on a plant: PRBS experiment → ARX model → RST law.

Rothe identified his tricycle from PRBS runs about operating points of 45, 60 and 75 %
intensity (±15 %, T_s = 0.1 s, sec. 4.1–4.4) and designed the RST controller on the model
(sec. 4.5). :func:`identify_arx` runs that experiment on a compiled plant in simulation: the
plant's own window layer (Rothe's windows, delay compensation) at the intensity a seeded PRBS
sets, the cadence read through Rothe's encoder chain at T_s, a settling phase at the operating
point first; the data are split into estimation and validation halves and the structure is
chosen as Rothe chose it (fewest parameters within 2 % of the best validation error,
:func:`fesmsk.control.arx.select_structure`). :func:`rst_law_for_plant` designs an
:class:`~fesmsk.control.rst.RSTLaw` on the model (damping and rise time: Rothe's Fig. 4.8
setting ζ = 1.0, t_r = 5 s by default). Results are cached per (plant, options).
"""

from __future__ import annotations

import math

import numpy as np

from fesmsk.control.base import CadenceLaw, LawOutput
from fesmsk.errors import InputError, check_range

__all__ = ["identify_arx", "rst_law_for_plant", "SequenceLaw"]

_CACHE: dict = {}


class SequenceLaw(CadenceLaw):
    """Open loop: sample k gets intensity ``u[k]`` (then the last value)."""

    name = "sequence"

    def __init__(self, u, ts_s: float):
        self.u = np.asarray(u, float)
        if self.u.ndim != 1 or self.u.size == 0 or np.any((self.u < 0) | (self.u > 1)):
            raise InputError("u", "sequence", "a non-empty 1-D sequence in [0, 1]")
        self.ts_s = float(ts_s)
        self.reset()

    def reset(self):
        self.k = 0

    def update(self, m):
        u = self.u[min(self.k, self.u.size - 1)]
        self.k += 1
        return LawOutput(float(u))


def identify_arx(plant, *, ts_s: float = 0.1, operating_point: float = 0.60,
                 amplitude: float = 0.15, duration_s: float = 60.0, settle_s: float = 10.0,
                 min_hold: int = 5, seed: int = 2001, delay_s: float = 0.2,
                 structures=((1, 2), (1, 2), (1, 2, 3, 4))):
    """(ArxModel, info) of a PRBS experiment on ``plant`` (module docstring)."""
    from fesmsk.control.arx import prbs, select_structure  # noqa: PLC0415
    from fesmsk.control.build import closed_loop, rothe_windows, rothe_zero_of  # noqa: PLC0415
    from fesmsk.control.sensors import RotheEncoder  # noqa: PLC0415
    from fesmsk.sim import SimulationOptions, simulate  # noqa: PLC0415

    u0 = check_range("operating_point", operating_point, 0.1, 0.9)
    a = check_range("amplitude", amplitude, 0.01, min(u0, 1 - u0))
    T = check_range("duration_s", duration_s, 10.0, 600.0, "s")
    key = (plant.spec, ts_s, u0, a, T, settle_s, min_hold, seed, delay_s, structures)
    if key in _CACHE:
        return _CACHE[key]
    n_settle = int(round(settle_s / ts_s))
    n = int(round(T / ts_s))
    u = np.concatenate([np.full(n_settle, u0),
                        prbs(n, levels=(u0 - a, u0 + a), seed=seed, min_hold=min_hold)])
    law = SequenceLaw(u, ts_s)
    prog = closed_loop(plant, law, rothe_windows(plant, delay_s), 0.0,
                       sensor=RotheEncoder(rothe_zero_of(plant), ts_s=ts_s))
    # start rolling near the operating point's cadence (Rothe's start-up motor)
    tr = simulate(plant, prog, SimulationOptions(
        (n_settle + n) * ts_s, initial_qdot=3.5, output_dt_s=ts_s))
    y = tr.measured_velocity_rad_s[n_settle:n_settle + n]
    uu = tr.intensity[n_settle:n_settle + n]
    if y.size < n or not np.all(np.isfinite(y)) or np.min(tr.crank_velocity_rad_s) <= 0:
        raise InputError("identification experiment", f"{u0:g} ± {a:g}",
                         "the crank stalled or the run was short; raise the operating point")
    half = n // 2
    search = select_structure(uu[:half], y[:half], ts_s, *structures,
                              u_val=uu[half:], y_val=y[half:])
    model = search.best
    info = {"operating_point": u0, "amplitude": a, "duration_s": T, "ts_s": ts_s,
            "structure": list(model.structure), "u0": model.u0, "y0_rad_s": model.y0,
            "validation_error_rad_s": float(search.errors[model.structure]),
            "mean_cadence_rpm": float(np.mean(y) * 30 / math.pi), "seed": seed,
            "source": "Rothe 2001 sec. 4.1-4.4 (PRBS +-15 % at T_s = 0.1 s, ARX, least "
                      "squares) on the fesmsk plant"}
    _CACHE[key] = (model, info)
    return model, info


def rst_law_for_plant(plant, ts_s: float = 0.1, damping: float = 1.0, rise_time_s: float = 5.0,
                      **identify):
    """An :class:`~fesmsk.control.rst.RSTLaw` designed on the plant's identified ARX model."""
    from fesmsk.control.rst import RSTLaw, design_rst  # noqa: PLC0415

    model, info = identify_arx(plant, ts_s=ts_s, **identify)
    law = RSTLaw(design_rst(model, damping, rise_time_s))
    law.identification = info
    return law
