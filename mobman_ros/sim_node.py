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
The simulator node: the PyBullet World behind ROS 2 topics.

Publishes ``/clock`` (sim time), ``~/joint_states``, ``~/odom`` and
``~/wrench`` stamped with sim time, from ``mobman_sim.sensors.read_sensors``
(the numbers the in-process runner gives the law). Subscribes
``~/effort_commands`` (std_msgs/Float64MultiArray, one effort per joint in
the order of the ``joints`` parameter). ``~/reset`` (std_srvs/Trigger) puts
the world back to its initial state.

Modes (parameter ``mode``):

* ``lockstep``: publish the state of step k, wait for one command, apply it,
  step once, publish step k+1. Nothing runs until a controller is
  connected, so the run is deterministic. If no command comes within
  ``lockstep_timeout`` (wall s), the world steps with the held (or zero)
  efforts and the timeout is counted.
* ``realtime``: step on a wall-clock timer at the scenario's dt with the
  latest command. A step for which no valid command came since the step
  before runs on the held one (or on zero efforts): such steps are counted
  (``held_command_steps``), their share of the last ``held_command_window``
  sim seconds is in ``/diagnostics`` (``held_command_share``), and the status
  is WARN above ``held_command_warn_share``. Lockstep counts them too (a
  lockstep timeout, a lost state).

A command with a non-finite value or the wrong length is refused (counted,
throttled log); one beyond the world's effort limits is clipped to them
(counted as ``commands_clipped``). The last valid one is held for at most
``command_timeout`` (sim s; 0 holds it forever), then the efforts are zero.

Fault injection (parameter ``faults``, a YAML mapping of
``mobman_sim.sensor_faults.Faults``): each step the state messages carry what
a ``FaultInjector`` makes of the true readings, the bump pushes the tool.
A lost step (or one whose delayed state has not come out yet) publishes
only ``/clock`` (and the ground truth); lockstep then steps at once with the
held command (``faulted_steps``). A delayed state carries its own, older
stamp; the command that answers it is the answer of the step in which it
was published, as in the in-process runner.

A bag (parameter ``bag``, a new folder): the node records every topic of
the graph into a rosbag2 MCAP bag from its own process
(:class:`mobman_ros.bag_recorder.BagRecorder` on this node). Its own
messages reach the bag's subscriptions without a transport, the
controller's with the same delivery that brings the effort commands, and
what came is taken right after each published state, while the controller
computes its answer: a recorder process of its own would have to be woken
for nearly every message (docs/outputs.md, what recording costs). The bag
is closed, with what the writers' sequence numbers say was lost, when the
node is destroyed.

The messages are written and read in the format of the ``wire_format``
parameter (``mobman_ros.wire``: serialised CDR written in place, or message
objects). ``clock_period`` thins out ``/clock`` and
``ground_truth_batch`` sends several steps of ground truth per message.

For a viewer: ``/robot_description`` (std_msgs/String, transient local) is
the URDF the world is built from, and ``~/markers``
(visualization_msgs/MarkerArray, ``mobman_ros.markers.SimMarkers``) draws
the robot at its simulated pose, the tip, the measured contact force, the
travelled path and the surface, every ``1 / marker_rate`` s of sim time
(docs/visuals.md).
"""

import math
import os
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import WrenchStamped
from mobman_control.params import ConfigError
from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import load_scenario
from mobman_sim.sensor_faults import FaultError
from mobman_sim.sensor_faults import FaultInjector
from mobman_sim.sensor_faults import parse_faults
from mobman_sim.sensors import read_sensors
from mobman_sim.share import package_file
from mobman_sim.visuals import BodyPoses
from mobman_sim.visuals import contact_force
from mobman_sim.visuals import ring_radii
from mobman_sim.world import EFFORT_JOINTS
from mobman_sim.world import World
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .interface import LOOP_HISTORY
from .interface import split_stamp
from .interface import TRUTH_FIELDS
from .interface import truth_layout
from .markers import ring_vertices
from .markers import SimMarkers
from .parameters import declare_node_parameters
from .runtime import run_node
from .wire import Wire
from .wire import WireError
from .wiring import CONTROLLER_REMAPS
from .wiring import topics_text
from .wiring import WiringHint

#: Wall seconds between two scans of the graph by the simulator's bag.
BAG_SCAN_PERIOD = 0.5
#: The bag takes its per-step topics after each state it publishes, all of them
#: after every this many (10 ms of the paper's sim time).
BAG_ALL_EVERY = 10


class HeldSteps:
    """A sliding window of the last ``size`` steps: which ran on a held command."""

    def __init__(self, size):
        """Start empty; the share counts the steps taken so far until ``size`` are."""
        self._ring = bytearray(size)
        self._next = 0
        self._held = 0
        self.count = 0              # steps in the window (at most size)

    def add(self, held):
        """Add one step (``held`` True when it ran on a held command)."""
        ring, i = self._ring, self._next
        new = 1 if held else 0
        self._held += new - ring[i]
        ring[i] = new
        self._next = i + 1 if i + 1 < len(ring) else 0
        if self.count < len(ring):
            self.count += 1

    @property
    def share(self):
        """Return the share of the window's steps that ran on a held command (0 if none)."""
        return self._held / self.count if self.count else 0.0


class SimNode(Node):
    """Steps a World and publishes what its sensors read."""

    def __init__(self, **kwargs):
        """Declare parameters, build the World and the topics, start the chosen mode."""
        super().__init__('sim', **kwargs)
        try:
            values = declare_node_parameters(self, 'sim')
            self.faults = parse_faults(values['faults'])
        except (ConfigError, FaultError) as exc:
            raise ValueError(str(exc)) from None
        self.mode = values['mode']
        joints = values['joints']
        if sorted(joints) != sorted(EFFORT_JOINTS):
            raise ValueError(f'joints: expected an order of {", ".join(EFFORT_JOINTS)}, '
                             f'got {list(joints)}')
        self.joints = joints
        self._inject = None if self.faults is None else FaultInjector(self.faults)
        # world effort j is command value _from_command[j]
        self._from_command = [joints.index(n) for n in EFFORT_JOINTS]
        self.scenario_path = values['scenario'] or package_file(
            'config', 'scenarios', 'paper.yaml')
        self.scenario = load_scenario(self.scenario_path)
        self.world = World(self.scenario)
        self.dt = self.world.dt
        self.command_timeout = values['command_timeout']
        self.lockstep_timeout = values['lockstep_timeout']
        self._clock_period_ns = round(values['clock_period'] * 1e9)
        self.truth_batch = values['ground_truth_batch']
        self.held_warn_share = values['held_command_warn_share']
        self._held_steps = HeldSteps(max(1, round(values['held_command_window'] / self.dt)))
        self.add_on_set_parameters_callback(self._on_set)
        self.robot_description = generate_urdf(self.scenario.robot)

        # One wire format for every message (serialised CDR or message objects).
        self.wire = Wire(values['wire_format'])
        # Reliable with a history of LOOP_HISTORY: the controller reads best effort with
        # a queue of one (the loop is unchanged), and a reliable reader starved for a
        # moment (a bag recorder on a busy machine) can still take every step.
        qos = QoSProfile(depth=LOOP_HISTORY, reliability=ReliabilityPolicy.RELIABLE)
        self._clock_pub = self.create_publisher(ClockMsg, '/clock', qos)
        self._js_pub = self.create_publisher(JointState, '~/joint_states', qos)
        self._odom_pub = self.create_publisher(Odometry, '~/odom', qos)
        self._wrench_pub = self.create_publisher(WrenchStamped, '~/wrench', qos)
        # The base's attitude, for a controller that takes the force in with it
        # (force_tilt); not waited for in lockstep: a level-base controller needs none.
        self._imu_pub = self.create_publisher(Imu, '~/imu', qos) if values['publish_imu'] \
            else None
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._truth_pub = None
        self._truth_rows = []             # ground truth not yet published, flat
        self._truth_writer = self.wire.rows_writer(truth_layout, len(TRUTH_FIELDS))
        if values['publish_ground_truth']:
            self._truth_pub = self.create_publisher(Float64MultiArray, '~/ground_truth', 1000)
        self._read_command = self.wire.reader(Float64MultiArray)
        self.create_subscription(Float64MultiArray, '~/effort_commands', self._on_command,
                                 qos, raw=self.wire.raw)
        self.create_service(Trigger, '~/reset', self._on_reset)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._description_pub = self.create_publisher(String, '/robot_description', latched)
        self._description_pub.publish(String(data=self.robot_description))
        self._start_markers(values['marker_rate'], values['odom_frame'])
        self._bag = None
        if values['bag']:
            self._bag = self._open_bag(values['bag'], values['bag_reliability'])

        self._clock_msg = ClockMsg()      # the sim time of the state being published
        self._clock_sent_ns = None        # the last /clock published
        self._js_names = None
        self._js_writer = None            # joint-state writer of self._js_names
        self._odom_writer = self.wire.odometry_writer(values['odom_frame'],
                                                      values['base_frame'])
        self._wrench_writer = self.wire.wrench_writer(values['sensor_frame'])
        self._imu_writer = self.wire.imu_writer(values['base_frame'])
        self._state_msgs = None           # (joint states, odom, wrench, imu or None)

        self.counters = {'steps': 0, 'commands': 0, 'refused_non_finite': 0,
                         'refused_length': 0, 'lockstep_timeouts': 0,
                         'command_timeouts': 0, 'commands_clipped': 0,
                         'held_command_steps': 0}
        if self._inject is not None:
            self.counters.update(faulted_steps=0, states_lost=0, states_delayed=0)
        self._injected_step = None        # faults: (world t, received) of the current step
        self._limits = [float(v) for v in self.world.effort_limits]     # world order
        self._reset_command()
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._waiting = False          # lockstep: state published, command awaited
        self._started = False
        self._published_at = 0.0
        self._republished_at = 0.0
        self._refuse_log_at = -math.inf
        self._hint = WiringHint(self.get_logger(), values['peer_hint_after'])
        self._publish_state()
        self._publish_markers()
        self.step_timer = None            # realtime: the wall-clock timer that steps
        if self.mode == 'lockstep':
            self.create_timer(0.02, self._lockstep_watch, clock=self._wall)
        else:
            self.step_timer = self.create_timer(self.dt, self._realtime_tick,
                                                clock=self._wall)
        self.create_timer(1.0, self._publish_diagnostics, clock=self._wall)
        self.get_logger().info(
            f'sim ready: {self.mode}, scenario {self.scenario_path}, dt {self.dt} s, '
            f'wire format {self.wire.format}')
        if self.faults is not None:
            self.get_logger().warning(f'fault injection: {self.faults}')

    # -- parameters ----------------------------------------------------------
    def _on_set(self, parameters):
        for p in parameters:
            if p.name == 'command_timeout':
                self.command_timeout = p.value
            elif p.name == 'lockstep_timeout':
                self.lockstep_timeout = p.value
            elif p.name == 'held_command_warn_share':
                self.held_warn_share = p.value
        return SetParametersResult(successful=True)

    # -- commands ------------------------------------------------------------
    def _reset_command(self):
        self._held = [0.0] * 5           # world order
        self._held_at = None             # sim time of the last valid command
        self._fresh = False              # realtime: a command came since the last step

    def _parse(self, data):
        """Return the efforts in world order, or None if the command is refused."""
        n = len(self.joints)
        if len(data) != n:
            self._refuse('refused_length', f'{len(data)} values, expected {n} '
                         f'({", ".join(self.joints)})')
            return None
        values = [float(v) for v in data]
        # A sum of finite floats is finite unless it overflows: only then look at each.
        if not math.isfinite(sum(values)) and not all(math.isfinite(v) for v in values):
            self._refuse('refused_non_finite', f'non-finite value in {values}')
            return None
        out = [values[k] for k in self._from_command]
        if any(abs(v) > lim for v, lim in zip(out, self._limits)):
            self.counters['commands_clipped'] += 1      # World.apply_efforts clips them
        return out

    def _refuse(self, counter, why):
        self.counters[counter] += 1
        now = time.monotonic()
        if now - self._refuse_log_at >= 1.0:
            self._refuse_log_at = now
            self.get_logger().warning(
                f'effort command refused: {why} (refused so far: non-finite '
                f'{self.counters["refused_non_finite"]}, length '
                f'{self.counters["refused_length"]})')

    def _on_command(self, data):
        try:
            values = self._read_command(data)
        except WireError as exc:
            self.get_logger().warning(f'effort command not readable: {exc}',
                                      throttle_duration_sec=1.0)
            return
        self._on_command_values(values)

    def _on_command_values(self, data):
        tau = self._parse(data)
        if tau is not None:
            self.counters['commands'] += 1
            self._held = tau
            self._held_at = self.world.t
            self._fresh = True
        if self.mode == 'lockstep' and self._waiting:
            self._advance()

    def _efforts(self):
        """Return the efforts for the next step: the held command, or zero if too old."""
        if self._held_at is None:
            return [0.0] * 5
        age = self.world.t - self._held_at
        if self.command_timeout > 0.0 and age > self.command_timeout + 1e-12:
            if any(v != 0.0 for v in self._held):
                self.counters['command_timeouts'] += 1
                self.get_logger().warning(
                    f'no valid effort command for {age:.3f} s (command_timeout '
                    f'{self.command_timeout} s): zero efforts')
                self._held = [0.0] * 5
            return self._held
        return self._held

    # -- stepping ------------------------------------------------------------
    def _advance(self):
        """Apply the efforts, step the world once and publish the new state."""
        self._step_once()
        self._waiting = False
        self._publish_state()

    def _step_once(self):
        self.world.set_efforts(self._efforts())      # apply_efforts without its array
        self.world.step()
        self.counters['steps'] += 1
        if not self._fresh:
            self.counters['held_command_steps'] += 1
        self._held_steps.add(not self._fresh)
        self._fresh = False
        self._marker_countdown -= 1
        if self._marker_countdown == 0:
            self._publish_markers()

    def _lockstep_watch(self):
        now = time.monotonic()
        if not self._started:
            connected = self._connected()
            self._hint.check(connected, self._wiring_text)
            if connected:
                self._started = True
                self.get_logger().info('controller connected: lockstep running')
                self._publish_state()
            return
        if not self._waiting:
            return
        if self.lockstep_timeout > 0.0 and now - self._published_at > self.lockstep_timeout:
            self.counters['lockstep_timeouts'] += 1
            self.get_logger().warning(
                f'lockstep: no command for {now - self._published_at:.3f} s: stepping '
                'with the held efforts', throttle_duration_sec=10.0)
            self._advance()
        elif now - self._republished_at > 0.1:
            # The state may have gone out before the controller matched: send it again
            # (same stamp; a controller answers each stamp once).
            self._republished_at = now
            self._send()

    def _connected(self):
        return (self._readers(self._js_pub) > 0 and self._readers(self._odom_pub) > 0
                and self._readers(self._wrench_pub) > 0
                and self.count_publishers(self._command_topic()) > 0
                and (self._truth_pub is None or self._readers(self._truth_pub) > 0))

    def _readers(self, pub):
        """Return the subscribers of pub's topic, this node's own bag left out."""
        if self._bag is None:
            return pub.get_subscription_count()
        own = self._bag.own_node()
        return sum(1 for s in self.get_subscriptions_info_by_topic(pub.topic_name)
                   if (s.node_name, s.node_namespace) != own)

    def _wiring_text(self):
        """Say which of the lockstep's topics have no controller on them."""
        subs = {p.topic_name: self._readers(p)
                for p in (self._js_pub, self._odom_pub, self._wrench_pub)}
        pubs = self.count_publishers(self._command_topic())
        text = (f'no controller after {self._hint.after:g} s: subscribers on '
                f'{topics_text(subs, "subscribers")}, publishers on {self._command_topic()}: '
                f'{pubs}')
        if self._truth_pub is not None:
            text += (f', subscribers on {self._truth_pub.topic_name}: '
                     f'{self._readers(self._truth_pub)}')
        return (text + '. Lockstep waits for all of them; start the controller remapped to '
                f'these topics ({CONTROLLER_REMAPS}, as the launch file does)')

    def _command_topic(self):
        return self.resolve_topic_name('~/effort_commands')

    def _realtime_tick(self):
        self._advance()

    # -- output --------------------------------------------------------------
    def _publish_state(self):
        """Fill the state messages from the sensors and publish them (if running)."""
        if self._inject is not None:
            self._publish_faulty_state()
            return
        r = read_sensors(self.world)
        self._set_clock(r.t)
        self._truth_sent = False
        self._fill(r, split_stamp(r.t))
        if self.mode == 'realtime' or self._started:
            self._send()
            self._waiting = self.mode == 'lockstep'

    def _received(self):
        """Return (true readings, what the injector makes of them), once per world step."""
        if self._injected_step is None or self._injected_step[0] != self.world.t:
            r = read_sensors(self.world)
            self.world.push_tool(self._inject.tool_push(r.t))
            lost = self._inject.lost
            received = self._inject(r)
            if self._inject.lost > lost:
                self.counters['states_lost'] += 1
            elif received is not None and received.t != r.t:
                self.counters['states_delayed'] += 1
            self._injected_step = (self.world.t, r, received)
        return self._injected_step[1:]

    def _publish_faulty_state(self):
        """
        Publish what the injector returns for this step.

        Lockstep steps at once, with the held command, through every step whose state
        is not published; a delayed state is published with its own stamp and waited
        for like any other.
        """
        running = self.mode == 'realtime' or self._started
        while True:
            r, received = self._received()
            self._set_clock(r.t)
            self._truth_sent = False
            if received is not None:
                self._fill(received, split_stamp(received.t))
                if running:
                    self._send()
                    self._waiting = self.mode == 'lockstep'
                return
            if not running:
                return
            self.counters['faulted_steps'] += 1
            self._send_clock()
            self._send_truth()
            if self.mode == 'realtime':
                return
            self._waiting = False
            self._step_once()

    def _set_clock(self, t):
        """Set the sim time of the state being published (the next /clock)."""
        clock = self._clock_msg.clock
        clock.sec, clock.nanosec = split_stamp(t)

    def _fill(self, r, stamp):
        """Write the state messages of readings ``r`` with ``stamp`` = (sec, nanosec)."""
        if r.joint_names != self._js_names:
            self._js_names = r.joint_names
            self._js_writer = self.wire.joint_state_writer(r.joint_names)
        sec, nanosec = stamp
        self._state_msgs = (
            self._js_writer.pack(sec, nanosec, r.joint_positions, r.joint_velocities,
                                 r.joint_efforts),
            self._odom_writer.pack(sec, nanosec, r.base_pose, r.base_twist),
            self._wrench_writer.pack(sec, nanosec, r.wrench_force, r.wrench_torque),
            None if self._imu_pub is None else
            self._imu_writer.pack(sec, nanosec, r.base_orientation))

    def _send(self):
        now = time.monotonic()
        if not self._waiting:
            self._published_at = now
        self._republished_at = now
        self._send_clock()
        js, odom, wrench, imu = self._state_msgs
        self._js_pub.publish(js)
        self._odom_pub.publish(odom)
        self._wrench_pub.publish(wrench)
        if imu is not None:
            self._imu_pub.publish(imu)
        self._send_truth()
        if self._bag is not None:       # while the controller computes its answer
            self._bag_sends += 1
            self._bag.take_pending(None if self._bag_sends % BAG_ALL_EVERY == 0
                                   else self._bag_busiest)

    def _open_bag(self, folder, reliability):
        """Return a BagRecorder of the graph into the new folder; ValueError naming bag."""
        from .bag_recorder import BagError
        from .bag_recorder import BagRecorder
        try:
            # the per-step topics only this node writes: best effort costs their
            # writers nothing, and nothing is dropped within one process
            steps = [p.topic_name for p in (self._clock_pub, self._js_pub, self._odom_pub,
                                            self._wrench_pub, self._imu_pub) if p is not None]
            own = steps + [p.topic_name for p in (self._truth_pub,
                                                  getattr(self, '_marker_pub', None))
                           if p is not None]
            bag = BagRecorder(self, os.path.abspath(folder), reliability=reliability,
                              custom_data={'recorded_by': 'mobman sim node',
                                           'scenario': self.scenario_path},
                              in_process=own)
        except BagError as exc:
            raise ValueError(f'bag: {exc}') from None
        bag.discover()
        # one message of each a step: taken after every state, the rest every BAG_ALL_EVERY
        self._bag_busiest = bag.taking(set(steps) | {self._command_topic()})
        self._bag_sends = 0
        # other topics, and what comes while no state is published (a controller's
        # last messages, a paused loop)
        self.create_timer(BAG_SCAN_PERIOD, self._scan_bag,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'recording to {folder} (MCAP, {reliability}; its own per-step '
                               'topics best effort, within this process)')
        return bag

    def _scan_bag(self):
        self._bag.discover()
        self._bag.take_pending()

    def _send_clock(self):
        """Publish /clock if clock_period has passed since the last one (or time went back)."""
        t = self._clock_msg.clock
        ns = t.sec * 1_000_000_000 + t.nanosec
        last = self._clock_sent_ns
        if last is None or ns < last or ns - last >= self._clock_period_ns:
            self._clock_sent_ns = ns
            self._clock_pub.publish(self._clock_msg)

    def _send_truth(self):
        """Add this step's ground truth; publish when ground_truth_batch steps are waiting."""
        if self._truth_pub is not None and not self._truth_sent:
            self._truth_sent = True
            # Only this node's step() and reset() move the world: the tilt of the
            # last read is the current one (read_contact_truth).
            normal_force, tilt = self.world.read_contact_truth()
            t = self._clock_msg.clock
            rows = self._truth_rows
            rows += (t.sec + t.nanosec * 1e-9, float(normal_force),
                     1.0 if normal_force > 0.0 else 0.0, float(tilt),
                     float(self.scenario.surface.alpha))
            if len(rows) >= self.truth_batch * len(TRUTH_FIELDS):
                self._flush_truth()

    def _flush_truth(self):
        """Publish the ground truth waiting (one message), if any."""
        rows = self._truth_rows
        if not rows or self._truth_pub is None:
            return
        self._truth_rows = []
        self._truth_pub.publish(self._truth_writer.pack(rows))

    def diagnostic_status(self):
        """Return the simulator's DiagnosticStatus: counters, held-command share, level."""
        c = self.counters
        bad = c['refused_non_finite'] + c['refused_length'] + c['lockstep_timeouts']
        share, window = self._held_steps.share, self._held_steps.count
        held = share > self.held_warn_share
        level = DiagnosticStatus.WARN if bad or held else DiagnosticStatus.OK
        if self.mode == 'lockstep' and not self._started:
            message = 'waiting for a controller'
        else:
            message = f'{self.mode}, t = {self.world.t:.3f} s'
        if held:
            message += (f', {share:.1%} of the last {window} steps on a held command '
                        f'(above held_command_warn_share {self.held_warn_share:g})')
        status = DiagnosticStatus(level=level, name=f'{self.get_name()}: simulator',
                                  message=message, hardware_id=self.get_fully_qualified_name())
        status.values = [KeyValue(key=k, value=str(v)) for k, v in c.items()] + [
            KeyValue(key='held_command_share', value=f'{share:.4f}'),
            KeyValue(key='held_command_window_steps', value=str(window))]
        return status

    def _publish_diagnostics(self):
        msg = DiagnosticArray(status=[self.diagnostic_status()])
        msg.header.stamp = self._clock_msg.clock
        self._diag_pub.publish(msg)

    def _start_markers(self, rate, frame):
        """Build ~/markers (every 1 / (rate dt) steps; never with rate 0)."""
        self._markers = None
        self._marker_every = 0
        self._marker_countdown = -1       # never 0: no markers
        if rate <= 0.0:
            return
        self._bodies = BodyPoses(self.world, self.robot_description)
        inner, outer = ring_radii(self.scenario.surface)
        surface = ring_vertices(self.world.surface.sim_height, inner, outer)
        self._markers = SimMarkers(self._bodies.shapes, frame, surface)
        self._marker_every = max(1, round(1.0 / (rate * self.dt)))
        # a history over as many steps as the loop's topics keep (LOOP_HISTORY), so that a
        # recorder held off that long still gets every frame (20 at 20 Hz and 1 kHz)
        depth = max(10, -(-LOOP_HISTORY // self._marker_every))
        self._marker_pub = self.create_publisher(
            MarkerArray, '~/markers',
            QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE))

    def _publish_markers(self):
        """Publish the MarkerArray of the world as it is now; count down to the next."""
        if self._markers is None:
            return
        self._marker_countdown = self._marker_every
        poses, tip, sensor_quat = self._bodies.read()
        _, row, _ = self.world.sensor_values()
        force = contact_force(sensor_quat, row[16:19], self.world.tool_mass,
                              self.scenario.gravity)
        self._marker_pub.publish(self._markers.frame_at(
            self.world.t, poses, tip, force, (row[0], row[1], 0.0)))

    def _on_reset(self, request, response):
        self._flush_truth()               # the steps of the run that ends here
        self.world.reset()
        self._reset_command()
        if self._inject is not None:
            self.world.push_tool(None)
            self._inject = FaultInjector(self.faults)
            self._injected_step = None
        self._waiting = False
        self._publish_state()
        if self._markers is not None:
            self._markers.reset()
            self._publish_markers()
        response.success = True
        response.message = 'world reset to the initial state (t = 0)'
        self.get_logger().info(response.message)
        return response

    def destroy_node(self):
        """Publish the ground truth still waiting, close the bag and the World; destroy."""
        try:
            self._flush_truth()
        except Exception:        # noqa: B902 - shutting down: the context may be gone
            pass
        bag, self._bag = getattr(self, '_bag', None), None
        if bag is not None:
            try:
                bag.close(self.get_logger())
            except OSError as exc:
                self.get_logger().error(f'bag: not closed: {exc}')
        self.world.close()
        return super().destroy_node()


def main(args=None):
    """Run the simulator node until shutdown; return the exit status."""
    return run_node(SimNode, args, name='sim')


if __name__ == '__main__':
    sys.exit(main())
