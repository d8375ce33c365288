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
The controller node: the force/motion law behind ROS 2 topics and parameters.

Subscribes ``joint_states`` (sensor_msgs/JointState), ``odom``
(nav_msgs/Odometry) and ``wrench`` (geometry_msgs/WrenchStamped), relative
names so they remap; pairs the three by exact stamp; builds the law's input
with ``mobman_control.measurement.from_sensors`` from the message fields
(the same call the in-process runner makes) and publishes
``~/effort_commands`` (std_msgs/Float64MultiArray, one value per joint in the
order of the ``joints`` parameter), ``~/state`` (std_msgs/Float64MultiArray,
layout in :data:`STATE_FIELDS`) and ``/diagnostics``.

Bad or stale input never drives the robot: zero efforts go out and the
diagnostics say why, until good data returns. All the law's gains are
parameters (see ``mobman_control.ros_params``).
"""

import math

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import WrenchStamped
from mobman_control.law import ForceMotionLaw
from mobman_control.law_setup import law_setup
from mobman_control.measurement import from_sensors
from mobman_control.measurement import MeasurementError
from mobman_control.node_main import run_node
from mobman_control.ros_params import LiveConfig
from mobman_control.ros_params import package_file
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension

JOINTS = ('wheel_left_joint', 'wheel_right_joint', 'arm_joint_1', 'arm_joint_2',
          'arm_joint_3')

# Layout of ~/state, one double each (also in the message's dim[0].label).
STATE_FIELDS = (
    't',
    'x', 'y', 'theta', 'theta1', 'theta2', 'theta3',
    'e_heading', 'e_zeta2', 'e_zeta3', 'e_theta1', 'e_theta2',
    'lambda_h', 'lambda_d', 'e_lambda',
    'alpha_hat', 'w_hat_1', 'w_hat_2',
    'c_hat_1', 'c_hat_2', 'c_hat_3', 'c_hat_4', 'c_hat_5',
    'omega_hat', 'eta', 'sigma_norm', 'in_contact', 'saturated',
    'tau_l', 'tau_r', 'tau_1', 'tau_2', 'tau_3',
)

_OK = DiagnosticStatus.OK
_WARN = DiagnosticStatus.WARN
_ERROR = DiagnosticStatus.ERROR
_STALE = DiagnosticStatus.STALE


def stamp_ns(stamp):
    """Return a builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def stamp_seconds(ns):
    """Return integer nanoseconds as the float seconds the law is given."""
    return ns / 1e9


class StampSynchronizer:
    """
    Pair messages of several topics that carry exactly the same stamp.

    ``add(slot, stamp_ns, msg)`` stores a message; when every slot holds one
    for the same stamp it returns them (a list in slot order) and forgets
    that stamp and every older one. At most ``depth`` stamps wait at once.
    """

    def __init__(self, slots, depth=10):
        """Pair ``slots`` topics, keeping at most ``depth`` incomplete stamps."""
        self._slots = slots
        self._depth = depth
        self._pending = {}
        self.dropped = 0

    def add(self, slot, ns, msg):
        """Store one message; return the complete set for its stamp or None."""
        entry = self._pending.get(ns)
        if entry is None:
            entry = self._pending[ns] = [None] * self._slots
            if len(self._pending) > self._depth:
                del self._pending[min(self._pending)]
                self.dropped += 1
        entry[slot] = msg
        if any(m is None for m in entry):
            return None
        for old in [k for k in self._pending if k <= ns]:
            if old != ns:
                self.dropped += 1
            del self._pending[old]
        return entry

    def clear(self):
        """Forget every waiting message."""
        self._pending.clear()


class ControllerNode(Node):
    """Runs ForceMotionLaw on each stamp-paired (joint_states, odom, wrench)."""

    def __init__(self, **kwargs):
        """Declare parameters, load the scenario, build the law and its topics."""
        super().__init__('controller', **kwargs)
        self._declare_node_parameters()
        self._live = LiveConfig(self)
        path = self.get_parameter('scenario').value
        from mobman_sim.scenario import load_scenario
        scenario = load_scenario(path)
        self.geometry, self.reference, self.dt = law_setup(scenario)
        self.tool_mass = self.geometry.tool_mass
        self.law = ForceMotionLaw(self._live.config, self.geometry, self.reference, self.dt)
        self.joints = tuple(self.get_parameter('joints').value)
        if len(self.joints) != 5 or len(set(self.joints)) != 5:
            raise ValueError('joints: expected 5 distinct names [wheel_left, wheel_right, '
                             f'arm_1, arm_2, arm_3], got {list(self.joints)}')
        self._arm_joints = self.joints[2:]
        self.sensor_frame = self.get_parameter('sensor_frame').value
        self.state_timeout = self.get_parameter('state_timeout').value
        self._publish_state = self.get_parameter('publish_state').value

        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
        self._sync = StampSynchronizer(3)
        self.create_subscription(JointState, 'joint_states', self._on_joint_states, qos)
        self.create_subscription(Odometry, 'odom', self._on_odom, qos)
        self.create_subscription(WrenchStamped, 'wrench', self._on_wrench, qos)
        self._cmd_pub = self.create_publisher(Float64MultiArray, '~/effort_commands', qos)
        self._state_pub = self.create_publisher(Float64MultiArray, '~/state', 1000)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)

        self._cmd = Float64MultiArray()
        self._cmd.layout.dim = [MultiArrayDimension(label='joints', size=5, stride=5)]
        self._zeros = [0.0] * 5
        self._state = Float64MultiArray()
        n = len(STATE_FIELDS)
        self._state.layout.dim = [MultiArrayDimension(label=','.join(STATE_FIELDS),
                                                      size=n, stride=n)]
        self._js_names = None
        self._js_index = None

        # Counters and status (also in the diagnostics).
        self.cycles = 0
        self.refused = {'stale': 0, 'non_finite': 0, 'missing_joint': 0,
                        'wrong_frame': 0, 'timeout': 0, 'future': 0, 'out_of_order': 0,
                        'bad_length': 0, 'duplicate_joint': 0, 'implausible': 0,
                        'law_fault': 0}
        self.last_tau = list(self._zeros)
        self._last_ns = None               # the last stamp answered (each is answered once)
        self._law_ns = None                # the last stamp the law ran on
        self._last_good_time = None        # node clock at that cycle
        self._level = None
        self._message = 'waiting for state'
        self._stale_sent = False
        self._diag_period_ns = 1_000_000_000
        self._last_diag_ns = None
        self._start_ns = self.get_clock().now().nanoseconds
        self._watch_ns = self._start_ns    # the watchdog counts state_timeout from here
        self.create_timer(0.02, self._watchdog)
        self.get_logger().info(
            f'controller ready: scenario {path}, dt {self.dt} s, config variant '
            f'{self._live.config.variant}')

    # -- parameters ----------------------------------------------------------
    def _declare_node_parameters(self):
        self.declare_parameter('scenario', package_file('config', 'scenarios', 'paper.yaml'),
                               ParameterDescriptor(
                                   description='scenario YAML: the robot lengths, tool '
                                               'mass, desired motion and dt the law uses',
                                   read_only=True))
        self.declare_parameter('joints', list(JOINTS), ParameterDescriptor(
            description='joint names in effort order [wheel_left, wheel_right, arm_1, '
                        'arm_2, arm_3]: commands are published in this order, joint '
                        'states are matched by these names',
            read_only=True))
        self.declare_parameter('sensor_frame', 'tip_ft_sensor', ParameterDescriptor(
            description='frame_id a wrench must carry; any other frame is refused',
            read_only=True))
        self.declare_parameter('state_timeout', 0.1, ParameterDescriptor(
            description='a paired state older than this (s, node clock) is refused; '
                        'with none for this long, zero efforts are published',
            floating_point_range=[FloatingPointRange(from_value=0.001, to_value=10.0,
                                                     step=0.0)]))
        self.declare_parameter('publish_state', True, ParameterDescriptor(
            description='publish ~/state (tracking errors and estimates) every cycle',
            read_only=True))

    # -- input ---------------------------------------------------------------
    def _on_joint_states(self, msg):
        self._offer(0, msg)

    def _on_odom(self, msg):
        self._offer(1, msg)

    def _on_wrench(self, msg):
        self._offer(2, msg)

    def _offer(self, slot, msg):
        ns = stamp_ns(msg.header.stamp)
        group = self._sync.add(slot, ns, msg)
        if group is not None:
            self._cycle(ns, *group)

    def _arm_index(self, names):
        if names != self._js_names:
            self._js_names = list(names)
            where = {n: i for i, n in enumerate(names)}
            missing = [n for n in self._arm_joints if n not in where]
            self._js_index = None if missing else [where[n] for n in self._arm_joints]
            self._js_missing = missing
            self._js_duplicates = sorted({n for n in names if names.count(n) > 1}) \
                if len(where) != len(names) else []
        return self._js_index

    def _cycle(self, ns, js, odom, wrench):
        """Run one control cycle on a paired state (stamp ``ns``)."""
        if self._cmd_pub.get_subscription_count() == 0:
            # Nobody would get the answer (a simulator in lockstep sends the state
            # again until one arrives): leave this stamp unanswered.
            self._set_status(_WARN, 'no subscriber on effort_commands yet')
            return
        if ns == self._last_ns:
            return                          # a repeated state: already answered
        self._last_ns = ns
        config = self._live.take()
        if config is not None:
            self.law.set_config(config)
        self.state_timeout = self.get_parameter('state_timeout').value

        now = self.get_clock().now().nanoseconds
        reason, kind = self._check(ns, now, js, wrench)
        if reason is None and self._law_ns is not None and ns < self._law_ns:
            if self._last_good_time is not None and now < self._last_good_time:
                # Stamps and the clock both went back: the simulator was reset.
                self.get_logger().warning('time went backwards: resetting the law')
                self.law.reset()
                self._sync.clear()          # stamps of the old run would linger
            else:
                reason, kind = (f'out-of-order stamp: {(self._law_ns - ns) * 1e-9:.6f} s '
                                'older than the last state used', 'out_of_order')
        if reason is None:
            p = odom.pose.pose.position
            o = odom.pose.pose.orientation
            tw = odom.twist.twist
            idx = self._js_index
            pos, vel = js.position, js.velocity
            f = wrench.wrench.force
            lin, ang = tw.linear, tw.angular
            arm_pos, arm_vel = [pos[i] for i in idx], [vel[i] for i in idx]
            # Every value used, as received: an infinite quaternion entry can still give
            # a finite yaw, so checking the measurement alone is not enough.
            used = (p.x, p.y, o.x, o.y, o.z, o.w, lin.x, lin.y, ang.z, f.x, f.y, f.z,
                    *arm_pos, *arm_vel)
            try:
                if not all(math.isfinite(v) for v in used):
                    raise MeasurementError('non-finite value in the state or the wrench')
                meas = from_sensors(stamp_seconds(ns), (p.x, p.y, p.z, o.x, o.y, o.z, o.w),
                                    (lin.x, lin.y, lin.z, ang.x, ang.y, ang.z),
                                    arm_pos, arm_vel, (f.x, f.y, f.z), self.tool_mass)
            except (MeasurementError, ArithmeticError) as exc:
                reason, kind = str(exc), 'non_finite'
        if reason is None:
            self._law_ns = ns
            tau, reason, kind = self._run_law(meas)
        if reason is not None:
            self.refused[kind] += 1
            self._publish_command(self._zeros)
            self._set_status(_ERROR, reason)
            return
        self.cycles += 1
        self._last_good_time = self._watch_ns = now
        self._stale_sent = False
        self._publish_command(tau)
        if self._publish_state:
            self._publish_telemetry(meas, tau)
        self._set_status(_OK, 'ok')

    def _run_law(self, meas):
        """
        Step the law; return (efforts, None, None) or (None, reason, counter).

        A state beyond the law's plausibility bounds is refused by the law
        itself (MeasurementError) with its states kept.
        An exception of the arithmetic, or a non-finite effort or state (a
        state far outside what the law was made for), resets the law: its
        integrators would otherwise stay NaN and refuse every later state.
        """
        law = self.law
        try:
            tau = law.step(meas).tolist()
        except MeasurementError as exc:
            return None, f'{exc}: zero efforts, law states kept', 'implausible'
        except (ArithmeticError, ValueError) as exc:
            why = f'the law failed ({type(exc).__name__}: {exc})'
        else:
            # One sum: finite unless a value is NaN or inf (or they overflow together).
            total = (tau[0] + tau[1] + tau[2] + tau[3] + tau[4] + law.eta + law.omega_hat
                     + law.force_integral + sum(law.c_hat.tolist()) + sum(law.w_hat.tolist())
                     + sum(law.mu.tolist()) + sum(law.vartheta.tolist()))
            if math.isfinite(total):
                return tau, None, None
            why = 'the law returned a non-finite effort or state'
        law.reset()
        return None, why + ': zero efforts, law reset', 'law_fault'

    def _check(self, ns, now, js, wrench):
        """Return (reason, counter) if the paired state must not be used, else (None, None)."""
        age = (now - ns) * 1e-9
        if age > self.state_timeout or ns < 0:
            return (f'stale state: stamp {age:.3f} s old (state_timeout '
                    f'{self.state_timeout} s; use_sim_time with the simulator?)', 'stale')
        if age < -self.state_timeout:
            return (f'stamp {-age:.3f} s in the future of the node clock (state_timeout '
                    f'{self.state_timeout} s)', 'future')
        if wrench.header.frame_id != self.sensor_frame:
            return (f'wrench in frame {wrench.header.frame_id!r}, expected '
                    f'{self.sensor_frame!r}', 'wrong_frame')
        idx = self._arm_index(js.name)
        if self._js_duplicates:
            return (f'joint name(s) repeated in joint_states: {", ".join(self._js_duplicates)}',
                    'duplicate_joint')
        if idx is None:
            return (f'joint(s) missing from joint_states: {", ".join(self._js_missing)}',
                    'missing_joint')
        n = len(js.name)
        if len(js.position) != n or len(js.velocity) != n:
            return (f'joint_states with {n} names, {len(js.position)} positions and '
                    f'{len(js.velocity)} velocities', 'bad_length')
        return None, None

    # -- output --------------------------------------------------------------
    def _publish_command(self, tau):
        self.last_tau = tau
        self._cmd.data = tau
        self._cmd_pub.publish(self._cmd)

    def _publish_telemetry(self, meas, tau):
        tel, ref, law = self.law.telemetry, self.reference, self.law
        q = meas.q
        self._state.data = [
            meas.t, q[0], q[1], q[2], q[3], q[4], q[5],
            tel.e[0], tel.e[1], tel.e[2], tel.e_arm[0], tel.e_arm[1],
            tel.force, ref.force, tel.force_error,
            law.alpha_hat, tel.w_hat[0], tel.w_hat[1],
            tel.c_hat[0], tel.c_hat[1], tel.c_hat[2], tel.c_hat[3], tel.c_hat[4],
            tel.omega_hat, tel.eta, tel.sigma_norm,
            1.0 if tel.in_contact else 0.0, 1.0 if tel.saturated else 0.0,
            tau[0], tau[1], tau[2], tau[3], tau[4]]
        self._state_pub.publish(self._state)

    def _watchdog(self):
        now = self.get_clock().now().nanoseconds
        if now < self._watch_ns:
            self._watch_ns = now            # the clock went back (a reset): count from now
        since = self._watch_ns
        if (now - since) * 1e-9 > self.state_timeout:
            if not self._stale_sent:
                self.refused['timeout'] += 1
                self._stale_sent = True
            self._publish_command(self._zeros)
            what = 'no valid state' if self._last_good_time is None else 'no valid state for'
            self._set_status(_STALE, f'{what} {(now - since) * 1e-9:.3f} s: zero efforts '
                             f'(state_timeout {self.state_timeout} s)')
        if self._last_diag_ns is None or now - self._last_diag_ns >= self._diag_period_ns \
                or now < self._last_diag_ns:
            self._publish_diagnostics(now)

    def _set_status(self, level, message):
        if level != self._level or message != self._message:
            changed = level != self._level
            self._level, self._message = level, message
            if level != _OK and changed:
                self.get_logger().warning(message, throttle_duration_sec=1.0)
            elif level == _OK and changed:
                self.get_logger().info('state ok: computing efforts')
            self._publish_diagnostics(self.get_clock().now().nanoseconds)

    def _publish_diagnostics(self, now):
        self._last_diag_ns = now
        level = _STALE if self._level is None else self._level
        status = DiagnosticStatus(level=level, name=f'{self.get_name()}: force/motion law',
                                  message=self._message,
                                  hardware_id=self.get_fully_qualified_name())
        status.values = [KeyValue(key='cycles', value=str(self.cycles))] + [
            KeyValue(key='refused_' + k, value=str(v)) for k, v in self.refused.items()] + [
            KeyValue(key='config_variant', value=self._live.config.variant),
            KeyValue(key='parameter_changes_accepted', value=str(self._live.accepted)),
            KeyValue(key='parameter_changes_refused', value=str(self._live.refused))]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = TimeMsg(sec=now // 1_000_000_000, nanosec=now % 1_000_000_000)
        self._diag_pub.publish(msg)

    @property
    def status(self):
        """Return the current (level, message) of the diagnostics."""
        return self._level, self._message

    @property
    def config(self):
        """Return the Config the law runs with."""
        return self.law.config


def main(args=None):
    """Run the controller node until shutdown."""
    run_node(ControllerNode, args)


if __name__ == '__main__':
    main()
