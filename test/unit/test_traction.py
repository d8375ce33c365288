# Copyright 2026 mobman maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Wheel slip and the traction limit (mobman_control.traction) and the law's use of them.

Rolling without slip gives zero slip for any forward speed and yaw rate; a
spinning wheel gives its excess rim speed. The factor falls while a wheel
slips (to its floor, never below), climbs back while both grip (to 1, never
above), and the law scales both wheel torques by it, leaves the arm alone,
and counts the cut as a saturation; with no wheel speeds, or the switch off,
it does nothing.
"""

import math

from mobman_control.controllers import make_law
from mobman_control.kinematics import Geometry
from mobman_control.measurement import from_sensors
from mobman_control.measurement import Measurement
from mobman_control.measurement import MeasurementError
from mobman_control.params import make_config
from mobman_control.reference import Reference
from mobman_control.traction import traction_scale
from mobman_control.traction import wheel_slip
import numpy as np
import pytest

G = Geometry()


def test_rolling_wheels_do_not_slip():
    """Rolling, r phi_dot = v -/+ l omega, gives zero slip forwards, backwards, turning."""
    for v, w in ((2.0, 1.0), (-0.5, 0.0), (0.0, -1.3), (1.2, -0.4)):
        rates = ((v - G.l * w) / G.r, (v + G.l * w) / G.r)
        assert wheel_slip(rates, v, w, G.r, G.l) == pytest.approx((0.0, 0.0), abs=1e-12)
    # The right wheel spinning 4 rad/s too fast: 2 m/s of slip at r = 0.5.
    assert wheel_slip((0.0, 4.0), 0.0, 0.0, G.r, G.l) == (0.0, 2.0)


def test_the_factor_falls_while_slipping_and_recovers_while_gripping():
    """Decay 10 /s, recovery 0.5 /s, floor 0.2, threshold 0.1 m/s, h = 1 ms."""
    args = (1e-3, 0.1, 10.0, 0.5, 0.2)
    s = 1.0
    for _ in range(10):
        s = traction_scale(s, (0.0, -0.3), *args)
    assert s == pytest.approx(0.99 ** 10)
    for _ in range(1000):
        s = traction_scale(s, (0.5, 0.0), *args)
    assert s == 0.2                                       # held at the floor
    s = traction_scale(s, (0.05, -0.05), *args)           # within the threshold: grips
    assert s == pytest.approx(0.2005)
    for _ in range(2000):
        s = traction_scale(s, (0.0, 0.0), *args)
    assert s == 1.0


def _measurement(wheel_rates):
    """Return a robot at rest on the circle's start, out of contact, its wheels as given."""
    q = np.array([2.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.1])
    return Measurement(0.0, q, np.zeros(6), np.zeros(3), wheel_rates)


def test_the_law_cuts_both_wheels_while_one_spins():
    """A spinning wheel scales both wheel torques by the factor; the arm's are untouched."""
    ref = Reference.circle()
    plain = make_law(make_config({'traction_control': False}), G, ref, 1e-3)
    guarded = make_law(make_config(), G, ref, 1e-3)
    want = plain.step(_measurement((0.0, 30.0)))
    got = guarded.step(_measurement((0.0, 30.0)))
    assert guarded.state.traction == pytest.approx(0.99)
    np.testing.assert_allclose(got[:2], 0.99 * want[:2], rtol=1e-12)
    np.testing.assert_array_equal(got[2:], want[2:])
    assert guarded.telemetry.saturated
    guarded.reset()
    assert guarded.state.traction == 1.0
    # Without wheel speeds the check is off: the same efforts as the law without it.
    blind = make_law(make_config(), G, ref, 1e-3)
    np.testing.assert_array_equal(blind.step(_measurement(None)), want)
    assert blind.state.traction == 1.0


def test_wheel_speeds_enter_the_measurement_and_are_checked():
    """from_sensors passes the wheel speeds as floats and refuses a non-finite one."""
    args = (0.0, (2.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0), (0.0,) * 6, (1.5, 1.5, 0.1),
            (0.0,) * 3, (0.0, 0.0, 0.5), 0.05)
    assert from_sensors(*args).wheel_rates is None
    assert from_sensors(*args, wheel_rates=np.array([1.0, -2.0])).wheel_rates == (1.0, -2.0)
    with pytest.raises(MeasurementError, match='wheel speed'):
        from_sensors(*args, wheel_rates=(1.0, math.nan))
