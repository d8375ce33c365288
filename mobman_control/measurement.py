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

Both the in-process runner and the controller node build a Measurement
with ``from_sensors`` from the same float64 numbers (odometry, joint states,
the sensor wrench), so the two paths feed the law identical inputs.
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


def from_sensors(t, base_pose, base_twist, arm_positions, arm_velocities,
                 sensor_force, tool_mass):
    """
    Build a Measurement from odometry, arm joint states and the sensor force.

    base_pose = (x, y, z, qx, qy, qz, qw) of the axle-centre frame (x
    forward), as in nav_msgs/Odometry; base_twist = (vx, vy, vz, wx, wy, wz)
    in that frame (odometry's child-frame convention); arm_* = theta1..3
    and their rates; sensor_force in the sensor frame.
    """
    x, y, _, qx, qy, qz, qw = base_pose
    psi = yaw_from_quaternion(qx, qy, qz, qw)
    theta = psi - 0.5 * math.pi           # paper heading: forward is theta + pi/2
    vf, vl, wz = base_twist[0], base_twist[1], base_twist[5]
    cpsi, spsi = math.cos(psi), math.sin(psi)
    q = np.array([x, y, theta, arm_positions[0], arm_positions[1], arm_positions[2]])
    q_dot = np.array([cpsi * vf - spsi * vl, spsi * vf + cpsi * vl, wz,
                      arm_velocities[0], arm_velocities[1], arm_velocities[2]])
    force = contact_force_world(q, sensor_force, tool_mass)
    values = np.concatenate((q, q_dot, force, [t]))
    if not np.all(np.isfinite(values)):
        raise MeasurementError('non-finite value in the state or the wrench')
    return Measurement(float(t), q, q_dot, force)
