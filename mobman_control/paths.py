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
Desired base motions q_d(t) and their chained-form references (no ROS).

Conventions (docs/architecture.md): the forward axis is f = (-sin theta, cos theta),
x_dot = -v sin theta, y_dot = v cos theta, theta_dot = omega. On a path
(x_d, y_d, theta_d) with forward speed v_d and yaw rate omega_d the chained
reference is

    zeta_d = (theta_d, x_d c + y_d s, -x_d s + y_d c)    (c, s of theta_d)
    u_d1 = omega_d,  u_d2 = v_d - zeta_d2 u_d1,  u_d1_dot = omega_d_dot

and zeta_d_dot = (u_d1, zeta_d3 u_d1, u_d2) (docs/theory.md, "The desired path"),
with (x_d, y_d) taken relative to the path's ``origin``: the chained form
holds about any fixed point, and each path names the one that keeps zeta_2
and zeta_3 small (a closed curve its centre, a line its start, waypoints
their first point). The law measures the robot about the same point.

``path_from_dict`` reads a mapping (a YAML block); every key below is required
unless marked optional, every number finite; anything else raises PathError
naming the key.

``kind: circle``
    center_x, center_y (m), radius (m, > 0), rate (rad/s, != 0; < 0 clockwise).
    Starts at (center_x + radius, center_y), heading rate t (+ pi clockwise).
``kind: ellipse``
    center_x, center_y (m), a, b (m, > 0: semi-axes along x and y), rate
    (rad/s, != 0). (x, y) = center + (a cos(rate t), b sin(rate t)).
``kind: lemniscate``
    center_x, center_y (m), a (m, > 0), rate (rad/s, != 0). The lemniscate of
    Gerono, (x, y) = center + (a cos phi, a sin phi cos phi), phi = rate t.
``kind: line``
    start_x, start_y (m), heading (rad, the paper's theta: the robot moves
    along (-sin heading, cos heading)), speed (m/s, > 0), length (m, > 0),
    accel (m/s^2, > 0). From rest to rest, then at rest at the end.
``kind: waypoints``
    points (a list of at least two [x, y] pairs, no two consecutive alike),
    speed (m/s, > 0), accel (m/s^2, > 0), lateral_accel (m/s^2, > 0,
    optional, default accel), yaw_rate (rad/s, > 0, optional, default none: the
    bound on |omega|). A C2 spline from rest to rest, then at rest.
"""

import abc
from collections import namedtuple
import math
import numbers

import numpy as np

from .path_spline import heading_of
from .path_spline import planning_grid
from .path_spline import speed_limits
from .path_spline import Spline
from .path_spline import tangent_u
from .path_spline import TimeLaw
from .path_spline import two_passes

#: What bounds() reports: max |v|, max |omega|, max |v omega|, max |v_dot|, min |u_d1|.
Bounds = namedtuple('Bounds', 'speed yaw_rate lateral_accel accel min_ud1')

BOUND_SAMPLES = 2001
PLAN_MARGIN = 0.99


class PathError(ValueError):
    """A path that cannot be built; the message starts with the offending key."""


def _check(key, value, positive=False, nonzero=False):
    """Return ``value`` as a float if it is a finite real number (and > 0, != 0 if asked)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise PathError(f'{key}: must be a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise PathError(f'{key}: must be finite, got {value!r}')
    if positive and value <= 0.0:
        raise PathError(f'{key}: must be > 0, got {value!r}')
    if nonzero and value == 0.0:
        raise PathError(f'{key}: must not be 0')
    return value


class Path(abc.ABC):
    """A desired motion of the axle centre: pose, velocity and the chained reference."""

    duration = math.inf    # time to the end of the motion; inf for a periodic path
    origin = (0.0, 0.0)    # the point the chained form is taken about (odom frame)
    key = ()               # what makes two paths equal: the kind and its parameters

    def __eq__(self, other):
        """Paths are equal when they are of one kind with equal parameters."""
        return type(self) is type(other) and self.key == other.key

    def __hash__(self):
        """Hash the kind and the parameters."""
        return hash((type(self).__name__, self.key))

    @abc.abstractmethod
    def pose(self, t):
        """Return (x_d, y_d, theta_d) at time t; theta_d is continuous (not wrapped)."""

    @abc.abstractmethod
    def velocity(self, t):
        """Return (v_d, omega_d): forward speed along (-sin theta_d, cos theta_d), yaw rate."""

    @abc.abstractmethod
    def acceleration(self, t):
        """Return (v_d_dot, omega_d_dot)."""

    def span(self):
        """Return the time over which bounds() samples: the duration, or one period."""
        return self.duration

    def chained(self, t):
        """Return ((zeta_d1, zeta_d2, zeta_d3), (u_d1, u_d2), u_d1_dot) at t, about origin."""
        x, y, th = self.pose(t)
        x, y = x - self.origin[0], y - self.origin[1]
        v, w = self.velocity(t)
        c, s = math.cos(th), math.sin(th)
        zd2 = x * c + y * s
        return (th, zd2, -x * s + y * c), (w, v - zd2 * w), self.acceleration(t)[1]

    def yaw_jerk(self, t, h=1e-4):
        """Return omega_d_ddot = u_d1_ddot, a central difference of omega_d_dot over +-h."""
        return (self.acceleration(t + h)[1] - self.acceleration(t - h)[1]) / (2.0 * h)

    def chained_rates(self, t):
        """
        Return (u_d1_dot, u_d2_dot).

        u_d2_dot = v_d_dot - zeta_d2_dot u_d1 - zeta_d2 u_d1_dot
                 = v_d_dot - zeta_d3 u_d1^2 - zeta_d2 u_d1_dot.
        """
        (_, zd2, zd3), (w, _), w_dot = self.chained(t)
        return w_dot, self.acceleration(t)[0] - zd3 * w * w - zd2 * w_dot

    def sample_times(self, samples):
        """Return the times bounds() samples: ``samples`` of them, uniform over span()."""
        return [self.span() * i / (samples - 1) for i in range(samples)]

    def bounds(self, samples=BOUND_SAMPLES):
        """Return Bounds sampled at sample_times(samples)."""
        speed = yaw = lateral = accel = 0.0
        low = math.inf
        for t in self.sample_times(samples):
            v, w = self.velocity(t)
            speed, yaw = max(speed, abs(v)), max(yaw, abs(w))
            lateral, low = max(lateral, abs(v * w)), min(low, abs(w))
            accel = max(accel, abs(self.acceleration(t)[0]))
        return Bounds(speed, yaw, lateral, accel, low)


class Circle(Path):
    """The circle about (center_x, center_y), started at angle 0, at ``rate`` rad/s."""

    def __init__(self, center_x, center_y, radius, rate):
        """Check and keep the parameters; rate < 0 runs clockwise, still forwards."""
        self.cx = _check('center_x', center_x)
        self.cy = _check('center_y', center_y)
        self.radius = _check('radius', radius, positive=True)
        self.rate = _check('rate', rate, nonzero=True)
        self._offset = 0.0 if self.rate > 0.0 else math.pi    # f along the travel
        self._zd2 = self.radius if self.rate > 0.0 else -self.radius
        self.origin = (self.cx, self.cy)
        self.key = (self.cx, self.cy, self.radius, self.rate)

    def span(self):
        """Return one period, 2 pi / |rate|."""
        return 2.0 * math.pi / abs(self.rate)

    def _theta(self, t):
        """theta_d = rate t (+ pi clockwise)."""
        th = self.rate * t
        return th if self._offset == 0.0 else th + self._offset

    def pose(self, t):
        """(x, y) = center + R (cos(rate t), sin(rate t))."""
        phi = self.rate * t
        return (self.cx + self.radius * math.cos(phi), self.cy + self.radius * math.sin(phi),
                self._theta(t))

    def velocity(self, t):
        """v_d = R |rate|, omega_d = rate."""
        return self.radius * abs(self.rate), self.rate

    def acceleration(self, t):
        """Both constant."""
        return 0.0, 0.0

    def chained(self, t):
        """
        Analytic about the centre: ((theta_d, +-R, 0), (rate, 0), 0), as in Section 4.

        The circle about its centre is the paper's reference wherever the centre is.
        """
        return (self._theta(t), self._zd2, 0.0), (self.rate, 0.0), 0.0

    def chained_rates(self, t):
        """Both zero."""
        return 0.0, 0.0

    def yaw_jerk(self, t, h=0.0):
        """Zero."""
        return 0.0

    def bounds(self, samples=BOUND_SAMPLES):
        """Analytic: R |w|, |w|, R w^2, 0, |w|."""
        w = abs(self.rate)
        return Bounds(self.radius * w, w, self.radius * w * w, 0.0, w)


class PeriodicCurve(Path):
    """
    A closed curve p(phi), phi = rate t, driven forwards.

    Subclasses give p and its phi-derivatives d1, d2, d3, and the angle of d1
    (continuous). With p_t = w d1: v = |w| |d1|, omega = w (d1 x d2) / |d1|^2,
    v_dot = w |w| (d1 . d2) / |d1|, omega_dot = w^2 d/dphi[(d1 x d2) / |d1|^2].
    """

    def __init__(self, center_x, center_y, rate):
        """Check the centre and the rate."""
        self.cx = _check('center_x', center_x)
        self.cy = _check('center_y', center_y)
        self.rate = _check('rate', rate, nonzero=True)
        self.origin = (self.cx, self.cy)

    @abc.abstractmethod
    def curve(self, phi):
        """Return p - center, d1, d2, d3 at phi, each (x, y)."""

    @abc.abstractmethod
    def tangent_angle(self, phi):
        """Return the continuous theta whose forward axis is along d1."""

    def span(self):
        """Return one period, 2 pi / |rate|."""
        return 2.0 * math.pi / abs(self.rate)

    def pose(self, t):
        """Center + p(phi); theta_d along the travel (+ pi when rate < 0)."""
        phi = self.rate * t
        p = self.curve(phi)[0]
        th = self.tangent_angle(phi) + (0.0 if self.rate > 0.0 else math.pi)
        return self.cx + p[0], self.cy + p[1], th

    def velocity(self, t):
        """Forward speed v = |w| |d1|, yaw rate omega = w (d1 x d2) / |d1|^2."""
        _, d1, d2, _ = self.curve(self.rate * t)
        n2 = d1[0] ** 2 + d1[1] ** 2
        return abs(self.rate) * math.sqrt(n2), self.rate * _cross(d1, d2) / n2

    def acceleration(self, t):
        """
        Return v_dot = w |w| (d1 . d2) / |d1| and omega_dot.

        omega_dot = w^2 (d1 x d3 - 2 (d1 x d2)(d1 . d2) / |d1|^2) / |d1|^2.
        """
        _, d1, d2, d3 = self.curve(self.rate * t)
        n2 = d1[0] ** 2 + d1[1] ** 2
        dot = d1[0] * d2[0] + d1[1] * d2[1]
        w = self.rate
        w_dot = w * w * (_cross(d1, d3) - 2.0 * _cross(d1, d2) * dot / n2) / n2
        return w * abs(w) * dot / math.sqrt(n2), w_dot


def _cross(a, b):
    """Return the z component of a x b."""
    return a[0] * b[1] - a[1] * b[0]


class Ellipse(PeriodicCurve):
    """(x, y) = center + (a cos phi, b sin phi), phi = rate t."""

    def __init__(self, center_x, center_y, a, b, rate):
        """Check and keep the semi-axes a (along x) and b (along y)."""
        super().__init__(center_x, center_y, rate)
        self.a = _check('a', a, positive=True)
        self.b = _check('b', b, positive=True)
        self.key = (self.cx, self.cy, self.a, self.b, self.rate)

    def curve(self, phi):
        """p, d1, d2, d3 of the ellipse."""
        a, b, c, s = self.a, self.b, math.cos(phi), math.sin(phi)
        return (a * c, b * s), (-a * s, b * c), (-a * c, -b * s), (a * s, -b * c)

    def tangent_angle(self, phi):
        """Theta = phi + atan2((a - b) s c, b c^2 + a s^2): tan theta = (a / b) tan phi."""
        a, b, c, s = self.a, self.b, math.cos(phi), math.sin(phi)
        return phi + math.atan2((a - b) * s * c, b * c * c + a * s * s)


class Lemniscate(PeriodicCurve):
    """Gerono's figure eight: (x, y) = center + a (cos phi, sin phi cos phi), phi = rate t."""

    def __init__(self, center_x, center_y, a, rate):
        """Check and keep the half-width a."""
        super().__init__(center_x, center_y, rate)
        self.a = _check('a', a, positive=True)
        self.key = (self.cx, self.cy, self.a, self.rate)

    def curve(self, phi):
        """p, d1, d2, d3 of the lemniscate of Gerono."""
        a, c, s = self.a, math.cos(phi), math.sin(phi)
        c2, s2 = math.cos(2 * phi), math.sin(2 * phi)
        return ((a * c, 0.5 * a * s2), (-a * s, a * c2), (-a * c, -2.0 * a * s2),
                (a * s, -4.0 * a * c2))

    def tangent_angle(self, phi):
        """Theta = atan2(sin phi, cos 2 phi): continuous (sin phi = 0 only where cos 2 phi = 1)."""
        return math.atan2(math.sin(phi), math.cos(2 * phi))


def ramp_profile(speed, length, accel):
    """
    Return (V, T_a, T): the top speed, the ramp time and the duration of a rest-to-rest move.

    Each ramp is v = V (1 - cos(pi t / T_a)) / 2, peak acceleration
    pi V / (2 T_a) = accel, distance V T_a / 2; a short move lowers V.
    """
    top = min(speed, math.sqrt(2.0 * accel * length / math.pi))
    ramp = math.pi * top / (2.0 * accel)
    cruise = max(length - top * ramp, 0.0) / top
    return top, ramp, 2.0 * ramp + cruise


def ramp_state(t, top, ramp, duration, length):
    """Return s, v, a at t on the ramp profile (at rest before 0 and after the end)."""
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    if t >= duration:
        return length, 0.0, 0.0
    peak = math.pi * top / (2.0 * ramp)
    if t < ramp:                                  # speeding up
        k = math.pi * t / ramp
        return 0.5 * top * (t - ramp / math.pi * math.sin(k)), 0.5 * top * (1 - math.cos(k)), \
            peak * math.sin(k)
    left = duration - t
    if left < ramp:                               # slowing down, mirrored
        k = math.pi * left / ramp
        return length - 0.5 * top * (left - ramp / math.pi * math.sin(k)), \
            0.5 * top * (1 - math.cos(k)), -peak * math.sin(k)
    return 0.5 * top * ramp + top * (t - ramp), top, 0.0


class Line(Path):
    """A straight move of ``length`` along heading theta, from rest to rest."""

    def __init__(self, start, heading, speed, length, accel=0.5):
        """Check the parameters and plan the ramps."""
        try:
            x0, y0 = start
        except (TypeError, ValueError):
            raise PathError(f'start: must be (x, y), got {start!r}') from None
        self.x0, self.y0 = _check('start_x', x0), _check('start_y', y0)
        self.heading = _check('heading', heading)
        self.speed = _check('speed', speed, positive=True)
        self.length = _check('length', length, positive=True)
        self.accel = _check('accel', accel, positive=True)
        self._top, self._ramp, self.duration = ramp_profile(self.speed, self.length, self.accel)
        self._f = (-math.sin(self.heading), math.cos(self.heading))
        self.origin = (self.x0, self.y0)
        self.key = (self.x0, self.y0, self.heading, self.speed, self.length, self.accel)

    def _state(self, t):
        """Return s, v, a at t."""
        return ramp_state(t, self._top, self._ramp, self.duration, self.length)

    def pose(self, t):
        """Start + s(t) f; the heading is constant."""
        s = self._state(t)[0]
        return self.x0 + s * self._f[0], self.y0 + s * self._f[1], self.heading

    def velocity(self, t):
        """(v(t), 0)."""
        return self._state(t)[1], 0.0

    def acceleration(self, t):
        """(a(t), 0)."""
        return self._state(t)[2], 0.0


class Waypoints(Path):
    """A C2 spline through the points, by arc length, timed from rest to rest."""

    def __init__(self, points, speed, accel, lateral_accel=None, yaw_rate=None):
        """Check the points and the limits, fit the spline and plan the speed."""
        self.points = _check_points(points)
        self.speed = _check('speed', speed, positive=True)
        self.accel = _check('accel', accel, positive=True)
        self.lateral_accel = self.accel if lateral_accel is None else \
            _check('lateral_accel', lateral_accel, positive=True)
        self.yaw_rate = math.inf if yaw_rate is None else \
            _check('yaw_rate', yaw_rate, positive=True)
        self.origin = self.points[0]
        self.key = (tuple(self.points), self.speed, self.accel, self.lateral_accel,
                    self.yaw_rate)
        self.spline = Spline(self.points)
        self._last = (None, None)                 # the frame of the last t asked
        grid = planning_grid(self.spline)
        self._check_regular(grid)
        self._knots = np.searchsorted(grid, self.spline.knots)
        self._heading = (np.array([self.spline.arc(u) for u in grid]),
                         np.unwrap([heading_of(tangent_u(self.spline, u)) for u in grid]))
        self.law = self._plan(grid)
        self.duration = self.law.duration

    def _check_regular(self, grid):
        """Refuse a spline that stops (p_u = 0: a cusp, where the path turns back on itself)."""
        speeds = [math.hypot(*tangent_u(self.spline, u)) for u in grid]
        if min(speeds) <= 1e-6 * max(speeds):
            raise PathError('points: the spline through them turns back on itself (a cusp); '
                            'move the points apart')

    def _plan(self, grid, tries=8):
        """Plan the speed, lowering the limits until the sampled motion keeps them."""
        s, v_lim = speed_limits(self.spline, grid, self.speed, self.lateral_accel,
                                self.yaw_rate)
        scale = 1.0
        for _ in range(tries):
            self.law = TimeLaw(s, two_passes(s, v_lim * math.sqrt(scale), self.accel * scale))
            self.duration = self.law.duration
            b = self.bounds()
            excess = max(b.accel / self.accel, b.lateral_accel / self.lateral_accel,
                         b.speed / self.speed, b.yaw_rate / self.yaw_rate)
            if excess <= PLAN_MARGIN:                 # peaks between samples: 1 % margin
                return self.law
            scale *= 0.97 * PLAN_MARGIN / excess
        raise PathError(f'points: no speed profile within the limits found '
                        f'(excess {excess:.3g})')

    def sample_times(self, samples):
        """Return uniform times and four per cell of the time law, sorted."""
        t = np.asarray(self.law.t)
        cells = [t[:-1] + f * np.diff(t) for f in (0.25, 0.5, 0.75)]
        return np.unique(np.concatenate([super().sample_times(samples), t, *cells])).tolist()

    def _frame(self, t):
        """Return the state (s, v, a) of the time law and the geometry (p, T, kappa, kappa_s)."""
        if t != self._last[0]:
            state = self.law(t)
            self._last = (t, (state, self.spline.geometry(state[0])))
        return self._last[1]

    def pose(self, t):
        """p(s(t)); theta_d of the tangent, the branch nearest the tabulated unwrapped angle."""
        (s, _, _), (p, tangent, _, _) = self._frame(t)
        th = heading_of(tangent)
        near = float(np.interp(s, *self._heading))
        return p[0], p[1], th + 2.0 * math.pi * round((near - th) / (2.0 * math.pi))

    def velocity(self, t):
        """Forward speed v = s_dot, yaw rate omega = kappa v."""
        (_, v, _), (_, _, k, _) = self._frame(t)
        return v, k * v

    def acceleration(self, t):
        """v_dot = s_ddot, omega_dot = kappa_s v^2 + kappa v_dot."""
        (_, v, a), (_, _, k, dk) = self._frame(t)
        return a, dk * v * v + k * a

    def knot_times(self):
        """Return the times at which the path passes the points (the spline's knots)."""
        return [self.law.t[i] for i in self._knots]


def _check_points(points):
    """Return the points as a list of (x, y) floats: a sequence of >= 2 pairs, no repeats."""
    if isinstance(points, (str, bytes, dict, set, frozenset)) or \
            not hasattr(points, '__len__') or len(points) < 2:
        raise PathError(f'points: must be a list of at least two [x, y] pairs, got {points!r}')
    out = []
    for i, p in enumerate(points):
        if isinstance(p, (str, bytes, dict, set)) or not hasattr(p, '__len__') or len(p) != 2:
            raise PathError(f'points[{i}]: must be an [x, y] pair, got {p!r}')
        out.append((_check(f'points[{i}][0]', p[0]), _check(f'points[{i}][1]', p[1])))
        if i and out[i] == out[i - 1]:
            raise PathError(f'points[{i}]: repeats the point before it, {p!r}')
    return out


class RampedIn(Path):
    """
    A path entered from rest: q_d(t) = inner(tau(t)), tau's rate rising from 0 to 1 over T.

    tau_dot = S(t / T) with the quintic smoothstep S(x) = 10 x^3 - 15 x^4 + 6 x^5
    (C2: the reference's acceleration is continuous, and zero at t = 0), so
    tau = T (2.5 x^4 - 3 x^5 + x^6) for t <= T and t - T / 2 after: the path
    then runs T / 2 behind the inner one. With p' the inner path's rates:
    v = tau_dot v'(tau), omega = tau_dot omega'(tau), and the accelerations
    tau_ddot v' + tau_dot^2 v'_dot (the same for omega).
    """

    def __init__(self, inner, ramp_time):
        """Wrap inner; ramp_time T > 0 (s)."""
        self.inner = inner
        self.ramp = _check('ramp_time', ramp_time, positive=True)
        self.origin = inner.origin
        self.key = (type(inner).__name__, inner.key, self.ramp)
        self.duration = inner.duration + 0.5 * self.ramp

    def span(self):
        """Return the ramp and the inner path's span."""
        return self.ramp + self.inner.span()

    def warp(self, t):
        """Return tau, tau_dot, tau_ddot at t."""
        if t <= 0.0:
            return t, 0.0, 0.0    # at rest at the start (tau = t <= 0: the inner start)
        T = self.ramp
        if t >= T:
            return t - 0.5 * T, 1.0, 0.0
        x = t / T
        x2 = x * x
        return (T * x2 * x2 * (2.5 - 3.0 * x + x2), x2 * x * (10.0 - 15.0 * x + 6.0 * x2),
                30.0 * x2 * (1.0 - x) * (1.0 - x) / T)

    def pose(self, t):
        """Return the inner pose at tau(t) (at rest on the inner start for t <= 0)."""
        return self.inner.pose(max(self.warp(t)[0], 0.0))

    def velocity(self, t):
        """Return tau_dot times the inner rates."""
        tau, rate, _ = self.warp(t)
        v, w = self.inner.velocity(max(tau, 0.0))
        return rate * v, rate * w

    def acceleration(self, t):
        """Return tau_ddot v' + tau_dot^2 v'_dot and the same for omega."""
        tau, rate, accel = self.warp(t)
        tau = max(tau, 0.0)
        v, w = self.inner.velocity(tau)
        a, w_dot = self.inner.acceleration(tau)
        return accel * v + rate * rate * a, accel * w + rate * rate * w_dot


class Delayed(Path):
    """A path started at t0 instead of 0: q_d(t) = inner(t - t0), at rest on its start before."""

    def __init__(self, inner, t0):
        """Wrap inner, started at t0 (s)."""
        self.inner = inner
        self.t0 = _check('t0', t0)
        self.origin = inner.origin
        self.key = (type(inner).__name__, inner.key, self.t0)
        self.duration = inner.duration + self.t0

    def span(self):
        """Return the inner path's span."""
        return self.inner.span()

    def sample_times(self, samples):
        """Return the inner path's sample times, shifted by t0."""
        return [t + self.t0 for t in self.inner.sample_times(samples)]

    def pose(self, t):
        """Return the inner pose at t - t0."""
        return self.inner.pose(t - self.t0)

    def velocity(self, t):
        """Return the inner velocity at t - t0."""
        return self.inner.velocity(t - self.t0)

    def acceleration(self, t):
        """Return the inner acceleration at t - t0."""
        return self.inner.acceleration(t - self.t0)


def ramped_in(path, ramp_time):
    """Return path entered from rest over ramp_time (s), or path itself when ramp_time is 0."""
    return path if ramp_time == 0.0 else RampedIn(path, ramp_time)


#: Every kind's constructor and keys; the optional keys with their defaults.
KINDS = {
    'circle': (lambda m: Circle(m['center_x'], m['center_y'], m['radius'], m['rate']),
               ('center_x', 'center_y', 'radius', 'rate'), {}),
    'ellipse': (lambda m: Ellipse(m['center_x'], m['center_y'], m['a'], m['b'], m['rate']),
                ('center_x', 'center_y', 'a', 'b', 'rate'), {}),
    'lemniscate': (lambda m: Lemniscate(m['center_x'], m['center_y'], m['a'], m['rate']),
                   ('center_x', 'center_y', 'a', 'rate'), {}),
    'line': (lambda m: Line((m['start_x'], m['start_y']), m['heading'], m['speed'],
                            m['length'], m['accel']),
             ('start_x', 'start_y', 'heading', 'speed', 'length', 'accel'), {}),
    'waypoints': (lambda m: Waypoints(m['points'], m['speed'], m['accel'], m['lateral_accel'],
                                      m['yaw_rate']),
                  ('points', 'speed', 'accel'), {'lateral_accel': None, 'yaw_rate': None}),
}


def path_from_dict(mapping):
    """
    Build a Path from a mapping such as a YAML block (the keys: module docstring).

    Raise PathError naming the key for an unknown kind, a missing or unknown
    key, or a value the path refuses.
    """
    if not isinstance(mapping, dict):
        raise PathError(f'path: must be a mapping, got {mapping!r}')
    kind = mapping.get('kind')
    if kind not in KINDS:
        raise PathError(f'kind: must be one of {", ".join(sorted(KINDS))}, got {kind!r}')
    build, required, optional = KINDS[kind]
    for key in required:
        if key not in mapping:
            raise PathError(f'{key}: missing (a {kind} needs {", ".join(required)})')
    for key in mapping:
        if key != 'kind' and key not in required and key not in optional:
            raise PathError(f'{key}: unknown key for a {kind}')
    return build({**optional, **mapping})
