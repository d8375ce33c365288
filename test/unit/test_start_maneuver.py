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
The start maneuver (mobman_control.start_maneuver) and the law's use of it.

For starts drawn anywhere within 1 m of a path's start, at any heading,
rolling either way and turning: the maneuver begins on the robot's state,
moves as a differential drive can (pose rates against central differences,
no side slip), keeps its speed, yaw rate and accelerations within the
limits (or within the robot's own rates, while it brakes), and hands over to
the path on its start pose at rest, its heading exactly the path's. Then the
special cases (on the path already, at rest near the start, a target behind
the robot) and the law: the first step plans, reset() forgets the plan, the
switch off leaves the path as given.
"""

from dataclasses import replace
import math

from conftest import examples
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
from mobman_control.controllers import make_law
from mobman_control.governor import Governed
from mobman_control.kinematics import Geometry
from mobman_control.kinematics import wrap_angle
from mobman_control.law import within_grip
from mobman_control.law_state import LawState
from mobman_control.law_terms import chained_errors
from mobman_control.measurement import Measurement
from mobman_control.params import make_config
from mobman_control.paths import Circle
from mobman_control.paths import Line
from mobman_control.paths import Waypoints
from mobman_control.reference import entered
from mobman_control.reference import Reference
from mobman_control.reference import start_limits
from mobman_control.start_maneuver import _duration
from mobman_control.start_maneuver import _plans
from mobman_control.start_maneuver import _STEPS
from mobman_control.start_maneuver import _worst
from mobman_control.start_maneuver import DETOUR_TIME
from mobman_control.start_maneuver import GRIP_FLOOR
from mobman_control.start_maneuver import grip_limits
from mobman_control.start_maneuver import MARGIN_STEP
from mobman_control.start_maneuver import NEAR
from mobman_control.start_maneuver import plan_start
from mobman_control.start_maneuver import RAMP_PEAK
from mobman_control.start_maneuver import ramp_time
from mobman_control.start_maneuver import StartLimits
from mobman_control.start_maneuver import StartManeuver
from mobman_control.start_maneuver import stroke_margin
from mobman_control.start_maneuver import tip_push
from mobman_control.start_maneuver import tolerant_margin
from mobman_control.surface_models import incline
from mobman_control.surface_models import Paraboloid
from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
import numpy as np
import pytest

LIMITS = StartLimits(speed=0.5, accel=1.0, yaw_rate=1.0, yaw_accel=1.0)
PATHS = {
    'circle': Circle(0.0, 0.0, 2.0, 1.0),
    'circle_clockwise': Circle(1.0, -1.0, 1.5, -0.7),
    'line': Line((1.0, 0.5), 0.3, 0.8, 3.0, 0.5),
    'waypoints': Waypoints([(0.0, 0.0), (2.0, 1.0), (3.0, 3.0)], 0.6, 0.5),
}
H = 1e-5


def start_of(path, offset, direction, heading, v0, w0):
    """Return a robot pose offset from the path's start."""
    x, y, _ = path.pose(0.0)
    return (x + offset * math.cos(direction), y + offset * math.sin(direction), heading)


def diff(f, t):
    """Return the central difference of the tuple-valued f at t."""
    a, b = f(t + H), f(t - H)
    return [(p - q) / (2.0 * H) for p, q in zip(a, b)]


starts = st.tuples(st.floats(0.0, 1.0), st.floats(-math.pi, math.pi),
                   st.floats(-10.0, 10.0), st.floats(-0.5, 0.5), st.floats(-1.0, 1.0),
                   st.floats(0.0, 2.0))


@pytest.mark.parametrize('name', sorted(PATHS))
@settings(max_examples=examples(40), deadline=None)
@given(start=starts)
def test_maneuver_starts_on_the_robot_and_joins_the_path_at_rest(name, start):
    """q_d(t0) and its rates are the robot's; at t_join it is on the path's start, at rest."""
    path = PATHS[name]
    offset, direction, heading, v0, w0, t0 = start
    pose = start_of(path, offset, direction, heading, v0, w0)
    m = plan_start(path, pose, v0, w0, t0, LIMITS)
    assert isinstance(m, StartManeuver)
    x, y, th = m.pose(t0)
    assert math.hypot(x - pose[0], y - pose[1]) < 1e-9
    assert abs(wrap_angle(th - pose[2])) < 1e-9
    v, w = m.velocity(t0)
    assert abs(v - v0) < 1e-12 and abs(w - w0) < 1e-12
    joined = m.joined.inner                               # the path, entered from rest
    xs, ys, ths = joined.pose(0.0)
    xe, ye, the = m.pose(m.t_join - 1e-9)
    assert math.hypot(xe - xs, ye - ys) < 1e-6
    assert abs(the - ths) < 1e-6                          # the same angle, not only mod 2 pi
    assert max(abs(r) for r in m.velocity(m.t_join - 1e-9)) < 1e-6
    t = m.t_join + 0.5
    assert m.pose(t) == joined.pose(t - m.t_join)


@pytest.mark.parametrize('name', sorted(PATHS))
@settings(max_examples=examples(30), deadline=None)
@given(start=starts, fraction=st.floats(0.0, 1.0))
def test_maneuver_moves_as_a_differential_drive_within_its_limits(name, start, fraction):
    """Pose rates are (-v sin, v cos, omega) with no side slip; rates and accelerations bounded."""
    path = PATHS[name]
    offset, direction, heading, v0, w0, t0 = start
    m = plan_start(path, start_of(path, offset, direction, heading, v0, w0), v0, w0, t0,
                   LIMITS)
    t = m.t_start + fraction * (m.t_join - m.t_start)
    if any(abs(t - (p.t0 + p.T)) < 2 * H for p in m.pieces) or abs(t - m.t_start) < 2 * H:
        return                                            # the joints of the pieces
    dx, dy, dth = diff(m.pose, t)
    v, w = m.velocity(t)
    th = m.pose(t)[2]
    last = m.pieces[-1]
    slip_tol = 1e-6 + (NEAR / last.T * 2.0 if t >= last.t0 else 0.0)  # the gap, moved last
    assert abs(dx * math.cos(th) + dy * math.sin(th)) < slip_tol
    assert abs(dth - w) < 1e-6
    assert abs(v) <= max(LIMITS.speed, abs(v0)) + 1e-9
    assert abs(w) <= max(LIMITS.yaw_rate, abs(w0)) + 1e-9
    a, w_dot = m.acceleration(t)
    assert abs(a) <= LIMITS.accel + 1e-9 and abs(w_dot) <= LIMITS.yaw_accel + 1e-9
    da, dw = diff(m.velocity, t)
    assert abs(da - a) < 1e-4 and abs(dw - w_dot) < 1e-4


def test_the_ramp_in_keeps_the_maneuvers_accelerations():
    """A path that starts moving is entered from rest over RAMP_PEAK max(v / a, w / b)."""
    path = PATHS['circle']                               # v = 2 m/s, omega = 1 rad/s
    assert ramp_time(path, LIMITS) == pytest.approx(RAMP_PEAK * 2.0 / LIMITS.accel)
    m = plan_start(path, (2.0, 0.0, math.pi / 2), -0.5, 0.0, 0.0, LIMITS)
    ts = np.linspace(m.t_join, m.t_settled + 1.0, 4001)
    acc = np.array([m.acceleration(t) for t in ts])
    assert np.abs(acc[:, 0]).max() <= LIMITS.accel * (1.0 + 1e-6)
    assert np.abs(acc[:, 0]).max() >= 0.99 * LIMITS.accel   # the bound is reached, not loose
    assert m.velocity(m.t_settled + 1.0) == pytest.approx(path.velocity(
        m.t_settled + 1.0 - m.t_join - 0.5 * (m.t_settled - m.t_join)))


def test_the_papers_start_brakes_drives_back_and_turns():
    """Rolling backwards at 0.5 m/s, heading pi/2 off: brake, drive back, turn -pi/2."""
    m = plan_start(PATHS['circle'], (2.0, 0.0, math.pi / 2), -0.5, 0.0, 0.0, LIMITS)
    assert [p.kind for p in m.pieces] == ['brake', 'drive', 'turn']
    brake, drive, turn = m.pieces
    assert brake.T == pytest.approx(0.5 * math.pi * 0.5 / LIMITS.accel)
    assert drive.a == pytest.approx(0.5 * 0.5 * brake.T)    # forward: the way it came
    assert turn.a == pytest.approx(-0.5 * math.pi)


def test_a_target_behind_is_backed_onto():
    """A start 0.5 m ahead of the path's start, facing away: no turn, a drive backwards."""
    path = PATHS['line']                                   # heading 0.3
    x, y, th = path.pose(0.0)
    ahead = (x - 0.5 * math.sin(th), y + 0.5 * math.cos(th), th)
    m = plan_start(path, ahead, 0.0, 0.0, 0.0, LIMITS)
    assert [p.kind for p in m.pieces] == ['drive']
    assert m.pieces[0].a == pytest.approx(-0.5)


def test_a_robot_on_the_path_gets_the_path_itself():
    """At the path's state at t0, nothing is planned; near its start at rest, a hold."""
    path = PATHS['circle']
    t0 = 0.3
    v, w = path.velocity(t0)
    assert plan_start(path, path.pose(t0), v, w, t0, LIMITS) is path
    line = PATHS['line']
    x, y, th = line.pose(0.0)
    m = plan_start(line, (x + 0.004, y, th), 0.0, 0.0, 0.0, LIMITS)
    assert [p.kind for p in m.pieces] == ['hold']
    assert m.pose(m.t_join - 1e-9)[:2] == pytest.approx((x, y), abs=1e-6)


def test_bad_limits_are_refused_by_name():
    """A limit that is not > 0 is a ValueError naming start_<limit>."""
    with pytest.raises(ValueError, match='start_yaw_accel'):
        StartManeuver(PATHS['circle'], (0.0, 0.0, 0.0), 0.0, 0.0, 0.0,
                      LIMITS._replace(yaw_accel=0.0))


def measurement(q, q_dot, t=0.0):
    """Return a Measurement at q, q_dot, out of contact."""
    return Measurement(t=t, q=np.array(q, float), q_dot=np.array(q_dot, float),
                       force=np.zeros(3))


@pytest.mark.parametrize('law', ['adaptive', 'computed_torque'])
def test_the_law_plans_at_its_first_step_and_forgets_on_reset(law):
    """The first step enters the path from the measured state; reset() restores the task."""
    config = make_config({'law': law})
    task = Reference.circle()
    urdf = generate_urdf(load_scenario(paper_scenario_path()).robot)
    ctrl = make_law(config, Geometry(), task, 0.001, urdf=urdf, surface=0.05)
    q = (2.0, 0.0, math.pi / 2, math.pi / 2, math.pi / 2, 0.1)
    q_dot = (0.5, 0.0, 0.0, 0.0, 0.0, 0.0)                # x_dot 0.5 at theta = pi/2: v = -0.5
    ctrl.step(measurement(q, q_dot))
    governed = ctrl.reference.path                        # on its clock (change 20)
    path = governed.inner
    assert isinstance(governed, Governed) and governed.clock(0.0) == 0.0
    assert isinstance(path, StartManeuver) and path.task is task.path
    assert path.velocity(0.0) == pytest.approx((-0.5, 0.0))
    ctrl.step(measurement(q, q_dot, 0.001))
    assert ctrl.reference.path is governed                # planned once
    ctrl.reset()
    assert ctrl.reference.path is task.path and ctrl.reference.start_until == -math.inf


def test_the_switch_off_tracks_the_path_as_given():
    """start_maneuver false (and no governor): q_d(t) is tracked from wherever the robot is."""
    law = make_law(make_config({'start_maneuver': False, 'reference_governor': False}),
                   Geometry(), Reference.circle(), 0.001)
    law.step(measurement((2.0, 0.0, math.pi / 2, math.pi / 2, math.pi / 2, 0.1),
                         (0.5, 0.0, 0.0, 0.0, 0.0, 0.0)))
    assert law.reference.path == Circle(0.0, 0.0, 2.0, 1.0)


def test_the_pose_tracker_runs_until_the_path_is_at_its_own_pace():
    """Before start_until the chained loop's reference is the pose tracker's; after, (28)'s."""
    ref = entered(Reference.circle(), (2.0, 0.0, math.pi / 2, 0, 0, 0), (0.5, 0, 0, 0, 0, 0),
                  0.0, start_limits(make_config({})))
    assert ref.start_until == ref.path.t_settled > ref.path.t_join > 0.0
    p = make_config({})
    q, q_dot = (2.0, 0.0, 1.0, 1.5, 1.5, 0.1), (0.1, 0.2, 0.3, 0.0, 0.0, 0.0)
    before = chained_errors(q, q_dot, ref.start_until - 0.01, ref, 0.0, (0.0,) * 4, p)
    after = chained_errors(q, q_dot, ref.start_until + 0.01, ref, 0.0, (0.0,) * 4, p)
    # The pose tracker takes zeta about the desired point, (28) about the path's origin.
    x_d, y_d, _ = ref.path.pose(ref.start_until - 0.01)
    c, s = math.cos(1.0), math.sin(1.0)
    assert before[2] == pytest.approx((2.0 - x_d) * c + (0.0 - y_d) * s)
    assert after[2] == pytest.approx(2.0 * c)


# -- the stroke check (start_stroke_check) --------------------------------------------

STEEP = 0.064                        # the envelope's lhs-09: alpha 0.064, circle R 2.33
LHS09 = {'path': Circle(0.0, 0.0, 2.328, 0.887), 'pose': (2.3634, 0.2126, -2.58), 'v0': -0.214}


def steep_margin(pose, alpha=STEEP, keep=0.0, th3=0.1):
    """Return stroke_margin of a robot at pose, stroke th3, arm down, on alpha's paraboloid."""
    q = (pose[0], pose[1], pose[2], math.pi / 2, math.pi / 2, th3)
    return stroke_margin(q, Geometry(), Paraboloid(), (alpha, alpha),
                         (math.pi / 2, math.pi / 2), keep)


def test_the_stroke_margin_follows_the_surface_under_the_tip():
    """Arm down, the tip is d ahead of the axle: theta3 changes by the height it crosses."""
    g = Geometry()
    margin = steep_margin((2.0, 0.0, 0.0), keep=0.01)       # the tip at (2.0, 0.5)
    assert margin(2.0, 0.0, 0.0) == pytest.approx(0.1 - 0.01)
    # Facing the centre (heading pi/2): the tip at (1.5, 0), higher by alpha (4.25 - 2.25).
    rise = STEEP * ((2.0 ** 2 + g.d ** 2) - (2.0 - g.d) ** 2)
    assert margin(2.0, 0.0, math.pi / 2) == pytest.approx(0.1 - rise - 0.01)
    # Facing out: lower, theta3 = 0.1 + drop, still nearer 0 than 0.3 here.
    drop = STEEP * ((2.0 + g.d) ** 2 - (2.0 ** 2 + g.d ** 2))
    assert margin(2.0, 0.0, -math.pi / 2) == pytest.approx(
        min(0.1 + drop, g.stroke - 0.1 - drop) - 0.01)


def least_margin(pieces, margin):
    """Return the least margin over the poses of pieces, finely sampled."""
    return min(margin(*_STEPS[p.kind](p.T * i / 200, p)[:3]) for p in pieces
               for i in range(201))


def test_a_plan_that_leaves_the_stroke_is_replaced_by_one_that_keeps_it():
    """lhs-09: the default's last turn sweeps the tip over the inner, higher side."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    margin = steep_margin(pose, keep=0.01)
    default = plan_start(path, pose, v0, 0.0, 0.0, LIMITS)
    checked = plan_start(path, pose, v0, 0.0, 0.0, LIMITS, margin)
    assert least_margin(default.pieces, margin) < 0.0
    assert least_margin(checked.pieces, margin) > 0.0
    assert [p.kind for p in checked.pieces] == ['brake', 'turn', 'drive', 'turn']
    # It still joins the path's start, at rest, on its heading.
    xs, ys, ths = checked.joined.inner.pose(0.0)
    xe, ye, the = checked.pose(checked.t_join - 1e-9)
    assert math.hypot(xe - xs, ye - ys) < 1e-6 and abs(the - ths) < 1e-6


def test_a_plan_within_the_stroke_is_kept():
    """A margin the default keeps (a flat surface) leaves the plan as without the check."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    flat = steep_margin(pose, alpha=1e-4, keep=0.01)
    default = plan_start(path, pose, v0, 0.0, 0.0, LIMITS)
    assert plan_start(path, pose, v0, 0.0, 0.0, LIMITS, flat).pieces == default.pieces


def assert_starts_on_the_robot_and_joins(m, pose, v0, w0, t0):
    """Assert that maneuver m begins on the robot's state and ends at rest on the path's start."""
    x, y, th = m.pose(t0)
    assert math.hypot(x - pose[0], y - pose[1]) < 1e-9
    assert m.velocity(t0) == pytest.approx((v0, w0), abs=1e-12)
    xs, ys, ths = m.joined.inner.pose(0.0)
    xe, ye, the = m.pose(m.t_join - 1e-9)
    assert math.hypot(xe - xs, ye - ys) < 1e-6 and abs(the - ths) < 1e-6
    assert max(abs(r) for r in m.velocity(m.t_join - 1e-9)) < 1e-6


@pytest.mark.parametrize('name', sorted(PATHS))
@settings(max_examples=examples(30), deadline=None)
@given(start=starts, alpha=st.floats(0.0, 0.1))
def test_the_checked_plan_joins_the_path_and_keeps_at_least_the_defaults_stroke(
        name, start, alpha):
    """Whatever the candidate taken, with detours or not, it begins on the robot and joins."""
    path = PATHS[name]
    offset, direction, heading, v0, w0, t0 = start
    pose = start_of(path, offset, direction, heading, v0, w0)
    margin = steep_margin(pose, alpha=alpha, keep=0.03)
    default = plan_start(path, pose, v0, w0, t0, LIMITS)
    m = plan_start(path, pose, v0, w0, t0, LIMITS, margin)
    assert_starts_on_the_robot_and_joins(m, pose, v0, w0, t0)
    if m.pieces != default.pieces:                        # replaced: the default fell short
        assert _worst(default.pieces, margin) < 0.0
        assert _worst(m.pieces, margin) >= _worst(default.pieces, margin)
    detoured = plan_start(path, pose, v0, w0, t0, LIMITS, margin, detour=True)
    assert_starts_on_the_robot_and_joins(detoured, pose, v0, w0, t0)
    # at least the stroke of the best of the eight, to the step the choice is made in
    assert _worst(detoured.pieces, margin) >= _worst(m.pieces, margin) - MARGIN_STEP


# -- the tolerance on the starting estimate (start_stroke_tolerance) ---------------------

def test_the_tolerant_margin_is_the_least_over_the_three_estimates():
    """k: the least of stroke_margin on W_hat / k, W_hat, k W_hat; k = 1: stroke_margin."""
    q = (2.0, 0.0, 0.0, math.pi / 2, math.pi / 2, 0.1)
    args = (q, Geometry(), Paraboloid())
    arm = (math.pi / 2, math.pi / 2)
    w = (0.03, 0.03)
    one = stroke_margin(*args, w, arm, 0.01)
    assert tolerant_margin(*args, w, arm, 0.01, 1.0)(2.0, 0.0, 1.0) == one(2.0, 0.0, 1.0)
    k = 3.0
    each = [stroke_margin(*args, (w[0] * f, w[1] * f), arm, 0.01) for f in (1.0 / k, 1.0, k)]
    tol = tolerant_margin(*args, w, arm, 0.01, k)
    for pose in ((2.0, 0.0, 0.0), (2.0, 0.0, math.pi / 2), (1.8, 0.3, -2.0)):
        assert tol(*pose) == min(m(*pose) for m in each)
        assert tol(*pose) <= one(*pose)
    # Facing the centre the tip rises: the stroke shortens most on k W_hat.
    inward = (2.0, 0.0, math.pi / 2)
    assert tol(*inward) == each[2](*inward) < one(*inward)


def test_a_tolerance_finds_a_short_stroke_that_an_estimate_well_under_the_surface_misses():
    """lhs-09 started from 0.3 of its alpha: on that alone the default looks fine; it is not."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    true = steep_margin(pose, keep=0.0)
    q = (pose[0], pose[1], pose[2], math.pi / 2, math.pi / 2, 0.1)
    low = (0.3 * STEEP, 0.3 * STEEP)

    def plan(k):
        margin = tolerant_margin(q, Geometry(), Paraboloid(), low, (math.pi / 2, math.pi / 2),
                                 0.03, k)
        return plan_start(path, pose, v0, 0.0, 0.0, LIMITS, margin).pieces
    default = plan_start(path, pose, v0, 0.0, 0.0, LIMITS).pieces
    assert plan(1.0) == default
    assert least_margin(default, true) < -0.1
    assert least_margin(plan(2.0), true) > 0.0


# -- the detours (start_detour) --------------------------------------------------------

# The envelope's seed-6 lhs-30: alpha 0.068, a circle of 2.46 m, the robot 0.41 m off its
# start, turned 0.47 rad, at theta3 = 0.1 m.
LHS30 = {'path': Circle(0.0, 0.0, 2.4582, 0.7306), 'pose': (2.8665, -0.0634, 0.4692),
         'v0': -0.0463, 'alpha': 0.068}


def test_a_detour_keeps_the_stroke_where_none_of_the_eight_plans_does():
    """lhs-30: every plan of the eight turns where the tip leaves the stroke; a detour does not."""
    path, pose, v0 = LHS30['path'], LHS30['pose'], LHS30['v0']
    margin = steep_margin(pose, alpha=LHS30['alpha'], keep=0.03)
    target = path.pose(0.0)
    eight = list(_plans(pose, v0, 0.0, 0.0, target, LIMITS, True))
    assert len(eight) == 8
    assert max(least_margin(p, margin) for p in eight) < -0.05
    default = plan_start(path, pose, v0, 0.0, 0.0, LIMITS, margin)
    m = plan_start(path, pose, v0, 0.0, 0.0, LIMITS, margin, detour=True)
    assert least_margin(m.pieces, margin) > 0.0
    assert _duration(m.pieces) <= _duration(default.pieces) + DETOUR_TIME + 1e-9
    # brake, the detour's turn and drive, then one of the eight from there
    kinds = [p.kind for p in m.pieces[:3]]
    assert kinds in (['brake', 'turn', 'drive'], ['brake', 'drive', 'turn'])
    assert_starts_on_the_robot_and_joins(m, pose, v0, 0.0, 0.0)


def test_a_detour_is_only_looked_for_when_the_default_falls_short():
    """lhs-09's default keeps a flat surface's stroke: with detours on, it is still taken."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    flat = steep_margin(pose, alpha=1e-4, keep=0.01)
    default = plan_start(path, pose, v0, 0.0, 0.0, LIMITS)
    assert plan_start(path, pose, v0, 0.0, 0.0, LIMITS, flat, detour=True).pieces == \
        default.pieces


def test_a_margin_that_is_not_a_number_leaves_the_default_plan():
    """No candidate can be scored on NaN: the detour search keeps the default, no exception."""
    path, pose, v0 = LHS30['path'], LHS30['pose'], LHS30['v0']
    default = plan_start(path, pose, v0, 0.0, 0.0, LIMITS)
    calls = []

    def short_then_nan(x, y, th):        # the default looks short, then nothing scores
        calls.append(1)
        return -1.0 if len(calls) == 1 else math.nan
    m = plan_start(path, pose, v0, 0.0, 0.0, LIMITS, short_then_nan, detour=True)
    assert len(calls) > 17 * len(default.pieces)             # candidates were tried
    assert m.pieces == default.pieces
    short = steep_margin(pose, alpha=LHS30['alpha'], keep=0.03)
    flaky = plan_start(path, pose, v0, 0.0, 0.0, LIMITS,
                       lambda x, y, th: math.nan if abs(th) > 3.0 else short(x, y, th),
                       detour=True)
    assert least_margin(flaky.pieces, short) > 0.0          # a scorable detour still wins


def first_step(values, reference, case=None, th3=0.1):
    """Return the law of the config values after its first step from case's start (lhs-09)."""
    case = LHS09 if case is None else case
    pose, v0 = case['pose'], case['v0']
    q = (pose[0], pose[1], pose[2], math.pi / 2, math.pi / 2, th3)
    q_dot = (-v0 * math.sin(pose[2]), v0 * math.cos(pose[2]), 0.0, 0.0, 0.0, 0.0)
    urdf = generate_urdf(load_scenario(paper_scenario_path()).robot)
    law = make_law(make_config(values), Geometry(), reference, 0.001, urdf=urdf)
    law.step(measurement(q, q_dot))
    return law


def lhs09_first_step(values, reference):
    """Return the law of the config values after its first step from lhs-09's start."""
    return first_step(values, reference)


@pytest.mark.parametrize('kind', ['adaptive', 'computed_torque'])
def test_the_law_checks_the_stroke_only_with_its_switch(kind):
    """start_stroke_check picks the other plan from lhs-09's start; off, the default."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    plans = {}
    for check in (True, False):
        law = lhs09_first_step({'law': kind, 'start_stroke_check': check,
                                'surface_initial': STEEP}, Reference(path=path))
        plans[check] = law.reference.path.inner.pieces        # under the governed clock
    assert plans[False] == plan_start(path, pose, v0, 0.0, 0.0, LIMITS).pieces
    assert plans[True] != plans[False]


@pytest.mark.parametrize('kind', ['adaptive', 'computed_torque'])
def test_the_law_takes_a_detour_only_with_its_switch(kind):
    """From lhs-30's start on its surface start_detour changes the plan; off, the eight's."""
    path, pose, v0 = LHS30['path'], LHS30['pose'], LHS30['v0']
    q = (pose[0], pose[1], pose[2], math.pi / 2, math.pi / 2, 0.1)
    alpha = LHS30['alpha']
    margin = tolerant_margin(q, Geometry(), Paraboloid(), (alpha, alpha),
                             (math.pi / 2, math.pi / 2), 0.03, 2.0)   # the defaults
    plans = {}
    for on in (True, False):
        law = first_step({'law': kind, 'start_detour': on, 'surface_initial': LHS30['alpha']},
                         Reference(path=path), LHS30)
        plans[on] = law.reference.path.inner.pieces

    def same(a, b):             # v0 comes back from x_dot, y_dot within float noise
        return [p.kind for p in a] == [p.kind for p in b] and all(
            tuple(p[1:]) == pytest.approx(tuple(r[1:]), abs=1e-12) for p, r in zip(a, b))
    assert same(plans[False], plan_start(path, pose, v0, 0.0, 0.0, LIMITS, margin).pieces)
    assert same(plans[True], plan_start(path, pose, v0, 0.0, 0.0, LIMITS, margin,
                                        detour=True).pieces)
    assert not same(plans[True], plans[False])


# -- the start within the grip (start_grip) --------------------------------------------

def test_the_incline_is_the_sine_of_the_normals_angle_from_the_vertical():
    """A plane rising 0.3 per metre along x: sin(atan(0.3)); level: 0."""
    assert incline(lambda x, y: 0.3 * x + 1.0, 2.0, -1.0) == pytest.approx(
        math.sin(math.atan(0.3)))
    assert incline(lambda x, y: 0.4, 2.0, -1.0) == 0.0


def test_the_push_on_the_tip_is_lambda_d_along_the_estimated_normal():
    """Arm down on W_hat = (alpha, alpha): sin(atan(2 alpha rho)) of lambda_d, rho the tip's."""
    g = Geometry()
    q = (2.0, 0.0, 0.0, math.pi / 2, math.pi / 2, 0.1)            # the tip at (2.0, 0.5)
    arm = (math.pi / 2, math.pi / 2)
    push = tip_push(q, g, Paraboloid(), (STEEP, STEEP), arm, 15.0, [(2.0, 0.0, 0.0)])
    rho = math.hypot(2.0, g.d)
    assert push == pytest.approx(15.0 * math.sin(math.atan(2.0 * STEEP * rho)), rel=1e-4)
    # The larger of the poses: facing out, the tip at rho = 2.5.
    out = tip_push(q, g, Paraboloid(), (STEEP, STEEP), arm, 15.0,
                   [(2.0, 0.0, 0.0), (2.0, 0.0, -math.pi / 2)])
    assert out == pytest.approx(15.0 * math.sin(math.atan(2.0 * STEEP * 2.5)), rel=1e-4)
    assert tip_push(q, g, Paraboloid(), (0.0, 0.0), arm, 15.0, [(2.0, 0.0, 0.0)]) == 0.0


def test_limits_within_the_grip_are_kept():
    """7 kg on friction 1, 0.65 of the grip: 5.4 m/s^2 is left, more than 1 m/s^2."""
    assert grip_limits(LIMITS, (7.0, 1.0, 0.65), 10.0, 2.0) is LIMITS


def test_the_accelerations_fall_together_to_what_the_grip_leaves():
    """0.65 * 0.3 (7 g - 10 N) - 6 N = 5.44 N over 7 kg: 0.78 of start_accel, and of yaw."""
    limits = LIMITS._replace(yaw_accel=2.0)
    room = 0.65 * 0.3 * (7.0 * 9.81 - 10.0) - 6.0
    out = grip_limits(limits, (7.0, 0.3, 0.65), 10.0, 6.0)
    k = room / 7.0
    assert out.accel == pytest.approx(k) and out.yaw_accel == pytest.approx(2.0 * k)
    assert (out.speed, out.yaw_rate) == (limits.speed, limits.yaw_rate)


def test_a_start_the_grip_cannot_hold_keeps_a_quarter_of_its_accelerations():
    """More push than grip: the floor GRIP_FLOOR, not zero (the plan must still move)."""
    out = grip_limits(LIMITS, (7.0, 0.1, 0.65), 10.0, 20.0)
    assert GRIP_FLOOR == 0.25
    assert out.accel == pytest.approx(0.25) and out.yaw_accel == pytest.approx(0.25)


@pytest.mark.parametrize('kind', ['adaptive', 'computed_torque'])
def test_the_law_plans_its_start_within_the_grip_only_with_its_switch(kind):
    """lhs-09's start on friction 0.3 with lambda_d 15 N: slower pieces; off, the default."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    q = (pose[0], pose[1], pose[2], math.pi / 2, math.pi / 2, 0.1)
    grip = (7.05, 0.3, 0.65)
    spans = {}
    for on in (True, False):
        law = lhs09_first_step({'law': kind, 'start_grip': on, 'start_grip_along': False,
                                'start_stroke_check': False, 'surface_initial': STEEP},
                               Reference(path=path, force=15.0, grip=grip))
        spans[on] = law.reference.path.inner.t_join
    assert spans[False] == plan_start(path, pose, v0, 0.0, 0.0, LIMITS).t_join
    # The push where the tip is and where it will be on the path's start: 4.4 N of 15.
    arm = (math.pi / 2, math.pi / 2)
    push = tip_push(q, Geometry(), Paraboloid(), (STEEP, STEEP), arm, 15.0,
                    [pose, path.pose(0.0)])
    assert 4.0 < push < 5.0
    limits = grip_limits(LIMITS, grip, 15.0, push)
    room = 0.65 * 0.3 * (7.05 * 9.81 - 15.0) - push
    assert limits.accel == pytest.approx(room / 7.05) and limits.accel < 1.0
    assert spans[True] == pytest.approx(plan_start(path, pose, v0, 0.0, 0.0, limits).t_join)
    assert spans[True] > spans[False]


#: On the start of a circle about the surface's top, turned 2.9 rad from its heading: the
#: turn onto it sweeps the tip out over steeper surface (OUTWARD) or in over flatter
#: (INWARD, the mirror image).
OUTWARD = {'path': Circle(0.0, 0.0, 2.0, 0.8), 'pose': (2.0, 0.0, -2.9), 'v0': 0.0}
INWARD = {'path': Circle(0.0, 0.0, 2.0, 0.8), 'pose': (2.0, 0.0, 2.9), 'v0': 0.0}


def test_the_maneuvers_poses_run_from_the_robot_to_the_paths_start():
    """StartManeuver.poses: 17 per piece, from the robot's pose to the path's start."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    start = plan_start(path, pose, v0, 0.0, 0.0, LIMITS)
    poses = start.poses()
    assert len(poses) == 17 * len(start.pieces)
    assert poses[0][:2] == pytest.approx(pose[:2])           # headings unwrapped
    assert wrap_angle(poses[0][2] - pose[2]) == pytest.approx(0.0, abs=1e-9)
    end = poses[-1]
    assert math.dist(end[:2], path.pose(0.0)[:2]) <= NEAR
    assert wrap_angle(end[2] - path.pose(0.0)[2]) == pytest.approx(0.0, abs=1e-9)


def along_limits(case, grip, force):
    """Return change 26's limits of case's start and those of the push along its plan."""
    path, pose, v0 = case['path'], case['pose'], case['v0']
    q = (pose[0], pose[1], pose[2], math.pi / 2, math.pi / 2, 0.1)
    arm, g = (math.pi / 2, math.pi / 2), Geometry()
    two = [pose, path.pose(0.0)]
    first = grip_limits(LIMITS, grip, force,
                        tip_push(q, g, Paraboloid(), (STEEP, STEEP), arm, force, two))
    poses = two + plan_start(path, pose, v0, 0.0, 0.0, first).poses()
    return first, grip_limits(LIMITS, grip, force,
                              tip_push(q, g, Paraboloid(), (STEEP, STEEP), arm, force, poses))


@pytest.mark.parametrize('kind', ['adaptive', 'computed_torque'])
def test_the_push_along_the_planned_start_slows_it_only_with_its_switch(kind):
    """
    Change 30: a turn that sweeps the tip outwards is planned again, slower; off, as 26.

    0.3 friction, lambda_d 15 N: the push where the tip is and on the path's
    start is 4.0 N, along the turn 4.6 N.
    """
    grip, path, pose = (7.05, 0.3, 0.65), OUTWARD['path'], OUTWARD['pose']
    first, second = along_limits(OUTWARD, grip, 15.0)
    assert second.accel < first.accel < 1.0
    assert second.yaw_accel / first.yaw_accel == pytest.approx(second.accel / first.accel)
    spans = {}
    for along in (True, False):
        law = first_step({'law': kind, 'start_grip_along': along, 'start_stroke_check': False,
                          'surface_initial': STEEP},
                         Reference(path=path, force=15.0, grip=grip), OUTWARD)
        spans[along] = law.reference.path.inner.t_join
    assert spans[False] == pytest.approx(plan_start(path, pose, 0.0, 0.0, 0.0, first).t_join)
    assert spans[True] == pytest.approx(plan_start(path, pose, 0.0, 0.0, 0.0, second).t_join)
    assert spans[True] > spans[False]


def test_a_replanned_start_under_its_governed_clock_is_taken_along_too():
    """
    within_grip on what a re-plan (25) returns: the start inside its Governed path.

    The plan is made with change 26's limits, then again with those of the
    push along it; with start_grip_along off, once.
    """
    grip, path, pose = (7.05, 0.3, 0.65), OUTWARD['path'], OUTWARD['pose']
    q = (pose[0], pose[1], pose[2], math.pi / 2, math.pi / 2, 0.1)
    reference = Reference(path=path, force=15.0, grip=grip)
    for along in (True, False):
        config = make_config({'start_grip_along': along, 'surface_initial': STEEP})
        calls = []

        def plan(limits):
            calls.append(limits)
            start = plan_start(path, pose, 0.0, 0.0, 0.0, limits)
            return replace(reference, path=Governed(start, 0.0))
        out = within_grip(plan, reference, LawState.initial(config, Paraboloid()), config, q,
                          0.0, Geometry())
        first, second = along_limits(OUTWARD, grip, 15.0)
        assert calls == ([first, second] if along else [first])
        assert out.path.inner.t_join == pytest.approx(
            plan_start(path, pose, 0.0, 0.0, 0.0, calls[-1]).t_join)


def test_a_turn_that_sweeps_the_tip_inwards_keeps_its_limits():
    """INWARD: no pose of the turn pushes harder than the two of change 26: one plan."""
    grip, path, pose = (7.05, 0.3, 0.65), INWARD['path'], INWARD['pose']
    first, second = along_limits(INWARD, grip, 15.0)
    assert second == first and first.accel < 1.0
    law = first_step({'start_stroke_check': False, 'surface_initial': STEEP},
                     Reference(path=path, force=15.0, grip=grip), INWARD)
    assert law.reference.path.inner.pieces == plan_start(path, pose, 0.0, 0.0, 0.0,
                                                         first).pieces


def test_without_plant_values_the_law_plans_as_before():
    """A Reference with no grip (grip None) and a generous one give the default plan."""
    path, pose, v0 = LHS09['path'], LHS09['pose'], LHS09['v0']
    default = plan_start(path, pose, v0, 0.0, 0.0, LIMITS).t_join
    for grip in (None, (7.05, 1.0, 0.65)):
        law = lhs09_first_step({'start_stroke_check': False, 'surface_initial': STEEP},
                               Reference(path=path, force=15.0, grip=grip))
        assert law.reference.path.inner.t_join == default
