"""De Groote 2016 Hill curves, Riener/Abdulla contraction curves and passive joint moments."""

import casadi as ca
import numpy as np
import pytest

from fesmsk.errors import InputError
from fesmsk.muscles import curves as C

PAPER = "degroote2016-paper"


def test_degroote_paper_constants_active_force_length_peak():
    # f_L(1) = 0.815 e^{-0.5(0.055/0.225)^2} + 0.433 e^{-0.5(0.283/0.170)^2} + 0.1 = 0.99933
    # (hand evaluation of supplementary eq. S2 with De Groote 2016's printed constants)
    hand = (0.815 * np.exp(-0.5 * (1 - 1.055) ** 2 / (0.162 + 0.063) ** 2)
            + 0.433 * np.exp(-0.5 * (1 - 0.717) ** 2 / (-0.030 + 0.200) ** 2) + 0.100)
    assert C.active_force_length(1.0, PAPER) == pytest.approx(hand, rel=1e-14)
    assert C.active_force_length(1.0, PAPER) == pytest.approx(1.0, abs=1e-3)
    # maximum near l = 1 (within 3 %), small at 0.4 and 1.8
    l = np.linspace(0.4, 1.8, 1401)
    for k in (PAPER, C.DEFAULT_CURVES):
        f = C.active_force_length(l, k)
        assert abs(l[np.argmax(f)] - 1.0) < 0.03
        assert f[0] < 0.1 and f[-1] < 0.1


def test_degroote_paper_constants_force_velocity_values():
    # f_V(0) = -0.318 asinh(-0.374) + 0.886 = 1.0023; f_V(-1) ~ 0 (max shortening, v_max)
    assert C.force_velocity(0.0, PAPER) == pytest.approx(-0.318 * np.arcsinh(-0.374) + 0.886,
                                                         rel=1e-14)
    assert C.force_velocity(0.0, PAPER) == pytest.approx(1.0, abs=3e-3)
    assert abs(C.force_velocity(-1.0, PAPER)) < 0.015
    v = np.linspace(-1, 1, 201)
    for k in (PAPER, C.DEFAULT_CURVES):
        assert np.all(np.diff(C.force_velocity(v, k)) > 0)   # monotone (Hill)


def test_default_constants_pass_through_opensims_key_points():
    """The default set is OpenSim's DeGrooteFregly2016Muscle: its header documents that the
    refitted curves pass through f_L(1) = 1, f_V(0) = 1, f_V(-1) = 0; the passive curve is 0
    at l~ = 0.2 (its minimum fibre length) and 1 at 1 + e0 = 1.6; the tendon (c2 = c3 = 0.2:
    "the y-value at 0 strain is 0") is 0 at slack and 1 at 4.9 % strain. (Values against
    OpenSim's own curve functions: tests/test_osim_export.py.)"""
    assert C.DEFAULT_CURVES == "degroote2016-opensim"
    assert C.active_force_length(1.0) == pytest.approx(1.0, abs=1e-15)
    assert C.force_velocity(0.0) == pytest.approx(1.0, abs=1e-15)
    assert C.force_velocity(-1.0) == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(C.passive_force_length(np.array([0.2, 1.6])), [0.0, 1.0],
                               atol=1e-15)
    assert C.tendon_force_length(1.0) == pytest.approx(0.0, abs=1e-15)
    assert C.tendon_force_length(1.049) == pytest.approx(1.0, rel=1e-13)
    with pytest.raises(InputError, match="curve_constants"):
        C.active_force_length(1.0, "degroote2016")


def test_degroote_force_velocity_inverse_consistency():
    v = np.linspace(-1, 1, 41)
    for k in (PAPER, C.DEFAULT_CURVES):
        np.testing.assert_allclose(C.force_velocity_inverse(C.force_velocity(v, k), k), v,
                                   atol=1e-13)
        f = np.linspace(0.0, 2.0, 9)
        np.testing.assert_allclose(C.tendon_force_length(C.tendon_force_length_inverse(
            f, constants=k), constants=k), f, atol=1e-13)


def test_degroote_paper_constants_passive_and_tendon():
    # passive: 0 at optimal length, 1 at 1 + e0 = 1.6 (eq. S3 as printed)
    np.testing.assert_allclose(C.passive_force_length(np.array([1.0, 1.6]), PAPER), [0.0, 1.0],
                               atol=1e-15)
    # tendon: 1 normalised force at 4.9 % strain (OpenSim kT definition)
    assert C.tendon_force_length(1.049, constants=PAPER) == pytest.approx(1.0, rel=1e-13)
    # at slack length c1 exp(kT (1 - c2)) - c3 is slightly negative with c2 = 0.995, c3 = 0.25
    assert -0.05 < C.tendon_force_length(1.0, constants=PAPER) < 0.0


def test_riener_contraction_curves():
    # eq. 12: Gaussian, 1 at l = 1, e^-1 at l = 1 +- eps
    assert C.riener_force_length(1.0, 0.4) == 1.0
    assert C.riener_force_length(1.4, 0.4) == pytest.approx(np.exp(-1))
    # eq. 14: 0.54 atan(0.51) + 0.745 = 0.99977 at rest; zero at tan^-1 root v = -0.998
    assert C.riener_force_velocity(0.0) == pytest.approx(0.54 * np.arctan(0.51) + 0.745)
    v0 = (np.tan(-0.745 / 0.54) - 0.51) / 5.69
    assert C.riener_force_velocity(v0) == pytest.approx(0.0, abs=1e-12)
    assert C.riener_force_velocity(v0 - 0.5) == 0.0   # clipped, never negative


def test_riener_passive_moments_reference_values():
    # Riener & Edrich 1999 evaluated by hand (degrees) at hip 30, knee 60, ankle plantarflexion 10
    ph, pk, pa = 30.0, 60.0, 10.0
    mh = np.exp(1.4655 - 0.0034 * pk - 0.0750 * ph) - np.exp(1.3403 - 0.0226 * pk + 0.0305 * ph) + 8.072
    mk = (np.exp(1.800 - 0.0460 * pa - 0.0352 * pk + 0.0217 * ph)
          - np.exp(-3.971 - 0.0004 * pa + 0.0495 * pk - 0.0128 * ph) - 4.820
          + np.exp(2.220 - 0.150 * pk))
    ma = np.exp(2.1016 - 0.0843 * pa - 0.0176 * pk) - np.exp(-7.9763 + 0.1949 * pa + 0.0008 * pk) - 1.792
    got = C.riener_passive_moments(np.radians(ph), np.radians(pk), np.radians(-pa))
    np.testing.assert_allclose(got, [mh, mk, -ma], rtol=1e-13)


def test_riener_passive_moments_resist_extremes():
    # restoring: hip flexed 100 deg -> extension moment; knee at 0 -> flexion moment (stop);
    # knee flexed 120 deg -> extension moment; ankle dorsiflexed 25 deg (knee straight) ->
    # plantarflexion (negative dorsiflexion) moment
    mh, _, _ = C.riener_passive_moments(np.radians(100), np.radians(60), 0.0)
    assert mh < 0
    _, mk0, _ = C.riener_passive_moments(0.0, 0.0, 0.0)
    _, mk1, _ = C.riener_passive_moments(0.0, np.radians(120), 0.0)
    assert mk0 > 0 > mk1
    _, _, ma = C.riener_passive_moments(0.0, 0.0, np.radians(25))
    assert ma < 0
    assert C.passive_damping_moment(2.0, 0.41) == pytest.approx(-0.82)


def test_numpy_and_casadi_agree():
    x = ca.SX.sym("x")
    pts = [0.55, 0.9, 1.0, 1.3]
    fns = [C.active_force_length, C.force_velocity, C.force_velocity_inverse,
           C.passive_force_length, C.tendon_force_length,
           lambda v: C.riener_force_length(v, 0.45), lambda v: C.riener_force_velocity(v - 1.5),
           lambda v: C.riener_passive_moments(v, 0.8 * v, 0.1 - v)[1],
           lambda v: C.passive_force_length(v, PAPER), lambda v: C.active_force_length(v, PAPER)]
    for fn in fns:
        f = ca.Function("f", [x], [fn(x)])
        for p in pts:
            arg = p if fn is not C.force_velocity_inverse else 0.5 + 0.3 * p
            assert float(f(arg)) == pytest.approx(float(fn(arg)), rel=1e-12, abs=1e-14)


def test_riener_length_and_velocity_from_moment_arms():
    # eq. 13/15 with Abdulla's vasti knee moment arm (eq. 18, geometry area's function);
    # reference: scipy.integrate.quad of the same arm
    from scipy.integrate import quad

    from fesmsk.muscles.geometry import abdulla2021_moment_arms
    r_vs = lambda k: abdulla2021_moment_arms(0.0, k)[2]   # noqa: E731
    for knee in (0.3, 1.2, 1.9):
        ref = 0.04 - quad(r_vs, 0.0, knee, epsabs=1e-14)[0]
        assert C.riener_muscle_length(0.04, [knee], [r_vs]) == pytest.approx(ref, rel=1e-12)
    # vasti lengthen with knee flexion; knee extension (qdot < 0) shortens them (v < 0)
    l = [C.riener_muscle_length(0.04, [k], [r_vs]) for k in (0.0, 0.5, 1.0, 1.5)]
    assert np.all(np.diff(l) > 0)
    assert C.riener_muscle_velocity([-2.0], [r_vs(1.0)]) < 0
    # CasADi path
    x = ca.SX.sym("x")
    f = ca.Function("l", [x], [C.riener_muscle_length(0.04, [x], [r_vs])])
    assert float(f(1.2)) == pytest.approx(C.riener_muscle_length(0.04, [1.2], [r_vs]), rel=1e-12)
