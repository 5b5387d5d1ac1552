"""The stimulator: channel intensities to pulse widths, within the device's limits.

Rothe 2001 (sec. 2.3, 3.2.5): intensity u in % → pulse width 5u µs at a fixed current
(60 mA), saturated at 500 µs; six channels (quadriceps, hamstrings, gluteals per side).
Ramos 2017 excites OpenSim muscles directly with u ∈ [0, 1]; in fesmsk every controller
drives Ding 2007 muscles through pulse widths, so u ∈ [0, 1] maps to a width by the same
linear law: p = min(100 u · ``us_per_percent``, ``max_pulse_width_us``) µs. Pulses at
``frequency_hz`` (Rothe: 20 Hz … ; Ramos 33 Hz after Abdulla; Coelho 2025: 35 Hz).

Channel sets (Ramos 2017 ch. 5: QH = quadriceps + hamstrings, QHG = + gluteus; Abdulla 2021:
quadriceps only) name which electrode channels exist; :data:`CHANNEL_SETS` per side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fesmsk.errors import InputError, check_choice, check_range

__all__ = ["Stimulator", "DingLinearStimulator", "CHANNEL_SETS", "channel_set",
           "ROTHE2001_STIMULATOR"]

#: electrode channel sets, right-leg names; the left leg has the same channels.
CHANNEL_SETS = {"Q": ("quadriceps",), "QH": ("quadriceps", "hamstrings"),
                "QHG": ("quadriceps", "hamstrings", "gluteals")}


def channel_set(name: str) -> tuple:
    """The channels of a set name (``Q``, ``QH``, ``QHG``; case-insensitive)."""
    return CHANNEL_SETS[check_choice("channel set", str(name).upper(), tuple(CHANNEL_SETS))]


@dataclass(frozen=True)
class Stimulator:
    """Pulse-width law and limits (see module docstring); SI inside except the ``_us`` names."""

    max_pulse_width_us: float = 500.0
    us_per_percent: float = 5.0
    frequency_hz: float = 35.0
    current_mA: float = 60.0
    source: str = "Rothe 2001 sec. 2.3/3.2.5 (5 µs per %, 500 µs cap, 60 mA)"

    def __post_init__(self):
        check_range("stimulator.max_pulse_width_us", self.max_pulse_width_us, 1.0, 1200.0, "µs")
        check_range("stimulator.us_per_percent", self.us_per_percent, 0.01, 100.0, "µs/%")
        check_range("stimulator.frequency_hz", self.frequency_hz, 1.0, 100.0, "Hz")
        check_range("stimulator.current_mA", self.current_mA, 0.0, 200.0, "mA")

    def width_s(self, intensity) -> np.ndarray:
        """Pulse width (s) of intensity u (clipped to [0, 1]), vectorised (a scalar by a float
        path: the same arithmetic)."""
        if np.ndim(intensity) == 0:
            u = min(max(float(intensity), 0.0), 1.0)
            return np.float64(min(100.0 * u * self.us_per_percent, self.max_pulse_width_us)
                              * 1e-6)
        u = np.clip(np.asarray(intensity, float), 0.0, 1.0)
        return np.minimum(100.0 * u * self.us_per_percent, self.max_pulse_width_us) * 1e-6

    @property
    def full_scale_intensity(self) -> float:
        """The intensity at which the width saturates (1 with Rothe's 5 µs/% and 500 µs)."""
        return min(1.0, self.max_pulse_width_us / (100.0 * self.us_per_percent))

    def muscle_widths_s(self, channel_intensity: dict, channel_index: dict, n_muscles: int
                        ) -> np.ndarray:
        """One width per plant muscle: every muscle of a channel gets the channel's pulse."""
        out = np.zeros(int(n_muscles))
        for ch, u in channel_intensity.items():
            if ch not in channel_index:
                raise InputError("channel", ch, f"one of {', '.join(channel_index)}")
            if u > 0:
                out[channel_index[ch]] = float(self.width_s(u))
        return out


ROTHE2001_STIMULATOR = Stimulator()


@dataclass(frozen=True)
class DingLinearStimulator(Stimulator):
    """A stimulator whose intensity is linear in the Ding force: u ∈ [0, 1] → the width p
    with ρ(p) = 1 − exp(−(p − p_d0)/p_dt) = u ρ(p_max) (Coelho 2025 eq. 4 inverted):

        p = p_d0 − p_dt ln(1 − u ρ(p_max)),

    so the amplitude A = a ρ(p), hence the steady Ding force, is proportional to u and u = 1
    gives p_max (``max_pulse_width_us``). Ramos 2017 (ch. 6) drives OpenSim excitations
    u ∈ [0, 1] directly; this is fesmsk's reading of "activation u" on Ding muscles (an
    excitation 0.25 would be a sub-threshold 125 µs pulse on Rothe's linear 5 µs/% law).
    ``us_per_percent`` is unused by the law (kept = p_max/100 for the logs)."""

    max_pulse_width_us: float = 1200.0
    us_per_percent: float = 12.0
    frequency_hz: float = 50.0
    pd0_us: float = 131.405
    pdt_us: float = 194.138
    source: str = ("Ding 2007 eq. 4 inverted (p_d0, p_dt: Ding 2007 averages); linear force "
                   "in u as Ramos 2017's direct excitations")

    @property
    def _rho_max(self) -> float:
        return 1.0 - float(np.exp(-(self.max_pulse_width_us - self.pd0_us) / self.pdt_us))

    def width_s(self, intensity) -> np.ndarray:
        u = np.clip(np.asarray(intensity, float), 0.0, 1.0)
        return (self.pd0_us - self.pdt_us * np.log1p(-u * self._rho_max)) * 1e-6

    def intensity_of_width(self, width_s) -> np.ndarray:
        """Inverse of :meth:`width_s` (0 for widths ≤ p_d0)."""
        w = np.asarray(width_s, float) * 1e6
        rho = np.where(w > self.pd0_us, 1.0 - np.exp(-(w - self.pd0_us) / self.pdt_us), 0.0)
        return rho / self._rho_max

    @property
    def full_scale_intensity(self) -> float:
        return 1.0
