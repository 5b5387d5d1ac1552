"""Normalised muscle force and joint-torque curves, each written once for numpy and CasADi.

Every function takes numpy arrays/floats (vectorised, broadcasting) or CasADi SX/MX/DM and
returns the same kind, through :func:`fesmsk._backend.ops`. Sources and equation numbers are
in each docstring; readings chosen where a printed equation is ambiguous are in
docs/muscles.md.

De Groote 2016 curves: two constant sets (:data:`CURVE_SETS`), chosen by the ``constants``
argument. The default, ``"degroote2016-opensim"``, is OpenSim 4.6's DeGrooteFregly2016Muscle
(the full-precision constants of De Groote's published code, refitted through f_L(1) = 1,
f_V(0) = 1, f_V(−1) = 0, passive zero at l̃ = 0.2, tendon force 0 at slack length), so that
fesmsk's muscle forces equal those of an exported .osim (tests/test_osim_export.py, 1e-6
F_max); ``"degroote2016-paper"`` is the supplement's printed 3-decimal set (docs/opensim.md
"Muscle force").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fesmsk._backend import is_symbolic, ops
from fesmsk.errors import InputError

# ---------------------------------------------------------------------------------------------
# Anderson et al. 2007 joint-level torque model, as used by Jafari 2022 (eq. 1-3)
# ---------------------------------------------------------------------------------------------


def anderson_torque_angle(theta, theta0, delta_theta):
    """Torque-angle factor A_TA(θ) = cos(π (θ − θ0)/Δθ) (Jafari 2022 eq. 1; Anderson 2007).

    Zero outside the active range |θ − θ0| ≥ Δθ/2 (the cosine would turn negative there and
    positive again beyond 3Δθ/2, neither of which is physical). ``theta``, ``theta0`` in rad,
    ``delta_theta`` (rad) > 0 is the width of the active range. Note Jafari's Table II lists
    π/Δθ, so ``delta_theta = π / table_value``.
    """
    xp = ops(theta, theta0, delta_theta)
    if not is_symbolic(delta_theta) and np.any(np.asarray(delta_theta) <= 0):
        raise InputError("delta_theta", delta_theta, "must be > 0 rad")
    x = (theta - theta0) / delta_theta
    return xp.where(xp.abs(x) < 0.5, xp.cos(xp.pi * x), 0.0)


def anderson_torque_velocity(omega, omega1, omega2):
    """Torque-velocity factor A_TV(ω) (Jafari 2022 eq. 2 = Anderson 2007 eq. 9), resolved reading.

    ``omega`` is the joint's shortening (concentric) angular velocity in rad/s (≥ 0 where the
    muscle group drives the crank). ``omega1 < omega2`` are the velocities of Jafari's
    Table II; the factor is 0.75 at ``omega1`` and 0.5 at ``omega2``::

        A_TV = (2 ω1 ω2 + ω (ω2 − 3 ω1)) / (2 ω1 ω2 + ω (2 ω2 − 4 ω1))

    This is Jafari's printed eq. 2 with the roles of ω1 and ω2 swapped: as printed (with
    ω1 < ω2) it gives 0.5 at ω1, 0.75 at ω2 and a pole at ω1 ω2 / (2 ω2 − ω1) ≈ 1 rad/s, which
    contradicts the text ("torque decreases as shortening velocity increases"). Anderson
    2007's own eq. 9 in C4 < C5 notation (C4: 75 %, C5: 50 % of isometric torque) is exactly
    the form above (cross-checked against RBDL's Millard2016 implementation of Anderson 2007).

    Outside the concentric range the factor is defined as follows:

    - eccentric (ω < 0): held at the isometric value 1. Anderson's eccentric branch needs the
      C6 parameter, which Jafari does not give; the hyperbola continued to ω < 0 would grow
      towards a pole at ω1 ω2 / (2 ω1 − ω2).
    - beyond the maximum shortening velocity ω_max = 2 ω1 ω2 / (3 ω1 − ω2) (numerator zero,
      reached before any pole when ω1 < ω2) the factor is 0, never negative, and stays 0 past
      the pole where numerator and denominator would both be negative.
    """
    xp = ops(omega, omega1, omega2)
    if not is_symbolic(omega1, omega2):
        w1, w2 = np.asarray(omega1, float), np.asarray(omega2, float)
        if np.any(w1 <= 0) or np.any(w2 <= w1):
            raise InputError("omega1, omega2", (omega1, omega2),
                             "need 0 < omega1 < omega2 rad/s (omega1: 75 %, omega2: 50 % of "
                             "isometric torque)")
    w = xp.fmax(omega, 0.0)
    num = 2.0 * omega1 * omega2 + w * (omega2 - 3.0 * omega1)
    den = 2.0 * omega1 * omega2 + w * (2.0 * omega2 - 4.0 * omega1)
    ok_den = xp.where(den > 0, den, 1.0)
    return xp.where(num > 0, xp.where(den > 0, num / ok_den, 0.0), 0.0)


def anderson_torque_velocity_as_printed(omega, omega1, omega2):
    """Jafari 2022 eq. 2 exactly as printed (no clipping); kept only to document the reading.

    With ω1 < ω2 this gives 0.5 at ω1 and 0.75 at ω2 and has a pole at ω1 ω2 / (2 ω2 − ω1).
    Use :func:`anderson_torque_velocity` in models.
    """
    return ((2.0 * omega1 * omega2 + omega * (omega1 - 3.0 * omega2))
            / (2.0 * omega1 * omega2 + omega * (2.0 * omega1 - 4.0 * omega2)))


# ---------------------------------------------------------------------------------------------
# De Groote et al. 2016 normalised Hill-type curves (OpenSim DeGrooteFregly2016Muscle)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DeGrooteConstants:
    """One set of constants of the De Groote et al. 2016 curves (supplementary eq. S1-S4).

    ``b``: active force-length Gaussians (b1, b2, b3, b4) per term (S2); ``d``: force-velocity
    d1..d4 (S4); ``kpe``, ``e0``: passive force-length shape and strain at one normalised force
    (S3), ``passive_zero``: the normalised fibre length where the passive force is 0 (1 in the
    paper, 0.2 in OpenSim); ``tendon_c``: tendon c1, c2, c3 (S1); ``tendon_strain``: the
    tendon strain at one normalised force, which fixes kT.
    """

    name: str
    b: tuple
    d: tuple
    kpe: float
    e0: float
    passive_zero: float
    tendon_c: tuple
    tendon_strain: float
    source: str


#: fesmsk's default: the constants of OpenSim 4.6's DeGrooteFregly2016Muscle
#: (DeGrooteFregly2016Muscle.h). The b are the full-precision values of De Groote's published
#: code (simtk.org/projects/optcntrlmuscle) with b11 set so that f_L(1) = 1; d1 and d4 are
#: solved so that f_V(-1) = 0 and f_V(0) = 1; the passive curve's zero is shifted to
#: l~ = 0.2 (so no negative force in [0.2, 1.8]); the tendon has c2 = 1, c3 = 0.2 (force 0
#: at slack length) and kT from the strain 0.049 at one normalised force.
DEGROOTE_OPENSIM = DeGrooteConstants(
    name="degroote2016-opensim",
    b=((0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
       (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
       (0.1, 1.0, 0.353553390593274, 0.0)),
    d=(-0.3211346127989808, -8.149, -0.374, 0.8825327733249912),
    kpe=4.0, e0=0.6, passive_zero=0.2,
    tendon_c=(0.200, 1.0, 0.200), tendon_strain=0.049,
    source="OpenSim 4.6 DeGrooteFregly2016Muscle.h (De Groote's optcntrlmuscle code; b11, "
           "d1, d4 refitted so f_L(1) = 1, f_V(-1) = 0, f_V(0) = 1; passive zero at 0.2)")
#: The supplement's printed 3-decimal constants (De Groote et al. 2016, Ann Biomed Eng
#: 44:2922, supplementary eq. S1-S4): f_L(1) = 0.9993, f_V(0) = 1.0023, f_V(-1) = 0.0121,
#: passive 0 at l~ = 1 (negative below), tendon c2 = 0.995, c3 = 0.25 (kT from the strain
#: 0.049 as OpenSim, where the paper rounds kT to 35).
DEGROOTE_PAPER = DeGrooteConstants(
    name="degroote2016-paper",
    b=((0.815, 1.055, 0.162, 0.063), (0.433, 0.717, -0.030, 0.200), (0.100, 1.000, 0.354, 0.000)),
    d=(-0.318, -8.149, -0.374, 0.886),
    kpe=4.0, e0=0.6, passive_zero=1.0,
    tendon_c=(0.200, 0.995, 0.250), tendon_strain=0.049,
    source="De Groote et al. 2016 supplementary eq. S1-S4, 3-decimal constants as printed")
CURVE_SETS = {c.name: c for c in (DEGROOTE_OPENSIM, DEGROOTE_PAPER)}
DEFAULT_CURVES = DEGROOTE_OPENSIM.name


def curve_constants(constants=DEFAULT_CURVES) -> DeGrooteConstants:
    """The :class:`DeGrooteConstants` of a set name (:data:`CURVE_SETS`) or the set itself."""
    if isinstance(constants, DeGrooteConstants):
        return constants
    if constants not in CURVE_SETS:
        raise InputError("curve_constants", constants, f"one of {', '.join(CURVE_SETS)}")
    return CURVE_SETS[constants]


def active_force_length(l_norm, constants=DEFAULT_CURVES):
    """De Groote 2016 active force-length: Σ_i b1 exp(−½ (l̃ − b2)² / (b3 + b4 l̃)²) (S2).

    ``l_norm`` = fibre length / optimal fibre length. f(1) = 1 with the default (OpenSim)
    constants, 0.9993 with ``constants="degroote2016-paper"``.
    """
    xp = ops(l_norm)
    out = 0.0 * l_norm
    for b1, b2, b3, b4 in curve_constants(constants).b:
        out = out + b1 * xp.exp(-0.5 * (l_norm - b2) ** 2 / (b3 + b4 * l_norm) ** 2)
    return out


def force_velocity(v_norm, constants=DEFAULT_CURVES):
    """De Groote 2016 force-velocity d1 ln(d2 ṽ + d3 + sqrt((d2 ṽ + d3)² + 1)) + d4 (S4).

    ``v_norm`` = fibre velocity / v_max, positive when lengthening (OpenSim sign), domain
    [−1, 1]. Default (OpenSim) constants: f(0) = 1, f(−1) = 0, f(1) = 1.794; paper constants:
    f(0) = 1.0023, f(−1) = 0.0121, f(1) = 1.789.
    """
    xp = ops(v_norm)
    d1, d2, d3, d4 = curve_constants(constants).d
    x = d2 * v_norm + d3
    return d1 * xp.log(x + xp.sqrt(x * x + 1.0)) + d4


def force_velocity_inverse(f_v, constants=DEFAULT_CURVES):
    """Inverse of :func:`force_velocity`: ṽ = (sinh((f − d4)/d1) − d3)/d2.

    (The supplementary material omits the −d3; OpenSim's implementation has it.)
    """
    xp = ops(f_v)
    d1, d2, d3, d4 = curve_constants(constants).d
    return (xp.sinh((f_v - d4) / d1) - d3) / d2


def passive_force_length(l_norm, constants=DEFAULT_CURVES):
    """De Groote 2016 passive force-length (S3), zero shifted to l̃0 as OpenSim does:

        f_PE = (exp(kPE (l̃ − 1)/e0) − c) / (exp(kPE) − c),  c = exp(kPE (l̃0 − 1)/e0)

    kPE = 4, e0 = 0.6: 1 at l̃ = 1.6. Default (OpenSim) l̃0 = 0.2: 0 at 0.2, 0.0182 at l̃ = 1;
    ``constants="degroote2016-paper"``: l̃0 = 1 (c = 1, the printed S3), 0 at l̃ = 1. Negative
    below l̃0; clip with fmax if needed.
    """
    xp = ops(l_norm)
    k = curve_constants(constants)
    c = np.exp(k.kpe * (k.passive_zero - 1.0) / k.e0)
    return (xp.exp(k.kpe * (l_norm - 1.0) / k.e0) - c) / (np.exp(k.kpe) - c)


def tendon_force_length(l_norm, strain_at_one_norm_force=None, constants=DEFAULT_CURVES):
    """De Groote 2016 tendon force c1 exp(kT (l̃_T − c2)) − c3 (S1).

    kT = ln((1 + c3)/c1)/(1 + ε0 − c2) as in OpenSim, so that the force is exactly 1 at strain
    ε0 (default: the set's 0.049; kT = 36.57 with the default constants, 33.94 with the
    paper's c, where the paper rounds kT to 35). Default (OpenSim) c = (0.2, 1, 0.2): 0 at
    slack length; paper c = (0.2, 0.995, 0.25): −0.013 there. ``l_norm`` = tendon length /
    tendon slack length.
    """
    xp = ops(l_norm)
    c1, c2, c3 = curve_constants(constants).tendon_c
    return c1 * xp.exp(tendon_kt(strain_at_one_norm_force, constants) * (l_norm - c2)) - c3


def tendon_kt(strain_at_one_norm_force=None, constants=DEFAULT_CURVES):
    """kT = ln((1 + c3)/c1)/(1 + ε0 − c2) of :func:`tendon_force_length`."""
    k = curve_constants(constants)
    c1, c2, c3 = k.tendon_c
    eps = k.tendon_strain if strain_at_one_norm_force is None else strain_at_one_norm_force
    return np.log((1.0 + c3) / c1) / (1.0 + eps - c2)


def tendon_force_length_inverse(f_norm, strain_at_one_norm_force=None, constants=DEFAULT_CURVES):
    """Inverse of :func:`tendon_force_length`: l̃_T = c2 + ln((F̃_T + c3)/c1)/kT."""
    xp = ops(f_norm)
    c1, c2, c3 = curve_constants(constants).tendon_c
    return c2 + xp.log((f_norm + c3) / c1) / tendon_kt(strain_at_one_norm_force, constants)


# ---------------------------------------------------------------------------------------------
# Riener contraction curves as used by Abdulla 2021 (eq. 12, 14) and passive joint moments
# ---------------------------------------------------------------------------------------------


def riener_force_length(l_norm, epsilon):
    """f_fl = exp(−((l̄ − 1)/ε)²) (Abdulla 2021 eq. 12); ε: Table 1 (RF 0.4, vasti 0.45)."""
    xp = ops(l_norm, epsilon)
    return xp.exp(-(((l_norm - 1.0) / epsilon) ** 2))


def riener_force_velocity(v_norm):
    """f_fv = 0.54 arctan(5.69 v̄ + 0.51) + 0.745 (Abdulla 2021 eq. 14), clipped at 0.

    v̄ = v/|v_m|, negative when shortening (eq. 15 sign). f(0) = 0.9998, zero near v̄ = −0.998
    (maximum shortening), → 1.593 for fast lengthening. Clipped to 0 beyond max shortening.
    """
    xp = ops(v_norm)
    return xp.fmax(0.54 * xp.arctan(5.69 * v_norm + 0.51) + 0.745, 0.0)


def riener_passive_moments(hip_flexion, knee_flexion, ankle_dorsiflexion):
    """Passive elastic joint moments (N·m) of Riener & Edrich 1999 (J Biomech 32:539).

    Abdulla 2021 uses "double exponential" passive moments citing Edrich, Riener & Quintern
    2000 without printing coefficients; these are the published able-bodied coefficients of
    the same form (angles in degrees inside the exponentials, cross-checked against three
    independent open-source implementations). Arguments in rad in fesmsk's convention (hip and
    knee flexion positive, ankle dorsiflexion positive); the paper's ankle angle is
    plantarflexion-positive, so φ_A = −dorsiflexion and the ankle moment changes sign.
    Returns (M_hip_flexion, M_knee_flexion, M_ankle_dorsiflexion), each positive in the
    direction of its coordinate. Backend-generic.
    """
    xp = ops(hip_flexion, knee_flexion, ankle_dorsiflexion)
    d = 180.0 / np.pi
    ph, pk, pa = hip_flexion * d, knee_flexion * d, -ankle_dorsiflexion * d
    m_hip = (xp.exp(1.4655 - 0.0034 * pk - 0.0750 * ph)
             - xp.exp(1.3403 - 0.0226 * pk + 0.0305 * ph) + 8.072)
    m_knee = (xp.exp(1.800 - 0.0460 * pa - 0.0352 * pk + 0.0217 * ph)
              - xp.exp(-3.971 - 0.0004 * pa + 0.0495 * pk - 0.0128 * ph) - 4.820
              + xp.exp(2.220 - 0.150 * pk))
    m_ankle_pf = (xp.exp(2.1016 - 0.0843 * pa - 0.0176 * pk)
                  - xp.exp(-7.9763 + 0.1949 * pa + 0.0008 * pk) - 1.792)
    return m_hip, m_knee, -m_ankle_pf


#: Relaxed knee viscous coefficient of paraplegics from pendulum tests, 0.41 ± 0.21 N·m·s/rad
#: (abstract of "Evaluation of FES-induced knee joint moments in paraplegics with denervated
#: muscles", pendulum test, N = 10). Abdulla 2021 prints no value; default for every joint.
PASSIVE_DAMPING_NMS_PER_RAD = 0.41


def passive_damping_moment(joint_velocity, damping=PASSIVE_DAMPING_NMS_PER_RAD):
    """Linear passive damping M = −B q̇ (Abdulla 2021 section 3.2). Backend-generic."""
    return -damping * joint_velocity


_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(24)


def riener_muscle_length(c_i, joint_angles, moment_arm_fns):
    """Muscle length from moment-arm integrals (Abdulla 2021 eq. 13), m.

    l_i = C_i − Σ_j ∫_0^{φ_j} r_ij(φ) dφ with r = −∂l/∂φ the fesmsk moment arm (positive when
    tension flexes the joint). Abdulla prints "+ ∫ ma dφ", which holds for ma = ∂l/∂φ; with
    the negative knee-extensor values of eq. 17-18 in the flexion-positive convention, only the
    minus sign makes the vasti lengthen as the knee flexes. Integrals from φ = 0 by 24-point
    Gauss-Legendre (exact to ~1e-15 for these smooth arms). ``moment_arm_fns``: one callable
    per joint angle, each backend-generic. Backend-generic.
    """
    length = c_i
    for phi, r in zip(joint_angles, moment_arm_fns):
        half = 0.5 * phi
        acc = 0.0 * phi
        for x, w in zip(_GL_NODES, _GL_WEIGHTS):
            acc = acc + w * r(half * (x + 1.0))
        length = length - half * acc
    return length


def riener_muscle_velocity(joint_velocities, moment_arms):
    """Muscle lengthening velocity v_i = −Σ_j r_ij q̇_j (Abdulla 2021 eq. 15 in fesmsk's sign).

    Negative when shortening (as Abdulla's v < 0 for contraction). Backend-generic.
    """
    v = 0.0
    for qd, r in zip(joint_velocities, moment_arms):
        v = v - r * qd
    return v


# ---------------------------------------------------------------------------------------------
# Conservative passive joint model (tissue potential) fitted to Silder et al. 2007
# ---------------------------------------------------------------------------------------------

#: Tissue terms of the passive potential, in parameter order. Each term's stretch coordinate
#: s (rad) is a fixed linear combination of (hip flexion, knee flexion, ankle dorsiflexion):
#: hamstrings (1, −c_ham, 0), rectus femoris (−1, c_rf, 0), posterior hip (gluteus, capsule)
#: (1, 0, 0), anterior hip (iliopsoas, capsule) (−1, 0, 0), knee extensors (vasti) (0, 1, 0),
#: posterior knee (capsule) (0, −1, 0), gastrocnemius (0, −c_gas, 1), soleus (0, 0, 1).
PASSIVE_TISSUE_TERMS = ("hamstrings", "rectus_femoris", "hip_posterior", "hip_anterior",
                        "knee_extensors", "knee_posterior", "gastrocnemius", "soleus")

#: Fitted parameters of :func:`silder2007_passive_moments`, flat: for each term of
#: :data:`PASSIVE_TISSUE_TERMS` (F [N·m], s0 [rad], w [rad]), then the couplings
#: (c_ham, c_rf, c_gas) and the constant moments (g_hip, g_knee, g_ankle) [N·m].
SILDER2007_PASSIVE_PARAMS = (
    # F (N m)       s0 (rad)          w (rad)
    48.50620465,     1.275553928,      0.1697203872,     # hamstrings: s0 73.1 deg, w 9.7 deg
    48.66483955,     1.35680614,       0.3157689443,     # rectus_femoris: s0 77.7 deg, w 18.1 deg
    9.579390335,     1.472214671,      0.3878813402,     # hip_posterior: s0 84.4 deg, w 22.2 deg
    60.0,            0.3902630482,     0.1716477727,     # hip_anterior: s0 22.4 deg, w 9.8 deg
    11.24560752,     2.239376008,      0.2197984785,     # knee_extensors: s0 128.3 deg, w 12.6 deg
    4.300712169,     -0.02675531846,   0.07427667678,    # knee_posterior: s0 -1.5 deg, w 4.3 deg
    60.0,            0.478986872,      0.1897159134,     # gastrocnemius: s0 27.4 deg, w 10.9 deg
    41.51695457,     0.629426143,      0.1823818765,     # soleus: s0 36.1 deg, w 10.4 deg
    0.5706290432, 0.5493112701, 0.5992051936,  # c_ham, c_rf, c_gas
    0.03517259621, 0.02910680427, -0.2362721497,  # g_hip, g_knee, g_ankle (N m)
)


def _stretch_rows(c_ham, c_rf, c_gas):
    """∂s/∂(φ_hip, φ_knee, φ_ankle) of each tissue term (order of PASSIVE_TISSUE_TERMS)."""
    return ((1.0, -c_ham, 0.0), (-1.0, c_rf, 0.0), (1.0, 0.0, 0.0), (-1.0, 0.0, 0.0),
            (0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, -c_gas, 1.0), (0.0, 0.0, 1.0))


def passive_tissue_model(hip_flexion, knee_flexion, ankle_dorsiflexion,
                         params=SILDER2007_PASSIVE_PARAMS):
    """Potential U (J) and moments M = −∇U (N·m) of the conservative passive tissue model.

    U = Σ_i F_i w_i asinh(exp((s_i − s0_i)/w_i)) − g·φ, with the stretch coordinates s_i of
    :data:`PASSIVE_TISSUE_TERMS`; the moments are written analytically from the same
    parameters: M_j = g_j − Σ_i f_i(s_i) ∂s_i/∂φ_j with the tissue "tension"
    f_i(s) = dE_i/ds = F_i / sqrt(1 + exp(−2 (s − s0_i)/w_i)). ``params``: flat sequence as
    :data:`SILDER2007_PASSIVE_PARAMS` (numbers, or CasADi symbols for fitting). Angles in rad,
    fesmsk convention; returns (U, M_hip, M_knee, M_ankle). Backend-generic.
    """
    xp = ops(hip_flexion, knee_flexion, ankle_dorsiflexion, *params)
    n = len(PASSIVE_TISSUE_TERMS)
    c_ham, c_rf, c_gas, g_h, g_k, g_a = params[3 * n:3 * n + 6]
    q = (hip_flexion, knee_flexion, ankle_dorsiflexion)
    energy = -(g_h * q[0] + g_k * q[1] + g_a * q[2])
    moments = [g_h + 0.0 * q[0], g_k + 0.0 * q[1], g_a + 0.0 * q[2]]
    for i, row in enumerate(_stretch_rows(c_ham, c_rf, c_gas)):
        force, s0, width = params[3 * i:3 * i + 3]
        s = 0.0
        for a, qj in zip(row, q):
            if not _is_zero(a):
                s = s + a * qj
        z = (s - s0) / width
        ez = xp.exp(z)
        energy = energy + force * width * xp.log(ez + xp.sqrt(1.0 + ez * ez))   # F w asinh(e^z)
        tension = force / xp.sqrt(1.0 + xp.exp(-2.0 * z))
        for j, a in enumerate(row):
            if not _is_zero(a):
                moments[j] = moments[j] - a * tension
    return (energy, *moments)


def _is_zero(a):
    return not is_symbolic(a) and isinstance(a, float) and a == 0.0


def silder2007_passive_energy(hip_flexion, knee_flexion, ankle_dorsiflexion):
    """Passive elastic energy U (J, one leg) of :func:`silder2007_passive_moments`."""
    return passive_tissue_model(hip_flexion, knee_flexion, ankle_dorsiflexion)[0]


def silder2007_passive_moments(hip_flexion, knee_flexion, ankle_dorsiflexion):
    """Conservative passive elastic joint moments (N·m, one leg) fitted to Silder et al. 2007.

    Arguments in rad in fesmsk's convention (hip and knee flexion positive, knee 0 = straight,
    ankle dorsiflexion positive); returns (M_hip, M_knee, M_ankle), each positive in the
    direction of its coordinate. Backend-generic (numpy, CasADi SX/MX/DM), C∞.

    Form (:func:`passive_tissue_model`, parameters :data:`SILDER2007_PASSIVE_PARAMS`): the
    moments are M = −∇U of the potential (J)

        U(φ) = Σ_i F_i w_i asinh(exp((s_i − s0_i)/w_i)) − g·φ,

    one term per tissue spanning the joints, each a convex function of a stretch coordinate
    s_i = a_i·φ: hamstrings s = φ_H − c_ham φ_K (stretched by hip flexion and knee extension),
    rectus femoris s = −φ_H + c_rf φ_K, posterior hip (gluteus, capsule) s = φ_H, anterior hip
    (iliopsoas, capsule) s = −φ_H, knee extensors s = φ_K, posterior knee capsule s = −φ_K,
    gastrocnemius s = φ_A − c_gas φ_K, soleus s = φ_A; g are constant moments. A term's tension
    f_i = dE_i/ds = F_i / sqrt(1 + exp(−2 (s − s0_i)/w_i)) adds −f_i a_ij to M_j (written
    analytically from the same parameters, so M = −∇U to rounding). No tibialis term: Silder's
    ankle moment is plantarflexing down to −30° and such a term was unidentifiable.

    Conservative: the stiffness −∂M_i/∂φ_j = Σ f_i' a_i a_iᵀ is symmetric (and positive
    semi-definite), so the passive moments do no net work over any closed path, e.g. zero per
    crank revolution (Riener & Edrich's form and its former re-fit do not: ∂M_hip/∂φ_knee ≠
    ∂M_knee/∂φ_hip, +5.2…+10.5 J/rev for Riener on the seats below, an energy source in a
    pedalling simulation). Every moment is monotone in each angle (falls with its own angle;
    hip/knee and knee/ankle couplings positive, as on Silder's curves).

    Extrapolation rule: each tension grows exponentially, f ≈ F e^{(s−s0)/w} (within 1 % for
    s < s0 − 2w), and saturates smoothly at F beyond about s0 + w, so every moment is bounded:
    |M| ≤ 58.0 N·m over hip −10…135°, knee 0…140°, ankle ±0.3 rad. Growth continued linearly
    could not meet such a bound: Silder's knee-15° hip curve already falls 3 N·m/° at hip 80°,
    which would give about −240 N·m at hip 135° with the knee straight. The data reach
    hamstring stretch s = 71° (s0 = 73°, so the hip knee-15° curve ends on the saturation knee);
    with the knee straight the hip moment is −50 N·m at hip 80° and −57…−58 N·m at hip ≥ 110°
    (a bound, not a measurement); at knee 90–120° it is −6…−10 N·m at hip 80–95°, growing to
    −24…−52 N·m at hip 130° as the hamstrings are stretched again.

    Data: Silder A, Whittington B, Heiderscheit B, Thelen DG (2007). Identification of passive
    elastic joint moment-angle relationships in the lower extremity. J Biomech 40(12):2628-2635,
    doi:10.1016/j.jbiomech.2006.12.017 (20 young adults, side-lying, limb on low-friction carts).
    Mean curves as digitized in DigitizedPassiveMoments_Silder2007.mat of
    github.com/stanfordnmbl/PassiveMuscleForceCalibration (Apache-2.0, commit 5244f7d; the
    calibration target of Uhlrich et al. 2022, Sci Rep 12:9842), sampled every 5° in
    models/passive/published_passive_moments.yaml: hip curves at knee 15, 60, 90, 110° (hip
    −15…80°, ankle 0; 80 points), knee curves at (hip, ankle) = (0, 20), (0, −15), (45, 0),
    (−15, 20)° (knee 0…120°; 100 points), ankle curves at hip 0, knee 0, 15, 60, 110° (ankle
    −30…20°; 44 points).

    Fit (all 224 points at once, the biarticular terms being shared): scipy ``least_squares``
    (trf, exact Jacobian) of (M_model − M_ref)/σ with σ = e_fit + 0.155 |M_ref| (e_fit =
    Silder's model-fit RMS, 2.5 / 1.4 / 0.7 N·m hip / knee / ankle; 0.155 = relative
    inter-subject SD of relaxed knee stiffness), the per-point scale of the tolerance
    2σ in tests/test_passive_moments.py, plus the penalty 10·max(0, |M| − 58 N·m) at the six
    corners of the box above (where, by the monotonicity, the extremes lie; active at both
    hip corners). Unknowns log F, s0, log w per term, c, g; bounds F ≤ 60 N·m (active for the
    anterior hip and gastrocnemius terms), 1.1° ≤ w ≤ 115°, 0.1 ≤ c ≤ 2.5, |g| ≤ 30 N·m; start values
    in the test's ``_fit``. 14 of 15 random restarts reach the same minimum (the 15th a worse one).

    Residuals (RMS / max |error| N·m, max |error|/tolerance): hip knee-15 1.26/5.09/0.28,
    knee-60 0.25/0.44/0.06, knee-90 0.36/0.97/0.09, knee-110 1.56/6.33/0.25; knee (0, 20)
    0.53/1.49/0.16, (0, −15) 0.24/0.54/0.13, (45, 0) 0.23/0.46/0.11, (−15, 20) 1.96/7.48/0.57;
    ankle knee-0 1.29/3.90/0.28, knee-15 0.31/0.84/0.10, knee-60 0.17/0.33/0.10, knee-110
    0.30/0.70/0.18. Pooled RMS hip 1.03, knee 1.03, ankle 0.68 (Riener & Edrich 10.0, 4.38,
    2.47).

    Hold-out (validation): fitted without the knee-90° hip curve, that curve is predicted with
    RMS 0.50 N·m, max 1.25 N·m, max |error|/tolerance 0.13; fitted without the (hip 45°,
    ankle 0) knee curve, RMS 0.61, max 1.16 N·m, ratio 0.30. The shipped parameters are the
    fit on all curves.

    Crank (1.75 m / 70 kg male, both legs, ankle as the seat's): work per revolution |W| <
    1e-14 J (Riener: +5.2 J Rothe standard seat, +8.2…+10.5 J recumbent_cycle,
    coelho2025_tricycle, abdulla2021_cycle); max |crank torque| 1.9 N·m (Rothe, hip 48–97°)
    and 2.5–3.8 N·m (presets, hip 84–132°, joint moments up to 37 N·m).
    """
    return passive_tissue_model(hip_flexion, knee_flexion, ankle_dorsiflexion)[1:]
