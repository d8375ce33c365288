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

"""The governed reference clock (docs/theory.md, change 20; mobman_control.governor)."""

import math

from mobman_control.controllers import make_law
from mobman_control.governor import govern
from mobman_control.governor import Governed
from mobman_control.governor import rate_step
from mobman_control.governor import rate_target
from mobman_control.governor import Resumed
from mobman_control.kinematics import Geometry
from mobman_control.law_state import LawState
from mobman_control.measurement import Measurement
from mobman_control.params import make_config
from mobman_control.paths import Circle
from mobman_control.reference import Reference
from mobman_control.reference import start_limits
from mobman_control.reference import task_clock
from mobman_control.reference import task_path
from mobman_control.reference import unplanned
from mobman_control.start_maneuver import plan_start
from mobman_control.start_maneuver import StartManeuver
import numpy as np
import pytest

CIRCLE = Circle(0.0, 0.0, 2.0, 1.0)


def test_rate_target_is_one_inside_the_deadband_and_falls_by_e_per_scale():
    assert rate_target(0.0, 0.05, 0.2) == 1.0
    assert rate_target(0.05, 0.05, 0.2) == 1.0
    assert rate_target(0.25, 0.05, 0.2) == pytest.approx(math.exp(-1.0))
    assert rate_target(0.45, 0.05, 0.2) == pytest.approx(math.exp(-2.0))
    assert 0.0 < rate_target(100.0, 0.05, 0.2) < 1e-100


def test_rate_step_follows_its_target_within_the_rate_limit_and_stays_in_0_1():
    # far below its rate: limited to 0.5 /s
    assert rate_step(1.0, 0.0, 0.01, 2.0, 0.5) == pytest.approx((0.995, -0.5))
    # close: first order at the bandwidth
    rate, rate_dot = rate_step(0.5, 0.6, 0.01, 2.0, 0.5)
    assert rate_dot == pytest.approx(0.2) and rate == pytest.approx(0.502)
    assert rate_step(0.999, 1.0, 1.0, 2.0, 0.5) == (1.0, 0.0)       # never beyond 1
    assert rate_step(0.001, 0.0, 1.0, 2.0, 0.5) == (0.0, 0.0)       # never below 0
    assert rate_step(1.0, 1.0, 0.001, 2.0, 0.5) == (1.0, 0.0)       # on schedule: unchanged


def test_a_governed_path_at_rate_one_is_its_inner_path():
    path = Governed(CIRCLE)
    for t in (0.0, 0.3, 2.0, 7.5):
        assert path.pose(t) == CIRCLE.pose(t)
        assert path.velocity(t) == CIRCLE.velocity(t)
        assert path.acceleration(t) == CIRCLE.acceleration(t)
    assert path.lag(7.5) == 0.0 and path.span() == CIRCLE.span()


def test_the_chain_rule_gives_the_rates_of_the_slowed_path():
    """The rates are sigma v' and sigma^2 v'_dot + sigma_dot v' (finite differences agree)."""
    inner = Circle(0.5, -0.2, 1.5, -0.8)
    path = Governed(inner)
    path.advance(2.0, 0.6, -0.3)
    s = path.clock(2.0)
    assert s == 2.0 and path.clock(3.0) == pytest.approx(2.6)
    assert path.lag(3.0) == pytest.approx(0.4)
    v, w = path.velocity(2.0)
    assert (v, w) == pytest.approx((0.6 * inner.velocity(s)[0], 0.6 * inner.velocity(s)[1]))
    # the pose moves at sigma times the inner path's rate
    h = 1e-6
    x0, y0, th0 = path.pose(2.0 - h)
    x1, y1, th1 = path.pose(2.0 + h)
    assert (th1 - th0) / (2 * h) == pytest.approx(w, rel=1e-6)
    speed = math.hypot(x1 - x0, y1 - y0) / (2 * h)
    assert speed == pytest.approx(abs(v), rel=1e-6)
    a, w_dot = path.acceleration(2.0)
    va, wa = inner.velocity(s)
    aa, wda = inner.acceleration(s)
    assert a == pytest.approx(0.36 * aa - 0.3 * va)
    assert w_dot == pytest.approx(0.36 * wda - 0.3 * wa)


def test_govern_slows_the_clock_when_the_base_is_far_and_not_when_it_is_close():
    near, far = Governed(CIRCLE), Governed(CIRCLE)
    for k in range(1, 1001):
        t = k * 1e-3
        x, y, _ = CIRCLE.pose(t)
        govern(near, x + 0.01, y, t, 1e-3, 0.05, 0.2, 2.0, 0.5)     # 1 cm off
        govern(far, x + 0.6, y, t, 1e-3, 0.05, 0.2, 2.0, 0.5)       # 0.6 m off
    assert near.rate == 1.0 and near.lag(1.0) == 0.0
    # over 1 s at the rate limit 0.5 /s the rate has fallen to 0.5, the clock lags 0.25 s
    assert far.rate == pytest.approx(0.5, abs=1e-3)
    assert far.lag(1.0) == pytest.approx(0.25, abs=2e-3)


def _measurement(t, x, y, theta):
    return Measurement(t=t, q=np.array([x, y, theta, math.pi / 2, math.pi / 2, 0.1]),
                       q_dot=np.zeros(6), force=np.zeros(3))


def test_the_law_puts_the_path_on_its_clock_and_forgets_it_on_reset():
    law = make_law(make_config({'start_maneuver': False}), Geometry(), Reference.circle(),
                   1e-3)
    law.step(_measurement(0.0, 2.0, 0.0, math.pi / 2))
    path = law.reference.path
    assert type(path) is Governed and path.inner == CIRCLE
    assert task_path(path) == CIRCLE and unplanned(law.reference).path == CIRCLE
    assert law.state.clock == (0.0, 0.0, 1.0, 0.0)
    # the robot stays at the start while the reference moves on: the clock slows
    for k in range(1, 2001):
        law.step(_measurement(k * 1e-3, 2.0, 0.0, math.pi / 2))
    t, s, rate, _ = law.state.clock
    assert t == pytest.approx(2.0) and rate < 0.6 and s < 1.9
    assert law.reference.lag(2.0) == pytest.approx(2.0 - s)
    assert 'governed clock' in law.reference.summary()
    law.reset()
    assert law.reference.path == CIRCLE and law.state.clock is None
    assert LawState.initial(make_config({})).clock is None


def test_the_switch_off_leaves_the_path_on_its_schedule():
    law = make_law(make_config({'start_maneuver': False, 'reference_governor': False}),
                   Geometry(), Reference.circle(), 1e-3)
    for k in range(200):
        law.step(_measurement(k * 1e-3, 2.0, 0.0, math.pi / 2))
    assert law.reference.path == CIRCLE and law.state.clock is None
    assert law.reference.lag(0.2) == 0.0


def test_two_laws_sharing_one_governed_reference_keep_their_own_clocks():
    """The clock's state is the law's: a law that stands still does not slow the other's."""
    cfg = make_config({'start_maneuver': False})
    a = make_law(cfg, Geometry(), Reference.circle(), 1e-3)
    a.step(_measurement(0.0, 2.0, 0.0, math.pi / 2))
    b = make_law(cfg, Geometry(), Reference.circle(), 1e-3)
    b.state.clock, b.state.t_prev = a.state.clock, a.state.t_prev
    b.reference = a.reference
    for k in range(1, 500):
        t = k * 1e-3
        x, y, th = CIRCLE.pose(t)
        a.step(_measurement(t, x, y, th))                   # on the path
        b.step(_measurement(t, 2.0, 0.0, math.pi / 2))      # left behind
    assert a.state.clock[2] == 1.0 and b.state.clock[2] < 1.0


def test_task_clock_reads_the_task_time_through_a_start_and_a_resume():
    """0 in the maneuver; on the ramp tau(s); on the task at its pace s - t_join - T/2."""
    limits = start_limits(make_config({}))
    start = plan_start(CIRCLE, (2.5, 0.3, 0.0), 0.0, 0.0, 0.0, limits)
    assert isinstance(start, StartManeuver)
    assert task_clock(start, 0.5 * start.t_join) == 0.0
    ramp = start.t_settled - start.t_join
    s = start.t_settled + 3.0
    assert task_clock(start, s) == pytest.approx(s - start.t_join - 0.5 * ramp)
    resumed_task = Resumed(CIRCLE, 4.0, start)
    assert resumed_task.pose(1.5) == CIRCLE.pose(5.5)
    assert resumed_task.velocity(1.5) == CIRCLE.velocity(5.5)
    assert task_clock(resumed_task, 1.5) == 5.5
    again = plan_start(resumed_task, (0.0, 0.0, 0.0), 0.0, 0.0, 10.0, limits)
    assert task_path(Governed(again)) == CIRCLE
    assert task_clock(again, again.t_settled + 1.0) == pytest.approx(
        4.0 + 1.0 + 0.5 * (again.t_settled - again.t_join))


def test_a_base_far_off_gets_a_new_start_from_where_it_is():
    """replan_distance: the start is re-planned onto the task where its reference had got to."""
    law = make_law(make_config({'start_maneuver': False}), Geometry(), Reference.circle(),
                   1e-3)
    for k in range(4001):                                     # the base never moves
        law.step(_measurement(k * 1e-3, 2.0, 0.0, math.pi / 2))
    path = law.reference.path
    assert type(path) is Governed and isinstance(path.inner, StartManeuver)
    resumed_task = path.inner.task
    assert type(resumed_task) is Resumed and resumed_task.task == CIRCLE
    assert 0.0 < resumed_task.s0 < 3.0                      # the task's time at the re-plan
    assert law.state.planned_at == pytest.approx(3.0, abs=0.01)   # after replan_hold
    assert law.state.replans == 1                           # no second by 4 s: replan_hold
    assert task_path(path) == CIRCLE and law.reference.start_until == path.inner.t_settled
    assert law.reference.lag(4.0) > 1.0                    # behind the first plan's schedule
    law.reset()
    assert law.reference.path == CIRCLE and law.state.planned_at is None
    assert law.state.replans == 0


def test_no_new_start_when_the_switch_is_off_or_the_base_is_close():
    off = make_law(make_config({'start_maneuver': False, 'replan_distance': 0.0}), Geometry(),
                   Reference.circle(), 1e-3)
    close = make_law(make_config({'start_maneuver': False}), Geometry(), Reference.circle(),
                     1e-3)
    for k in range(4001):
        t = k * 1e-3
        off.step(_measurement(t, 2.0, 0.0, math.pi / 2))
        x, y, th = CIRCLE.pose(t)
        close.step(_measurement(t, x + 0.04, y, th))          # within the deadband
    assert off.reference.path.inner == CIRCLE and off.state.planned_at == 0.0
    assert off.state.replans == close.state.replans == 0
    assert close.reference.path.inner == CIRCLE and close.state.planned_at == 0.0
