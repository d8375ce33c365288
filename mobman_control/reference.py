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
The task the law tracks: a path of the base, the arm pose, lambda_d, the surface model.

``Reference.path`` is a mobman_control.paths.Path (q_d(t) and its
chained-form reference about ``path.origin``), ``surface`` a
mobman_control.surface_models model, ``tracker`` the base loop that follows
the path:

* ``chained``: the paper's loop (28), (39) on the chained form. Its V1
  decreases as -k2 u_d1^2 s2^2 in zeta_2: it needs a reference that keeps
  turning (|u_d1| bounded away from 0: circles, ellipses);
* ``unicycle``: a tracker on the path's pose errors that needs forward
  motion but no turning (lines, stops, figure eights, waypoints), beyond the
  paper (docs/theory.md, "Paths that do not turn").

:func:`choose_tracker` resolves ``auto`` from the path's smallest |u_d1|.
"""

from dataclasses import dataclass, field, replace
import math

from .governor import Governed
from .governor import Resumed
from .kinematics import base_velocity
from .paths import Circle
from .paths import RampedIn
from .start_maneuver import plan_start
from .start_maneuver import StartLimits
from .start_maneuver import StartManeuver
from .surface_models import Paraboloid

TRACKERS = ('auto', 'chained', 'unicycle')


class TaskError(ValueError):
    """A task the law cannot track; the message starts with the offending key."""


def choose_tracker(choice, path, min_yaw_rate):
    """
    Return 'chained' or 'unicycle' for the path under choice ('auto', 'chained', 'unicycle').

    auto takes the chained loop when the path's |u_d1| stays at or above
    min_yaw_rate (rad/s) over its span (after its ramp-in, if it has one:
    the chained loop starts on the path, so the ramp's slow start costs it
    nothing), else the unicycle tracker, for the whole run. An explicit
    'chained' on a path that turns slower than min_yaw_rate is refused
    (TaskError): the loop would not converge there.
    """
    if choice not in TRACKERS:
        raise TaskError(f'desired.tracker: must be one of {", ".join(TRACKERS)}, '
                        f'got {choice!r}')
    if choice == 'unicycle':
        return choice
    turning = getattr(path, 'inner', path).bounds().min_ud1     # after a ramp-in
    if turning >= min_yaw_rate:
        return 'chained'
    if choice == 'chained':
        raise TaskError(f'desired.tracker: the chained-form loop needs a path that keeps '
                        f'turning (|u_d1| >= desired.tracker_min_yaw_rate = {min_yaw_rate:g} '
                        f'rad/s); this one turns as slowly as {turning:.3g} rad/s: use auto '
                        'or unicycle')
    return 'unicycle'


def check_reachable(path, speed_max, lateral_accel_max, key='desired.path'):
    """
    Refuse (TaskError naming key) a path faster or tighter than the base's reference bounds.

    speed_max and lateral_accel_max are the law's bounds of its base
    reference (bound_references): a path beyond them would be tracked with
    a clipped reference, a steady error the user did not ask for.
    """
    b = path.bounds()
    if b.speed > speed_max * (1.0 + 1e-9):
        raise TaskError(f'{key}: the path needs a forward speed of {b.speed:.3g} m/s, above '
                        f'speed_max = {speed_max:g} m/s')
    if b.lateral_accel > lateral_accel_max * (1.0 + 1e-9):
        raise TaskError(f'{key}: the path needs a lateral acceleration of '
                        f'{b.lateral_accel:.3g} m/s^2, above lateral_accel_max = '
                        f'{lateral_accel_max:g} m/s^2')


@dataclass(frozen=True)
class Reference:
    """The desired motion and force: a path of the axle centre, arm pose, lambda_d."""

    path: object = field(default_factory=lambda: Circle(0.0, 0.0, 2.0, 1.0))
    theta1: float = 0.5 * math.pi
    theta2: float = 0.5 * math.pi
    force: float = 10.0       # lambda_d (N)
    surface: object = field(default_factory=Paraboloid)
    tracker: str = 'chained'
    # desired.tracker was auto: the law's auto_pose_tracker may take the pose tracker.
    auto_tracker: bool = False
    # Until this time (s) the pose tracker follows the path whatever the tracker: the
    # start maneuver and the path's ramp-in (set by entered()).
    start_until: float = -math.inf
    # The wheels' grip, (mass kg, friction, share) of plant.*, or None: the start
    # maneuver keeps its accelerations within it (change 26).
    grip: tuple = None

    @classmethod
    def circle(cls, radius=2.0, rate=1.0, **kwargs):
        """Return the reference of the circle about the origin (the paper's task)."""
        return cls(path=Circle(0.0, 0.0, radius, rate), **kwargs)

    def clock(self, t):
        """Return s at t: t itself, or the governed clock's reading (change 20)."""
        path = self.path
        return path.clock(t) if type(path) is Governed else t

    def lag(self, t):
        """
        Return how far the task runs behind its schedule at t (s); 0 without a governor.

        The governed clock's lag behind t; after a re-planned start (change
        25), the task's time under the first plan less its time now.
        """
        path = self.path
        if type(path) is not Governed:
            return 0.0
        given = _planned_onto(path)
        if type(given) is not Resumed:
            return path.lag(t)
        return task_clock(given.schedule, t) - task_clock(path.inner, path.clock(t))

    def zeta(self, t):
        """Return zeta_d and u_d = (u_d1, u_d2) of the chained form, about path.origin."""
        return self.path.chained(t)[:2]

    def pose_tracked(self, auto_pose_tracker):
        """Return True when the pose tracker follows the path (after any start maneuver)."""
        return self.tracker == 'unicycle' or (self.auto_tracker and auto_pose_tracker)

    def summary(self, auto_pose_tracker=False):
        """Return one line naming the path, its base loop and the surface model."""
        path = task_path(self.path)
        name = type(path).__name__.lower()
        where = ', '.join(f'{v:g}' if isinstance(v, float) else str(v) for v in path.key
                          if not isinstance(v, tuple))
        loop = 'unicycle' if self.pose_tracked(auto_pose_tracker) else self.tracker
        given = self.path.inner if type(self.path) is Governed else self.path
        start = ', entered by a start maneuver' if isinstance(given, StartManeuver) else ''
        if type(self.path) is Governed:
            start += ', on a governed clock'
        return (f'{name} ({where}) on the {loop} loop{start}, surface model '
                f'{self.surface.kind}')

    def desired_q(self, t):
        """Return q_d = (x_d, y_d, theta_d, theta1_d, theta2_d) at t."""
        x, y, th = self.path.pose(t)
        return x, y, th, self.theta1, self.theta2


def _planned_onto(governed_path):
    """Return the path a Governed path's plan enters: its start maneuver's, or its inner."""
    inner = governed_path.inner
    return inner.task if isinstance(inner, StartManeuver) else inner


def task_path(path):
    """Return the path a reference was given: under a clock, a start, a re-planned start."""
    if type(path) is Governed:
        path = path.inner
    if isinstance(path, StartManeuver):
        path = path.task
    return path.task if type(path) is Resumed else path


def task_clock(path, s):
    """
    Return the task's own time at the time s of a planned path (a start, its ramp, a resume).

    0 during a start maneuver; on its ramp-in tau(s) of paths.RampedIn; s0
    added after a re-planned start.
    """
    if isinstance(path, StartManeuver):
        tau = 0.0
        if s >= path.t_join:
            joined = path.joined.inner
            tau = s - path.t_join
            if isinstance(joined, RampedIn):
                tau = max(joined.warp(tau)[0], 0.0)
        path, s = path.task, tau
    return path.s0 + s if type(path) is Resumed else s


def unplanned(reference):
    """Return reference as it was given: no start maneuver, no clock, no pose tracker for it."""
    return replace(reference, path=task_path(reference.path), start_until=-math.inf)


def resumed(reference, q, q_dot, t, limits):
    """
    Return reference re-planned from the robot's state at t, on a new governed clock.

    The start maneuver is planned onto the task from the task's present
    time (change 25): a base far off its reference is brought back by the
    start's gentle pieces instead of chased. reference's path is Governed.
    """
    path = reference.path
    given = _planned_onto(path)
    schedule = given.schedule if type(given) is Resumed else path.inner
    task = Resumed(task_path(path), task_clock(path.inner, path.clock(t)), schedule)
    v0, w0 = base_velocity(q, q_dot)
    planned = plan_start(task, (q[0], q[1], q[2]), v0, w0, t, limits)
    until = planned.t_settled if isinstance(planned, StartManeuver) else -math.inf
    return replace(reference, path=Governed(planned, t), start_until=until)


def governed(reference, t):
    """Return reference with its path on a governed clock that reads t now (change 20)."""
    return replace(reference, path=Governed(reference.path, t))


def start_limits(config):
    """Return the StartLimits of a Config (or any object with its start_* attributes)."""
    return StartLimits(config.start_speed, config.start_accel, config.start_yaw_rate,
                       config.start_yaw_accel)


def entered(reference, q, q_dot, t, limits, margin=None, detour=False):
    """
    Return reference with its path entered from the robot's measured state at t.

    q, q_dot: the law's (x, y, theta, ...) and their rates; the forward speed
    is v0 = -x_dot sin(theta) + y_dot cos(theta), the yaw rate theta_dot
    (mobman_control.start_maneuver.plan_start; margin: the predicted stroke
    margin of a base pose, start_maneuver.stroke_margin, or None; detour:
    with a margin, the detours of change 28 are candidates too).
    """
    v0, w0 = base_velocity(q, q_dot)
    path = plan_start(task_path(reference.path), (q[0], q[1], q[2]), v0, w0, t, limits,
                      margin, detour)
    until = path.t_settled if isinstance(path, StartManeuver) else -math.inf
    return replace(reference, path=path, start_until=until)
