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

"""The force taken in with the base's roll and pitch (force_tilt; measurement.tilt_of)."""

import math

from mobman_control.kinematics import sensor_rotation
from mobman_control.measurement import from_sensors
from mobman_control.measurement import GRAVITY
from mobman_control.measurement import MeasurementError
from mobman_control.measurement import tilt_of
import numpy as np
import pytest

TOOL_MASS = 0.05


def quaternion(roll, pitch, yaw):
    """Return (qx, qy, qz, qw) of R_z(yaw) R_y(pitch) R_x(roll)."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def rotation(roll, pitch, yaw):
    """Return R_z(yaw) R_y(pitch) R_x(roll)."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def test_a_level_base_has_no_tilt_whatever_its_heading():
    for yaw in (0.0, 1.0, -2.5, math.pi):
        np.testing.assert_allclose(tilt_of(quaternion(0.0, 0.0, yaw)), np.eye(3), atol=1e-15)


def test_the_tilt_is_the_attitude_with_its_yaw_taken_out():
    """T R_z(psi) = R: the roll and pitch, in the world's axes; the yaw never enters."""
    roll, pitch = 0.03, -0.0202
    for yaw in (0.0, 0.7, -3.0):
        t = np.array(tilt_of(quaternion(roll, pitch, yaw)))
        rz = rotation(0.0, 0.0, yaw)
        np.testing.assert_allclose(t @ rz, rotation(roll, pitch, yaw), atol=1e-12)
        np.testing.assert_allclose(t @ t.T, np.eye(3), atol=1e-12)


@pytest.mark.parametrize('pitch', [-0.0202, 0.05])
def test_with_the_attitude_the_force_of_a_pitched_base_is_the_true_one(pitch):
    """The sensor turns with the pitched base; from_sensors with its attitude undoes it."""
    x, y, theta = 1.0, -0.5, 0.4
    arm = (math.pi / 2 + 0.1, math.pi / 2 - 0.05, 0.12)
    psi = theta + 0.5 * math.pi                       # the base frame's yaw (x forward)
    q = (x, y, theta) + arm
    true_rotation = np.array(tilt_of(quaternion(0.0, pitch, psi))) @ sensor_rotation(q)
    contact = np.array([1.2, -0.8, 15.0])            # on the tip, world frame
    reading = true_rotation.T @ (contact + TOOL_MASS * GRAVITY)
    pose = (x, y, 0.0, 0.0, 0.0, math.sin(0.5 * psi), math.cos(0.5 * psi))
    twist = (0.0,) * 6
    level = from_sensors(1.0, pose, twist, arm, (0.0, 0.0, 0.0), reading, TOOL_MASS)
    tilted = from_sensors(1.0, pose, twist, arm, (0.0, 0.0, 0.0), reading, TOOL_MASS,
                          attitude=quaternion(0.0, pitch, psi))
    np.testing.assert_allclose(tilted.force, contact, atol=1e-12)
    # Taken as level, about lambda_d times the pitch goes astray.
    assert np.linalg.norm(level.force - contact) == pytest.approx(
        15.0 * abs(pitch), rel=0.1)
    assert np.array_equal(tilted.q, level.q) and np.array_equal(tilted.q_dot, level.q_dot)


@pytest.mark.parametrize('attitude, words', [
    ((0.0, 0.0, 0.0, 2.0), 'not a unit quaternion'),
    ((0.0, 0.0, 0.0, 0.0), 'not a unit quaternion'),
    ((math.nan, 0.0, 0.0, 1.0), 'not a unit quaternion'),
])
def test_an_attitude_that_is_not_a_rotation_is_refused(attitude, words):
    pose = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    with pytest.raises(MeasurementError, match=words):
        from_sensors(0.0, pose, (0.0,) * 6, (1.5, 1.5, 0.1), (0.0,) * 3, (0.0, 0.0, 10.0),
                     TOOL_MASS, attitude=attitude)
