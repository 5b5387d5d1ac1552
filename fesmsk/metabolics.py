"""Muscle metabolic energy rate (Umberger, Gerritsen & Martin 2003) and work efficiency.

Umberger BR, Gerritsen KGM, Martin PE (2003) A model of human muscle energy expenditure.
Comput Methods Biomech Biomed Eng 6(2):99-111. Per muscle, in W/kg of muscle (eq. 1, the
paper's numbering as quoted in Ramos 2017 eq. 4.4):

    Ė = ḣ_AM + ḣ_SL + ẇ

- A = u if u > a else (u + a)/2: heat rises with the excitation u, falls with the activation a;
- ḣ_AM = (128 f_FT + 25) · A^0.6 · S            (1.28·%FT + 25; 25 W/kg slow, 153 W/kg fast),
  × (0.4 + 0.6 F_iso) on the descending limb (l̃ > 1);
- shortening (v ≤ 0): ḣ_SL = [min(−α_ST ṽ, 4·25) (1 − f_FT) − α_FT ṽ f_FT] · A² · S,
  lengthening (v > 0): ḣ_SL = α_L ṽ · A · S, both × F_iso when l̃ > 1;
  ṽ = v_CE / l_opt (l_opt/s, lengthening > 0), α_ST = 4·25 / v_max,ST, α_FT = 1·153 / v_max,FT,
  α_L = 4 α_ST, v_max,FT = 12 l_opt/s, v_max,ST = v_max,FT / 2.5;
- ẇ = −F_CE v_CE / m (negative work counted in 2003);
- the heat rate ḣ_AM + ḣ_SL is not allowed below 1 W/kg (p. 104; OpenSim's reading);
- S = 1.5 for primarily aerobic work (1.0 anaerobic); m = F_max/σ · ρ · l_opt.

:data:`UMBERGER2010` is Umberger 2010 (J R Soc Interface 7:1329): negative work excluded
from ẇ and α_L = 0.3 α_ST (OpenSim's probe with ``include_negative_mechanical_work=false``).
F_CE is the active fibre force along the fibre (no passive force, no cos α), v_CE the fibre
velocity along the fibre, shortening negative (the sign of
:meth:`fesmsk.muscles.layer.MuscleLayer.fibre_state`). Efficiency: Ramos 2017 eq. 4.5 /
Abdulla 2021 eq. 2, η = W / E × 100 %. Readings and choices: docs/metabolics.md.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from fesmsk._backend import is_symbolic, ops
from fesmsk.errors import InputError, check_range

__all__ = ["UmbergerParams", "UMBERGER2003", "UMBERGER2010", "muscle_mass_kg",
           "umberger2003_rates", "energy_J", "work_J", "efficiency_pct", "MuscleEnergetics",
           "load_fibre_types", "layer_energetics", "layer_rates", "layer_mtu_power_W"]


@dataclass(frozen=True)
class UmbergerParams:
    """Constants of the Umberger 2003 energy model (SI; heat rates in W per kg of muscle)."""

    aerobic_scale: float = 1.5                    # S: 1.5 aerobic, 1.0 anaerobic
    h_am_slow_W_per_kg: float = 25.0              # ḣ_AM at %FT = 0
    h_am_fast_slope_W_per_kg: float = 128.0       # 1.28 W/kg per %FT: ḣ_AM(FT) = 153 W/kg
    am_exponent: float = 0.6                      # A^0.6
    v_max_fast_lopt_per_s: float = 12.0           # v_CE(max) of fast fibres
    v_max_slow_lopt_per_s: float = 12.0 / 2.5     # slow fibres: 2.5 × slower (4.8 l_opt/s)
    shortening_slow_max_W_per_kg: float = 100.0   # 4 × 25: slow shortening heat at v_max,ST
    shortening_fast_max_W_per_kg: float = 153.0   # 1 × 153: fast shortening heat at v_max,FT
    shortening_exponent: float = 2.0              # A² (shortening)
    lengthening_ratio: float = 4.0                # α_L / α_ST: 4.0 (2003), 0.3 (2010)
    lengthening_exponent: float = 1.0             # A (lengthening)
    descending_am_fraction: float = 0.4           # ḣ_AM (0.4 + 0.6 F_iso) for l̃ > 1
    heat_floor_W_per_kg: float = 1.0              # ḣ_AM + ḣ_SL ≥ 1 W/kg
    include_negative_work: bool = True            # 2003: ẇ < 0 when lengthening
    specific_tension_Pa: float = 0.25e6           # σ (mammalian muscle)
    density_kg_per_m3: float = 1059.7             # ρ
    version: str = "2003"
    source: str = ("Umberger, Gerritsen & Martin 2003, Comput Methods Biomech Biomed Eng "
                   "6:99-111 (constants as in OpenSim Umberger2010MuscleMetabolicsProbe)")

    def __post_init__(self):
        for name in ("aerobic_scale", "h_am_slow_W_per_kg", "v_max_fast_lopt_per_s",
                     "v_max_slow_lopt_per_s", "specific_tension_Pa", "density_kg_per_m3"):
            check_range(f"UmbergerParams.{name}", getattr(self, name), 1e-12, None)
        for name in ("h_am_fast_slope_W_per_kg", "am_exponent", "shortening_slow_max_W_per_kg",
                     "shortening_fast_max_W_per_kg", "shortening_exponent", "lengthening_ratio",
                     "lengthening_exponent", "heat_floor_W_per_kg"):
            check_range(f"UmbergerParams.{name}", getattr(self, name), 0.0, None)
        check_range("UmbergerParams.descending_am_fraction", self.descending_am_fraction, 0, 1)


UMBERGER2003 = UmbergerParams()
UMBERGER2010 = replace(UMBERGER2003, lengthening_ratio=0.3, include_negative_work=False,
                       version="2010", source="Umberger 2010, J R Soc Interface 7:1329-1340 "
                       "(2003 model without negative work, alpha_L = 0.3 alpha_ST)")


def muscle_mass_kg(f_max_N, l_opt_m, specific_tension_Pa=UMBERGER2003.specific_tension_Pa,
                   density_kg_per_m3=UMBERGER2003.density_kg_per_m3):
    """Muscle mass m = F_max / σ · ρ · l_opt (kg): PCSA × optimal fibre length × density."""
    f, lo = _positive("f_max_N", f_max_N), _positive("l_opt_m", l_opt_m)
    sigma = check_range("specific_tension_Pa", specific_tension_Pa, 1e-12, None, "Pa")
    rho = check_range("density_kg_per_m3", density_kg_per_m3, 1e-12, None, "kg/m^3")
    m = f / sigma * rho * lo
    return float(m) if np.ndim(m) == 0 else m


def umberger2003_rates(excitation, activation, l_norm, v_ce_m_s, f_ce_N, f_iso, mass_kg,
                       l_opt_m, fast_twitch_fraction, params: UmbergerParams = UMBERGER2003):
    """Energy rates (W) per muscle: {'h_am_W', 'h_sl_W', 'w_dot_W', 'total_W'} (module eq.).

    ``excitation`` u (None: u = a, the reading for FES-driven muscles without a neural
    excitation), ``activation`` a in [0, 1]; ``l_norm`` l̃ = l_CE/l_opt; ``v_ce_m_s`` fibre
    velocity (m/s, lengthening > 0); ``f_ce_N`` active fibre force along the fibre (N, ≥ 0);
    ``f_iso`` the normalised active force-length factor f_L(l̃) (dimensionless); ``mass_kg``,
    ``l_opt_m``, ``fast_twitch_fraction`` per muscle. numpy: arrays broadcast (N, m) against
    (m,); CasADi: SX/MX column expressions (no input checks). ``total_W`` = max(ḣ_AM + ḣ_SL,
    floor)·m + ẇ·m, so it exceeds the sum of the three terms where the floor acts.
    """
    p = params
    args = (excitation, activation, l_norm, v_ce_m_s, f_ce_N, f_iso, mass_kg, l_opt_m,
            fast_twitch_fraction)
    if is_symbolic(*args):
        a, l_n, v, f_ce, f_iso, m, l_opt, ft = (
            x if is_symbolic(x) else ca.DM(np.asarray(x, float)) for x in args[1:])
        u = a if excitation is None else (excitation if is_symbolic(excitation)
                                          else ca.DM(np.asarray(excitation, float)))
    else:
        u, a, l_n, v, f_ce, f_iso, m, l_opt, ft = _checked(*args)
    xp = ops(u, a, l_n, v, f_ce)
    A = xp.where(u > a, u, 0.5 * (u + a))
    descending = l_n > 1.0
    S = p.aerobic_scale
    h_am0 = p.h_am_slow_W_per_kg + p.h_am_fast_slope_W_per_kg * ft
    h_am = xp.where(descending, h_am0 * (p.descending_am_fraction
                                         + (1.0 - p.descending_am_fraction) * f_iso), h_am0)
    h_am = h_am * A ** p.am_exponent * S
    v_l = v / l_opt                                            # l_opt/s, lengthening > 0
    alpha_st = p.shortening_slow_max_W_per_kg / p.v_max_slow_lopt_per_s
    alpha_ft = p.shortening_fast_max_W_per_kg / p.v_max_fast_lopt_per_s
    slow = xp.fmin(-alpha_st * v_l, p.shortening_slow_max_W_per_kg)   # slow fibres saturate
    shortening = (slow * (1.0 - ft) - alpha_ft * v_l * ft) * A ** p.shortening_exponent
    lengthening = p.lengthening_ratio * alpha_st * v_l * A ** p.lengthening_exponent
    h_sl = xp.where(v_l <= 0, shortening, lengthening) * S
    h_sl = xp.where(descending, h_sl * f_iso, h_sl)
    w_dot = -f_ce * v / m
    if not p.include_negative_work:
        w_dot = xp.fmax(w_dot, 0.0)
    heat = xp.fmax(h_am + h_sl, p.heat_floor_W_per_kg)
    return {"h_am_W": h_am * m, "h_sl_W": h_sl * m, "w_dot_W": w_dot * m,
            "total_W": (heat + w_dot) * m}


def energy_J(t_s, rates):
    """Trapezoid integral over time (axis 0) of a rate in W, or of each entry of a rates dict.

    ``rates``: array (N,) / (N, m) -> J (scalar / (m,)); a dict from
    :func:`umberger2003_rates` -> {'h_am_J', 'h_sl_J', 'w_dot_J', 'total_J'}.
    """
    if isinstance(rates, dict):
        return {k[:-2] + "_J" if k.endswith("_W") else k: energy_J(t_s, v)
                for k, v in rates.items()}
    t = np.asarray(t_s, float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise InputError("t_s", t_s, "must be a strictly increasing 1-D array of >= 2 times (s)")
    P = np.asarray(rates, float)
    if P.shape[:1] != t.shape or not np.all(np.isfinite(P)):
        raise InputError("rates", P.shape, f"need finite values with {t.size} rows (one per time)")
    return np.trapezoid(P, t, axis=0)


def work_J(t_s, power_W, include_negative: bool = False):
    """Mechanical work (J) of a power trace: ∫ max(P, 0) dt (Ramos 2017 sec. 5.4: negative work
    not counted), or the net ∫ P dt with ``include_negative``."""
    P = np.asarray(power_W, float)
    return energy_J(t_s, P if include_negative else np.maximum(P, 0.0))


def efficiency_pct(work_J, energy_J):
    """η = W / E × 100 (Ramos 2017 eq. 4.5, Abdulla 2021 eq. 2); E > 0 J required.

    A negative ``work_J`` (net work absorbed) gives a negative efficiency, not an error.
    """
    w = check_range("work_J", work_J, None, None, "J")
    e = check_range("energy_J", energy_J, None, None, "J")
    if not e > 0:
        raise InputError("energy_J", energy_J, "must be > 0 J (the metabolic energy)")
    return 100.0 * w / e


# ---------------------------------------------------------------------------------------------
# Muscle layer helpers (gait10dof18musc): masses, fibre types, rates from MTU kinematics
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MuscleEnergetics:
    """Per-muscle constants of the energy model, in the layer's muscle order."""

    names: tuple
    mass_kg: tuple
    fast_twitch_fraction: tuple
    l_opt_m: tuple
    source: str

    def by_name(self) -> dict:
        """{muscle: {'mass_kg', 'fast_twitch_fraction', 'l_opt_m'}}."""
        return {n: {"mass_kg": m, "fast_twitch_fraction": f, "l_opt_m": lo}
                for n, m, f, lo in zip(self.names, self.mass_kg, self.fast_twitch_fraction,
                                       self.l_opt_m)}


def load_fibre_types(name: str = "gait10dof18musc_fibre_types") -> tuple[dict, str]:
    """({base muscle: fast-twitch fraction}, source) from ``models/muscles/<name>.yaml``."""
    from fesmsk.muscles.musclesets import load_muscles_yaml

    raw = load_muscles_yaml(name, "fibre_types", "gait10dof18musc_fibre_types")
    out = {}
    for k, v in raw["muscles"].items():
        out[k] = 1.0 - check_range(f"{raw['name']}.{k}.slow_twitch_fraction",
                                   v["slow_twitch_fraction"], 0.0, 1.0)
    return out, str(raw["source"])


def layer_energetics(layer, fibre_types: str = "gait10dof18musc_fibre_types",
                     params: UmbergerParams = UMBERGER2003) -> MuscleEnergetics:
    """Masses (from the layer's F_max and scaled l_opt) and fast-twitch fractions per muscle."""
    ft, source = load_fibre_types(fibre_types)
    ms = layer.geometry.muscle_set
    bases = [ms.lookup(n)[0].name for n in layer.muscle_names]
    missing = [b for b in bases if b not in ft]
    if missing:
        raise InputError("fibre_types", fibre_types, f"has no entry for {', '.join(missing)}")
    mass = muscle_mass_kg(layer.f_max, layer.l_opt, params.specific_tension_Pa,
                          params.density_kg_per_m3)
    return MuscleEnergetics(tuple(layer.muscle_names), tuple(map(float, mass)),
                            tuple(ft[b] for b in bases), tuple(map(float, layer.l_opt)), source)


def layer_rates(layer, l_mt, v_mt, activation, excitation=None,
                params: UmbergerParams = UMBERGER2003, energetics: MuscleEnergetics | None = None):
    """:func:`umberger2003_rates` of a rigid-tendon :class:`~fesmsk.muscles.layer.MuscleLayer`
    from MTU length and lengthening velocity (numpy (N, m) / (m,), or CasADi columns).

    Fibre state from ``layer.fibre_state`` (v_CE = ṽ v_max l_opt, the clipped velocity the force
    model uses), F_CE = F_max a f_L(l̃) f_V(ṽ) (along the fibre), F_iso = f_L(l̃).
    """
    from fesmsk.muscles import curves

    if layer.tendon != "rigid":
        raise InputError("layer.tendon", layer.tendon, "layer_rates needs the rigid tendon")
    e = energetics or layer_energetics(layer, params=params)
    sym = is_symbolic(l_mt, v_mt, activation, excitation)
    cast = (lambda x: ca.DM(np.asarray(x, float))) if sym else np.asarray
    l_n, v_n, _ = layer.fibre_state(l_mt, v_mt)
    l_opt, v_max = cast(layer.l_opt), cast(layer.v_max)
    k = getattr(layer, "curve_constants", curves.DEFAULT_CURVES)
    f_iso = curves.active_force_length(l_n, k)
    f_ce = cast(layer.f_max) * activation * f_iso * curves.force_velocity(v_n, k)
    return umberger2003_rates(excitation, activation, l_n, v_n * v_max * l_opt, f_ce, f_iso,
                              cast(e.mass_kg), l_opt, cast(e.fast_twitch_fraction), params)


def layer_mtu_power_W(layer, l_mt, v_mt, activation, passive: bool = True):
    """Power each muscle delivers to the skeleton, −F_T v_mt (W; > 0 while it shortens under
    load). Summed over the stimulated muscles it is their power on the crank (docs/metabolics.md)."""
    return -layer.tendon_force(l_mt, v_mt, activation, passive) * v_mt


# ---------------------------------------------------------------------------------------------
# input checks (numpy)
# ---------------------------------------------------------------------------------------------


def _array(field, x):
    try:
        a = np.asarray(x, float)
    except (TypeError, ValueError):
        raise InputError(field, x, "must be a number or an array of numbers") from None
    bad = ~np.isfinite(a)
    if np.any(bad):
        raise InputError(field, float(a[bad].flat[0]), "must be finite (not NaN or inf)")
    return a


def _in_range(field, x, lo, hi, allowed):
    a = _array(field, x)
    bad = (a < lo) | (a > hi)
    if np.any(bad):
        raise InputError(field, float(a[bad].flat[0]), allowed)
    return a


def _positive(field, x):
    return _in_range(field, x, np.nextafter(0.0, 1.0), np.inf, "must be > 0")


def _checked(excitation, activation, l_norm, v_ce_m_s, f_ce_N, f_iso, mass_kg, l_opt_m,
             fast_twitch_fraction):
    a = _in_range("activation", activation, 0.0, 1.0, "must lie in [0, 1]")
    u = a if excitation is None else _in_range("excitation", excitation, 0.0, 1.0,
                                               "must lie in [0, 1] (or None: u = a)")
    out = (u, a, _positive("l_norm", l_norm), _array("v_ce_m_s", v_ce_m_s),
           _in_range("f_ce_N", f_ce_N, 0.0, np.inf, "must be >= 0 N (active fibre force)"),
           _in_range("f_iso", f_iso, 0.0, np.inf, "must be >= 0 (normalised f_L)"),
           _positive("mass_kg", mass_kg), _positive("l_opt_m", l_opt_m),
           _in_range("fast_twitch_fraction", fast_twitch_fraction, 0.0, 1.0,
                     "must lie in [0, 1]"))
    try:
        np.broadcast_shapes(*(np.shape(x) for x in out))
    except ValueError:
        raise InputError("shapes", [np.shape(x) for x in out],
                         "inputs must broadcast (e.g. (N, m) states with (m,) muscles)") from None
    return out
