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


def read_sensors(world):
    """Return the SensorReadings of the world's current state."""
    st = world.state()
    x, y, theta = float(st.q[0]), float(st.q[1]), float(st.q[2])
    psi = theta + 0.5 * math.pi
    c, s = math.cos(psi), math.sin(psi)
    vx, vy = float(st.q_dot[0]), float(st.q_dot[1])
    pose = (x, y, float(world.scenario.robot.wheel_radius),
            0.0, 0.0, math.sin(0.5 * psi), math.cos(0.5 * psi))
    twist = (c * vx + s * vy, -s * vx + c * vy, 0.0, 0.0, 0.0, float(st.q_dot[2]))
    positions = (float(st.wheel_angles[0]), float(st.wheel_angles[1]),
                 float(st.q[3]), float(st.q[4]), float(st.q[5]))
    velocities = (float(st.wheel_rates[0]), float(st.wheel_rates[1]),
                  float(st.q_dot[3]), float(st.q_dot[4]), float(st.q_dot[5]))
    # Time as a ROS stamp carries it (whole nanoseconds), so the runner and the
    # controller node give the law the same float.
    t = int(round(st.t * 1e9)) / 1e9
    return SensorReadings(
        t=t, base_pose=pose, base_twist=twist, joint_names=EFFORT_JOINTS,
        joint_positions=positions, joint_velocities=velocities,
        joint_efforts=tuple(float(v) for v in st.applied_efforts),
        wrench_force=tuple(float(v) for v in st.sensor_force),
        wrench_torque=tuple(float(v) for v in st.sensor_torque))
