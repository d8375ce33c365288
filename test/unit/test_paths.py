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
The desired paths of mobman_control.paths.

Every path's derivatives against central differences of its own pose and
velocity (H = 1e-5 s: the truncation error H^2 |f'''| / 6 and the rounding
error 1e-16 |f| / H are both below 1e-9 for these sizes; the tolerance is
1e-6). The accelerations are continuous but their own rate (the jerk) jumps
at the joints of the speed profiles, where a central difference errs by up
to H |jump| / 4 = 2.5e-6 per m/s^3 of jump, so they get 2e-5. Checked:
velocity, yaw rate, accelerations, the chained reference
zeta_d_dot = (u_d1, zeta_d3 u_d1, u_d2), u_d1_dot and u_d2_dot, and the
nonholonomic constraint. Then the circle about the origin bit for bit
against the law's Reference, the clockwise circle, the bounds, the line's
stop, the waypoints passed through and the limits kept, the law's own
chained form of q_d, and every bad path_from_dict input naming its key.
"""

import math
import random
import struct
from types import SimpleNamespace

from conftest import examples
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
from mobman_control.law_terms import chained_errors
from mobman_control.paths import Circle
from mobman_control.paths import Ellipse
from mobman_control.paths import Lemniscate
from mobman_control.paths import Line
from mobman_control.paths import path_from_dict
from mobman_control.paths import PathError
from mobman_control.paths import Waypoints
from mobman_control.reference import Reference
import pytest

H = 1e-5          # finite-difference step (s)
TOL = 1e-6
TOL_RATE = 2e-5   # accelerations: see the module docstring

WAYPOINTS = Waypoints([(0.0, 0.0), (2.0, 1.0), (4.0, 0.0), (5.0, 3.0), (2.0, 4.0)], 1.0, 0.5)
LOOP = Waypoints([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 0.5), (1.0, 0.2)],
                 0.8, 0.6, lateral_accel=0.4)
HAIRPIN = Waypoints([(0.0, 0.0), (1.0, 0.0), (0.0, 0.05)], 1.0, 0.5, yaw_rate=1.0)
STRAIGHT = Waypoints([(0.0, 0.0), (1.0, 2.0)], 1.5, 1.0)
PATHS = {
    'circle': Circle(0.0, 0.0, 2.0, 1.0),
    'circle_off_centre': Circle(1.5, -0.7, 1.2, 0.8),
    'circle_clockwise': Circle(-0.5, 2.0, 1.5, -0.6),
    'ellipse': Ellipse(1.0, 2.0, 3.0, 1.5, 0.7),
    'ellipse_clockwise': Ellipse(0.0, 0.0, 1.0, 2.5, -0.4),
    'lemniscate': Lemniscate(0.5, -1.0, 2.0, 0.5),
    'lemniscate_clockwise': Lemniscate(0.0, 0.0, 1.5, -0.9),
    'line': Line((1.0, -2.0), 0.4, 1.0, 3.0, 0.5),
    'line_short': Line((0.0, 0.0), -2.0, 2.0, 0.3, 1.0),
    'waypoints': WAYPOINTS,
    'loop': LOOP,
    'hairpin': HAIRPIN,
    'straight': STRAIGHT,
}


def diff(f, t):
    """Return the central difference of the tuple-valued f at t."""
    a, b = f(t + H), f(t - H)
    return [(x - y) / (2.0 * H) for x, y in zip(a, b)]


def flat_chained(path):
    """Return t -> (zeta_d1, zeta_d2, zeta_d3, u_d1, u_d2)."""
    def f(t):
        zeta, ud, _ = path.chained(t)
        return (*zeta, *ud)
    return f


def near_knot(path, t):
    """Return True within 1e-3 s of a waypoint, where dkappa/ds (so omega_dot) jumps."""
    return isinstance(path, Waypoints) and any(abs(t - k) < 1e-3 for k in path.knot_times())


def close(a, b, tol=TOL):
    """Return True when a and b agree to tol, absolute and relative."""
    return abs(a - b) <= tol * (1.0 + abs(b))


def sample_time(path, fraction):
    """Return a time: fraction of 1.2 durations, or of three periods for a periodic path."""
    return fraction * (1.2 * path.duration if math.isfinite(path.duration) else 3 * path.span())


@pytest.mark.parametrize('name', sorted(PATHS))
@settings(max_examples=examples(40), deadline=None)
@given(fraction=st.floats(0.0, 1.0))
def test_pose_derivative_is_the_velocity(name, fraction):
    """(x_dot, y_dot, theta_dot) = (-v sin theta, v cos theta, omega): also the constraint."""
    path = PATHS[name]
    t = sample_time(path, fraction)
    dx, dy, dth = diff(path.pose, t)
    v, w = path.velocity(t)
    th = path.pose(t)[2]
    assert close(dx, -v * math.sin(th)) and close(dy, v * math.cos(th))
    assert close(dth, w)
    assert abs(dx * math.cos(th) + dy * math.sin(th)) < TOL      # no side slip


@pytest.mark.parametrize('name', sorted(PATHS))
@settings(max_examples=examples(40), deadline=None)
@given(fraction=st.floats(0.0, 1.0))
def test_velocity_derivative_is_the_acceleration(name, fraction):
    """(v_dot, omega_dot) against differences of velocity()."""
    path = PATHS[name]
    t = sample_time(path, fraction)
    if near_knot(path, t):
        return
    dv, dw = diff(path.velocity, t)
    a, w_dot = path.acceleration(t)
    assert close(dv, a, TOL_RATE) and close(dw, w_dot, TOL_RATE)


@pytest.mark.parametrize('name', sorted(PATHS))
@settings(max_examples=examples(40), deadline=None)
@given(fraction=st.floats(0.0, 1.0))
def test_chained_reference_obeys_the_chained_form(name, fraction):
    """zeta_d_dot = (u_d1, zeta_d3 u_d1, u_d2); u_d1_dot and u_d2_dot against differences."""
    path = PATHS[name]
    t = sample_time(path, fraction)
    (zd1, zd2, zd3), (ud1, ud2), ud1_dot = path.chained(t)
    d = diff(flat_chained(path), t)
    assert close(d[0], ud1) and close(d[1], zd3 * ud1) and close(d[2], ud2)
    if not near_knot(path, t):
        assert close(d[3], ud1_dot, TOL_RATE)
        assert path.chained_rates(t)[0] == ud1_dot
        assert close(d[4], path.chained_rates(t)[1], TOL_RATE)


@pytest.mark.parametrize('name', sorted(PATHS))
def test_chained_reference_is_the_chained_form_of_the_pose(name):
    """zeta_d = T1 (q_d - origin), u_d1 = omega_d, u_d2 = v_d - zeta_d2 u_d1, at sample times."""
    path = PATHS[name]
    for i in range(50):
        t = sample_time(path, i / 49)
        x, y, th = path.pose(t)
        x, y = x - path.origin[0], y - path.origin[1]
        v, w = path.velocity(t)
        (zd1, zd2, zd3), (ud1, ud2), _ = path.chained(t)
        c, s = math.cos(th), math.sin(th)
        assert zd1 == th and close(zd2, x * c + y * s, 1e-12) and close(zd3, -x * s + y * c, 1e-12)
        assert ud1 == w and close(ud2, v - zd2 * w, 1e-12)


def bits(x):
    """Return the bytes of a float: -0.0 and 0.0 differ."""
    return struct.pack('<d', x)


@settings(max_examples=examples(200), deadline=None)
@given(radius=st.floats(0.01, 50.0), rate=st.floats(0.01, 10.0), t=st.floats(0.0, 1e4))
def test_circle_about_the_origin_is_the_laws_reference_bit_for_bit(radius, rate, t):
    """Circle(0, 0, R, w).chained(t) gives the very floats of Reference.zeta(t)."""
    zeta, ud, ud1_dot = Circle(0.0, 0.0, radius, rate).chained(t)
    zeta_ref, ud_ref = Reference.circle(radius=radius, rate=rate).zeta(t)
    assert zeta == zeta_ref and ud == ud_ref and ud1_dot == 0.0
    assert [bits(x) for x in (*zeta, *ud)] == [bits(x) for x in (*zeta_ref, *ud_ref)]


def test_circle_about_the_origin_bit_for_bit_on_a_fine_grid():
    """The same, every millisecond of a 20 s run (the paper's scenario: R = 2, w = 1)."""
    path, ref = Circle(0, 0, 2.0, 1.0), Reference()
    for i in range(20001):
        t = i * 1e-3
        zeta, ud, _ = path.chained(t)
        assert (zeta, ud) == ref.zeta(t)
        assert bits(zeta[2]) == bits(0.0) and bits(ud[1]) == bits(0.0)


def test_circle_starts_at_angle_zero_and_follows_it():
    """Pose (R, 0, 0) at t = 0, then (R cos wt, R sin wt, wt)."""
    path = Circle(0.0, 0.0, 2.0, 1.0)
    assert path.pose(0.0) == (2.0, 0.0, 0.0)
    x, y, th = path.pose(1.3)
    assert (x, y, th) == (2.0 * math.cos(1.3), 2.0 * math.sin(1.3), 1.3)


def test_clockwise_circle_drives_forwards_clockwise():
    """Rate < 0: the polar angle decreases, v > 0 and the forward axis points along the travel."""
    path = Circle(1.0, 2.0, 1.5, -0.6)
    assert path.pose(0.0)[:2] == (2.5, 2.0)
    assert path.velocity(3.0) == (1.5 * 0.6, -0.6)
    for t in (0.0, 1.0, 4.0, 9.0):
        x, y, th = path.pose(t)
        dx, dy, _ = diff(path.pose, t)
        assert -math.sin(th) * dx + math.cos(th) * dy > 0.0          # forwards
        assert (x - 1.0) * dy - (y - 2.0) * dx < 0.0                  # clockwise
        assert close(th, -0.6 * t + math.pi, 1e-15)


@pytest.mark.parametrize('rate', [1.0, -0.7, 2.5])
def test_circle_bounds(rate):
    """Speed R |w|, yaw rate |w|, lateral acceleration R w^2, no forward acceleration."""
    b = Circle(0.3, -1.0, 1.7, rate).bounds()
    assert b.speed == pytest.approx(1.7 * abs(rate))
    assert b.lateral_accel == pytest.approx(1.7 * rate * rate)
    assert b.yaw_rate == pytest.approx(abs(rate)) and b.min_ud1 == pytest.approx(abs(rate))
    assert b.accel == 0.0


def test_sampled_bounds_of_a_circle_as_an_ellipse():
    """An ellipse with a = b is the circle: the generic curve agrees with it."""
    circle, ellipse = Circle(1.0, 2.0, 1.5, -0.8), Ellipse(1.0, 2.0, 1.5, 1.5, -0.8)
    for t in (0.0, 0.7, 3.1, 10.0):
        assert all(close(a, b, 1e-12) for a, b in zip(circle.pose(t), ellipse.pose(t)))
        assert all(close(a, b, 1e-12) for a, b in zip(circle.velocity(t), ellipse.velocity(t)))
    bc, be = circle.bounds(), ellipse.bounds()
    assert all(close(a, b, 1e-9) for a, b in zip(bc, be))


def test_lemniscate_is_gerono_with_its_inflection_at_the_centre():
    """(a cos phi, a sin phi cos phi); u_d1 = 0 at the crossing, so min |u_d1| is 0."""
    path = Lemniscate(0.0, 0.0, 2.0, 0.5)
    x, y, _ = path.pose(1.0)
    assert close(x, 2.0 * math.cos(0.5)) and close(y, 2.0 * math.sin(0.5) * math.cos(0.5))
    t_cross = 0.5 * math.pi / 0.5
    assert abs(path.pose(t_cross)[0]) < 1e-12 and abs(path.velocity(t_cross)[1]) < 1e-12
    assert path.bounds().min_ud1 < 1e-3
    assert Ellipse(0, 0, 2.0, 1.0, 1.0).bounds().min_ud1 > 0.1


@pytest.mark.parametrize('name', ['line', 'line_short'])
def test_line_stops_within_its_limits_and_stays_at_rest(name):
    """Rest before 0, |a| <= accel, v <= speed, then v = a = 0 at the end point."""
    path = PATHS[name]
    b = path.bounds(20001)
    assert b.accel <= path.accel * (1 + 1e-12) and b.speed <= path.speed
    assert b.yaw_rate == 0.0 and b.min_ud1 == 0.0
    end = (path.x0 - path.length * math.sin(path.heading),
           path.y0 + path.length * math.cos(path.heading))
    for t in (path.duration, path.duration + 1.0, 1e6):
        x, y, th = path.pose(t)
        assert close(x, end[0], 1e-12) and close(y, end[1], 1e-12) and th == path.heading
        assert path.velocity(t) == (0.0, 0.0) and path.acceleration(t) == (0.0, 0.0)
        assert path.chained(t)[1:] == ((0.0, 0.0), 0.0)
    assert path.pose(-1.0) == (path.x0, path.y0, path.heading)
    assert path.velocity(-1.0) == (0.0, 0.0)


def test_line_reaches_its_speed_when_long_enough():
    """A long line cruises at its speed; a short one peaks at sqrt(2 a L / pi)."""
    assert Line((0, 0), 0.0, 1.0, 10.0, 0.5).bounds().speed == pytest.approx(1.0)
    assert PATHS['line_short'].bounds(20001).speed == pytest.approx(
        math.sqrt(2 * 1.0 * 0.3 / math.pi), rel=1e-6)


@pytest.mark.parametrize('path', [WAYPOINTS, LOOP, HAIRPIN, STRAIGHT],
                         ids=['waypoints', 'loop', 'hairpin', 'straight'])
def test_waypoints_are_passed_through(path):
    """
    At its knot times the path is at the points to 1e-9 m.

    The spline interpolates the points exactly; the time law meets its grid's
    s_i exactly at its knots; what is left is rounding and the tolerance of the
    arc-length inversion (1e-14 in u), far below 1e-9.
    """
    for t, p in zip(path.knot_times(), path.points):
        x, y, _ = path.pose(t)
        assert math.hypot(x - p[0], y - p[1]) < 1e-9


@pytest.mark.parametrize('path', [WAYPOINTS, LOOP, HAIRPIN, STRAIGHT],
                         ids=['waypoints', 'loop', 'hairpin', 'straight'])
def test_waypoints_keep_their_limits_and_end_at_rest(path):
    """Speed, forward and lateral acceleration within the limits; at rest at the last point."""
    b = path.bounds(20001)        # the planner keeps 1 % below its limits at its own samples
    assert b.speed <= path.speed * 1.001 and b.yaw_rate <= path.yaw_rate * 1.001
    assert b.accel <= path.accel * 1.001 and b.lateral_accel <= path.lateral_accel * 1.001
    assert b.min_ud1 == 0.0                                   # at rest at both ends
    for t in (path.duration, path.duration + 5.0):
        x, y, _ = path.pose(t)
        assert math.hypot(x - path.points[-1][0], y - path.points[-1][1]) < 1e-9
        assert path.velocity(t) == (0.0, 0.0) and path.acceleration(t) == (0.0, 0.0)
    assert path.velocity(-1.0) == (0.0, 0.0)


def test_a_hairpin_turns_slowly_and_a_cusp_is_refused():
    """The yaw-rate bound slows the hairpin's bend; turning back exactly is a cusp."""
    assert Waypoints([(0.0, 0.0), (1.0, 0.0), (0.0, 0.05)], 1.0, 0.5).bounds().yaw_rate > 10.0
    assert HAIRPIN.bounds().yaw_rate <= 1.0
    with pytest.raises(PathError, match='^points: .*cusp'):
        Waypoints([(0.0, 0.0), (1.0, 0.0), (0.0, 0.0)], 1.0, 0.5)


def test_waypoint_heading_is_continuous_over_a_full_turn():
    """The loop turns by more than pi: theta_d is unwrapped, no 2 pi jump between samples."""
    n = 4000
    th = [LOOP.pose(LOOP.duration * i / n)[2] for i in range(n + 1)]
    assert max(abs(b - a) for a, b in zip(th, th[1:])) < 0.05
    assert th[-1] - th[0] > 1.5 * math.pi


LOOP_GAINS = SimpleNamespace(k0=5.0, k1=6.0, k2=1.0, k3=1.0, k_x=2.0, k_y=8.0, k_theta=4.0,
                             bound_references=False, speed_max=2.5, lateral_accel_max=3.0,
                             k_a=(1.0, 1.0), k_u1=(1.0, 1.0), auto_pose_tracker=False)


@pytest.mark.parametrize('tracker', ['chained', 'unicycle'])
@pytest.mark.parametrize('name', sorted(PATHS))
def test_the_laws_chained_form_of_q_d_is_the_reference(name, tracker):
    """A robot exactly on the path: the law's e and u~ of the base are zero, either loop."""
    path = PATHS[name]
    ref = Reference(path=path, theta1=0.0, theta2=0.0, tracker=tracker)
    for i in range(20):
        t = sample_time(path, i / 19)
        x, y, th = path.pose(t)
        v, w = path.velocity(t)
        q_dot = (-v * math.sin(th), v * math.cos(th), w, 0.0, 0.0, 0.0)
        out = chained_errors((x, y, th, 0.0, 0.0, 0.0), q_dot, t, ref, 0.0, (0.0,) * 4,
                             LOOP_GAINS)
        e, u_t = out[5], out[10]
        assert max(abs(z) for z in e) < 1e-12
        assert abs(u_t[0]) < 1e-12 and abs(u_t[1]) < 1e-12


# The waypoints' time law is C2: omega_d_ddot, in the chained loop's u_r_dot, jumps at
# every cell of it, so a difference across a cell sees neither side: the chained loop's
# rate is checked on the C3 paths (auto never runs it on waypoints, which stop).
RATE_CASES = [(name, tracker) for name in sorted(PATHS) for tracker in ('chained', 'unicycle')
              if not (tracker == 'chained' and isinstance(PATHS[name], Waypoints))]


@pytest.mark.parametrize('name, tracker', RATE_CASES)
def test_the_rate_of_u_r_is_its_derivative_along_the_motion_on_every_path(name, tracker):
    """
    u_r_dot of the base, analytic, is d u_r / dt along the measured motion, off the path.

    Central differences over +-1e-6 s of u_r as the state moves along its
    rates (eta by its eta_dot): the terms in u_d1_dot, u_d1_ddot and u_d2_dot
    of the general reference are checked here (they vanish on a circle).
    """
    path = PATHS[name]
    ref = Reference(path=path, theta1=0.0, theta2=0.0, tracker=tracker)
    rng = random.Random(7)
    d = 1e-6
    for i in range(12):
        t = sample_time(path, (i + 0.5) / 12)
        if near_knot(path, t):
            continue
        x, y, th = path.pose(t)
        q = [x + rng.uniform(-0.3, 0.3), y + rng.uniform(-0.3, 0.3),
             th + rng.uniform(-0.3, 0.3), 0.1, 0.2, 0.0]
        v, w = rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)
        q_dot = [-v * math.sin(q[2]), v * math.cos(q[2]), w, 0.0, 0.0, 0.0]
        eta = rng.uniform(-0.2, 0.2)
        out = chained_errors(tuple(q), q_dot, t, ref, eta, (0.0,) * 4, LOOP_GAINS)
        eta_dot, u_r_dot = out[9], out[13]

        def u_r_at(k, q=q, q_dot=q_dot, t=t, eta=eta, eta_dot=eta_dot):
            q_k = tuple(a + k * d * b for a, b in zip(q, q_dot))
            return chained_errors(q_k, q_dot, t + k * d, ref, eta + k * d * eta_dot,
                                  (0.0,) * 4, LOOP_GAINS)[11]
        numeric = [(a - b) / (2.0 * d) for a, b in zip(u_r_at(1), u_r_at(-1))]
        assert close(u_r_dot[0], numeric[0], 1e-5) and close(u_r_dot[1], numeric[1], 1e-5)


GOOD = {
    'circle': {'kind': 'circle', 'center_x': 0.0, 'center_y': 0.0, 'radius': 2.0, 'rate': 1},
    'ellipse': {'kind': 'ellipse', 'center_x': 0, 'center_y': 1, 'a': 2.0, 'b': 1.0,
                'rate': -0.5},
    'lemniscate': {'kind': 'lemniscate', 'center_x': 0, 'center_y': 0, 'a': 2.0, 'rate': 0.4},
    'line': {'kind': 'line', 'start_x': 0, 'start_y': 0, 'heading': 0.5, 'speed': 1.0,
             'length': 4.0, 'accel': 0.5},
    'waypoints': {'kind': 'waypoints', 'points': [[0, 0], [1, 1], [3, 0]], 'speed': 1.0,
                  'accel': 0.5},
}
TYPES = {'circle': Circle, 'ellipse': Ellipse, 'lemniscate': Lemniscate, 'line': Line,
         'waypoints': Waypoints}


def test_line_refuses_a_start_that_is_not_a_pair():
    """Line(start=...) takes an (x, y) pair."""
    for start in (1.0, (1.0,), (1.0, 2.0, 3.0)):
        with pytest.raises(PathError, match='^start:'):
            Line(start, 0.0, 1.0, 1.0)


@pytest.mark.parametrize('kind', sorted(GOOD))
def test_path_from_dict_builds_every_kind(kind):
    """Each kind's documented keys build that path."""
    assert type(path_from_dict(GOOD[kind])) is TYPES[kind]


def test_path_from_dict_circle_is_the_constructors():
    """The YAML circle and Circle(...) give the same reference."""
    a, b = path_from_dict(GOOD['circle']), Circle(0.0, 0.0, 2.0, 1.0)
    assert a.chained(1.7) == b.chained(1.7)


def test_path_from_dict_takes_the_optional_keys():
    """lateral_accel and yaw_rate are optional for waypoints: accel and no bound by default."""
    path = path_from_dict(GOOD['waypoints'])
    assert path.lateral_accel == 0.5 and path.yaw_rate == math.inf
    path = path_from_dict({**GOOD['waypoints'], 'lateral_accel': 0.2, 'yaw_rate': 0.5})
    assert path.lateral_accel == 0.2 and path.yaw_rate == 0.5


def changed(kind, **change):
    """Return GOOD[kind] with keys changed; a value None removes the key."""
    out = {**GOOD[kind], **change}
    return {k: v for k, v in out.items() if v is not None}


BAD = [
    ('not a mapping', [1, 2], 'path'),
    ('no kind', {'radius': 1.0}, 'kind'),
    ('unknown kind', {'kind': 'spiral'}, 'kind'),
    ('missing radius', changed('circle', radius=None), 'radius'),
    ('missing rate', changed('lemniscate', rate=None), 'rate'),
    ('missing points', changed('waypoints', points=None), 'points'),
    ('unknown key', changed('circle', phase=0.0), 'phase'),
    ('key of another kind', changed('line', radius=1.0), 'radius'),
    ('radius 0', changed('circle', radius=0.0), 'radius'),
    ('radius < 0', changed('circle', radius=-1.0), 'radius'),
    ('rate 0', changed('circle', rate=0), 'rate'),
    ('nan centre', changed('circle', center_x=math.nan), 'center_x'),
    ('inf centre', changed('ellipse', center_y=math.inf), 'center_y'),
    ('string number', changed('ellipse', a='2'), 'a'),
    ('bool number', changed('ellipse', b=True), 'b'),
    ('b <= 0', changed('ellipse', b=-2.0), 'b'),
    ('a <= 0', changed('lemniscate', a=0.0), 'a'),
    ('speed 0', changed('line', speed=0.0), 'speed'),
    ('length < 0', changed('line', length=-1.0), 'length'),
    ('accel nan', changed('line', accel=math.nan), 'accel'),
    ('heading inf', changed('line', heading=-math.inf), 'heading'),
    ('start none', changed('line', start_x='x'), 'start_x'),
    ('one point', changed('waypoints', points=[[0, 0]]), 'points'),
    ('points a mapping', changed('waypoints', points={'a': [0, 0], 'b': [1, 1]}), 'points'),
    ('points a set', changed('waypoints', points={(0, 0), (1, 1)}), 'points'),
    ('points a string', changed('waypoints', points='0,0;1,1'), 'points'),
    ('a point of three', changed('waypoints', points=[[0, 0], [1, 1, 1]]), 'points[1]'),
    ('a point not a pair', changed('waypoints', points=[[0, 0], 5]), 'points[1]'),
    ('repeated point', changed('waypoints', points=[[0, 0], [1, 1], [1, 1]]), 'points[2]'),
    ('nan point', changed('waypoints', points=[[0, 0], [1, math.nan]]), 'points[1][1]'),
    ('waypoint speed < 0', changed('waypoints', speed=-1.0), 'speed'),
    ('waypoint accel 0', changed('waypoints', accel=0.0), 'accel'),
    ('lateral accel < 0', changed('waypoints', lateral_accel=-1.0), 'lateral_accel'),
    ('yaw rate 0', changed('waypoints', yaw_rate=0.0), 'yaw_rate'),
    ('a cusp', changed('waypoints', points=[[0, 0], [1, 0], [0, 0]]), 'points'),
]


@pytest.mark.parametrize('mapping, key', [(m, k) for _, m, k in BAD], ids=[n for n, _, _ in BAD])
def test_path_from_dict_refuses_a_bad_input_naming_its_key(mapping, key):
    """Raise PathError (a ValueError), its message starting with the key."""
    with pytest.raises(PathError) as err:
        path_from_dict(mapping)
    assert isinstance(err.value, ValueError)
    assert str(err.value).startswith(key + ':'), str(err.value)
