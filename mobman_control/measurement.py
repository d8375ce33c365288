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
What the law sees: time, q, q_dot and the contact force in the world frame.

A Measurement is built in one way, ``from_sensors``, from the numbers a
robot's sensors report (odometry, arm joint states, the sensor wrench). The
in-process runner and the controller node both call it on the same float64
numbers, so the two paths feed the law identical inputs.
"""

from dataclasses import dataclass
import math

import numpy as np

from .kinematics import sensor_rotation

GRAVITY = np.array([0.0, 0.0, -9.81])


class MeasurementError(ValueError):
    """The sensor data cannot make a valid measurement (says why)."""


@dataclass(frozen=True)
class Measurement:
    """Time (s), q (6), q_dot (6) and the contact force on the tip (3, world, N)."""

    t: float
    q: np.ndarray
    q_dot: np.ndarray
    force: np.ndarray
    wheel_rates: tuple = None     # (left, right) wheel speeds (rad/s), or None: not measured


def yaw_from_quaternion(qx, qy, qz, qw):
    """Yaw (rotation about world z) of a unit quaternion."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def contact_force_world(q, sensor_force, tool_mass):
    """
    Contact force on the tip from the sensor reading (tool at rest).

    The sensor reports what the tool applies to it, in its own frame: the
    contact force plus the tool's weight. F = R F_sensor - m_tool g.
    """
    rot = sensor_rotation(q)
    return rot @ np.asarray(sensor_force, dtype=float) - tool_mass * GRAVITY


def sensor_reading_at_rest(q, tool_mass):
    """
    Return what the sensor reads with the tool at rest and out of contact (3, N).

    The inverse of contact_force_world for zero contact force:
    F_sensor = R^T m_tool g. A reading minus this is the sensor's offset.
    """
    rot = sensor_rotation(q)
    return rot.T @ (tool_mass * GRAVITY)


_array = np.array
_new_object = object.__new__
_set_attribute = object.__setattr__
_dot = np.dot
_atan2, _cos, _sin, _isfinite = math.atan2, math.cos, math.sin, math.isfinite
_HALF_PI = 0.5 * math.pi
_G0, _G1, _G2 = GRAVITY.tolist()


def _new_measurement(t, q, q_dot, force, wheel_rates=None):
    """Return Measurement(t, q, q_dot, force, wheel_rates), at half the cost of its __init__."""
    # The frozen dataclass's __init__ sets each field via object.__setattr__;
    # filling __dict__ at once gives the same object (type, fields, equality).
    meas = _new_object(Measurement)
    _set_attribute(meas, '__dict__', {'t': t, 'q': q, 'q_dot': q_dot, 'force': force,
                                      'wheel_rates': wheel_rates})
    return meas


def _measure(t, x, y, qx, qy, qz, qw, vf, vl, wz, a0, a1, a2, d0, d1, d2, f0, f1, f2,
             tool_mass):
    """
    Return (t, q, q_dot, force) as tuples of floats: the arithmetic of from_sensors.

    All arguments are Python floats: the pose (x, y, qx..qw), the base-frame
    twist (vf, vl, wz), the arm positions a* and rates d*, the sensor force
    f*. Raises MeasurementError on a non-finite result.
    """
    # The arithmetic of the NumPy original, step for step on the same floats
    # (yaw_from_quaternion, sensor_rotation, contact_force_world), so the
    # numbers are bit-identical (test/unit/test_hot_path.py checks).
    psi = _atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    theta = psi - _HALF_PI              # paper heading: forward is theta + pi/2
    cpsi, spsi = _cos(psi), _sin(psi)
    dx, dy = cpsi * vf - spsi * vl, spsi * vf + cpsi * vl
    ca, sa = _cos(theta + a0), _sin(theta + a0)
    c2, s2 = _cos(a1), _sin(a1)
    z0, z1, z2 = c2 * ca, c2 * sa, -s2
    x0, x1, x2 = -s2 * ca, -s2 * sa, -c2
    y0, y1, y2 = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0
    # R F_sensor stays a NumPy 3x3 times 3, as in contact_force_world: the
    # BLAS gemv behind it may round with fused multiply-adds in an order of
    # its own (OpenBLAS on AVX2 does), which Python floats cannot repeat.
    # np.dot calls the same gemv as @ for these C-ordered arrays, faster.
    r0, r1, r2 = _dot(_array(((x0, y0, z0), (x1, y1, z1), (x2, y2, z2))),
                      _array((f0, f1, f2))).tolist()
    fx = r0 - tool_mass * _G0
    fy = r1 - tool_mass * _G1
    fz = r2 - tool_mass * _G2
    # A sum of finite numbers is finite unless it overflows; only then (or
    # with a NaN or inf among them) check one by one.
    if not _isfinite(x + y + theta + a0 + a1 + a2 + dx + dy + wz + d0 + d1 + d2
                     + fx + fy + fz + t):
        values = (x, y, theta, a0, a1, a2, dx, dy, wz, d0, d1, d2, fx, fy, fz, t)
        if not all(_isfinite(v) for v in values):
            raise MeasurementError('non-finite value in the state or the wrench')
    return t, (x, y, theta, a0, a1, a2), (dx, dy, wz, d0, d1, d2), (fx, fy, fz)


#: How far from 1 the norm of an attitude quaternion may be (an IMU's rounding).
UNIT_TOLERANCE = 1e-3


def tilt_of(attitude):
    """
    Return T = R(q) R_z(psi)^T (3x3 rows): the base's roll and pitch, its yaw taken out.

    attitude = (qx, qy, qz, qw), the base's orientation in the world (an
    IMU's, x forward); psi its yaw. A level base gives the identity; the
    IMU's yaw, which may drift, never enters. Raises MeasurementError for a
    non-finite or non-unit quaternion.
    """
    qx, qy, qz, qw = (float(v) for v in attitude)
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not _isfinite(norm) or abs(norm - 1.0) > UNIT_TOLERANCE:
        raise MeasurementError(f'attitude: not a unit quaternion (norm {norm!r})')
    qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    r = ((1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qz * qw), 2.0 * (qx * qz + qy * qw)),
         (2.0 * (qx * qy + qz * qw), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - qx * qw)),
         (2.0 * (qx * qz - qy * qw), 2.0 * (qy * qz + qx * qw), 1.0 - 2.0 * (qx * qx + qy * qy)))
    psi = _atan2(r[1][0], r[0][0])
    c, s = _cos(psi), _sin(psi)
    # R R_z(psi)^T, R_z(psi)^T = ((c, s, 0), (-s, c, 0), (0, 0, 1))
    return tuple((row[0] * c - row[1] * s, row[0] * s + row[1] * c, row[2]) for row in r)


def tilted(force, tool_mass, tilt):
    """
    Return the contact force (world) of a tilted base from the level-base one.

    The sensor's rotation is the tilt T times the planar one R:
    T R F_s - m g, where R F_s = F_level + m g (g the gravity vector).
    """
    wx, wy, wz = (force[0] + tool_mass * _G0, force[1] + tool_mass * _G1,
                  force[2] + tool_mass * _G2)                 # R F_s
    return tuple(row[0] * wx + row[1] * wy + row[2] * wz - tool_mass * g
                 for row, g in zip(tilt, (_G0, _G1, _G2)))


def from_sensors(t, base_pose, base_twist, arm_positions, arm_velocities,
                 sensor_force, tool_mass, wheel_rates=None, attitude=None):
    """
    Build a Measurement from odometry, arm joint states and the sensor force.

    base_pose = (x, y, z, qx, qy, qz, qw) of the axle-centre frame (x
    forward), as in nav_msgs/Odometry; base_twist = (vx, vy, vz, wx, wy, wz)
    in that frame (odometry's child-frame convention); arm_* = theta1..3
    and their rates; sensor_force in the sensor frame; wheel_rates: the
    (left, right) wheel joint speeds (rad/s) for the slip check, or None;
    attitude: the base's orientation (qx, qy, qz, qw) from an IMU, or None
    (the base taken as level): with it the sensor's rotation takes in the
    base's roll and pitch (tilt_of; law option force_tilt).
    """
    x, y, _, qx, qy, qz, qw = base_pose
    a0, a1, a2 = arm_positions[0], arm_positions[1], arm_positions[2]
    d0, d1, d2 = arm_velocities[0], arm_velocities[1], arm_velocities[2]
    f0, f1, f2 = sensor_force
    t, q, q_dot, force = _measure(
        float(t), float(x), float(y), float(qx), float(qy), float(qz), float(qw),
        float(base_twist[0]), float(base_twist[1]), float(base_twist[5]),
        float(a0), float(a1), float(a2), float(d0), float(d1), float(d2),
        float(f0), float(f1), float(f2), float(tool_mass))
    if wheel_rates is not None:
        wheel_rates = (float(wheel_rates[0]), float(wheel_rates[1]))
        if not (_isfinite(wheel_rates[0]) and _isfinite(wheel_rates[1])):
            raise MeasurementError('non-finite wheel speed')
    if attitude is not None:
        force = tilted(force, float(tool_mass), tilt_of(attitude))
    return _new_measurement(t, _array(q), _array(q_dot), _array(force), wheel_rates)
