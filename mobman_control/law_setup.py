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
designer knows), the desired motion and force, the kind of surface (not its
shape) and the control period; it knows no inertia. These are the
controller's read-only parameters ``robot.*``, ``desired.*``, ``surface.*``
and ``control_period`` (mobman_control.params, scope ``controller``), named
as the keys of a scenario file.
:func:`controller_values` reads them from any object shaped like
mobman_sim's Scenario, without importing the simulator, so the in-process
runner and the demo hand the law and the controller node the very numbers
the simulator is built from.
"""

import math
import re

from .feasibility import GRIP_SHARE
from .feasibility import Plant
from .feasibility import reasons
from .kinematics import Geometry
from .params import check_value
from .params import ConfigError
from .params import TASK_SCHEMA
from .paths import Delayed
from .paths import KINDS
from .paths import path_from_dict
from .paths import PathError
from .paths import ramped_in
from .paths import Waypoints
from .reference import choose_tracker
from .reference import Reference
from .reference import task_path
from .reference import TaskError
from .surface_models import surface_model

#: Controller parameter -> (scenario section, field), as the scenario file names them.
ROBOT = ('wheel_radius', 'half_axle', 'arm_offset', 'l1', 'l2', 'arm_base_height',
         'tool_length', 'tool_mass', 'stroke')
#: The task's entries of the schema (desired.*, surface.*; the live ramp of lambda_d is
#: the node's, not the task's).
_TASK = {s.name: s for s in TASK_SCHEMA if s.name.startswith(('desired.', 'surface.'))
         and s.name != 'desired.force_ramp'}
#: What the controller knows of the scenario's surface: its model and centre, not its shape.
SURFACE = ('center_x', 'center_y')


def _task_defaults():
    """Return the schema's defaults of every desired.* and surface.* entry."""
    return {name: spec.default for name, spec in _TASK.items()}


def desired_values(desired):
    """
    Return the controller's desired.* values from a scenario's desired section (a mapping).

    Every key of the section is a desired.* parameter (points may be a list of
    [x, y] pairs, as a YAML file writes them, or flat); the rest take the
    schema's defaults. Raises ConfigError naming desired.<key>.
    """
    values = {k: v for k, v in _task_defaults().items() if k.startswith('desired.')}
    for key, value in dict(desired).items():
        name = f'desired.{key}'
        if name not in _TASK:
            raise ConfigError(f'{name}: unknown key')
        if key == 'points' and isinstance(value, (list, tuple)) and \
                all(isinstance(p, (list, tuple)) for p in value):
            value = [float(c) for p in value for c in p] if all(len(p) == 2 for p in value) \
                else value
        values[name] = check_value(_TASK[name], value)
    return values


def controller_values(scenario):
    """Return the controller's robot.*, desired.*, surface.* and control_period of a scenario."""
    values = {f'robot.{k}': float(getattr(scenario.robot, k)) for k in ROBOT}
    values.update(desired_values(scenario.desired))
    surface = scenario.surface
    values['surface.model'] = getattr(surface, 'model', '') or (
        'plane' if surface.shape == 'plane' else 'paraboloid')
    values['surface.terms'] = str(getattr(surface, 'terms', _TASK['surface.terms'].default))
    values.update({f'surface.{k}': float(getattr(surface, k)) for k in SURFACE})
    values['control_period'] = float(scenario.dt)
    values.update(plant_values(scenario.robot))
    return values


def plant_values(robot):
    """
    Return the plant.* values of a scenario's robot: mass, COM height, friction, stroke mass.

    plant.grip_share is the check's default (feasibility.GRIP_SHARE): a
    scenario does not set it.

    The COM sums the platform at its wheel radius, link 1 at its middle,
    link 2 at the column's top and link 3 with the tool halfway down the
    arm's reach; PyBullet's friction is the product of wheel and ground's.
    """
    r = robot
    reach = 2.0 * r.l2 + 0.5 * r.stroke + r.tool_length
    parts = ((r.platform_mass, r.wheel_radius),
             (r.link1_mass, r.arm_base_height + r.l1),
             (r.link2_mass, r.arm_base_height + 2.0 * r.l1),
             (r.link3_mass + r.tool_mass, r.arm_base_height + 2.0 * r.l1 - 0.5 * reach))
    mass = sum(m for m, _ in parts)
    # Ahead of the axle: the chassis at its COM, the casters at theirs, the wheels
    # on the axle and the arm over its theta1 axis (a vertical arm, the paper's pose).
    chassis = r.platform_mass - 2.0 * r.wheel_mass - 4.0 * r.caster_mass
    arm = r.link1_mass + r.link2_mass + r.link3_mass + r.tool_mass
    ahead = (chassis * r.chassis_com_x + 2.0 * r.caster_mass * (r.front_caster_x + r.rear_caster_x)
             + arm * r.arm_offset)
    return {'plant.grip_share': GRIP_SHARE,       # the check's own default, not the robot's
            'plant.mass': float(mass),
            'plant.com_height': float(sum(m * z for m, z in parts) / mass),
            'plant.com_x': float(ahead / mass),
            'plant.front_support_x': float(r.front_caster_x),
            'plant.rear_support_x': float(r.rear_caster_x),
            'plant.rear_support_clearance': float(r.rear_caster_clearance),
            'plant.friction': float(r.wheel_friction * r.ground_friction),
            'plant.stroke_mass': float(r.link3_mass + r.tool_mass)}


def plant_of_values(values, joint3_limit):
    """Return the feasibility Plant of the controller's values, with its stroke effort limit."""
    return Plant(stroke=values['robot.stroke'], mass=values['plant.mass'],
                 friction=values['plant.friction'], joint3_limit=joint3_limit,
                 stroke_mass=values['plant.stroke_mass'],
                 com_height=values['plant.com_height'],
                 grip_share=values.get('plant.grip_share', GRIP_SHARE),
                 com_x=values.get('plant.com_x', 0.0),
                 front_support_x=values.get('plant.front_support_x', 0.0),
                 rear_support_x=values.get('plant.rear_support_x', 0.0),
                 rear_support_clearance=values.get('plant.rear_support_clearance', 0.0),
                 incline=values.get('plant.incline', 0.0))


def task_reasons(values, geometry, reference, joint3_limit):
    """Return why the controller cannot do its task (traction, wheel, tipping, force)."""
    return reasons(task_path(reference.path), geometry, reference.theta1, reference.theta2,
                   reference.force, None, plant_of_values(values, joint3_limit))


def ramp(current, target, rate, h):
    """Return ``current`` moved towards ``target`` by at most ``rate h`` (rate 0: at once)."""
    if rate <= 0.0 or abs(target - current) <= rate * h:
        return target
    return current + rate * h if target > current else current - rate * h


def path_of(values):
    """
    Return the Path of the desired.* values (the keys of desired.path's kind).

    Raises PathError naming desired.<key> for a value the path refuses.
    """
    kind = values['desired.path']
    mapping = {'kind': kind}
    for key in KINDS[kind][1] + tuple(KINDS[kind][2]):
        value = values[f'desired.{key}']
        if key == 'points':
            if len(value) % 2:
                raise PathError('desired.points: expected x, y pairs (an even count), got '
                                f'{len(value)} values')
            value = [value[i:i + 2] for i in range(0, len(value), 2)]
        elif key in ('lateral_accel', 'yaw_rate') and value == 0.0:
            value = None                          # 0: the default (accel, no bound)
        mapping[key] = value
    try:
        return ramped_in(path_from_dict(mapping), values['desired.ramp_time'])
    except PathError as exc:
        raise PathError(f'desired.{exc}') from None


def law_from_values(values):
    """
    Return (Geometry, Reference, dt) of the law from the controller's parameter values.

    Raises ValueError (PathError, TaskError) naming the key for a task this
    law cannot track: a path its kind refuses, or the chained loop asked
    for a path that stops turning.
    """
    r = {k: values[f'robot.{k}'] for k in ROBOT}
    path = path_of(values)
    tracker = choose_tracker(values['desired.tracker'], path,
                             values['desired.tracker_min_yaw_rate'])
    geometry = Geometry(d=r['arm_offset'], l=r['half_axle'], r=r['wheel_radius'],
                        l1=r['l1'], l2=r['l2'], arm_base_height=r['arm_base_height'],
                        tip_length=r['tool_length'], tool_mass=r['tool_mass'],
                        stroke=r['stroke'])
    try:
        surface = surface_model(values['surface.model'], values['surface.center_x'],
                                values['surface.center_y'], values['surface.terms'])
    except ValueError as exc:
        raise TaskError(str(exc)) from None
    reference = Reference(path=path, theta1=values['desired.theta1'],
                          theta2=values['desired.theta2'], force=values['desired.force'],
                          surface=surface, tracker=tracker,
                          auto_tracker=values['desired.tracker'] == 'auto',
                          grip=_grip(values))
    return geometry, reference, float(values['control_period'])


def _grip(values):
    """Return (mass, friction, share) of the plant.* values, or None without them."""
    keys = ('plant.mass', 'plant.friction', 'plant.grip_share')
    if not all(k in values for k in keys):
        return None
    return tuple(float(values[k]) for k in keys)


def path_from_poses(points, start, t0, values):
    """
    Return the Path of a reference topic's poses: waypoints from the robot, timed by the limits.

    points: the poses' (x, y) in the odom frame; start: the robot's (x, y),
    put first unless the first pose is within 5 cm of it; t0: when the
    motion starts (s, the law's clock). The timing is planned as for
    desired.path waypoints, from rest to rest within desired.speed,
    desired.accel, desired.lateral_accel and desired.yaw_rate. Raises
    PathError naming the pose (``reference.poses[i]``) for a non-finite or
    repeated pose or a path that turns back on itself.
    """
    pts = [tuple(p) for p in points]
    for i, (x, y) in enumerate(pts):
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PathError(f'reference.poses[{i}]: not finite: ({x!r}, {y!r})')
    first = 0
    if not pts or math.hypot(pts[0][0] - start[0], pts[0][1] - start[1]) > 0.05:
        pts.insert(0, tuple(start))
        first = 1                                  # points[k] is poses[k - 1]
    if len(pts) < 2:
        raise PathError('reference.poses: needs a pose away from the robot')
    lateral, yaw = values['desired.lateral_accel'], values['desired.yaw_rate']
    try:
        path = Waypoints(pts, values['desired.speed'], values['desired.accel'],
                         lateral if lateral > 0.0 else None, yaw if yaw > 0.0 else None)
    except PathError as exc:
        text = re.sub(r'^points\[(\d+)\]',
                      lambda m: f'poses[{int(m.group(1)) - first}]', str(exc))
        raise PathError('reference.' + text.replace('points:', 'poses:', 1)) from None
    return Delayed(path, t0)


def law_setup(scenario):
    """Return (Geometry, Reference, dt) of the law for a scenario (through its values)."""
    return law_from_values(controller_values(scenario))


__all__ = ['ConfigError', 'PathError', 'TaskError', 'controller_values', 'desired_values',
           'law_from_values', 'law_setup', 'path_from_poses', 'path_of', 'plant_of_values',
           'plant_values', 'ramp', 'task_reasons']
