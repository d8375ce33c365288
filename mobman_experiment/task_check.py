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
The feasibility check of a scenario: mobman_control.feasibility with the plant's numbers.

The harness knows the simulated robot and the true surface, so it can fill
the check's Plant and height; the envelope counts a refused case as
``infeasible``, and mobman-experiment warns before it runs one.
"""

from mobman_control.feasibility import reasons
from mobman_control.feasibility import steepest_incline
from mobman_control.feasibility import stroke_needed
from mobman_control.feasibility import task_pitch
from mobman_control.feasibility import task_stroke
from mobman_control.law_setup import controller_values
from mobman_control.law_setup import law_setup
from mobman_control.law_setup import plant_of_values
from mobman_control.law_setup import plant_values
from mobman_sim.surface import Surface


def plant_of(scenario):
    """Return the Plant of a scenario's robot: masses, friction, limits, stroke, COM height."""
    values = dict(plant_values(scenario.robot), **{'robot.stroke': scenario.robot.stroke})
    return plant_of_values(values, scenario.effort_limits.joint3)


def stroke_of(scenario, height):
    """
    Return (min, max) of theta3 along the scenario's path on the surface height(x, y).

    As the feasibility check predicts it: the arm at its desired angles, the
    base pitched back onto its outriggers where lambda_d lifts its front
    (feasibility.task_pitch).
    """
    geometry, reference, _ = law_setup(scenario)
    pitch = task_pitch(plant_of(scenario), geometry, reference.theta1, reference.theta2,
                       reference.force)
    return stroke_needed(reference.path, geometry, reference.theta1, reference.theta2, height,
                         pitch=pitch)


def incline_of(scenario):
    """Return plant.incline of a scenario: the steepest sin(phi) of its surface under the tip."""
    geometry, reference, _ = law_setup(scenario)
    height = Surface(scenario.surface).height
    lo, hi = stroke_of(scenario, height)
    theta3 = task_stroke(lo, hi, scenario.robot.stroke)
    return steepest_incline(reference.path, geometry, reference.theta1, reference.theta2,
                            theta3, height)


def controller_task(scenario):
    """Return the controller's task values of a scenario (controller_values), plant.incline too."""
    values = controller_values(scenario)
    values['plant.incline'] = float(incline_of(scenario))   # the node knows no surface
    return values


def scenario_reasons(scenario):
    """Return why the scenario's task cannot be done (an empty list: it can)."""
    geometry, reference, _ = law_setup(scenario)
    return reasons(reference.path, geometry, reference.theta1, reference.theta2,
                   reference.force, Surface(scenario.surface).height, plant_of(scenario))
