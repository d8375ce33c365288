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
What the robot's sensors report, as the simulator node publishes it.

The in-process runner and the simulator node both take their numbers from
read_sensors, so the controller sees the same float64 values either way.
Odometry is planar, as wheel odometry is: the pose of the axle-centre frame
(x forward, yaw psi = theta + pi/2) and its twist in that frame.
"""

from dataclasses import dataclass
import math

from .world import EFFORT_JOINTS


@dataclass(frozen=True)
class SensorReadings:
    """Odometry, joint states and the tip wrench at time t (tuples of floats)."""

    t: float
    base_pose: tuple        # x, y, z, qx, qy, qz, qw
    base_twist: tuple       # vx, vy, vz, wx, wy, wz in the base frame
    joint_names: tuple
    joint_positions: tuple
    joint_velocities: tuple
    joint_efforts: tuple
    wrench_force: tuple     # the tool on the sensor, sensor frame (N)
    wrench_torque: tuple    # about the sensor origin (N m)
    base_orientation: tuple = (0.0, 0.0, 0.0, 1.0)   # qx, qy, qz, qw: the IMU's (world)


_new_object = object.__new__
_set_attribute = object.__setattr__
_cos, _sin = math.cos, math.sin
_HALF_PI = 0.5 * math.pi


def stamp_time(t):
    """Return t (s) as a ROS stamp carries it: rounded to whole nanoseconds."""
    return int(round(t * 1e9)) / 1e9


def odometry(theta, vx, vy):
    """
    Return (qz, qw, v_forward, v_left) of the axle-centre frame.

    qz, qw: the yaw quaternion of psi = theta + pi/2 (qx = qy = 0); the
    velocity (vx, vy) (world frame) rotated into the base frame.
    """
    psi = theta + _HALF_PI
    c, s = _cos(psi), _sin(psi)
    return _sin(0.5 * psi), _cos(0.5 * psi), c * vx + s * vy, -s * vx + c * vy


def read_sensors(world):
    """Return the SensorReadings of the world's current state."""
    # The floats of world.state() without its arrays: the same numbers.
    t, row, applied = world.sensor_values()
    (x, y, theta, th1, th2, th3, vx, vy, wz, dth1, dth2, dth3,
     wl, wr, dwl, dwr, fx, fy, fz, mx, my, mz) = row
    qz, qw, vf, vl = odometry(theta, vx, vy)
    # The frozen dataclass's __init__ sets its nine fields one by one through
    # object.__setattr__; filling __dict__ at once gives the same object.
    r = _new_object(SensorReadings)
    _set_attribute(r, '__dict__', {
        # Time as a ROS stamp carries it (whole nanoseconds), so the runner and
        # the controller node give the law the same float.
        't': stamp_time(t),
        'base_pose': (x, y, float(world.scenario.robot.wheel_radius), 0.0, 0.0, qz, qw),
        'base_twist': (vf, vl, 0.0, 0.0, 0.0, wz),
        'joint_names': EFFORT_JOINTS,
        'joint_positions': (wl, wr, th1, th2, th3),
        'joint_velocities': (dwl, dwr, dth1, dth2, dth3),
        'joint_efforts': applied,
        'wrench_force': (fx, fy, fz),
        'wrench_torque': (mx, my, mz),
        'base_orientation': tuple(world.base_orientation)})
    return r
