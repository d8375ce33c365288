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
What the law knows of its robot and task: lengths, the desired motion, the period.

The controller knows the robot's lengths and the tool's mass (what its
designer knows), the desired motion and force, and the control period; it
knows no inertia. These are the controller's read-only parameters
``robot.*``, ``desired.*`` and ``control_period`` (mobman_control.params,
scope ``controller``), named as the keys of a scenario file.
:func:`controller_values` reads them from any object shaped like
mobman_sim's Scenario, without importing the simulator, so the in-process
runner and the demo hand the law and the controller node the very numbers
the simulator is built from.
"""

import math

from .kinematics import Geometry
from .law import Reference

#: Controller parameter -> (scenario section, field), as the scenario file names them.
ROBOT = ('wheel_radius', 'half_axle', 'arm_offset', 'l1', 'l2', 'arm_base_height',
         'tool_length', 'tool_mass')
DESIRED = ('center_x', 'center_y', 'radius', 'rate', 'theta1', 'theta2', 'force')


def controller_values(scenario):
    """Return the controller's robot.*, desired.* and control_period values of a scenario."""
    values = {f'robot.{k}': float(getattr(scenario.robot, k)) for k in ROBOT}
    values.update({f'desired.{k}': float(getattr(scenario.desired, k)) for k in DESIRED})
    values['control_period'] = float(scenario.dt)
    return values


def ramp(current, target, rate, h):
    """Return ``current`` moved towards ``target`` by at most ``rate h`` (rate 0: at once)."""
    if rate <= 0.0 or abs(target - current) <= rate * h:
        return target
    return current + rate * h if target > current else current - rate * h


def law_from_values(values):
    """
    Return (Geometry, Reference, dt) of the law from the controller's parameter values.

    Raises ValueError naming the key for a task this law cannot track: a
    circle away from the origin, or one that does not turn (desired.rate 0:
    the chained form's reference needs u_d1 != 0).
    """
    if values['desired.center_x'] != 0.0 or values['desired.center_y'] != 0.0:
        raise ValueError('desired.center_x, desired.center_y: the law tracks a circle about '
                         'the origin; both must be 0')
    if not (math.isfinite(values['desired.rate']) and values['desired.rate'] != 0.0):
        raise ValueError(f'desired.rate: {values["desired.rate"]!r}: the chained-form law '
                         'needs a turning reference (a rate that is not 0)')
    r = {k: values[f'robot.{k}'] for k in ROBOT}
    d = {k: values[f'desired.{k}'] for k in DESIRED}
    geometry = Geometry(d=r['arm_offset'], l=r['half_axle'], r=r['wheel_radius'],
                        l1=r['l1'], l2=r['l2'], arm_base_height=r['arm_base_height'],
                        tip_length=r['tool_length'], tool_mass=r['tool_mass'])
    reference = Reference(radius=d['radius'], rate=d['rate'], theta1=d['theta1'],
                          theta2=d['theta2'], force=d['force'])
    return geometry, reference, float(values['control_period'])


def law_setup(scenario):
    """Return (Geometry, Reference, dt) of the law for a scenario (through its values)."""
    return law_from_values(controller_values(scenario))
