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
Every parameter of the package: one schema, declared once.

Each entry of ``SCHEMA`` gives a name, a scope, a type, a default (the
default variant's value), a range or a set of choices, a description and
whether it may change while the node runs. The scope says whose parameter it
is:

* ``law``: a gain or option of the force/motion law (a :class:`Config`),
  declared by the controller node;
* ``controller``: the controller node's own (topics, frames, timeouts);
* ``sim``: the simulator node's.

The same entries validate the YAML files (``load_config``,
``load_parameters``), build the ROS ParameterDescriptors the nodes declare
(``mobman_ros.parameters``), check ``ros2 param set``, generate the shipped
YAML (``to_yaml``) and make the parameter tables of the docs. No ROS import
here.
"""

from dataclasses import dataclass
import math

import yaml

from .feasibility import GRIP_SHARE
from .paths import KINDS
from .reference import TRACKERS
from .surface_models import MODELS as SURFACE_MODELS

PATH_KINDS = tuple(KINDS)


class ConfigError(ValueError):
    """A controller configuration value or file is invalid; names the key."""


SCOPES = ('law', 'controller', 'sim')

#: The scopes each node declares.
NODE_SCOPES = {'controller': ('law', 'controller'), 'sim': ('sim',)}


@dataclass(frozen=True)
class Spec:
    """One parameter: type is 'double', 'double[N]', 'bool', 'int', 'string' or 'string[N]'."""

    name: str
    type: str  # noqa: A003 - the schema's field name, as in ROS parameter descriptors
    default: object
    lo: float = -math.inf
    hi: float = math.inf
    description: str = ''
    live: bool = True
    paper: object = None   # the value of the printed paper (variant 'paper')
    scope: str = 'law'
    choices: tuple = ()    # the allowed values of a 'string', if only some are

    @property
    def size(self):
        """Array length for 'double[N]' and 'string[N]', 0 for 'double[]' (any), else None."""
        if self.type.endswith(']'):
            return int(self.type[self.type.index('[') + 1:-1] or 0)
        return None

    @property
    def element(self):
        """Return the type of one value: 'double', 'bool', 'int' or 'string'."""
        return self.type.split('[')[0]


SCHEMA = (                 # the law's entries; the nodes' follow in NODE_SCHEMA
    # Kinematic loop of the chained form, (28) and the eta filter.
    Spec('k0', 'double', 5.0, 1e-6, 1e4, 'eta filter rate k0 (1/s) of (28)', paper=30.0),
    Spec('k1', 'double', 6.0, 1e-6, 1e4, 'heading error gain k1 of (28)', paper=200.0),
    Spec('k2', 'double', 1.0, 1e-6, 1e3, 'chained-form gain k2 of s3 = e3 + k2 e2 u_d1',
         paper=1.0),
    Spec('k3', 'double', 1.0, 1e-6, 1e3, 'chained-form gain k3 on s3 in u2', paper=1.0),
    Spec('k_a', 'double[2]', (10.0, 10.0), 0.0, 1e3,
         'K_a: arm position gains on theta1, theta2 (1/s) of (28); docs/theory.md, change 29',
         paper=(1.0, 1.0)),
    Spec('k_u1', 'double[2]', (1.0, 1.0), 0.0, 1e3,
         'K_u1: integral gains on the arm velocity error of (30) (not given in the paper)',
         paper=(1.0, 1.0)),
    # The pose tracker of paths that stop turning (desired.tracker, chained.py).
    Spec('k_x', 'double', 4.0, 1e-6, 1e3,
         'pose tracker: gain (1/s) on the forward position error'),
    Spec('k_y', 'double', 8.0, 1e-6, 1e4,
         'pose tracker: gain (1/m^2) on the lateral position error, times v_d'),
    Spec('k_theta', 'double', 6.0, 1e-6, 1e3,
         'pose tracker: gain (1/s) on the heading error'),
    # Dynamic loop (38).
    Spec('k_sigma', 'double[5]', (80.0, 80.0, 1.0, 1.0, 1.0), 0.0, 1e4,
         'K_sigma: feedback on sigma per coordinate u1, u2, theta1, theta2, theta3',
         paper=(1.0, 1.0, 1.0, 1.0, 1.0)),
    Spec('gamma', 'double[5]', (0.1,) * 5, 0.0, 1e3,
         'gamma_i: adaptation rates of c_hat_i in (43)', paper=(0.1,) * 5),
    Spec('beta', 'double[5]', (1.0,) * 5, 1e-6, 1e3,
         'beta_i: weights of the robust terms of (38)', paper=(1.0,) * 5),
    Spec('c_hat_initial', 'double[5]', (1.0,) * 5, 0.0, 1e4,
         'initial c_hat_i', live=False, paper=(1.0,) * 5),
    Spec('b_delta', 'double[2]', (1.0, 1.0), 0.0, 1e3,
         'b_delta1, b_delta2: bounds of the surface-error rate of Assumption 2.4',
         paper=(1.0, 1.0)),
    Spec('decay_floor', 'double', 0.05, 0.0, 10.0,
         'floor added to rho_i = q_i = 1/(1+t)^2 (boundary layer of the robust term)',
         paper=0.0),
    Spec('leak_floor', 'double', 0.01, 0.0, 10.0,
         'floor added to the leakage h_i = 1/(1+t)^2 of (43)', paper=0.0),
    Spec('arm_weight_max', 'double', 100.0, 0.0, 1e9,
         'largest weight of the robust term -weight sigma of (38) on the arm coordinates '
         'theta1, theta2, theta3 (the base entries keep all of it); 0 = no cap', paper=0.0),
    # Force loop.
    Spec('k_lambda', 'double', 0.5, 0.0, 1e3, 'K_lambda: force error feedback of (38)',
         paper=0.5),
    Spec('k_vartheta', 'double', 0.01, 0.0, 1e3,
         'K_vartheta: rate of the force filter (29) on the arm coordinates', paper=0.01),
    Spec('k_force_integral', 'double', 2.0, 0.0, 1e3,
         'integral gain on the force error along the estimated normal (1/s)', paper=0.0),
    Spec('integral_stop_band', 'double', 0.002, 0.0, 1.0,
         'the force integral holds while theta3 is within this distance (m) of an end of '
         'its stroke; 0 = never', paper=0.0),
    Spec('force_filter_cutoff', 'double', 0.0, 0.0, 1e4,
         'cutoff (Hz) of a first-order low-pass on the measured contact force; 0 = off',
         paper=0.0),
    Spec('contact_threshold', 'double', 1.0, 0.0, 1e3,
         'force (N) above which the tip counts as in contact', paper=1.0),
    Spec('contact_loss_delay', 'double', 0.02, 0.0, 10.0,
         'time (s) below contact_threshold before the contact-loss mode starts', paper=None),
    Spec('approach_speed', 'double', 0.05, 0.0, 1.0,
         'speed (m/s) of the tip towards the surface in the contact-loss mode', paper=None),
    Spec('approach_gain', 'double', 50.0, 0.0, 1e4,
         'gain (N s/m) on the normal speed error in the contact-loss mode', paper=None),
    # Surface estimate.
    Spec('surface_initial', 'double', 0.005, 1e-6, 10.0,
         'initial estimate of the surface parameter alpha (W_hat = [a, a])', live=False,
         paper=0.005),
    Spec('surface_gain', 'double', 1.0, 0.0, 1e4,
         'rate (1/s) of the normalised force-direction surface estimator', paper=10.0),
    Spec('surface_bounds', 'double[2]', (0.001, 0.5), 0.0, 100.0,
         'projection interval of W_hat', paper=(0.001, 0.5)),
    Spec('omega_hat_max', 'double', 1.0, 0.0, 1e6, 'projection bound of omega_hat of (42)',
         paper=None),
    Spec('c_hat_max', 'double', 100.0, 0.0, 1e9, 'projection bound of each c_hat_i',
         paper=None),
    Spec('c_hat_min', 'double', 0.4, 0.0, 1e9,
         'lower projection bound of each c_hat_i (keeps the robust term alive in long runs)',
         paper=0.0),
    Spec('sat_width', 'double', 0.05, 1e-9, 1e3,
         'boundary layer of the saturation that replaces sgn(sigma) in (40), Remark 4.2',
         paper=0.05),
    # Limits and references.
    Spec('effort_limits', 'double[5]', (10.0, 10.0, 20.0, 20.0, 30.0), 1e-6, 1e4,
         'limits of tau_l, tau_r (N m), tau_1, tau_2 (N m), tau_3 (N)',
         paper=(10.0, 10.0, 20.0, 20.0, 30.0)),
    Spec('eta_max', 'double', 2.0, 1e-6, 1e3, 'bound of eta (rad/s)'),
    Spec('speed_max', 'double', 2.5, 1e-6, 1e3, 'bound of the forward speed reference (m/s)',
         paper=None),
    Spec('lateral_accel_max', 'double', 3.0, 1e-6, 1e3,
         'bound of the size of the reference lateral acceleration v u1 (m/s^2)'),
    # The start maneuver (docs/theory.md, change 17): from the first measured state onto
    # the path's start (mobman_control.start_maneuver).
    Spec('start_speed', 'double', 0.5, 1e-6, 100.0,
         'start maneuver: top forward speed (m/s)', live=False),
    Spec('start_accel', 'double', 1.0, 1e-6, 100.0,
         'start maneuver: largest forward acceleration (m/s^2)', live=False),
    Spec('start_yaw_rate', 'double', 1.0, 1e-6, 100.0,
         'start maneuver: top yaw rate of its turns in place (rad/s)', live=False),
    Spec('start_yaw_accel', 'double', 1.0, 1e-6, 100.0,
         'start maneuver: largest yaw acceleration (rad/s^2)', live=False),
    Spec('start_stroke_margin', 'double', 0.03, 0.0, 1.0,
         'start stroke check: stroke (m) to keep from each end of theta3 along the maneuver',
         live=False),
    Spec('start_stroke_tolerance', 'double', 2.0, 1.0, 100.0,
         'start stroke check: the factor the starting surface estimate may be off by; the '
         'check predicts theta3 on W_hat / k, W_hat and k W_hat and keeps the least stroke '
         '(docs/theory.md, change 28; 1: on W_hat alone)', live=False, paper=1.0),
    # Traction (docs/theory.md, change 19; mobman_control.traction).
    Spec('slip_threshold', 'double', 0.3, 1e-6, 100.0,
         'traction: wheel slip (m/s, wheel rim speed against the ground under it) that '
         'counts as slipping'),
    Spec('traction_decay', 'double', 10.0, 0.0, 1e4,
         'traction: rate (1/s) at which the wheel-torque factor falls while a wheel slips'),
    Spec('traction_recovery', 'double', 2.0, 0.0, 1e4,
         'traction: rate (1/s) at which the factor climbs back to 1 once both grip '
         '(change 31: 0.5 before)'),
    Spec('traction_floor', 'double', 0.2, 0.0, 1.0,
         'traction: the lowest wheel-torque factor'),
    # The governed reference clock (docs/theory.md, change 20; mobman_control.governor).
    Spec('governor_deadband', 'double', 0.05, 0.0, 100.0,
         'reference governor: distance of the base from its reference (m) below which the '
         'reference runs on its schedule'),
    Spec('governor_scale', 'double', 0.2, 1e-6, 100.0,
         'reference governor: distance beyond the deadband (m) over which the '
         "reference's rate falls by a factor e"),
    Spec('governor_bandwidth', 'double', 2.0, 1e-6, 1e4,
         "reference governor: rate (1/s) at which the reference's rate follows its target"),
    Spec('governor_rate_limit', 'double', 0.5, 1e-6, 1e4,
         "reference governor: largest change of the reference's rate (1/s)"),
    Spec('replan_distance', 'double', 0.5, 0.0, 100.0,
         'reference governor: a base farther than this (m) from its reference gets a new '
         'start maneuver from where it is onto the task where its reference had got to; '
         '0 = never', live=False, paper=0.0),
    Spec('replan_hold', 'double', 3.0, 0.0, 1e4,
         'reference governor: the least time (s) between two planned starts', live=False),
    # The fixes over the printed law, each on its own switch.
    Spec('saturate_efforts', 'bool', True, description='clip efforts to effort_limits '
         '(wheels together, keeping their ratio) with anti-windup on every integrator',
         paper=False),
    Spec('bound_references', 'bool', True,
         description='bound eta, the forward speed and the lateral acceleration of the '
         'reference', paper=False),
    Spec('surface_isotropic', 'bool', False,
         description='estimate one alpha for the rotationally symmetric surface '
         '(W_hat = [a, a]) instead of the two entries of W_hat separately', paper=False),
    Spec('surface_from_force', 'bool', True,
         description='estimate the surface from the measured force direction instead of '
         '(41)', paper=False),
    Spec('force_integral', 'bool', True,
         description='integral action on the force error along the estimated normal',
         paper=False),
    Spec('drop_measured_acceleration', 'bool', True,
         description='leave the measured-acceleration term out of Y1 (it closes an '
         'algebraic loop)', paper=False),
    Spec('tool_inertia', 'bool', True,
         description="put the tool's centripetal inertia m (w x v_tip) back into the "
         'measured contact force', paper=False),
    Spec('start_stroke_check', 'bool', True, live=False,
         description='start maneuver: when the estimated surface predicts that the planned '
         'turns take theta3 past start_stroke_margin of a stroke end, take the other facing '
         'or a turn the other way, whichever keeps the most stroke', paper=False),
    Spec('start_detour', 'bool', True, live=False,
         description='start maneuver: when start_stroke_check finds that the planned turns '
         'leave the stroke, also try plans that first turn in place and drive 0.4 m, '
         'so that their turns sweep the tip elsewhere (docs/theory.md, change 28)',
         paper=False),
    Spec('force_tilt', 'bool', True, live=False,
         description="take the measured force into the world frame with the base's roll "
         "and pitch from its IMU (the controller's imu topic, sensor_msgs/Imu, paired by "
         "stamp; the simulator's publish_imu) instead of taking the base as level",
         paper=False),
    Spec('start_grip', 'bool', True, live=False,
         description="start maneuver: keep its accelerations within what the wheels' grip "
         "(plant.*) leaves once the surface's push on the tip is held: start_accel and "
         'start_yaw_accel scaled down together, to no less than a quarter (change 26)',
         paper=False),
    Spec('start_grip_along', 'bool', True, live=False,
         description="start_grip: take the surface's push along the planned start too (where "
         'its turns and drives take the tip), and plan it again with the limits that leaves '
         '(change 30); false: only where the tip is and where it will be on the reference',
         paper=False),
    Spec('start_maneuver', 'bool', True, live=False,
         description="plan the reference from the robot's first measured state onto the "
         "path's start (brake, turn, drive, turn; then the path from rest) instead of "
         'tracking the path from wherever the robot starts', paper=False),
    Spec('reference_governor', 'bool', True, live=False,
         description='run the path on a clock that slows down while the base is more than '
         'governor_deadband from its reference, so that the base catches up at no more than '
         "the path's speed (change 20)", paper=False),
    Spec('traction_control', 'bool', True,
         description='scale both wheel torques down while a wheel slips (wheel speed '
         'against odometry by more than slip_threshold) and back up once they grip',
         paper=False),
    Spec('auto_pose_tracker', 'bool', True, live=False,
         description='desired.tracker auto: follow every path with the pose tracker (beyond '
         "the paper); false: auto takes the paper's chained loop (28) for paths that keep "
         'turning', paper=False),
    Spec('use_tau_h', 'bool', False,
         description='add the surface-error compensation tau_h of (40)', paper=True),
    Spec('contact_loss_mode', 'bool', True,
         description='out of contact for contact_loss_delay, push with lambda_d alone and '
         'brake the approach along the estimated normal to approach_speed',
         paper=False),
    Spec('adaptive_projection', 'bool', True,
         description='project W_hat, omega_hat and c_hat to their bounds, floor the '
         'leakage and boundary layer', paper=False),
    # Which law (docs/baselines.md): the adaptive law, or the exact-model baseline.
    Spec('law', 'string', 'adaptive', live=False, paper='adaptive',
         choices=('adaptive', 'computed_torque'),
         description='adaptive: the robust adaptive law; computed_torque: the same '
         'kinematic and force loops with the inverse dynamics of model_urdf and the known '
         'surface surface_initial in place of the adaptive terms (a baseline)'),
    Spec('model_urdf', 'string', '', live=False,
         description="computed_torque: path of the robot's URDF it takes its inertias "
         "from; '' when the program that builds the law hands it the URDF itself"),
)

#: The default joint names in effort order [wheel_left, wheel_right, arm_1, arm_2, arm_3].
JOINTS = ('wheel_left_joint', 'wheel_right_joint', 'arm_joint_1', 'arm_joint_2',
          'arm_joint_3')
_WIRE = ('auto', 'cdr', 'messages')
_WIRE_TEXT = ('how messages are written and read: cdr (serialised bytes with the '
              "package's codec), messages (rclpy message objects) or auto (cdr if its "
              'start-up self-check passes)')
_SCENARIO_TEXT = "; '' is the package's config/scenarios/paper.yaml"


def _node(scope, name, type_, default, description, lo=-math.inf, hi=math.inf, live=False,
          choices=()):
    return Spec(name, type_, default, lo, hi, description, live=live, scope=scope,
                choices=choices)


#: What the controller knows of its robot and its task, read-only controller parameters
#: with the keys of a scenario file (mobman_control.law_setup.controller_values).
_HALF_PI = 0.5 * math.pi
TASK_SCHEMA = (
    _node('controller', 'robot.wheel_radius', 'double', 0.5, 'r: wheel radius (m)', 1e-6,
          100.0),
    _node('controller', 'robot.half_axle', 'double', 0.5,
          'l: half the distance between the wheels (m)', 1e-6, 100.0),
    _node('controller', 'robot.arm_offset', 'double', 0.5,
          'd: axle centre to the theta1 axis, forward (m)', 0.0, 100.0),
    _node('controller', 'robot.l1', 'double', 0.5,
          'half length of link 1 (the column is 2 l1) (m)', 1e-6, 100.0),
    _node('controller', 'robot.l2', 'double', 0.15, 'half length of link 2 (m)', 1e-6,
          100.0),
    _node('controller', 'robot.arm_base_height', 'double', 0.55,
          'height of the theta1 joint above the ground (m)', 1e-6, 100.0),
    _node('controller', 'robot.tool_length', 'double', 0.1,
          'force sensor origin to the tip point along the stroke (m)', 1e-6, 100.0),
    _node('controller', 'robot.stroke', 'double', 0.3,
          'theta3 travel: the prismatic joint moves in [0, stroke] (m)', 1e-6, 100.0),
    _node('controller', 'robot.tool_mass', 'double', 0.05,
          'mass of the tool beyond the force sensor (kg): its weight is taken out of the '
          'reading', 0.0, 100.0),
    _node('controller', 'desired.path', 'string', 'circle',
          'the desired path of the axle centre (docs/tasks.md: which desired.* keys each '
          'kind reads)', choices=PATH_KINDS),
    _node('controller', 'desired.center_x', 'double', 0.0,
          'circle, ellipse, lemniscate: centre, x (m, odom frame)', -1e4, 1e4),
    _node('controller', 'desired.center_y', 'double', 0.0,
          'circle, ellipse, lemniscate: centre, y (m, odom frame)', -1e4, 1e4),
    _node('controller', 'desired.radius', 'double', 2.0,
          'circle: radius of the desired circle of the axle centre (m)', 1e-6, 1e4),
    _node('controller', 'desired.rate', 'double', 1.0,
          'circle, ellipse, lemniscate: angular rate (rad/s) of the path parameter; not 0; '
          '< 0 clockwise', -100.0, 100.0),
    _node('controller', 'desired.a', 'double', 2.0,
          'ellipse: semi-axis along x; lemniscate: half width (m)', 1e-6, 1e4),
    _node('controller', 'desired.b', 'double', 1.0, 'ellipse: semi-axis along y (m)',
          1e-6, 1e4),
    _node('controller', 'desired.start_x', 'double', 0.0, 'line: start, x (m)', -1e4, 1e4),
    _node('controller', 'desired.start_y', 'double', 0.0, 'line: start, y (m)', -1e4, 1e4),
    _node('controller', 'desired.heading', 'double', 0.0,
          'line: heading theta (rad); the base moves along (-sin, cos) of it', -100.0, 100.0),
    _node('controller', 'desired.length', 'double', 4.0, 'line: length (m)', 1e-6, 1e4),
    _node('controller', 'desired.points', 'double[]', (0.0, 0.0, 2.0, 0.0),
          'waypoints: x0, y0, x1, y1, ... (m, odom frame; at least two points)', -1e4, 1e4),
    _node('controller', 'desired.speed', 'double', 0.5,
          'line, waypoints: top forward speed (m/s)', 1e-6, 100.0),
    _node('controller', 'desired.accel', 'double', 0.5,
          'line, waypoints: largest forward acceleration (m/s^2)', 1e-6, 100.0),
    _node('controller', 'desired.lateral_accel', 'double', 0.0,
          'waypoints: largest lateral acceleration (m/s^2); 0 = desired.accel', 0.0, 100.0),
    _node('controller', 'desired.yaw_rate', 'double', 0.0,
          'waypoints: largest yaw rate (rad/s); 0 = no bound', 0.0, 100.0),
    _node('controller', 'desired.ramp_time', 'double', 0.0,
          'enter the path from rest: its speed rises smoothly from 0 over this time (s); '
          '0 starts on the path at its full speed (the paper)', 0.0, 1e3),
    _node('controller', 'desired.tracker', 'string', 'auto',
          'base loop: chained (the paper (28): needs a path that keeps turning), unicycle '
          '(a pose tracker, beyond the paper) or auto (unicycle while auto_pose_tracker is '
          'true; else chained when the yaw rate u_d1 of the path stays at or above '
          'desired.tracker_min_yaw_rate in size)', choices=TRACKERS),
    _node('controller', 'desired.tracker_min_yaw_rate', 'double', 0.2,
          'auto: the smallest size of u_d1 (rad/s) over the path for the chained loop',
          0.0, 100.0),
    _node('controller', 'desired.theta1', 'double', _HALF_PI,
          'desired theta1 of the arm (rad)', -10.0, 10.0),
    _node('controller', 'desired.theta2', 'double', _HALF_PI,
          'desired theta2 of the arm (rad)', -10.0, 10.0),
    _node('controller', 'desired.force', 'double', 10.0,
          'lambda_d: desired contact force (N); a live change is reached at '
          'desired.force_ramp', 0.0, 1e3, live=True),
    _node('controller', 'desired.force_ramp', 'double', 5.0,
          'rate (N/s) at which lambda_d moves to a new desired.force; 0 steps at once',
          0.0, 1e4, live=True),
    _node('controller', 'surface.model', 'string', 'paraboloid',
          'the surface the law assumes, of unknown parameters W: paraboloid (about '
          'surface.center_*), plane (unknown tilt and height) or polynomial '
          '(surface.terms)', choices=SURFACE_MODELS),
    _node('controller', 'surface.center_x', 'double', 0.0,
          'paraboloid, polynomial: the centre of the surface, x (m, odom frame)', -1e4, 1e4),
    _node('controller', 'surface.center_y', 'double', 0.0,
          'paraboloid, polynomial: the centre of the surface, y (m, odom frame)', -1e4, 1e4),
    _node('controller', 'surface.terms', 'string', 'x2 y2',
          'polynomial: its terms, out of x2 y2 xy x y in (x - center_x, y - center_y), each '
          'with an unknown coefficient'),
    # What the feasibility check needs of the robot beyond its lengths
    # (mobman_control.feasibility): the node checks its task with them at start.
    _node('controller', 'plant.mass', 'double', 7.05,
          "the whole robot (kg), for the traction check and the start's grip (start_grip)",
          1e-6, 1e5),
    _node('controller', 'plant.com_height', 'double', 0.7129432624113475,
          "height of the robot's centre of mass (m), for the tipping check", 0.0, 100.0),
    _node('controller', 'plant.com_x', 'double', 0.08780141843971631,
          "the robot's centre of mass ahead of the axle, the arm at its task pose (m), for the "
          'wheel check', -100.0, 100.0),
    _node('controller', 'plant.front_support_x', 'double', 1.0,
          'the front casters ahead of the axle (m), free-rolling supports; 0 = none (wheel '
          'check)', 0.0, 100.0),
    _node('controller', 'plant.rear_support_x', 'double', -0.5,
          'the rear outriggers behind the axle (m, negative), free-rolling supports; 0 = none '
          '(wheel check)', -100.0, 0.0),
    _node('controller', 'plant.rear_support_clearance', 'double', 0.01,
          "the rear outriggers' gap to the ground at rest (m): where lambda_d lifts the "
          "base's front, the stroke check predicts it resting back on them; 0 = level",
          0.0, 1.0),
    _node('controller', 'plant.incline', 'double', 0.2019093511740032,
          "sin of the steepest inclination of the surface under the tip (the surface's "
          'push on the frictionless tip is lambda_d times it), for the wheel check; 0 leaves '
          'the push out', 0.0, 1.0),
    _node('controller', 'plant.friction', 'double', 1.0,
          'the lowest wheel-ground friction coefficient expected, for the traction check '
          "and the start's grip (start_grip)", 1e-6, 100.0),
    _node('controller', 'plant.stroke_mass', 'double', 0.55,
          'what the prismatic joint carries: link 3 and the tool (kg)', 0.0, 1e4),
    _node('controller', 'plant.grip_share', 'double', GRIP_SHARE,
          "the share of the wheels' grip the path's own accelerations may use, and the start "
          "maneuver's (start_grip); the rest is left to the feedback (traction check)",
          0.01, 1.0),
    _node('controller', 'control_period', 'double', 0.001,
          'the control period dt (s) the law assumes for its first step; later steps '
          'use the measured time between states (at most 10 dt)', 1e-5, 0.1),
)


def _runtime_entries(scope):
    """Return the entries both nodes have, alike: the wire format and the wiring hint."""
    return (
        _node(scope, 'wire_format', 'string', 'auto', _WIRE_TEXT, choices=_WIRE),
        _node(scope, 'peer_hint_after', 'double', 5.0,
              'after this long (wall s) without its peer the node says which topics it '
              'waits on and what remapping is probably missing (then once a minute); '
              '0 never', 0.0, 3600.0),
    )


#: How a bag may subscribe (mobman_ros.bag_recorder.recording_qos): the first is the default.
BAG_RELIABILITIES = ('reliable', 'best_effort')

NODE_SCHEMA = (
    _node('controller', 'joints', 'string[5]', JOINTS,
          'joint names in effort order [wheel_left, wheel_right, arm_1, arm_2, arm_3]: '
          'commands are published in this order, joint states are matched by these names'),
    _node('controller', 'sensor_frame', 'string', 'tip_ft_sensor',
          'frame_id a wrench must carry; any other frame is refused'),
    _node('controller', 'odom_frame', 'string', 'odom',
          'frame_id odometry must carry (the frame of the desired path)'),
    _node('controller', 'base_frame', 'string', 'base_link',
          'child_frame_id odometry must carry (the axle-centre frame its twist is given in)'),
    _node('controller', 'plant.check', 'bool', True,
          'check the task at start and on every ~/reference with plant.* (traction, '
          "the inner wheel, tipping, the stroke's force); an infeasible task is refused: "
          'zero efforts, '
          'diagnostics ERROR'),
    _node('controller', 'state_timeout', 'double', 0.1,
          'a paired state older than this (s, node clock) is refused; with none for this '
          'long, zero efforts are published', 0.001, 10.0, live=True),
    _node('controller', 'publish_state', 'bool', True,
          'publish ~/state (tracking errors and estimates) every cycle'),
    _node('controller', 'state_batch', 'int', 1,
          'rows of ~/state per message: 1 sends each cycle as it is computed (layout '
          '[fields]); n > 1 sends n cycles at once (layout [cycles, fields]), n times fewer '
          'messages, none left out', 1, 1000),
    *_runtime_entries('controller'),
    _node('controller', 'marker_rate', 'double', 1.0,
          'rate (Hz, node clock) of ~/markers: the desired path and the estimated surface '
          'about the tip; 0 publishes none', 0.0, 100.0),
    _node('controller', 'tare_max_offset', 'double', 1.0,
          "~/tare is refused when the reading is farther than this (N) from the tool's "
          'weight: the tool may be in contact', 0.0, 1e3, live=True),
    _node('controller', 'tare_max_speed', 'double', 0.01,
          '~/tare is refused while any base or joint rate exceeds this (m/s, rad/s)',
          0.0, 10.0, live=True),
    _node('sim', 'scenario', 'string', '', 'scenario YAML file' + _SCENARIO_TEXT),
    _node('sim', 'mode', 'string', 'lockstep',
          'lockstep: one physics step per command for the state just published; realtime: '
          'step on a wall-clock timer at dt', choices=('lockstep', 'realtime')),
    _node('sim', 'command_timeout', 'double', 0.05,
          'hold the last valid command at most this long (sim s), then zero efforts; 0 '
          'holds it forever', 0.0, 60.0, live=True),
    _node('sim', 'lockstep_timeout', 'double', 1.0,
          'lockstep: step without a command after waiting this long (wall s); 0 waits '
          'forever', 0.0, 3600.0, live=True),
    _node('sim', 'joints', 'string[5]', JOINTS,
          'joint names in the order of the values of ~/effort_commands'),
    _node('sim', 'odom_frame', 'string', 'odom', 'frame_id of ~/odom'),
    _node('sim', 'base_frame', 'string', 'base_link',
          'child_frame_id of ~/odom (the axle-centre frame, x forward)'),
    _node('sim', 'sensor_frame', 'string', 'tip_ft_sensor', 'frame_id of ~/wrench'),
    _node('sim', 'publish_imu', 'bool', True,
          "publish ~/imu (sensor_msgs/Imu in base_frame: the base's orientation, no rates) "
          'with each state, for a controller with force_tilt'),
    _node('sim', 'publish_ground_truth', 'bool', False,
          'publish ~/ground_truth (what only the simulator knows) each step; lockstep then '
          'also waits for its subscriber'),
    _node('sim', 'clock_period', 'double', 0.0,
          'publish /clock when sim time has advanced at least this much (s) since the last '
          'one, and whenever it goes back; 0 publishes every step. Keep it well under the '
          "controller's state_timeout", 0.0, 1.0),
    _node('sim', 'ground_truth_batch', 'int', 1,
          'steps of ~/ground_truth per message: 1 sends each step (layout [fields]); n > 1 '
          'sends n steps at once (layout [steps, fields]), none left out', 1, 1000),
    _node('sim', 'faults', 'string', '',
          'fault injection: a YAML mapping of mobman_sim.sensor_faults.Faults keys, e.g. '
          "'{force_noise_std: 0.5, state_loss: 0.2}'; '' none"),
    _node('sim', 'held_command_warn_share', 'double', 0.05,
          '/diagnostics turns WARN when more than this share of the steps of the last '
          'held_command_window ran on a held command (none new since the step before)',
          0.0, 1.0, live=True),
    _node('sim', 'held_command_window', 'double', 1.0,
          'the sliding window (sim s) of held_command_share', 0.001, 600.0),
    _node('sim', 'marker_rate', 'double', 20.0,
          'publish ~/markers (visualization_msgs/MarkerArray) this often (Hz of sim time); '
          '0 never', 0.0, 100.0),
    _node('sim', 'bag', 'string', '',
          'record every topic of the graph into this new folder (a rosbag2 MCAP bag) from '
          "the simulator's own process, which the loop's messages reach without another "
          "process's wake-ups; '' none"),
    _node('sim', 'bag_reliability', 'string', BAG_RELIABILITIES[0],
          'how the bag takes the volatile topics: reliable (nothing lost) or best_effort '
          '(what it misses is counted)', choices=BAG_RELIABILITIES),
    *_runtime_entries('sim'),
)

LAW_SCHEMA = SCHEMA
NODE_SCHEMA = TASK_SCHEMA + NODE_SCHEMA
SCHEMA = LAW_SCHEMA + NODE_SCHEMA

#: The law's entries by name (the fields of a Config).
SPECS = {s.name: s for s in LAW_SCHEMA}


def node_schema(node):
    """Return the entries the node 'controller' or 'sim' declares, in schema order."""
    scopes = NODE_SCOPES[node]
    return tuple(s for s in SCHEMA if s.scope in scopes)


def _check(spec, value):
    """Return value converted to the spec's type, or raise ConfigError."""
    name = spec.name
    if spec.type == 'bool':
        if not isinstance(value, bool):
            raise ConfigError(f'{name}: expected true or false, got {value!r}')
        return value
    if spec.element == 'string':
        return _check_strings(spec, value)
    if spec.type == 'int':
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f'{name}: expected an integer, got {value!r}')
        items = (value,)
    elif spec.size is None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f'{name}: expected a number, got {value!r}')
        items = (float(value),)
    else:
        count = spec.size or 'any number of'
        if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
            raise ConfigError(f'{name}: expected a list of {count} numbers, got {value!r}')
        if spec.size and len(value) != spec.size:
            raise ConfigError(f'{name}: expected {spec.size} values, got {len(value)}')
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
            raise ConfigError(f'{name}: expected numbers, got {list(value)!r}')
        items = tuple(float(v) for v in value)
    for v in items:
        if math.isnan(v) or not (spec.lo <= v <= spec.hi):
            raise ConfigError(
                f'{name}: {v!r} is outside [{spec.lo}, {spec.hi}]')
    if spec.type == 'int':
        return value
    return items[0] if spec.size is None else items


def _check_strings(spec, value):
    name = spec.name
    if spec.size is None:
        if not isinstance(value, str):
            raise ConfigError(f'{name}: expected a string, got {value!r}')
        if spec.choices and value not in spec.choices:
            raise ConfigError(f'{name}: expected one of {", ".join(spec.choices)}, '
                              f'got {value!r}')
        return value
    if isinstance(value, (str, bytes)) or not hasattr(value, '__len__') or \
            not all(isinstance(v, str) for v in value):
        raise ConfigError(f'{name}: expected a list of {spec.size} strings, got {value!r}')
    if len(value) != spec.size:
        raise ConfigError(f'{name}: expected {spec.size} names, got {len(value)}')
    if len(set(value)) != len(value):
        raise ConfigError(f'{name}: expected {spec.size} distinct names, got {list(value)!r}')
    return tuple(value)


def check_value(spec, value):
    """Return value converted to the spec's type, or raise ConfigError naming the key."""
    return _check(spec, value)


def cross_check(values):
    """Rules that span several parameters; raise ConfigError on a violation."""
    if not values['c_hat_min'] <= values['c_hat_max']:
        raise ConfigError(f'c_hat_min: {values["c_hat_min"]} must not exceed c_hat_max '
                          f'{values["c_hat_max"]}')
    lo, hi = values['surface_bounds']
    if not lo < hi:
        raise ConfigError(f'surface_bounds: lower {lo} must be below upper {hi}')
    if values['adaptive_projection'] and not lo <= values['surface_initial'] <= hi:
        raise ConfigError(
            f'surface_initial: {values["surface_initial"]} is outside surface_bounds '
            f'[{lo}, {hi}]')


class Config:
    """A validated, immutable set of controller parameters (attribute access)."""

    __slots__ = ('_values',)

    def __init__(self, values):
        object.__setattr__(self, '_values', dict(values))

    def __getattr__(self, name):
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError('Config is immutable; use replace()')

    def as_dict(self):
        """Return a plain dict of every parameter."""
        return dict(self._values)

    def replace(self, **changes):
        """Return a new Config with some values changed, validated as a whole."""
        return make_config({**self._values, **changes})

    @property
    def variant(self):
        """Return 'paper' if every fix is off and gains are as printed, else 'default'/'custom'."""
        if all(self._values[s.name] == _as_type(s, s.paper) for s in LAW_SCHEMA
               if s.paper is not None):
            return 'paper'
        if all(self._values[s.name] == _as_type(s, s.default) for s in LAW_SCHEMA):
            return 'default'
        return 'custom'


def _as_type(spec, value):
    if spec.size is not None:
        return tuple(value) if spec.element == 'string' else tuple(float(v) for v in value)
    if spec.type == 'double':
        return float(value)
    return value


def make_config(values=None):
    """Validate a mapping of parameter values over the defaults into a Config."""
    values = dict(values or {})
    unknown = sorted(set(values) - set(SPECS))
    if unknown:
        raise ConfigError(f'unknown parameter(s): {", ".join(unknown)}')
    out = {}
    for spec in LAW_SCHEMA:
        out[spec.name] = _check(spec, values.get(spec.name, spec.default))
    cross_check(out)
    return Config(out)


def paper_values():
    """Return the parameter values of the printed law (variant 'paper')."""
    return {s.name: s.paper if s.paper is not None else s.default for s in LAW_SCHEMA}


class _UniqueKeyLoader(yaml.SafeLoader):
    """A SafeLoader that refuses a key given twice in one mapping."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f'{key}: given twice', key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


#: Parameters every ROS node has (rclpy declares them), accepted in any node's file.
ROS_PARAMETERS = {'use_sim_time': Spec('use_sim_time', 'bool', False, scope='ros',
                                       description='take time from /clock')}


def read_parameter_file(path, node_name):
    """Return the ros__parameters mapping of ``node_name`` in a YAML file (unchecked values)."""
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.load(f, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: not valid YAML: {exc}') from None
    if not isinstance(doc, dict) or node_name not in doc:
        raise ConfigError(f'{path}: expected a top-level key {node_name!r}')
    section = doc[node_name]
    if not isinstance(section, dict) or 'ros__parameters' not in section:
        raise ConfigError(f'{path}: {node_name}.ros__parameters is missing')
    params = section['ros__parameters']
    if not isinstance(params, dict):
        raise ConfigError(f'{path}: {node_name}.ros__parameters must be a mapping')
    return _flatten(params)


def _flatten(mapping, prefix=''):
    """Return nested mappings as one with dotted keys, as rcl reads a parameter file."""
    out = {}
    for key, value in mapping.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out.update(_flatten(value, name + '.'))
        else:
            out[name] = value
    return out


def check_node_values(node_name, values):
    """
    Return ``values`` of node 'controller' or 'sim' checked against its schema.

    Every key must be one the node declares (or use_sim_time); each value is
    converted to its spec's type. Raises ConfigError naming the key.
    """
    specs = {s.name: s for s in node_schema(node_name)}
    specs.update(ROS_PARAMETERS)
    unknown = sorted(str(k) for k in set(values) - set(specs))
    if unknown:
        raise ConfigError(f'unknown parameter(s) of {node_name}: {", ".join(unknown)}')
    return {name: _check(specs[name], value) for name, value in values.items()}


def load_parameters(path, node_name, overrides=None, section=None):
    """
    Load the parameters of node 'controller' or 'sim' from a ros__parameters YAML.

    Accepts exactly what the node accepts: every key of the node's scopes,
    checked as the node checks it; a missing key takes its default. For the
    controller the law's entries are also validated together (``make_config``,
    the cross-parameter rules). ``section`` is the file's top-level key (the
    node's name, by default). Returns a dict of every value given.
    """
    params = dict(read_parameter_file(path, section or node_name))
    params.update(overrides or {})
    try:
        values = check_node_values(node_name, params)
        if node_name == 'controller':
            make_config({k: v for k, v in values.items() if k in SPECS})
    except ConfigError as exc:
        raise ConfigError(f'{path}: {exc}') from None
    return values


def load_config(path, node_name='controller', overrides=None):
    """
    Load the law's Config from a controller YAML in the ros__parameters layout.

    The file holds ``<node_name>: {ros__parameters: {...}}``; a missing
    parameter takes its default; the controller node's own parameters
    (``state_timeout``, ``joints``, ...) are checked as the node checks them
    and left out of the Config. ``overrides`` maps names to values.
    """
    values = load_parameters(path, 'controller', overrides, section=node_name)
    return make_config({k: v for k, v in values.items() if k in SPECS})


def _yaml_value(spec, value):
    v = _as_type(spec, value)
    if isinstance(v, tuple):
        return '[' + ', '.join(repr(x) for x in v) + ']'
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float) and math.isinf(v):
        return '.inf'
    if isinstance(v, str):
        return "''" if v == '' else repr(v)
    return repr(v)


def to_yaml(values, node_name='controller', header='', node_parameters=True):
    """
    Render a ros__parameters YAML file, one commented line per parameter.

    ``values`` gives the law's values (every entry of LAW_SCHEMA) for the
    controller; the node's own entries follow with their defaults (or the
    value in ``values``) when ``node_parameters``. For 'sim', the simulator's
    entries.
    """
    lines = [header.rstrip()] if header else []
    lines += [f'{node_name}:', '  ros__parameters:']
    specs = node_schema(node_name) if node_name in NODE_SCOPES else LAW_SCHEMA
    for spec in specs:
        if spec.scope != 'law' and not node_parameters:
            continue
        value = values.get(spec.name, spec.default) if spec.scope != 'law' \
            else values[spec.name]
        lines.append(f'    # {spec.description}')
        lines.append(f'    {spec.name}: {_yaml_value(spec, value)}')
    return '\n'.join(lines) + '\n'
