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
A reference that waits for the robot: the path run on a governed clock (change 20).

The desired motion is q_d(s) with its own clock s instead of the time t:
s_dot = sigma in [0, 1]. While the base keeps within ``deadband`` of its
reference, sigma = 1 and q_d(s) is the path on its schedule; when the base
falls behind (a wheel skids, an effort saturates, a push), the reference
slows down so that the base catches up at no more than the path's own speed,
instead of chasing a point that runs away at full speed. The target is

    sigma* = exp(-max(0, |p - p_d(s)| - deadband) / scale)

(the virtual-vehicle reference of Egerstedt, Hu and Stotsky, IEEE TAC 2001),
and sigma follows it at ``bandwidth`` with |sigma_dot| <= ``rate_limit``, so
that the reference's extra acceleration sigma_dot v'(s) stays bounded. The
path is then run behind its schedule by t - s, which the law reports.

With s(t) the chain rule gives the reference's rates from the path's own
(primes: with respect to s):

    v_d = sigma v',  omega_d = sigma omega',
    v_d_dot = sigma^2 v'_dot + sigma_dot v',  the same for omega_d.
"""

import math

from .paths import Path


class Governed(Path):
    """
    inner on the clock s(t), advanced by the law once per step (see advance).

    The clock's state is the law's (LawState.clock): the law sets it with
    set_state before it reads the path, so that two laws may share one
    reference.
    """

    def __init__(self, inner, t0=0.0):
        """Wrap inner; the clock reads s = t0 at t0, at rate 1."""
        self.inner = inner
        self.origin = inner.origin
        self.key = ('governed', type(inner).__name__, inner.key)
        self.duration = inner.duration     # on the path's clock: a lower bound in t
        self._t = self._s = float(t0)
        self.rate = 1.0
        self.rate_dot = 0.0
        self._pose_at = None          # the last pose read, by its s: govern and the law
        self._pose = None             # both read the pose at the same s every step

    def span(self):
        """Return the inner path's span."""
        return self.inner.span()

    def clock(self, t):
        """Return s at t: the last advance's s moved on at its rate."""
        return self._s + self.rate * (t - self._t)

    def lag(self, t):
        """Return how far the reference runs behind the path's schedule at t (s)."""
        return t - self.clock(t)

    def state(self):
        """Return (t, s, sigma, sigma_dot): what the law keeps of the clock in its LawState."""
        return self._t, self._s, self.rate, self.rate_dot

    def set_state(self, state):
        """Set the clock from a state() (the law's own, before it reads the path)."""
        self._t, self._s, self.rate, self.rate_dot = state

    def advance(self, t, rate, rate_dot):
        """Move the clock to t at the old rate, then run on at rate (with its rate_dot)."""
        self._s = self.clock(t)
        self._t = t
        self.rate, self.rate_dot = rate, rate_dot

    def pose(self, t):
        """Return the inner pose at s(t) (kept for the next read at the same s)."""
        s = self.clock(t)
        if s != self._pose_at:
            self._pose_at, self._pose = s, self.inner.pose(s)
        return self._pose

    def velocity(self, t):
        """Return sigma times the inner rates."""
        v, w = self.inner.velocity(self.clock(t))
        return self.rate * v, self.rate * w

    def acceleration(self, t):
        """Return sigma^2 v'_dot + sigma_dot v' and the same for omega."""
        s, r, r_dot = self.clock(t), self.rate, self.rate_dot
        a, w_dot = self.inner.acceleration(s)
        if r_dot == 0.0:                  # a steady clock: no sigma_dot v' term to read
            return r * r * a, r * r * w_dot
        v, w = self.inner.velocity(s)
        return r * r * a + r_dot * v, r * r * w_dot + r_dot * w


class Resumed(Path):
    """
    The task continued from its own time s0: q_d(t) = task(s0 + t) (change 25).

    What a start maneuver re-planned from a base that is far off is planned
    onto: the task from where its reference had got to. schedule is the
    first plan (the path the law entered at its first step), against which
    reference.Reference.lag measures how far the task runs behind.
    """

    def __init__(self, task, s0, schedule):
        """Wrap task from its time s0 (s); schedule: the first plan."""
        self.task = task
        self.s0 = float(s0)
        self.schedule = schedule
        self.origin = task.origin
        self.key = ('resumed', type(task).__name__, task.key, self.s0)
        self.duration = max(task.duration - self.s0, 0.0)

    def span(self):
        """Return the task's span."""
        return self.task.span()

    def pose(self, t):
        """Return the task's pose at s0 + t."""
        return self.task.pose(self.s0 + t)

    def velocity(self, t):
        """Return the task's rates at s0 + t."""
        return self.task.velocity(self.s0 + t)

    def acceleration(self, t):
        """Return the task's accelerations at s0 + t."""
        return self.task.acceleration(self.s0 + t)


def rate_target(distance, deadband, scale):
    """Return sigma* of the module docstring for the base's distance to its reference (m)."""
    beyond = distance - deadband
    return 1.0 if beyond <= 0.0 else math.exp(-beyond / scale)


def rate_step(rate, target, h, bandwidth, rate_limit):
    """Return (sigma, sigma_dot) after h: sigma follows target, |sigma_dot| <= rate_limit."""
    rate_dot = bandwidth * (target - rate)
    if rate_dot > rate_limit:
        rate_dot = rate_limit
    elif rate_dot < -rate_limit:
        rate_dot = -rate_limit
    rate += h * rate_dot
    if rate >= 1.0:
        return 1.0, 0.0
    if rate <= 0.0:
        return 0.0, 0.0
    return rate, rate_dot


def govern(path, x, y, t, h, deadband, scale, bandwidth, rate_limit):
    """
    Advance a Governed path to t from the base's measured position (x, y).

    The distance is taken to the reference of this step at the old rate;
    the new rate then holds until the next step. Return the distance (m).
    """
    xd, yd, _ = path.pose(t)
    distance = math.hypot(x - xd, y - yd)
    rate, rate_dot = rate_step(path.rate, rate_target(distance, deadband, scale), h,
                               bandwidth, rate_limit)
    path.advance(t, rate, rate_dot)
    return distance
