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
Can the robot do the task at all? A check from the robot's and the task's numbers alone.

No law and no run: it asks whether the task's steady state exists for this
robot, whatever the controller. Each check returns a reason when it does not:

* ``stroke``: along the path, with the arm at its desired theta1, theta2,
  the tip meets the surface with theta3 inside [margin, stroke - margin];
  where lambda_d's push on the tip lifts the base's front off its casters,
  the base rests back on its rear outriggers, pitched nose up
  (:func:`rest_pitch`), and the stroke is predicted so;
* ``force``: lambda_d, plus the weight the stroke carries, within the
  prismatic joint's effort limit;
* ``traction``: the path's largest horizontal acceleration times the
  robot's mass within ``grip_share`` of what the wheels' friction holds,
  the wheels unloaded by lambda_d (the surface pushes the tip up); the rest
  of the grip is left to the feedback that corrects errors and disturbances;
* ``wheel``: in the path's steady turn, the wheel on the inside of it holds
  its share of the lateral force (the turn's and the surface's push on the
  frictionless tip) and the yaw moment the arm's lever puts on the base,
  within its own grip (:func:`inner_wheel`, quasi-static; the casters roll
  freely and hold no horizontal force);
* ``tipping``: the path's lateral acceleration below g times the half axle
  over the height of the centre of mass (the base tips over a wheel).

The surface enters as a height function z(x, y) (the true one, where a
harness knows it; a nominal one otherwise; none leaves the stroke check
out). The harness that knows the plant fills a :class:`Plant`; the
controller node fills it from its ``plant.*`` parameters
(law_setup.plant_of_values), with its own effort limit on the stroke; the
paths and kinematics are the law's.
"""

from dataclasses import dataclass
import math

from .kinematics import tip_position
from .surface_models import incline

GRAVITY = 9.81
#: The share of the wheels' grip a path's own accelerations may use (the check's default):
#: over the standard envelope every case whose path asked for more than about 0.66 of
#: the grip failed, and one at 0.658 passed (docs/reliability.md).
GRIP_SHARE = 0.65


@dataclass(frozen=True)
class Plant:
    """What the check needs of the robot beyond the law's Geometry."""

    stroke: float            # theta3 travel [0, stroke] (m)
    mass: float              # the whole robot (kg)
    friction: float          # wheel-ground friction coefficient (the product PyBullet uses)
    joint3_limit: float      # the prismatic joint's effort limit (N)
    stroke_mass: float       # what the prismatic joint carries: link 3 and the tool (kg)
    com_height: float        # height of the robot's centre of mass (m)
    margin: float = 0.01     # kept from each end of the stroke (m)
    grip_share: float = GRIP_SHARE   # of the wheels' grip a path may use
    com_x: float = 0.0       # centre of mass ahead of the axle, the arm at its task pose (m)
    front_support_x: float = 0.0    # front casters ahead of the axle (m; 0: none)
    rear_support_x: float = 0.0     # rear outriggers behind the axle (m, < 0; 0: none)
    rear_support_clearance: float = 0.0   # the outriggers' gap to the ground at rest (m)
    incline: float = 0.0     # sin of the surface's steepest inclination under the tip,
    #                          where the check has no height function (0: no push)


def _times(path, samples):
    """Return the sample times: the path's duration (or a period), at least 20 s."""
    span = path.duration if math.isfinite(path.duration) else path.span()
    end = max(span, 20.0)
    return [end * i / (samples - 1) for i in range(samples)]


def pitch_moment(plant, force, tip_ahead):
    """Return the moment (N m) about the axle, + nose down: the weight's less the tip's push."""
    return plant.mass * GRAVITY * plant.com_x - force * tip_ahead


def rest_pitch(plant, force, tip_ahead):
    """
    Return the base's nose-up pitch (rad) while the tip pushes on the surface with force.

    Quasi-static, about the axle: the weight's moment m g com_x holds the
    front on its casters; the surface's push on the tip, force at tip_ahead
    (m ahead of the axle), lifts it. Once the push wins, the base tips back
    until its rear outriggers touch: atan(clearance / distance behind the
    axle). 0 while the casters keep their load, or without outriggers.
    """
    lifts = pitch_moment(plant, force, tip_ahead) < 0.0
    if not lifts or plant.rear_support_x >= 0.0 or plant.rear_support_clearance <= 0.0:
        return 0.0
    return math.atan2(plant.rear_support_clearance, -plant.rear_support_x)


def pitched(tip, x, y, th, pitch, axle_height):
    """Return the tip of a base at (x, y, th) pitched nose up by pitch about its axle."""
    if pitch == 0.0:
        return tip
    fx, fy = -math.sin(th), math.cos(th)                 # the base's forward axis
    dx, dy, dz = tip[0] - x, tip[1] - y, tip[2] - axle_height
    ahead = dx * fx + dy * fy
    cp, sp = math.cos(pitch), math.sin(pitch)
    ahead2, dz2 = ahead * cp - dz * sp, dz * cp + ahead * sp
    return (x + dx + (ahead2 - ahead) * fx, y + dy + (ahead2 - ahead) * fy,
            axle_height + dz2)


def stroke_needed(path, geometry, theta1, theta2, height, samples=400, pitch=0.0):
    """
    Return (min, max) of the theta3 that puts the tip on the surface along the path.

    The tip's height falls by 1 per unit of theta3 times sin(theta2), its
    horizontal place moves by cos(theta2): a few fixed-point steps solve
    z_tip(theta3) = height(x_tip, y_tip) at each sample. pitch: the base's
    nose-up pitch about its axle (:func:`rest_pitch`; 0: level).
    """
    s2 = math.sin(theta2)
    if abs(s2) < 1e-3:
        return -math.inf, math.inf              # a horizontal stroke never reaches down
    lo, hi = math.inf, -math.inf
    for t in _times(path, samples):
        x, y, th = path.pose(t)
        th3 = 0.0
        for _ in range(6):
            tip = pitched(tip_position((x, y, th, theta1, theta2, th3), geometry),
                          x, y, th, pitch, geometry.r)
            th3 += (tip[2] - float(height(tip[0], tip[1]))) / s2
        lo, hi = min(lo, th3), max(hi, th3)
    return lo, hi


def task_pitch(plant, geometry, theta1, theta2, force):
    """Return rest_pitch of the task: lambda_d at the tip of the arm at mid-stroke."""
    tip = tip_position((0.0, 0.0, 0.0, theta1, theta2, 0.5 * plant.stroke), geometry)
    return rest_pitch(plant, force, tip[1])              # heading 0: +y ahead


def task_stroke(lo, hi, stroke):
    """
    Return the theta3 the path holds the tip at: the middle of [lo, hi] in [0, stroke].

    Mid-stroke where stroke_needed could not tell (a stroke that never reaches down).
    """
    mid = 0.5 * (lo + hi)
    return min(max(mid, 0.0), stroke) if math.isfinite(mid) else 0.5 * stroke


def steepest_under(poses, geometry, theta1, theta2, theta3, height):
    """Return the largest sin(phi) of the surface under the tip, the base at each (x, y, th)."""
    worst = 0.0
    for x, y, th in poses:
        tip = tip_position((x, y, th, theta1, theta2, theta3), geometry)
        worst = max(worst, incline(height, tip[0], tip[1]))
    return worst


def steepest_incline(path, geometry, theta1, theta2, theta3, height, samples=400):
    """Return the largest sin(phi) of the surface under the tip along the path (phi: from up)."""
    poses = (path.pose(t) for t in _times(path, samples))
    return steepest_under(poses, geometry, theta1, theta2, theta3, height)


@dataclass(frozen=True)
class WheelLoad:
    """The steady turn's demand on the wheel inside it (inner_wheel)."""

    use: float           # share of its grip it needs (> 1: it slides)
    inner: float         # its load (N)
    wheels: float        # both wheels' load (N)
    lateral: float       # lateral force the wheels hold (N)
    yaw: float           # yaw moment they hold by their forward forces (N m)


def inner_wheel(plant, half_axle, tip, accel, push, force):
    """
    Return the WheelLoad of the turn: accel (m/s^2), the tip's push (N), lambda_d (N).

    tip = (ahead of the axle, height) of the tip (m). Quasi-static, the turn's
    inertia and the surface's push on the frictionless tip both outwards:
    the casters take the pitch moment the wheels cannot, the wheels all of
    the horizontal force, and the roll moment is shared as the load is.
    """
    x_t, z_t = tip
    m, mu, g, track = plant.mass, plant.friction, GRAVITY, 2.0 * half_axle
    total = m * g - force                                   # on the ground
    pitch = pitch_moment(plant, force, x_t)                 # about the axle, + nose down
    x_s = plant.front_support_x if pitch >= 0.0 else plant.rear_support_x
    support = pitch / x_s if x_s != 0.0 else 0.0            # the casters' or outriggers' load
    wheels = total - support                                # N, on both wheels
    lateral = m * accel + push                              # F = m a + p
    yaw = m * accel * plant.com_x + push * x_t              # M_z = m a x_c + p x_t
    roll = m * accel * plant.com_height + push * z_t        # M_r = m a h + p z_t
    inner = 0.5 * wheels - (wheels / total if total > 0.0 else 1.0) * roll / track
    if inner <= 0.0 or wheels <= 0.0:
        return WheelLoad(math.inf, inner, wheels, lateral, yaw)
    use = math.hypot(lateral / (mu * wheels), yaw / (track * mu * inner))
    return WheelLoad(use, inner, wheels, lateral, yaw)


def reasons(path, geometry, theta1, theta2, force, height, plant, samples=400):
    """
    Return the list of reasons the task cannot be done (empty: feasible).

    height None (a controller that does not know the surface's height)
    leaves the stroke check out.
    """
    out = []
    pitch = task_pitch(plant, geometry, theta1, theta2, force)
    lo, hi = (plant.margin, plant.margin) if height is None else stroke_needed(
        path, geometry, theta1, theta2, height, samples, pitch)
    if lo < plant.margin or hi > plant.stroke - plant.margin:
        rests = (f', the base resting back on its outriggers ({pitch:.3f} rad: '
                 "lambda_d's push lifts its front)" if pitch else '')
        out.append(f'stroke: the tip meets the surface with theta3 from {lo:.3f} to '
                   f'{hi:.3f} m along the path{rests}; the arm has [0, {plant.stroke:g}] m '
                   f'(less {plant.margin:g} m at each end)')
    pushed = force + plant.stroke_mass * GRAVITY
    if pushed > plant.joint3_limit:
        out.append(f'force: lambda_d = {force:g} N and the weight on the stroke need '
                   f'{pushed:.3g} N of the prismatic joint; its limit is '
                   f'{plant.joint3_limit:g} N')
    b = path.bounds()
    accel = math.hypot(b.lateral_accel, b.accel)
    grip = plant.friction * (plant.mass * GRAVITY - force)
    if plant.mass * accel > plant.grip_share * grip:
        out.append(f'traction: the path needs {plant.mass * accel:.3g} N of horizontal force '
                   f'({accel:.3g} m/s^2 on {plant.mass:.3g} kg); the wheels hold '
                   f'{max(grip, 0.0):.3g} N (friction {plant.friction:g}, unloaded by '
                   f'lambda_d), of which a path may use {plant.grip_share:.0%}')
    theta3 = task_stroke(lo, hi, plant.stroke) if height is not None else 0.5 * plant.stroke
    sine = plant.incline if height is None else steepest_incline(
        path, geometry, theta1, theta2, theta3, height, samples)
    tip = tip_position((0.0, 0.0, 0.0, theta1, theta2, theta3), geometry)  # heading 0: +y ahead
    w = inner_wheel(plant, geometry.l, (tip[1], tip[2]), accel, force * sine, force)
    if w.use > 1.0 and w.inner <= 0.0:
        out.append(f'wheel: in the turn the wheel inside it lifts (the roll moment takes '
                   f"all of its share of the wheels' {w.wheels:.3g} N)")
    elif w.use > 1.0:
        out.append(f'wheel: in the turn the wheel inside it needs {w.use:.0%} of its grip '
                   f"(its load {w.inner:.3g} N of the wheels' {w.wheels:.3g} N; "
                   f'{w.lateral:.3g} N lateral, {w.yaw:.3g} N m of yaw; friction '
                   f'{plant.friction:g}): it slides')
    tip_over = GRAVITY * geometry.l / plant.com_height if plant.com_height > 0.0 else math.inf
    if b.lateral_accel > tip_over:
        out.append(f'tipping: the lateral acceleration of the path, '
                   f'{b.lateral_accel:.3g} m/s^2, exceeds g l / h = {tip_over:.3g} m/s^2')
    return out
