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
What the law takes from a scenario: lengths, the desired motion, the period.

The controller knows the robot's lengths and the tool's mass (what its
designer knows), the desired motion and force, and the control period; it
knows no inertia. Works on any object shaped like mobman_sim's Scenario,
without importing the simulator.
"""

from .kinematics import Geometry
from .law import Reference


def law_setup(scenario):
    """Return (Geometry, Reference, dt) of the law for a scenario."""
    r, d = scenario.robot, scenario.desired
    if d.center_x != 0.0 or d.center_y != 0.0:
        raise ValueError('the law tracks a circle about the origin: desired.center_x '
                         'and desired.center_y must be 0')
    geometry = Geometry(d=r.arm_offset, l=r.half_axle, r=r.wheel_radius, l1=r.l1, l2=r.l2,
                        arm_base_height=r.arm_base_height, tip_length=r.tool_length,
                        tool_mass=r.tool_mass)
    reference = Reference(radius=d.radius, rate=d.rate, theta1=d.theta1, theta2=d.theta2,
                          force=d.force)
    return geometry, reference, float(scenario.dt)
