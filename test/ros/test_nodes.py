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
The simulator and controller nodes: topics, watchdogs, bad input, remapping.

Each test builds its own small graph in one process (nodes in one
executor) on a domain of this module; one test runs the simulator as a
separate process. No test waits longer than it needs to, and every wait
has a timeout. The CDR codec of the hot path is checked against rclpy's
serialisation (hypothesis), and so are the batched ~/state and
~/ground_truth, the thinned /clock and the message-object fallback.
"""

import math
import struct
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from mobman_ros import wire
from mobman_ros.cdr import CdrError
from mobman_ros.controller_node import ControllerNode
from mobman_ros.interface import STATE_FIELDS
from mobman_ros.observer import rows_of
from mobman_ros.sim_node import SimNode
from mobman_ros.stamp_sync import StampSynchronizer
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
from mobman_sim.sensors import read_sensors
from mobman_sim.share import package_file
from mobman_sim.world import World
from nav_msgs.msg import Odometry
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rclpy.time import Time as RosTime
from ros_fixtures import call
from ros_fixtures import domain_id
from ros_fixtures import executor_with
from ros_fixtures import ros_context
from ros_fixtures import ros_env
from ros_fixtures import set_parameters
from ros_fixtures import spin_for
from ros_fixtures import spin_until
from ros_fixtures import WAIT_FOR_EVERY_COMMAND
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

pytestmark = pytest.mark.ros

SIM_REMAPS = ['--ros-args', '-r', 'joint_states:=/sim/joint_states', '-r', 'odom:=/sim/odom',
              '-r', 'wrench:=/sim/wrench', '-r', 'imu:=/sim/imu',
              '-r', '~/effort_commands:=/sim/effort_commands']


@pytest.fixture(scope='module')
def readings():
    """Return the sensor readings of the paper scenario at t = 0."""
    with World(load_scenario(paper_scenario_path())) as world:
        return read_sensors(world)


class Probe(Node):
    """A test node: publishes fake state, records commands and diagnostics."""

    def __init__(self, context, prefix='/probe', commands='/controller/effort_commands',
                 **kwargs):
        """Publish state under ``prefix``; listen to ``commands`` and /diagnostics."""
        super().__init__('probe', context=context, **kwargs)
        self.driven = ()                 # nodes whose ROS time the test drives with this one
        self.js_pub = self.create_publisher(JointState, prefix + '/joint_states', 1)
        self.odom_pub = self.create_publisher(Odometry, prefix + '/odom', 1)
        self.wrench_pub = self.create_publisher(WrenchStamped, prefix + '/wrench', 1)
        self.imu_pub = self.create_publisher(Imu, prefix + '/imu', 1)   # force_tilt's attitude
        self.commands = []
        self.diagnostics = []
        self.create_subscription(Float64MultiArray, commands,
                                 lambda m: self.commands.append(list(m.data)), 10)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, 10)

    def _on_diag(self, msg):
        for s in msg.status:
            if s.name.startswith('controller'):
                self.diagnostics.append((s.level, s.message,
                                         {kv.key: kv.value for kv in s.values}))

    def publish_state(self, r, stamp=None, imu_frame='base_link', attitude=None, **kwargs):
        """
        Publish one (joint_states, odom, wrench) set from SensorReadings ``r``, and its Imu.

        The Imu (the base's attitude, r's unless given) goes with the same
        stamp, unless imu_frame is None.
        """
        stamp = stamp or self.get_clock().now().to_msg()
        js, odom, wrench = self.messages(r, stamp, **kwargs)
        self.js_pub.publish(js)
        self.odom_pub.publish(odom)
        self.wrench_pub.publish(wrench)
        if imu_frame is not None:
            self.imu_pub.publish(self.imu_message(r, stamp, imu_frame, attitude))

    @staticmethod
    def imu_message(r, stamp, frame='base_link', attitude=None):
        """Return the Imu of SensorReadings ``r`` (its attitude unless given) at stamp."""
        msg = Imu()
        msg.header.stamp, msg.header.frame_id = stamp, frame
        o = msg.orientation
        o.x, o.y, o.z, o.w = attitude or r.base_orientation
        return msg

    def messages(self, r, stamp, frame='tip_ft_sensor', names=None, positions=None,
                 order=(0, 1, 2, 3, 4), odom_frames=('odom', 'base_link')):
        """Return one (joint_states, odom, wrench) set from SensorReadings ``r``."""
        names = names or r.joint_names
        positions = positions or r.joint_positions
        js = JointState(name=[names[i] for i in order],
                        position=[positions[i] for i in order],
                        velocity=[r.joint_velocities[i] for i in order])
        js.header.stamp = stamp
        odom = Odometry()
        odom.header.stamp = stamp
        odom.header.frame_id, odom.child_frame_id = odom_frames
        p, o = odom.pose.pose.position, odom.pose.pose.orientation
        p.x, p.y, p.z, o.x, o.y, o.z, o.w = r.base_pose
        t = odom.twist.twist
        t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = \
            r.base_twist
        wrench = WrenchStamped()
        wrench.header.stamp = stamp
        wrench.header.frame_id = frame
        f = wrench.wrench.force
        f.x, f.y, f.z = r.wrench_force
        return js, odom, wrench


def connected(*pairs):
    """Return a predicate: every publisher has a subscriber."""
    return lambda: all(p.get_subscription_count() > 0 for p in pairs)


#: The time both nodes of controller_graph start at (sim time the test drives).
GRAPH_START_NS = 100_000_000_000


def set_graph_time(controller, probe, ns):
    """Set the ROS time of both nodes (what /clock would do); their timers follow it."""
    probe.driven = (controller, probe)
    for node in probe.driven:
        node.get_clock().set_ros_time_override(RosTime(nanoseconds=ns))


def advance_graph_time(controller, probe, seconds):
    """Move the time of both nodes forward by ``seconds``."""
    now = controller.get_clock().now().nanoseconds
    set_graph_time(controller, probe, now + round(seconds * 1e9))


def next_stamp(probe):
    """Return the stamp of the next state: one control period on, where the test drives time."""
    if probe.driven:
        advance_graph_time(*probe.driven, 0.001)
    return probe.get_clock().now().to_msg()


@pytest.fixture
def controller_graph():
    """
    Yield (executor, controller, probe): the controller reads /probe/* (remapped).

    Both run on a ROS time the test sets (use_sim_time and an override), so
    a state's age is what the test makes it, however long the host takes to
    deliver it: staleness and the watchdog never depend on wall-clock time.
    """
    with ros_context(domain_id(10)) as context:
        args = ['--ros-args', '-r', 'joint_states:=/probe/joint_states',
                '-r', 'odom:=/probe/odom', '-r', 'wrench:=/probe/wrench',
                '-r', 'imu:=/probe/imu']
        sim_time = [Parameter('use_sim_time', value=True)]
        controller = ControllerNode(context=context, cli_args=args,
                                    parameter_overrides=sim_time)
        probe = Probe(context, parameter_overrides=sim_time)
        set_graph_time(controller, probe, GRAPH_START_NS)
        with executor_with(context, controller, probe) as executor:
            assert spin_until(executor, connected(probe.js_pub, probe.odom_pub,
                                                  probe.wrench_pub)), 'no discovery'
            assert spin_until(executor, lambda: controller._cmd_pub.get_subscription_count())
            yield executor, controller, probe


def send_and_wait(executor, probe, r, timeout=30.0, **kwargs):
    """Publish one state set (stamped now); return the command that answers it."""
    n = len(probe.commands)
    if 'stamp' not in kwargs:
        kwargs['stamp'] = next_stamp(probe)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        probe.publish_state(r, **kwargs)   # again (same stamp) until discovery is done
        if spin_until(executor, lambda: len(probe.commands) > n, 0.1):
            return probe.commands[n]
    raise AssertionError(f'no command in {timeout} s')


def test_synchronizer_pairs_exact_stamps_only():
    """Three topics pair on the same stamp; older incomplete stamps are dropped."""
    sync = StampSynchronizer(3, depth=3)
    assert sync.add(0, 10, 'a') is None
    assert sync.add(1, 11, 'b') is None
    assert sync.add(1, 10, 'c') is None
    assert sync.add(2, 10, 'd') == ['a', 'c', 'd']
    assert sync.add(0, 11, 'e') is None
    assert sync.add(2, 11, 'f') == ['e', 'b', 'f']
    for k in range(5):
        sync.add(0, 100 + k, k)
    assert sync.dropped == 2


def test_synchronizer_lets_unpaired_stamps_go_first():
    """Stamps that never pair (far ahead) give way to new ones: a later set still pairs."""
    sync = StampSynchronizer(2, depth=3)
    for k in range(3):
        assert sync.add(0, 10 ** 15 + k, 'junk') is None
    assert sync.add(0, 5, 'a') is None          # the longest-waiting junk stamp goes
    assert sync.add(1, 5, 'b') == ['a', 'b']
    assert sync.dropped == 1


def test_controller_answers_remapped_state_and_publishes_state_topic(controller_graph,
                                                                     readings):
    """A good paired state on remapped topics gives finite, non-zero efforts and ~/state."""
    executor, controller, probe = controller_graph
    states = []
    probe.create_subscription(Float64MultiArray, '/controller/state',
                              lambda m: states.append(m), 10)
    spin_until(executor, lambda: controller._state_pub.get_subscription_count() > 0)
    tau = send_and_wait(executor, probe, readings)
    assert len(tau) == 5 and all(math.isfinite(v) for v in tau)
    assert any(v != 0.0 for v in tau)
    assert controller.cycles == 1
    assert spin_until(executor, lambda: states, 2.0)
    msg = states[-1]
    assert msg.layout.dim[0].label.split(',') == list(STATE_FIELDS)
    assert len(msg.data) == len(STATE_FIELDS)
    row = dict(zip(STATE_FIELDS, msg.data))
    assert row['lambda_d'] == controller.reference.force
    assert row['tau_l'] == tau[0]


def test_controller_state_timeout_zeroes_efforts_and_recovers(controller_graph, readings):
    """No state for state_timeout: zero efforts, STALE diagnostics; good data recovers."""
    executor, controller, probe = controller_graph
    tau = send_and_wait(executor, probe, readings)
    assert any(v != 0.0 for v in tau)
    n = len(probe.commands)
    spin_for(executor, 0.05)
    assert controller.status == (DiagnosticStatus.OK, 'ok')      # the clock stands still
    advance_graph_time(controller, probe, 2.0 * controller.state_timeout)
    assert spin_until(executor, lambda: controller.status[0] == DiagnosticStatus.STALE, 10.0)
    assert spin_until(executor, lambda: len(probe.commands) > n, 10.0)
    assert probe.commands[-1] == [0.0] * 5
    assert spin_until(executor, lambda: any(
        d[0] == DiagnosticStatus.STALE and 'zero efforts' in d[1] for d in probe.diagnostics))
    assert controller.refused['timeout'] == 1
    tau = send_and_wait(executor, probe, readings)
    assert any(v != 0.0 for v in tau)
    assert controller.status == (DiagnosticStatus.OK, 'ok')


def test_controller_refuses_a_stale_stamp(controller_graph, readings):
    """A set stamped older than state_timeout gives zero efforts and says why."""
    executor, controller, probe = controller_graph
    old = controller.get_clock().now() - rclpy_duration(0.5)
    assert send_and_wait(executor, probe, readings, stamp=old.to_msg()) == [0.0] * 5
    assert controller.refused['stale'] == 1
    assert 'stale' in controller.status[1]


def rclpy_duration(seconds):
    """Return an rclpy Duration of ``seconds``."""
    from rclpy.duration import Duration
    return Duration(nanoseconds=int(seconds * 1e9))


@pytest.mark.parametrize('kind, kwargs, words', [
    ('wrong_frame', {'frame': 'tool0'}, "frame 'tool0'"),
    ('wrong_frame', {'odom_frames': ('odom', 'odom')}, "odometry of 'odom' in 'odom'"),
    ('missing_joint', {'names': ('wheel_left_joint', 'wheel_right_joint', 'arm_joint_1',
                                 'arm_joint_2', 'elbow')}, 'arm_joint_3'),
    ('non_finite', {'positions': (0.0, 0.0, float('nan'), 1.0, 0.1)}, 'non-finite'),
])
def test_controller_refuses_bad_state_and_recovers(controller_graph, readings, kind, kwargs,
                                                   words):
    """Wrong wrench or odometry frame, a joint missing by name, NaN: zeros, counted, diagnosed."""
    executor, controller, probe = controller_graph
    assert send_and_wait(executor, probe, readings, **kwargs) == [0.0] * 5
    assert controller.refused[kind] == 1
    level, message = controller.status
    assert level == DiagnosticStatus.ERROR and words in message, message
    assert spin_until(executor, lambda: any(words in d[1] for d in probe.diagnostics))
    assert controller.cycles == 0                    # the law never saw it
    tau = send_and_wait(executor, probe, readings)
    assert any(v != 0.0 for v in tau) and controller.cycles == 1


def test_controller_matches_joints_by_name(controller_graph, readings):
    """Joint states in another order (same stamp, same values) give the same efforts."""
    executor, controller, probe = controller_graph
    stamp = controller.get_clock().now().to_msg()
    tau = send_and_wait(executor, probe, readings, stamp=stamp)
    controller.law.reset()
    controller._last_ns = None
    order = [4, 2, 0, 3, 1]
    tau2 = send_and_wait(executor, probe, readings, stamp=stamp, order=order)
    assert tau2 == tau


@pytest.fixture
def realtime_sim():
    """Yield (executor, sim, probe) with the sim in realtime mode, command_timeout 0.05."""
    with ros_context(domain_id(11)) as context:
        sim = SimNode(context=context, parameter_overrides=[
            Parameter('mode', value='realtime'), Parameter('command_timeout', value=0.05)])
        probe = Node('cmd_probe', context=context)
        pub = probe.create_publisher(Float64MultiArray, '/sim/effort_commands', 1)
        efforts = []
        probe.create_subscription(JointState, '/sim/joint_states',
                                  lambda m: efforts.append((m.header.stamp, list(m.effort))),
                                  1)
        probe.pub, probe.efforts = pub, efforts
        with executor_with(context, sim, probe) as executor:
            assert spin_until(executor, lambda: pub.get_subscription_count() > 0)
            yield executor, sim, probe


def test_sim_command_timeout_zeroes_efforts(realtime_sim):
    """A command is held for command_timeout (sim s), then the efforts are zero."""
    executor, sim, probe = realtime_sim
    cmd = [1.0, 1.0, 2.0, 3.0, 4.0]
    probe.pub.publish(Float64MultiArray(data=cmd))
    assert spin_until(executor, lambda: sim._held_at is not None, 2.0)
    t_cmd = sim._held_at
    assert spin_until(executor, lambda: probe.efforts and probe.efforts[-1][1] == cmd, 2.0)
    assert spin_until(executor, lambda: sim.counters['command_timeouts'] == 1, 3.0)
    t_zero = sim.world.t
    assert t_zero - t_cmd == pytest.approx(0.05, abs=0.005)
    assert spin_until(executor, lambda: probe.efforts[-1][1] == [0.0] * 5, 2.0)


def test_sim_refuses_bad_commands_and_holds_the_last_valid(realtime_sim):
    """A NaN or the wrong length: refused, counted; the last valid command is kept."""
    executor, sim, probe = realtime_sim
    (res,) = set_parameters(executor, probe, '/sim', {'command_timeout': 0.0})
    assert res.successful and sim.command_timeout == 0.0
    cmd = [0.5, 0.5, 0.0, 0.0, 1.0]
    probe.pub.publish(Float64MultiArray(data=cmd))
    assert spin_until(executor, lambda: sim.counters['commands'] == 1, 2.0)
    probe.pub.publish(Float64MultiArray(data=[0.0, float('nan'), 0.0, 0.0, 0.0]))
    assert spin_until(executor, lambda: sim.counters['refused_non_finite'] == 1, 2.0)
    probe.pub.publish(Float64MultiArray(data=[1.0, 2.0]))
    assert spin_until(executor, lambda: sim.counters['refused_length'] == 1, 2.0)
    assert spin_until(executor, lambda: probe.efforts and probe.efforts[-1][1] == cmd, 2.0)
    assert sim.counters['commands'] == 1
    spin_for(executor, 0.1)                      # held with command_timeout 0
    assert probe.efforts[-1][1] == cmd


def test_sim_joints_parameter_orders_the_command():
    """The values of a command go to the joints named by the joints parameter, in order."""
    with ros_context(domain_id(12)) as context:
        order = ['arm_joint_3', 'arm_joint_2', 'arm_joint_1', 'wheel_right_joint',
                 'wheel_left_joint']
        sim = SimNode(context=context, parameter_overrides=[
            Parameter('mode', value='realtime'), Parameter('joints', value=order)])
        try:
            assert sim._parse([5.0, 4.0, 3.0, 2.0, 1.0]) == [1.0, 2.0, 3.0, 4.0, 5.0]
        finally:
            sim.destroy_node()


def test_sim_and_controller_in_one_process_lockstep_and_reset(readings):
    """Both nodes in one executor: lockstep steps once per command; reset restarts t."""
    with ros_context(domain_id(13)) as context:
        sim = SimNode(context=context, parameter_overrides=[WAIT_FOR_EVERY_COMMAND])
        controller = ControllerNode(context=context, cli_args=SIM_REMAPS, parameter_overrides=[
            Parameter('use_sim_time', value=True)])
        client = Node('reset_client', context=context)
        with executor_with(context, sim, controller, client) as executor:
            assert spin_until(executor, lambda: sim.world.t >= 0.1 - 1e-9, 20.0)
            spin_for(executor, 0.01)
            c = sim.counters
            assert c['lockstep_timeouts'] == 0 and c['refused_non_finite'] == 0
            assert abs(c['steps'] - controller.cycles) <= 1
            assert c['steps'] == round(sim.world.t / sim.dt)
            assert controller.status == (DiagnosticStatus.OK, 'ok')
            assert controller.get_clock().now().nanoseconds > 0       # use_sim_time
            res = call(executor, client.create_client(Trigger, '/sim/reset'),
                       Trigger.Request())
            assert res.success
            t_before = controller.cycles
            assert spin_until(executor, lambda: controller.cycles > t_before + 5, 10.0)
            assert sim.world.t < 0.1
            assert controller._last_ns < 100_000_000   # the law restarted with the world


def test_sim_in_its_own_process_serves_a_controller():
    """The simulator in a child process (python -m); the controller here drives it."""
    domain = domain_id(14)
    proc = subprocess.Popen(
        [sys.executable, '-m', 'mobman_ros.sim_node', '--ros-args', '-p',
         'lockstep_timeout:=5.0'], env=ros_env(domain), stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    try:
        with ros_context(domain) as context:
            controller = ControllerNode(context=context, cli_args=SIM_REMAPS,
                                        parameter_overrides=[
                                            Parameter('use_sim_time', value=True)])
            with executor_with(context, controller) as executor:
                assert spin_until(executor, lambda: controller.cycles >= 50, 30.0), \
                    'the simulator process did not answer'
                assert controller.status[0] == DiagnosticStatus.OK
                assert controller.refused['stale'] == 0
    finally:
        proc.terminate()
        try:
            out, _ = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
    assert 'sim ready: lockstep' in out, out


def test_controller_with_the_sim_in_realtime_mode():
    """Realtime: the sim steps on its wall timer, the controller keeps it in contact."""
    with ros_context(domain_id(15)) as context:
        sim = SimNode(context=context, parameter_overrides=[
            Parameter('mode', value='realtime')])
        controller = ControllerNode(context=context, cli_args=SIM_REMAPS, parameter_overrides=[
            Parameter('use_sim_time', value=True)])
        with executor_with(context, sim, controller) as executor:
            assert spin_until(executor, lambda: sim.world.t >= 0.3, 20.0)
            assert controller.cycles > 50
            assert controller.status[0] == DiagnosticStatus.OK, controller.status
            assert sim.counters['commands'] > 50
            assert sim.world.ground_truth().in_contact


def bits(values):
    """Return the IEEE bits of floats: NaN, -0.0 and all compare exactly."""
    return struct.pack(f'<{len(values)}d', *values)


def test_a_big_endian_state_still_reaches_the_controller(controller_graph, readings):
    """Bytes the decoders refuse go to rclpy's deserialiser: same cycle, same efforts."""
    executor, controller, probe = controller_graph
    assert controller.wire.raw
    stamp = controller.get_clock().now().to_msg()
    tau = send_and_wait(executor, probe, readings, stamp=stamp)
    controller.law.reset()
    controller._last_ns = None
    n = len(probe.commands)
    js, odom, wrench = probe.messages(readings, stamp)
    seen = []
    original = controller._read_odom

    def refuse(data):
        seen.append(data)
        raise CdrError('as if big-endian')

    controller._read_odom = wire._cdr_reader(Odometry, wire._odometry_values, refuse)
    try:
        controller._on_joint_states(serialize_message(js))
        controller._on_odom(serialize_message(odom))
        controller._on_wrench(serialize_message(wrench))
        controller._on_imu(serialize_message(probe.imu_message(readings, stamp)))
    finally:
        controller._read_odom = original
    assert seen and spin_until(executor, lambda: len(probe.commands) > n, 2.0)
    assert probe.commands[n] == tau


# -- fewer messages per step: batches and /clock ------------------------------------------
def test_state_batch_sends_every_cycle_in_batches(readings):
    """state_batch 3: one ~/state message per 3 cycles, layout [cycles, fields], no row lost."""
    with ros_context(domain_id(16)) as context:
        args = ['--ros-args', '-r', 'joint_states:=/probe/joint_states',
                '-r', 'odom:=/probe/odom', '-r', 'wrench:=/probe/wrench',
                '-r', 'imu:=/probe/imu']
        sim_time = Parameter('use_sim_time', value=True)
        controller = ControllerNode(context=context, cli_args=args, parameter_overrides=[
            Parameter('state_batch', value=3), sim_time])
        probe = Probe(context, parameter_overrides=[sim_time])
        set_graph_time(controller, probe, GRAPH_START_NS)
        states = []
        probe.create_subscription(Float64MultiArray, '/controller/state', states.append, 10)
        with executor_with(context, controller, probe) as executor:
            assert spin_until(executor, connected(probe.js_pub, probe.odom_pub,
                                                  probe.wrench_pub, controller._state_pub))
            assert spin_until(executor, lambda: controller._cmd_pub.get_subscription_count())
            stamps = []
            for _ in range(7):
                stamp = next_stamp(probe)
                stamps.append(stamp.sec * 1_000_000_000 + stamp.nanosec)
                send_and_wait(executor, probe, readings, stamp=stamp)
            assert spin_until(executor, lambda: len(states) >= 2, 10.0)
            spin_for(executor, 0.1)
    assert controller.cycles == 7 and len(states) == 2      # the 7th row waits
    n = len(STATE_FIELDS)
    for msg in states:
        dims = [(d.label, d.size, d.stride) for d in msg.layout.dim]
        assert dims == [('cycles', 3, 3 * n), (','.join(STATE_FIELDS), n, n)]
    rows = [row for msg in states for row in rows_of(msg)]
    assert [r[0] for r in rows] == [ns / 1e9 for ns in stamps[:6]]     # t of each cycle
    assert all(len(r) == n for r in rows)


def test_lockstep_with_a_thin_clock_and_batched_truth_loses_no_step():
    """clock_period 5 ms, ground_truth_batch 7: every step's truth, /clock 5 ms apart."""
    with ros_context(domain_id(17)) as context:
        sim = SimNode(context=context, parameter_overrides=[
            WAIT_FOR_EVERY_COMMAND, Parameter('publish_ground_truth', value=True),
            Parameter('ground_truth_batch', value=7), Parameter('clock_period', value=0.005)])
        controller = ControllerNode(context=context, cli_args=SIM_REMAPS, parameter_overrides=[
            Parameter('use_sim_time', value=True)])
        rec = Node('truth_recorder', context=context)
        truth, clock = [], []
        rec.create_subscription(Float64MultiArray, '/sim/ground_truth', truth.append, 1000)
        rec.create_subscription(ClockMsg, '/clock', lambda m: clock.append(
            m.clock.sec * 1_000_000_000 + m.clock.nanosec), 1000)
        with executor_with(context, sim, controller, rec) as executor:
            assert spin_until(executor, lambda: sim.world.t >= 0.1 - 1e-9, 20.0)
            spin_for(executor, 0.05)
            steps = sim.counters['steps']
            assert sim.counters['lockstep_timeouts'] == 0
            assert controller.status == (DiagnosticStatus.OK, 'ok')
            assert sum(controller.refused.values()) == 0
    rows = [row for msg in truth for row in rows_of(msg)]
    assert all(len(msg.data) == 7 * 5 for msg in truth)
    dt_ns = round(sim.dt * 1e9)
    assert [round(r[0] * 1e9) for r in rows] == [k * dt_ns for k in range(len(rows))]
    assert len(rows) > steps - 7
    assert clock and clock[0] == 0
    assert all(b - a == 5 * dt_ns for a, b in zip(clock, clock[1:])), clock[:10]


def states_of_a_lockstep_run(domain, steps, wire_format):
    """Return the ~/state rows of ``steps`` lockstep steps in one wire format."""
    with ros_context(domain) as context:
        fmt = Parameter('wire_format', value=wire_format)
        sim = SimNode(context=context, parameter_overrides=[fmt, WAIT_FOR_EVERY_COMMAND])
        controller = ControllerNode(context=context, cli_args=SIM_REMAPS, parameter_overrides=[
            Parameter('use_sim_time', value=True), Parameter('state_batch', value=10), fmt])
        assert sim.wire.format == controller.wire.format == wire_format
        rec = Node('state_recorder', context=context)
        states = []
        rec.create_subscription(Float64MultiArray, '/controller/state', states.append, 1000)
        with executor_with(context, sim, controller, rec) as executor:
            assert spin_until(executor, lambda: sum(len(rows_of(m)) for m in states) >= steps,
                              30.0)
    return [list(row) for msg in states for row in rows_of(msg)][:steps]


def test_the_message_object_path_gives_the_same_run():
    """With the codec off (another middleware), the lockstep run is the same, bit for bit."""
    with_cdr = states_of_a_lockstep_run(domain_id(18), 100, 'cdr')
    without = states_of_a_lockstep_run(domain_id(18), 100, 'messages')
    assert len(with_cdr) == len(without) == 100
    assert bits([v for row in with_cdr for v in row]) == bits([v for r in without for v in r])


# -- the parameters the nodes add: descriptors, docs and YAML -----------------------------
NODE_PARAMETERS = {
    'controller': ('robot.wheel_radius', 'desired.radius', 'control_period', 'joints',
                   'sensor_frame', 'odom_frame', 'base_frame',
                   'state_timeout', 'publish_state', 'state_batch'),
    'sim': ('scenario', 'mode', 'command_timeout', 'lockstep_timeout', 'joints',
            'odom_frame', 'base_frame', 'sensor_frame', 'publish_ground_truth',
            'clock_period', 'ground_truth_batch', 'faults'),
}


def test_node_parameters_are_described_ranged_and_documented(tmp_path):
    """Each has a description, numbers a range, a row in docs/ros.md; YAML sets them."""
    docs = open(package_file('docs', 'ros.md'), encoding='utf-8').read()
    params = tmp_path / 'params.yaml'
    params.write_text('controller:\n  ros__parameters:\n    state_batch: 25\n'
                      'sim:\n  ros__parameters:\n    clock_period: 0.02\n'
                      '    ground_truth_batch: 4\n')
    with ros_context(domain_id(19)) as context:
        args = ['--ros-args', '--params-file', str(params)]
        nodes = {'controller': ControllerNode(context=context, cli_args=args),
                 'sim': SimNode(context=context, cli_args=args)}
        try:
            for name, node in nodes.items():
                for p in NODE_PARAMETERS[name]:
                    d = node.describe_parameter(p)
                    assert d.description, p
                    value = node.get_parameter(p).value
                    if isinstance(value, float):
                        assert d.floating_point_range, p
                    elif isinstance(value, int) and not isinstance(value, bool):
                        assert d.integer_range, p
                    assert f'`{p}`' in docs, f'{p} is not in docs/ros.md'
            assert nodes['controller'].state_batch == 25
            assert nodes['sim'].truth_batch == 4
            assert nodes['sim']._clock_period_ns == 20_000_000
        finally:
            for node in nodes.values():
                node.destroy_node()


def tare(controller, service='tare'):
    """Call the tare service (or clear_tare) as a client would; return the response."""
    from std_srvs.srv import Trigger
    handler = controller._on_tare if service == 'tare' else controller._on_clear_tare
    return handler(Trigger.Request(), Trigger.Response())


def test_tare_removes_a_sensor_offset_and_refuses_when_unsafe(controller_graph, readings):
    """
    ~/tare at rest, off the surface: the offset goes, a real force still reads.

    Refused with the reason (and the offset kept) before any state, while the
    robot moves, or when the reading is farther from the tool's weight than
    tare_max_offset (it may be a contact); ~/clear_tare forgets the offset.
    """
    from mobman_control.measurement import sensor_reading_at_rest
    executor, controller, probe = controller_graph
    services = dict(controller.get_service_names_and_types())
    assert '/controller/tare' in services and '/controller/clear_tare' in services
    refused = tare(controller)
    assert not refused.success and 'no state' in refused.message
    q = [readings.base_pose[0], readings.base_pose[1], 0.0, *readings.joint_positions[2:]]
    q[2] = 2.0 * math.atan2(readings.base_pose[5], readings.base_pose[6]) - 0.5 * math.pi
    bias = (0.4, -0.3, 2.0)                             # 2.08 N: reads as a contact
    at_rest = sensor_reading_at_rest(q, controller.tool_mass).tolist()

    def reading(extra=(0.0, 0.0, 0.0), moving=False):
        fields = {**readings.__dict__, 'wrench_force': tuple(
            a + b + c for a, b, c in zip(at_rest, bias, extra))}
        if not moving:
            fields['base_twist'] = (0.0,) * 6
            fields['joint_velocities'] = (0.0,) * 5
        return readings.__class__(**fields)

    send_and_wait(executor, probe, reading(moving=True))
    refused = tare(controller)
    assert not refused.success and 'moves' in refused.message, refused.message
    send_and_wait(executor, probe, reading())
    assert controller.law.telemetry.force > 1.9        # the bias reads as contact
    refused = tare(controller)                           # 2.08 N > tare_max_offset 1.0 N
    assert not refused.success and 'may be in contact' in refused.message, refused.message
    assert controller.force_offset is None
    (res,) = set_parameters(executor, probe, '/controller', {'tare_max_offset': 3.0})
    assert res.successful, res.reason
    done = tare(controller)
    assert done.success, done.message
    assert all(abs(o - b) < 1e-9 for o, b in zip(controller.force_offset, bias))
    send_and_wait(executor, probe, reading())
    assert controller.law.telemetry.force < 1e-9       # offset gone: no contact
    send_and_wait(executor, probe, reading(extra=(0.0, 0.0, 5.0)))
    assert abs(controller.law.telemetry.force - 5.0) < 1e-6   # a real force still reads
    cleared = tare(controller, 'clear_tare')
    assert cleared.success and controller.force_offset is None
    send_and_wait(executor, probe, reading())
    assert controller.law.telemetry.force > 1.9        # the raw reading again


def test_lambda_d_changes_live_at_its_ramp(controller_graph, readings):
    """ros2 param set desired.force: lambda_d moves there at desired.force_ramp, per cycle."""
    executor, controller, probe = controller_graph
    send_and_wait(executor, probe, readings)
    assert controller.law.reference.force == 10.0
    (res,) = set_parameters(executor, probe, '/controller', {'desired.force_ramp': 1000.0})
    assert res.successful, res.reason
    (res,) = set_parameters(executor, probe, '/controller', {'desired.force': 14.0})
    assert res.successful, res.reason
    seen = []
    for _ in range(6):                    # 1 ms a cycle: +1 N each, 4 N in 4 cycles
        send_and_wait(executor, probe, readings)
        seen.append(controller.law.reference.force)
    assert seen[:4] == pytest.approx([11.0, 12.0, 13.0, 14.0]) and seen[4:] == [14.0, 14.0]
    (res,) = set_parameters(executor, probe, '/controller', {'desired.force': -1.0})
    assert not res.successful                          # out of range: refused, kept
    assert controller.law.reference.force == 14.0


def test_an_infeasible_task_is_not_driven_and_says_why(readings):
    """lambda_d 40 N needs more of the stroke than its 30 N limit: zero efforts, ERROR, reason."""
    with ros_context(domain_id(11)) as context:
        args = ['--ros-args', '-r', 'joint_states:=/probe/joint_states',
                '-r', 'odom:=/probe/odom', '-r', 'wrench:=/probe/wrench',
                '-r', 'imu:=/probe/imu']
        params = [Parameter('use_sim_time', value=True), Parameter('desired.force', value=40.0)]
        controller = ControllerNode(context=context, cli_args=args, parameter_overrides=params)
        probe = Probe(context, parameter_overrides=params[:1])
        set_graph_time(controller, probe, GRAPH_START_NS)
        assert controller._infeasible and controller._infeasible[0].startswith('force:')
        with executor_with(context, controller, probe) as executor:
            assert spin_until(executor, connected(probe.js_pub, probe.odom_pub,
                                                  probe.wrench_pub)), 'no discovery'
            assert spin_until(executor, lambda: controller._cmd_pub.get_subscription_count())
            tau = send_and_wait(executor, probe, readings)
            assert tau == [0.0] * 5
            assert controller.refused['infeasible'] == 1 and controller.cycles == 0
            level, message = controller.status
            assert level == DiagnosticStatus.ERROR
            assert 'task infeasible' in message and '30 N' in message
    # The same task with the check off is driven.
    with ros_context(domain_id(11)) as context:
        params = [Parameter('desired.force', value=40.0), Parameter('plant.check', value=False)]
        controller = ControllerNode(context=context, parameter_overrides=params)
        assert controller._infeasible == []
        controller.destroy_node()
