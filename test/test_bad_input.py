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
saying why; good data afterwards is used again. The simulator applies only
finite efforts within its world's limits and counts what it refused.
"""

import math

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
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

pytestmark = pytest.mark.ros

DT_NS = 1_000_000                    # one control period (1 ms)
TIMEOUT = 0.1                        # state_timeout of the controller under test
# An effort x scaled to the limit l as x / (|x| / l) may exceed l by an ulp (see
# test_law_singular.test_wheel_scaling_stays_within_the_limit): allow that much.
ULP = 1e-12

BAD = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e160, 0.0, -0.0, 5e-324]
any_float = st.one_of(st.sampled_from(BAD), st.floats(allow_nan=True, allow_infinity=True),
                      st.floats(-10.0, 10.0))
EXAMPLES = settings(max_examples=120, deadline=None,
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


def feed(node, msgs, order=(0, 1, 2)):
    """Call the three subscription callbacks in ``order``; return what was published."""
    handlers = (node._on_joint_states, node._on_odom, node._on_wrench)
    n = len(node._cmd_pub.sent)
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
@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(steps=st.lists(st.tuples(
    st.sampled_from(['next', 'repeat', 'older', 'stale', 'future', 'far_future', 'negative',
                     'reset']),
    st.integers(1, 50)), min_size=1, max_size=12))
def test_controller_stamps_property(controller, readings, steps):
    """Stamps out of order, stale, from the future, negative; the clock jumping back."""
    for what, k in steps:
        now = controller.now_ns
        last = controller._law_ns if controller._law_ns is not None else now
        if what == 'next':
            ns = next_ns(controller)
        elif what == 'repeat':
            ns = controller._last_ns if controller._last_ns is not None else now
        elif what == 'older':
            ns = last - k * DT_NS
        elif what == 'stale':
            ns = now - int((TIMEOUT + 0.01 * k) * 1e9)
        elif what == 'future':
            ns = now + int((TIMEOUT + 0.01 * k) * 1e9)
        elif what == 'far_future':
            ns = 2 ** 31 * 1_000_000_000 - k
        elif what == 'negative':
            ns = -k * DT_NS
        else:                                  # the simulator is reset: clock and stamps
            set_clock(controller, k * DT_NS)
            ns = controller.now_ns
        answered = ns == controller._last_ns
        before = snapshot(controller)
        sent = feed(controller, good_messages(readings, ns))
        if answered:
            assert sent == [] and snapshot(controller) == before   # each stamp answered once
            continue
        kind = assert_one_answer(controller, before, sent)
        if what == 'negative' or (what == 'stale' and ns < now - TIMEOUT * 1e9):
            assert kind == 'stale'
        elif what in ('future', 'far_future'):
            assert kind == 'future'
        elif what == 'older' and ns >= max(0, now - TIMEOUT * 1e9):
            assert kind == 'out_of_order'
        elif what in ('next', 'reset'):
            assert kind is None, controller.status
    assert_recovers(controller, readings)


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


@settings(max_examples=100, deadline=None,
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
    for i in data.draw(st.permutations([0, 1, 2])):
        handlers[i](raw[i])
    sent = controller._cmd_pub.sent[n:]
    assert len(sent) <= 1                       # unreadable bytes are dropped, not answered
    for tau in sent:
        assert_within_limits(controller, tau)
    assert_recovers(controller, readings)


@settings(max_examples=100, deadline=None,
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
