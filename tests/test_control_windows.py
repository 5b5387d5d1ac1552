"""Stimulation windows: wrap through 0, left = right + 180 deg, delay shift, Rothe zero.

Expected values are hand-computed from the definitions (window [on, off) in the pedalling
direction; Rothe 2001 App. C windows; shift = omega * delay) or brute-force grid searches.
"""

import math

import numpy as np
import pytest

from fesmsk.control.windows import (StimulationWindow, WindowSchedule, in_window,
                                     rothe2001_schedule, rothe_zero_rad)
from fesmsk.errors import InputError

D = np.radians


def test_in_window_plain_and_wrapping():
    # plain [10, 50): hand cases at the edges
    got = in_window(D(np.array([9.99, 10.0, 30.0, 49.99, 50.0, 375.0])), D(10), D(50))
    assert got.tolist() == [False, True, True, True, False, True]
    # wrapping [300, 40): 350 and 10 in, 40 and 100 out, 300 in, -20 (= 340) in
    got = in_window(D(np.array([350.0, 10.0, 40.0, 100.0, 300.0, -20.0])), D(300), D(40))
    assert got.tolist() == [True, True, False, False, True, True]
    # full circle and empty window
    assert in_window(D(np.array([0.0, 123.0, 359.9])), 0.0, 2 * math.pi).all()
    assert not in_window(D(np.array([0.0, 123.0])), D(90), D(90)).any()


def test_left_is_right_plus_180():
    s = WindowSchedule((StimulationWindow("quadriceps", D(300), D(40)),), delay_s=0.0)
    on = s.active(D(350.0))                 # right in [300, 40); left window [120, 220)
    assert bool(on["quadriceps_r"]) and not bool(on["quadriceps_l"])
    on = s.active(D(170.0))                 # 170 in the left window only
    assert bool(on["quadriceps_l"]) and not bool(on["quadriceps_r"])


def test_delay_shift_moves_windows_earlier():
    s = WindowSchedule((StimulationWindow("gluteals", D(60), D(100)),), delay_s=0.2)
    # omega = 3 rad/s, delay 0.2 s: shift 0.6 rad = 34.377 deg (hand), window -> [25.6, 65.6)
    assert not bool(s.active(D(30.0), 0.0)["gluteals_r"])
    assert bool(s.active(D(30.0), 3.0)["gluteals_r"])
    assert bool(s.active(D(25.7), 3.0)["gluteals_r"])
    assert not bool(s.active(D(25.5), 3.0)["gluteals_r"])
    assert not bool(s.active(D(70.0), 3.0)["gluteals_r"])    # 70 + 34.4 > 100
    assert bool(s.active(D(70.0), -3.0)["gluteals_r"])       # no shift backwards
    assert s.shift_rad(3.0) == pytest.approx(0.6, abs=1e-15)


def test_rothe_schedule_in_fesmsk_angles():
    # Rothe 2001 App. C: Q 0-145, H 150-325, G 50-165 (right), zero at 328 deg fesmsk
    s = rothe2001_schedule(D(328.0), delay_s=0.0)
    w = {x.channel: (math.degrees(x.on_rad), math.degrees(x.off_rad)) for x in s.windows}
    assert w["quadriceps"] == pytest.approx((328.0, 113.0))       # 145 + 328 - 360
    assert w["hamstrings"] == pytest.approx((118.0, 293.0))
    assert w["gluteals"] == pytest.approx((18.0, 133.0))
    on = s.active(D(10.0))                 # Rothe angle 42: Q right, H left (42+180=222 in 150-325)
    assert bool(on["quadriceps_r"]) and bool(on["hamstrings_l"]) and not bool(on["quadriceps_l"])
    with pytest.raises(InputError):
        rothe2001_schedule(0.0, channels=("triceps",))


def test_rothe_zero_is_max_hip_flexion():
    from fesmsk.ergometers.cycle import CycleGeometry, leg_kinematics

    g = CycleGeometry(0.75, 0.1, 0.15, 0.8)
    th, leg = 0.43, 0.50
    z = rothe_zero_rad(th, leg, g)
    # independent: brute-force argmax on a 0.001 deg grid
    phi = np.radians(np.arange(0.0, 360.0, 0.001))
    k = leg_kinematics(phi, th, leg, g.crank_length_m, g.seat_x_m, g.seat_y_m, g.trunk_rad)
    assert math.degrees(z) == pytest.approx(math.degrees(phi[np.argmax(k.hip_flexion)]), abs=2e-3)


def test_scalar_window_path_equals_the_vectorised_one():
    """in_window and WindowSchedule.active take a float path for scalars: the same booleans
    as the numpy path (Python's % is numpy's mod), wrapping and negative angles included."""
    rng = np.random.default_rng(0)
    a, on, off = (rng.uniform(-8.0, 14.0, 3000) for _ in range(3))
    vec = in_window(a, on, off)
    assert [bool(in_window(float(x), float(y), float(z))) for x, y, z in zip(a, on, off)] \
        == vec.tolist()
    sched = WindowSchedule((StimulationWindow("quadriceps", 5.5, 2.0),
                            StimulationWindow("hamstrings", 2.6, 5.6)), delay_s=0.2)
    w = rng.uniform(-3.0, 6.0, 300)
    both = sched.active(a[:300], w)
    for k in range(300):
        one = sched.active(float(a[k]), float(w[k]))
        assert {c: bool(v) for c, v in one.items()} == {c: bool(v[k]) for c, v in both.items()}


def test_scalar_stimulator_width_equals_the_vectorised_one():
    """Stimulator.width_s takes a float path for a scalar intensity: the same widths as the
    array path (clipping at 0 and 1 included)."""
    from fesmsk.control.stimulator import Stimulator
    s = Stimulator()
    u = np.linspace(-0.5, 1.5, 401)
    assert [float(s.width_s(float(v))) for v in u] == s.width_s(u).tolist()
