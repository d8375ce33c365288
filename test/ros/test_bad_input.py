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
Bad input thrown at the nodes' subscription callbacks (hypothesis).

The callbacks are called directly on node instances; no DDS traffic is
needed. The controller's command publisher is replaced by a recorder (so
every effort it publishes is seen) and its clock is driven by hand (ROS
time override, as /clock would), so stamps can be stale, from the future or
go back with the clock (a simulator reset).

Properties: no exception escapes a callback; every state set is answered by
exactly one command, either the law's (finite, within effort_limits) after a
cycle, or zeros with exactly one refusal counter raised and the diagnostics
saying why; good data afterwards is used again. The stamp examples each start
from one fixed state (START_NS) and check every answer against StampModel, the
node's rules for stamps. The simulator applies only finite efforts within its
world's limits and counts what it refused.
"""

import math

from conftest import examples
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from hypothesis import example
from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
from mobman_ros.cdr import Float64ArrayDecoder
from mobman_ros.controller_node import ControllerNode
from mobman_ros.interface import JOINTS
from mobman_ros.sim_node import SimNode
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
from mobman_sim.sensors import read_sensors
from mobman_sim.world import World
from nav_msgs.msg import Odometry
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rclpy.time import Time
from ros_fixtures import domain_id
from ros_fixtures import ros_context
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from test_nodes import Probe

pytestmark = pytest.mark.ros

DT_NS = 1_000_000                    # one control period (1 ms)
TIMEOUT = 0.1                        # state_timeout of the controller under test
# An effort x scaled to the limit l as x / (|x| / l) may exceed l by an ulp (see
# test_law_singular.test_wheel_scaling_stays_within_the_limit): allow that much.
ULP = 1e-12

BAD = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e160, 0.0, -0.0, 5e-324]
any_float = st.one_of(st.sampled_from(BAD), st.floats(allow_nan=True, allow_infinity=True),
                      st.floats(-10.0, 10.0))
EXAMPLES = settings(max_examples=examples(120), deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


class Recorder:
    """Stands in for a publisher: records what would go out, has one subscriber."""

    def __init__(self):
        """Start with nothing recorded."""
        self.sent = []

    def publish(self, msg):
        """Record a copy of the message's data (serialised or not) or status."""
        if isinstance(msg, bytes):
            self.sent.append(list(Float64ArrayDecoder()(msg)))
        else:
            self.sent.append(list(msg.data) if hasattr(msg, 'data') else msg)

    def get_subscription_count(self):
        """Return 1: somebody listens."""
        return 1


@pytest.fixture(scope='module')
def readings():
    """Return the sensor readings of the paper scenario at t = 0."""
    with World(load_scenario(paper_scenario_path())) as world:
        return read_sensors(world)


@pytest.fixture(scope='module')
def context():
    """Yield one rclpy context for the module (its own domain)."""
    with ros_context(domain_id(20)) as ctx:
        yield ctx


@pytest.fixture(scope='module')
def controller(context):
    """Yield a ControllerNode with a recording command publisher and a hand-driven clock."""
    node = ControllerNode(context=context, parameter_overrides=[
        Parameter('use_sim_time', value=True), Parameter('state_timeout', value=TIMEOUT)])
    node._cmd_pub = Recorder()
    node._diag_pub = Recorder()
    node.now_ns = 10_000_000_000     # the node clock (sim time) the test drives
    node.get_clock().set_ros_time_override(Time(nanoseconds=node.now_ns))
    try:
        yield node
    finally:
        node.destroy_node()


def set_clock(node, ns):
    """Set the controller's ROS clock (what a /clock message does)."""
    node.now_ns = ns
    node.get_clock().set_ros_time_override(Time(nanoseconds=ns))


def stamp_of(ns, header):
    """Write integer nanoseconds into a header stamp."""
    header.stamp.sec, header.stamp.nanosec = divmod(ns, 1_000_000_000)


def good_messages(r, ns):
    """Return (joint_states, odom, wrench) from SensorReadings ``r``, stamped ``ns``."""
    js = JointState(name=list(r.joint_names), position=list(r.joint_positions),
                    velocity=list(r.joint_velocities), effort=list(r.joint_efforts))
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = 'odom', 'base_link'
    p, o = odom.pose.pose.position, odom.pose.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = r.base_pose
    t = odom.twist.twist
    t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = r.base_twist
    wrench = WrenchStamped()
    wrench.header.frame_id = 'tip_ft_sensor'
    f, m = wrench.wrench.force, wrench.wrench.torque
    f.x, f.y, f.z = r.wrench_force
    m.x, m.y, m.z = r.wrench_torque
    for msg in (js, odom, wrench):
        stamp_of(ns, msg.header)
    return js, odom, wrench


def feed_imu(node, header):
    """Offer the controller a level Imu stamped as ``header`` (force_tilt, the default)."""
    if node._tilt:      # level: roll and pitch 0 (the yaw is not used)
        imu = Probe.imu_message(None, header.stamp, attitude=(0.0, 0.0, 0.0, 1.0))
        node._on_imu(serialize_message(imu))


def feed(node, msgs, order=(0, 1, 2)):
    """
    Call the three subscription callbacks in ``order``; return what was published.

    The base's Imu of the first message's stamp goes in first: with the
    default force_tilt the set pairs on that stamp when the three do, and
    the last of the three completes it, as before.
    """
    handlers = (node._on_joint_states, node._on_odom, node._on_wrench)
    n = len(node._cmd_pub.sent)
    feed_imu(node, msgs[0].header)
    for i in order:
        handlers[i](serialize_message(msgs[i]))     # as a raw subscription gets it
    return node._cmd_pub.sent[n:]


def snapshot(node):
    """Return (cycles, total refusals, a copy of the refusal counters)."""
    return node.cycles, sum(node.refused.values()), dict(node.refused)


def next_ns(node):
    """Advance the controller's clock by one period and return the new time (ns)."""
    set_clock(node, node.now_ns + DT_NS)
    return node.now_ns


def assert_within_limits(node, tau):
    """Check that every effort is finite and within the law's effort_limits."""
    limits = node.law.config.effort_limits
    assert len(tau) == 5
    assert all(math.isfinite(v) for v in tau), tau
    assert all(abs(v) <= lim * (1.0 + ULP) for v, lim in zip(tau, limits)), tau


def assert_one_answer(node, before, sent):
    """Check one command per state set: the law's, or zeros with one refusal counted."""
    cycles, refusals, counters = before
    assert len(sent) == 1, sent
    tau = sent[0]
    assert_within_limits(node, tau)
    if node.cycles == cycles + 1:
        assert sum(node.refused.values()) == refusals
        assert node.status == (DiagnosticStatus.OK, 'ok')
    else:
        assert node.cycles == cycles
        assert tau == [0.0] * 5
        raised = [k for k, v in node.refused.items() if v != counters[k]]
        assert len(raised) == 1 and node.refused[raised[0]] == counters[raised[0]] + 1, raised
        level, message = node.status
        assert level == DiagnosticStatus.ERROR and message
        return raised[0]
    return None


def assert_recovers(node, readings):
    """Check that a good state set after a bad one is used: one cycle, finite efforts."""
    ns = next_ns(node)
    before = snapshot(node)
    sent = feed(node, good_messages(readings, ns))
    assert assert_one_answer(node, before, sent) is None, node.status
    assert node.cycles == before[0] + 1


# -- controller: joint states -------------------------------------------------------------
names_st = st.lists(st.sampled_from(JOINTS + ('elbow', 'arm_joint_4', 'ARM_JOINT_1', '',
                                              'arm_joint_1 ')), max_size=8)
values_st = st.lists(any_float, max_size=8)


@EXAMPLES
@given(data=st.data())
def test_controller_joint_states_property(controller, readings, data):
    """NaN/inf anywhere, lengths that disagree, joints missing, renamed or repeated."""
    ns = next_ns(controller)
    js, odom, wrench = good_messages(readings, ns)
    kind = data.draw(st.sampled_from(['names', 'values', 'both', 'one_value']))
    if kind in ('names', 'both'):
        js.name = data.draw(names_st)
    if kind in ('values', 'both'):
        js.position = data.draw(values_st)
        js.velocity = data.draw(values_st)
    if kind == 'one_value':
        field = data.draw(st.sampled_from(['position', 'velocity']))
        values = list(getattr(js, field))
        values[data.draw(st.integers(0, 4))] = data.draw(st.sampled_from(BAD[:3]))
        setattr(js, field, values)
    order = data.draw(st.permutations([0, 1, 2]))
    before = snapshot(controller)
    kind = assert_one_answer(controller, before, feed(controller, (js, odom, wrench), order))
    names = list(js.name)
    arm = JOINTS[2:]
    if any(names.count(n) > 1 for n in names):
        assert kind == 'duplicate_joint'
    elif any(n not in names for n in arm):
        assert kind == 'missing_joint'
        assert all(n in controller.status[1] for n in arm if n not in names)
    elif len(js.position) != len(names) or len(js.velocity) != len(names):
        assert kind == 'bad_length'
    else:
        idx = [names.index(n) for n in arm]
        used = [js.position[i] for i in idx] + [js.velocity[i] for i in idx]
        if not all(math.isfinite(v) for v in used):
            assert kind == 'non_finite'
    assert_recovers(controller, readings)


# -- controller: odometry and wrench ------------------------------------------------------
frames_st = st.sampled_from(['tip_ft_sensor', '', 'tool0', 'TIP_FT_SENSOR', 'tip_ft_sensor ',
                             '/tip_ft_sensor'])


@EXAMPLES
@given(data=st.data())
def test_controller_odom_and_wrench_property(controller, readings, data):
    """Non-finite or huge pose, twist, force and torque; wrong or empty frame ids."""
    ns = next_ns(controller)
    js, odom, wrench = good_messages(readings, ns)
    fields = [(odom.pose.pose.position, 'xyz'), (odom.pose.pose.orientation, 'xyzw'),
              (odom.twist.twist.linear, 'xyz'), (odom.twist.twist.angular, 'xyz'),
              (wrench.wrench.force, 'xyz'), (wrench.wrench.torque, 'xyz')]
    for _ in range(data.draw(st.integers(1, 4))):
        obj, axes = fields[data.draw(st.integers(0, len(fields) - 1))]
        setattr(obj, data.draw(st.sampled_from(axes)), data.draw(any_float))
    wrench.header.frame_id = data.draw(frames_st)
    odom.header.frame_id = data.draw(st.sampled_from(['odom', 'odom', '', 'map']))
    odom.child_frame_id = data.draw(st.sampled_from(['base_link', 'base_link', '', 'odom']))
    order = data.draw(st.permutations([0, 1, 2]))
    before = snapshot(controller)
    kind = assert_one_answer(controller, before, feed(controller, (js, odom, wrench), order))
    if wrench.header.frame_id != 'tip_ft_sensor':
        assert kind == 'wrong_frame'
        assert repr(wrench.header.frame_id) in controller.status[1]
    elif (odom.header.frame_id, odom.child_frame_id) != ('odom', 'base_link'):
        assert kind == 'wrong_frame'
        assert 'odometry of' in controller.status[1]
    else:
        p, o = odom.pose.pose.position, odom.pose.pose.orientation
        lin, ang, f = odom.twist.twist.linear, odom.twist.twist.angular, wrench.wrench.force
        used = [p.x, p.y, o.x, o.y, o.z, o.w, lin.x, lin.y, ang.z, f.x, f.y, f.z]
        if not all(math.isfinite(v) for v in used):
            assert kind in ('non_finite', 'implausible', 'law_fault')
        else:
            assert kind in (None, 'non_finite', 'implausible', 'law_fault')
    assert_recovers(controller, readings)


# -- controller: stamps and the clock -----------------------------------------------------
START_NS = 17 * DT_NS       # every stamps example starts here: clock, stamp and law restarted


class StampModel:
    """
    The controller's rules for stamps, on the test's own record of the stamps it sent.

    In the node's order: a stamp already answered is not answered again; a stale
    (older than state_timeout, or negative) or future (beyond state_timeout) one is
    refused; one older than the last the law ran on is either a simulator reset
    (the node clock is also back, before the last good cycle: the law restarts
    there) or refused out_of_order; any other is used.
    """

    def __init__(self, answered, law_ns, good_time):
        """Start from the last stamp answered, the last used and the clock then (or None)."""
        self.answered, self.law_ns, self.good_time = answered, law_ns, good_time

    def expect(self, ns, now):
        """Return 'answered', 'stale', 'future', 'out_of_order', 'reset' or None (a cycle)."""
        if ns == self.answered:
            return 'answered'
        age = (now - ns) * 1e-9
        if age > TIMEOUT or ns < 0:
            return 'stale'
        if age < -TIMEOUT:
            return 'future'
        if self.law_ns is not None and ns < self.law_ns:
            back = self.good_time is not None and now < self.good_time
            return 'reset' if back else 'out_of_order'
        return None

    def update(self, ns, now, expected):
        """Record what the node did with stamp ``ns`` at clock ``now``."""
        if expected != 'answered':
            self.answered = ns
        if expected in (None, 'reset'):
            self.law_ns, self.good_time = ns, now


def send_stamp(node, readings, model, ns):
    """Send a good state stamped ``ns``; check the answer against ``model``; return it."""
    now = node.now_ns
    expected = model.expect(ns, now)
    before = snapshot(node)
    law_state = node.law.state                  # a law reset replaces it
    sent = feed(node, good_messages(readings, ns))
    model.update(ns, now, expected)
    if expected == 'answered':
        assert sent == [] and snapshot(node) == before      # each stamp answered once
    else:
        kind = assert_one_answer(node, before, sent)
        assert kind == (None if expected == 'reset' else expected), (expected, node.status)
        if expected == 'reset':
            assert node.law.state is not law_state          # the law restarted here
            assert node.law.t_prev == ns / 1e9
        else:
            assert node.law.state is law_state
    assert (node._last_ns, node._law_ns, node._last_good_time) == \
        (model.answered, model.law_ns, model.good_time)
    return expected


def start_stamps(node, readings):
    """
    Bring the controller to a fixed state; return its StampModel.

    A good cycle 1 s after any clock or stamp used before, then the clock and the
    stamp back to START_NS: a simulator reset, so whatever state the last test or
    example left, the law restarts at START_NS and the last stamp answered, the
    last used and the clock of that cycle are all START_NS.
    """
    high = max(node.now_ns, node._law_ns or 0) + 1_000_000_000
    set_clock(node, high)
    model = StampModel(node._last_ns, node._law_ns, node._last_good_time)
    assert send_stamp(node, readings, model, high) is None, node.status
    set_clock(node, START_NS)
    assert send_stamp(node, readings, model, START_NS) == 'reset', node.status
    assert (model.answered, model.law_ns, model.good_time) == (START_NS,) * 3
    return model


def stamp_of_step(node, model, what, k):
    """Return the stamp of step (what, k) of the stamps property; 'reset' sets the clock."""
    now = node.now_ns
    if what == 'next':
        return next_ns(node)
    if what == 'repeat':
        return model.answered
    if what == 'older':
        return model.law_ns - k * DT_NS
    if what == 'stale':
        return now - int((TIMEOUT + 0.01 * k) * 1e9)
    if what == 'future':
        return now + int((TIMEOUT + 0.01 * k) * 1e9)
    if what == 'far_future':
        return 2 ** 31 * 1_000_000_000 - k
    if what == 'negative':
        return -k * DT_NS
    set_clock(node, k * DT_NS)                  # the simulator is reset: clock and stamps
    return node.now_ns


def assert_stamps_recover(node, readings, model):
    """
    Check that good states in step with the clock are used again, within state_timeout.

    They are used at once (as a reset if the clock is still before the last good
    cycle) unless the law last ran on a stamp ahead of the clock (accepted within
    state_timeout); until the clock passes that stamp they are refused out_of_order
    (or, at that stamp, already answered).
    """
    for _ in range(int(TIMEOUT * 1e9) // DT_NS + 2):
        expected = send_stamp(node, readings, model, next_ns(node))
        if expected in (None, 'reset'):
            return
        assert expected in ('out_of_order', 'answered'), expected
    raise AssertionError('good states not used again within state_timeout')


FOUND_STAMPS = [('older', 15), ('older', 1), ('reset', 16), ('older', 2), ('older', 34)]


@example(steps=FOUND_STAMPS)
# The reset's own state (2 ms) already answered, the next one is late from before the reset
# (16 ms, ahead of the clock): the law restarts there; 3 to 15 ms are refused, 16 ms used.
@example(steps=[('older', 15), ('reset', 2), ('older', 1)])
# The reset's own state (15 ms) already answered: the next good state (16 ms) is the reset.
@example(steps=[('older', 2), ('reset', 15)])
@settings(max_examples=examples(60), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(steps=st.lists(st.tuples(
    st.sampled_from(['next', 'repeat', 'older', 'stale', 'future', 'far_future', 'negative',
                     'reset']),
    st.integers(1, 50)), min_size=1, max_size=12))
def test_controller_stamps_property(controller, readings, steps):
    """Stamps out of order, stale, from the future, negative; the clock jumping back."""
    model = start_stamps(controller, readings)
    for what, k in steps:
        send_stamp(controller, readings, model, stamp_of_step(controller, model, what, k))
    assert_stamps_recover(controller, readings, model)


def test_a_reset_whose_first_state_was_answered_resets_at_the_next(controller, readings):
    """
    The sequence hypothesis found (FOUND_STAMPS), step by step, from START_NS (17 ms).

    The reset's own state carries a stamp already answered (refused before the
    reset), so it gets no answer; the next state, older than the last used while
    the clock is before the last good cycle, is the reset: the law restarts there.
    """
    model = start_stamps(controller, readings)
    law = controller.law

    def step(what, k, stamp_ms):
        ns = stamp_of_step(controller, model, what, k)
        assert ns == stamp_ms * DT_NS, (what, k, ns)
        return send_stamp(controller, readings, model, ns)

    # older 15, older 1: stamps 2 and 16 ms, older than the last used (17 ms), the clock
    # (17 ms) not back: refused; the last stamp answered is 16 ms.
    assert step('older', 15, 2) == 'out_of_order'
    assert step('older', 1, 16) == 'out_of_order'
    assert controller._last_ns == 16 * DT_NS
    # reset 16: the clock back to 16 ms, its state stamped 16 ms, already answered.
    assert step('reset', 16, 16) == 'answered'
    assert controller.now_ns == 16 * DT_NS and controller._law_ns == START_NS
    # older 2: stamp 15 ms, older than the last used (17 ms), and the clock (16 ms) is
    # before the last good cycle (17 ms): the simulator was reset, the law restarts.
    assert controller._last_good_time == START_NS
    state = law.state
    assert step('older', 2, 15) == 'reset'
    assert law.state is not state and law.t_prev == 15 * DT_NS / 1e9
    assert (controller._law_ns, controller._last_good_time) == (15 * DT_NS, 16 * DT_NS)
    # older 34: stamp 15 - 34 = -19 ms: stale.
    assert step('older', 34, -19) == 'stale'
    assert_recovers(controller, readings)


def test_unpaired_future_stamps_do_not_block_later_states(controller, readings):
    """Stamps an hour ahead on one topic, never paired, do not block the states after them."""
    assert_recovers(controller, readings)
    dropped = controller._sync.dropped
    try:
        for i in range(controller._sync._depth):
            _, odom, _ = good_messages(readings, controller.now_ns + 3_600_000_000_000 + i)
            controller._on_odom(serialize_message(odom))
        assert_recovers(controller, readings)
    finally:
        controller._sync.clear()           # the tests after this one need a working node
    assert_recovers(controller, readings)
    assert controller._sync.dropped > dropped          # the unpaired stamps made room


def test_sim_reset_resets_the_law_but_a_late_stamp_does_not(controller, readings):
    """Stamps going back with the clock reset the law; alone they are refused."""
    set_clock(controller, max(controller.now_ns, controller._law_ns or 0) + 5_000_000_000)
    for _ in range(20):
        assert_recovers(controller, readings)
    c_hat = controller.law.c_hat.copy()
    assert controller.law.t_prev > 5.0
    late = controller._law_ns - 5 * DT_NS
    before = snapshot(controller)
    sent = feed(controller, good_messages(readings, late))
    assert assert_one_answer(controller, before, sent) == 'out_of_order'
    assert (controller.law.c_hat == c_hat).all()          # the law kept its states
    stale = controller.now_ns - int(2 * TIMEOUT * 1e9)
    feed(controller, good_messages(readings, stale))
    assert controller.refused['stale'] == before[2]['stale'] + 1
    assert (controller.law.c_hat == c_hat).all()
    # The simulator is reset: /clock and the stamps start again at 0.
    set_clock(controller, 0)
    before = snapshot(controller)
    sent = feed(controller, good_messages(readings, 0))
    assert assert_one_answer(controller, before, sent) is None
    assert controller.law.t_prev == 0.0                   # the law restarted
    assert_recovers(controller, readings)


def test_a_future_stamp_does_not_block_later_states(controller, readings):
    """A stamp from the future is refused and later normal stamps are still used."""
    assert_recovers(controller, readings)
    before = snapshot(controller)
    feed(controller, good_messages(readings, controller.now_ns + 3_600_000_000_000))
    assert controller.refused['future'] == before[2]['future'] + 1
    assert 'future' in controller.status[1]
    for _ in range(3):
        assert_recovers(controller, readings)


def test_watchdog_after_the_clock_jumps_back(controller, readings):
    """After a reset of the clock, no state for state_timeout gives zeros and STALE."""
    assert_recovers(controller, readings)
    set_clock(controller, 1_000_000)                      # back by seconds
    controller._watchdog()
    assert controller.status[0] == DiagnosticStatus.OK
    set_clock(controller, 1_000_000 + int(1.5 * TIMEOUT * 1e9))
    n = len(controller._cmd_pub.sent)
    controller._watchdog()
    assert controller.status[0] == DiagnosticStatus.STALE
    assert controller._cmd_pub.sent[n:] == [[0.0] * 5]
    assert_recovers(controller, readings)


@pytest.mark.parametrize('x, dx', [(1e160, 0.0), (2.0, 1e100), (2.0, 1e200)])
def test_an_absurd_state_is_refused_and_the_node_recovers(controller, readings, x, dx):
    """A finite but absurd state: the law refuses it, zeros go out, counted, states kept."""
    assert_recovers(controller, readings)
    ns = next_ns(controller)
    js, odom, wrench = good_messages(readings, ns)
    odom.pose.pose.position.x = x
    odom.twist.twist.linear.x = dx
    js.velocity = [dx] * 5
    for _ in range(3):     # the law may take a step or two to overflow
        before = snapshot(controller)
        kind = assert_one_answer(controller, before, feed(controller, (js, odom, wrench)))
        if kind is not None:
            break
        ns = next_ns(controller)
        for msg in (js, odom, wrench):
            stamp_of(ns, msg.header)
    assert kind == 'implausible', controller.status
    assert 'law states kept' in controller.status[1]
    assert controller.law.t_prev is not None              # not reset: its states are kept
    assert_recovers(controller, readings)


def test_diagnostics_name_every_refusal(controller, readings):
    """The /diagnostics status carries one refused_<kind> counter per refusal kind."""
    assert_recovers(controller, readings)
    ns = next_ns(controller)
    js, odom, wrench = good_messages(readings, ns)
    js.name = ['arm_joint_1'] + list(js.name)
    feed(controller, (js, odom, wrench))
    assert controller.status[0] == DiagnosticStatus.ERROR
    assert 'arm_joint_1' in controller.status[1] and 'repeated' in controller.status[1]
    controller._publish_diagnostics(controller.now_ns)
    status = controller._diag_pub.sent[-1].status[0]
    values = {kv.key: kv.value for kv in status.values}
    for kind, count in controller.refused.items():
        assert values['refused_' + kind] == str(count)
    assert int(values['refused_duplicate_joint']) >= 1
    assert status.level == DiagnosticStatus.ERROR and 'repeated' in status.message


# -- simulator: effort commands -----------------------------------------------------------
@pytest.fixture(scope='module')
def sim(context):
    """Yield a SimNode (lockstep, not started: commands are only parsed and held)."""
    node = SimNode(context=context, parameter_overrides=[
        Parameter('command_timeout', value=0.0)])
    try:
        yield node
    finally:
        node.destroy_node()


@settings(max_examples=examples(100), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.lists(st.one_of(any_float, st.floats(-1e6, 1e6)), max_size=8))
def test_sim_applies_only_finite_efforts_within_limits(sim, data):
    """NaN/inf, wrong length, huge values: refused or clipped, and counted."""
    before = dict(sim.counters)
    held = list(sim._held)
    sim._on_command(serialize_message(Float64MultiArray(data=data)))
    c = sim.counters
    changed = {k for k in c if c[k] != before[k]}
    if len(data) != 5:
        assert changed == {'refused_length'} and sim._held == held
    elif not all(math.isfinite(v) for v in data):
        assert changed == {'refused_non_finite'} and sim._held == held
    else:
        assert 'commands' in changed and sim._held == [float(v) for v in data]
        limits = sim.world.effort_limits
        clipped = any(abs(v) > lim for v, lim in zip(data, limits))
        assert ('commands_clipped' in changed) == clipped
    sim._advance()
    applied = sim.world.state().applied_efforts
    limits = sim.world.effort_limits
    assert all(math.isfinite(v) for v in applied)
    assert all(abs(v) <= lim for v, lim in zip(applied, limits)), (applied, limits)
    assert all(abs(v) == min(abs(h), lim) for v, h, lim in zip(applied, sim._held, limits))


# -- the raw (CDR) callbacks: corrupted bytes -------------------------------------------
def _corrupt(data, draw):
    """Return ``data`` with some bytes overwritten, cut short or extended (drawn)."""
    b = bytearray(data)
    for _ in range(draw(st.integers(0, 6))):
        if b:
            b[draw(st.integers(0, len(b) - 1))] = draw(st.integers(0, 255))
    cut = draw(st.sampled_from([None, 0, 2, 8, len(b) // 2, len(b) - 1]))
    if cut is not None:
        b = b[:cut]
    return bytes(b) + draw(st.binary(max_size=16))


@EXAMPLES
@given(data=st.data())
def test_controller_raw_callbacks_take_corrupted_bytes(controller, readings, data):
    """Bytes of the three state messages, corrupted: no exception, one safe answer at most."""
    assert controller.wire.raw
    ns = next_ns(controller)
    raw = [serialize_message(m) for m in good_messages(readings, ns)]
    which = data.draw(st.sets(st.integers(0, 2), min_size=1))
    raw = [_corrupt(b, data.draw) if i in which else b for i, b in enumerate(raw)]
    handlers = (controller._on_joint_states, controller._on_odom, controller._on_wrench)
    n = len(controller._cmd_pub.sent)
    feed_imu(controller, good_messages(readings, ns)[0].header)
    for i in data.draw(st.permutations([0, 1, 2])):
        handlers[i](raw[i])
    sent = controller._cmd_pub.sent[n:]
    assert len(sent) <= 1                       # unreadable bytes are dropped, not answered
    for tau in sent:
        assert_within_limits(controller, tau)
    assert_recovers(controller, readings)


@settings(max_examples=examples(100), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_sim_raw_command_takes_corrupted_bytes(sim, data):
    """A corrupted effort command in CDR: refused or held, applied efforts finite and limited."""
    assert sim.wire.raw
    good = serialize_message(Float64MultiArray(data=[1.0, -1.0, 2.0, 0.5, 3.0]))
    sim._on_command(_corrupt(good, data.draw))
    sim._advance()
    applied = sim.world.state().applied_efforts
    limits = sim.world.effort_limits
    assert all(math.isfinite(v) for v in applied)
    assert all(abs(v) <= lim for v, lim in zip(applied, limits)), (applied, limits)
