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
names so they remap, and ``~/reference`` (nav_msgs/Path: a new path to
follow, docs/tasks.md); pairs the three by exact stamp; builds the law's input
with ``mobman_control.measurement.from_sensors`` from the message fields
(the same call the in-process runner makes) and publishes
``~/effort_commands`` (std_msgs/Float64MultiArray, one value per joint in the
order of the ``joints`` parameter), ``~/state`` (std_msgs/Float64MultiArray,
layout in ``mobman_ros.interface.STATE_FIELDS``) and ``/diagnostics``.

Bad or stale input never drives the robot: zero efforts go out and the
diagnostics say why, until good data returns. All the law's gains are
parameters (see ``mobman_ros.parameters``).

Messages are read and written in the format of the ``wire_format``
parameter (``mobman_ros.wire``); ``state_batch`` > 1 sends that many
~/state rows per message.
"""

from dataclasses import replace
import math
import sys

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import WrenchStamped
from mobman_control.controllers import make_law
from mobman_control.kinematics import tip_position
from mobman_control.law_setup import law_from_values
from mobman_control.law_setup import path_from_poses
from mobman_control.law_setup import ramp
from mobman_control.law_setup import task_reasons
from mobman_control.measurement import from_sensors
from mobman_control.measurement import MeasurementError
from mobman_control.measurement import sensor_reading_at_rest
from mobman_control.params import ConfigError
from mobman_control.reference import check_reachable
from mobman_control.reference import choose_tracker
from mobman_control.surface_models import estimated_height
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rclpy.clock import Clock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from sensor_msgs.msg import Imu
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from .interface import LOOP_HISTORY
from .interface import stamp_seconds
from .interface import STATE_FIELDS
from .interface import state_key_values
from .interface import state_layout
from .markers import desired_path_marker
from .markers import estimated_surface_marker
from .parameters import declare_node_parameters
from .parameters import LiveConfig
from .runtime import run_node
from .stamp_sync import StampSynchronizer
from .wire import Wire
from .wire import WireError
from .wiring import CONTROLLER_REMAPS
from .wiring import topics_text
from .wiring import WiringHint

_OK = DiagnosticStatus.OK
_WARN = DiagnosticStatus.WARN
_ERROR = DiagnosticStatus.ERROR
_STALE = DiagnosticStatus.STALE


class ControllerNode(Node):
    """Runs ForceMotionLaw on each stamp-paired (joint_states, odom, wrench)."""

    def __init__(self, **kwargs):
        """Declare parameters, load the scenario, build the law and its topics."""
        super().__init__('controller', **kwargs)
        try:
            values = declare_node_parameters(self, 'controller')
            self._live = LiveConfig(self)
        except ConfigError as exc:
            raise ValueError(str(exc)) from None
        # The robot and the task: the node's own read-only parameters, no scenario file.
        self.geometry, self.reference, self.dt = law_from_values(values)
        config = self._live.config
        check_reachable(self.reference.path, config.speed_max, config.lateral_accel_max)
        self.tool_mass = self.geometry.tool_mass
        try:
            self.law = make_law(config, self.geometry, self.reference, self.dt)
        except ConfigError as exc:
            raise ValueError(str(exc)) from None
        self._task = values                 # desired.*: the limits a ~/reference is timed by
        # The feasibility check (plant.*): an infeasible task is not driven.
        self._infeasible = self._task_reasons(self.reference)
        if self._infeasible:
            self.get_logger().error('task infeasible, the robot will not be driven: '
                                    + '; '.join(self._infeasible))
        self.joints = values['joints']
        self._arm_joints = self.joints[2:]
        self.sensor_frame = values['sensor_frame']
        self.odom_frames = (values['odom_frame'], values['base_frame'])
        self.state_timeout = values['state_timeout']
        self._publish_state = values['publish_state']
        self.state_batch = values['state_batch']
        self._force_target = self.reference.force       # desired.force, changed live
        self._force_ramp = values['desired.force_ramp']
        self.add_post_set_parameters_callback(self._on_node_parameters)

        # One wire format for every message (serialised CDR or message objects).
        self.wire = Wire(values['wire_format'])
        # The state is taken best effort, as sensor data (a reliable publisher then sends
        # it without acknowledgements); a lost state is sent again by a lockstep
        # simulator. The command is reliable: each stamp is answered once.
        sensor_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
        # With force_tilt the base's attitude (imu) is paired with the state as well.
        self._tilt = self._live.config.force_tilt
        self._state_topics = ('joint_states', 'odom', 'wrench') + (('imu',) if self._tilt
                                                                   else ())
        self._sync = StampSynchronizer(len(self._state_topics))
        self._read_joint_states = self.wire.reader(JointState)
        self._read_odom = self.wire.reader(Odometry)
        self._read_wrench = self.wire.reader(WrenchStamped)
        raw = self.wire.raw
        self.create_subscription(JointState, 'joint_states', self._on_joint_states,
                                 sensor_qos, raw=raw)
        self.create_subscription(Odometry, 'odom', self._on_odom, sensor_qos, raw=raw)
        self.create_subscription(WrenchStamped, 'wrench', self._on_wrench, sensor_qos,
                                 raw=raw)
        if self._tilt:
            self._read_imu = self.wire.reader(Imu)
            self.create_subscription(Imu, 'imu', self._on_imu, sensor_qos, raw=raw)
        self.create_subscription(PathMsg, '~/reference', self._on_reference, qos)
        # A history of LOOP_HISTORY for a recorder that falls behind (the simulator
        # reads one).
        self._cmd_pub = self.create_publisher(
            Float64MultiArray, '~/effort_commands',
            QoSProfile(depth=LOOP_HISTORY, reliability=ReliabilityPolicy.RELIABLE))
        self._state_pub = self.create_publisher(Float64MultiArray, '~/state', 1000)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)

        self._cmd_writer = self.wire.array_writer((('joints', 5, 5),))
        self._zeros = [0.0] * 5
        self._state_rows = []              # rows of ~/state not yet published, flat
        self._last_row = None              # the last row published
        self._state_writer = self.wire.rows_writer(state_layout, len(STATE_FIELDS))
        self._js_names = None
        self._js_index = None
        self._wheel_index = None
        self.force_offset = None           # sensor offset removed by ~/tare (3, N), or None
        self._last_reading = None          # (q, raw sensor force) of the last cycle run
        self._marker_pub = None
        if values['marker_rate'] > 0.0:
            self._marker_pub = self.create_publisher(
                MarkerArray, '~/markers',
                QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
            self.create_timer(1.0 / values['marker_rate'], self._publish_markers)
        self.create_service(Trigger, '~/tare', self._on_tare)
        self.create_service(Trigger, '~/clear_tare', self._on_clear_tare)
        self.tare_max_offset = values['tare_max_offset']
        self.tare_max_speed = values['tare_max_speed']

        # Counters and status (also in the diagnostics).
        self.cycles = 0
        self.refused = {'stale': 0, 'non_finite': 0, 'missing_joint': 0,
                        'wrong_frame': 0, 'timeout': 0, 'future': 0, 'out_of_order': 0,
                        'bad_length': 0, 'duplicate_joint': 0, 'implausible': 0,
                        'law_fault': 0, 'reference': 0, 'infeasible': 0}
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
        # On a steady clock: with use_sim_time and no simulator the node clock stands still.
        self._hint = WiringHint(self.get_logger(), values['peer_hint_after'])
        self._state_seen = False
        self.create_timer(0.5, self._check_wiring, clock=Clock(clock_type=ClockType.STEADY_TIME))
        ref = self.reference
        self.get_logger().info(
            f'controller ready: {ref.summary(config.auto_pose_tracker)}, lambda_d {ref.force} N, '
            f'dt {self.dt} s, '
            f'config variant {self._live.config.variant}, wire format {self.wire.format}')

    # -- parameters ----------------------------------------------------------
    def _on_node_parameters(self, parameters):
        for p in parameters:
            if p.name == 'state_timeout':
                self.state_timeout = p.value
            elif p.name == 'desired.force':
                self._force_target = p.value
                self.get_logger().info(f'lambda_d -> {p.value} N at {self._force_ramp} N/s')
            elif p.name == 'desired.force_ramp':
                self._force_ramp = p.value
            elif p.name in ('tare_max_offset', 'tare_max_speed'):
                setattr(self, p.name, p.value)

    def _ramp_force(self, ns):
        """Move the law's lambda_d towards desired.force over the time since the last cycle."""
        ref = self.law.reference
        if ref.force == self._force_target:
            return
        h = self.dt if self._law_ns is None else max(0.0, (ns - self._law_ns) * 1e-9)
        self.law.reference = replace(ref, force=ramp(ref.force, self._force_target,
                                                     self._force_ramp, h))

    def _on_reference(self, msg):
        """
        Take a nav_msgs/Path on ~/reference as the path to follow from now on, or refuse it.

        The poses are the geometry (odom frame; their orientations and stamps
        are not used): the path is planned from the robot's position through
        them, from rest to rest, within desired.speed, desired.accel,
        desired.lateral_accel and desired.yaw_rate, and starts at the
        message's stamp (or at once, if that has passed). A refusal names its
        cause and leaves the current path in force.
        """
        try:
            path, tracker = self._reference_of(msg)
        except ValueError as exc:
            self.refused['reference'] += 1
            self.get_logger().warning(f'reference refused, the current path kept: {exc}')
            return
        self.law.reference = ref = replace(self.law.reference, path=path, tracker=tracker)
        self._infeasible = []             # checked in _reference_of: this task is feasible
        loop = 'unicycle' if ref.pose_tracked(self.law.config.auto_pose_tracker) else tracker
        self.get_logger().info(
            f'reference accepted: {len(msg.poses)} poses, {path.duration - path.t0:.2f} s '
            f'from t = {path.t0:.3f} s, on the {loop} loop')

    def _publish_markers(self):
        """Publish the desired path and the estimated surface about the tip (docs/visuals.md)."""
        if self._last_reading is None or self._marker_pub.get_subscription_count() == 0:
            return
        law, frame = self.law, self.odom_frames[0]
        ref, t = law.reference, self._law_ns * 1e-9
        path = ref.path
        span = min(path.duration if math.isfinite(path.duration) else path.span(), 120.0)
        rows = [path.pose(t + span * i / 199)[:2] for i in range(200)]
        tip = tip_position(self._last_reading[0], self.geometry)
        w = tuple(law.state.surface_estimate)
        height = estimated_height(ref.surface, w, tip)
        centre = getattr(ref.surface, 'center', None)
        if ref.surface.kind == 'plane' or centre is None:
            centre, inner, outer = (tip[0], tip[1]), 0.0, 0.5
        else:
            rho = math.hypot(tip[0] - centre[0], tip[1] - centre[1])
            inner, outer = max(0.0, rho - 0.4), rho + 0.4
        self._marker_pub.publish(MarkerArray(markers=[
            desired_path_marker(rows, frame, t),
            estimated_surface_marker(height, frame, inner, outer, t, centre=centre)]))

    def _reference_of(self, msg):
        """Return (path, tracker) of a ~/reference message; ValueError names the cause."""
        frame = self.odom_frames[0]
        if msg.header.frame_id != frame:
            raise ValueError(f'reference.header.frame_id: {msg.header.frame_id!r}, the '
                             f'path must be given in {frame!r} (odom_frame)')
        if self._last_reading is None or self._law_ns is None:
            raise ValueError('no state received yet: the path starts at the robot')
        if not msg.poses:
            raise ValueError('reference.poses: empty')
        q = self._last_reading[0]
        now = self._law_ns * 1e-9
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        points = [(p.pose.position.x, p.pose.position.y) for p in msg.poses]
        path = path_from_poses(points, (q[0], q[1]), max(now, stamp), self._task)
        config = self.law.config
        check_reachable(path, config.speed_max, config.lateral_accel_max, 'reference')
        why = self._task_reasons(replace(self.law.reference, path=path))
        if why:
            raise ValueError('reference: infeasible: ' + '; '.join(why))
        return path, choose_tracker(self._task['desired.tracker'], path,
                                    self._task['desired.tracker_min_yaw_rate'])

    def _task_reasons(self, reference):
        """Return why the robot cannot do this task (plant.* and the law's limits), or []."""
        if not self._task['plant.check']:
            return []
        return task_reasons(self._task, self.geometry, reference,
                            self._live.config.effort_limits[4])

    # -- input ---------------------------------------------------------------
    # Each topic gives the synchroniser the values the cycle uses: joint states
    # (names, positions, velocities), odometry ((frame_id, child_frame_id), pose
    # x y z qx qy qz qw, twist vx vy vz wx wy wz), wrench (frame_id, force), as
    # the wire's readers return them.
    def _on_joint_states(self, data):
        values = self._read(self._read_joint_states, data)
        if values is not None:
            ns, names, positions, velocities = values
            self._offer(0, ns, (names, positions, velocities))

    def _on_odom(self, data):
        values = self._read(self._read_odom, data)
        if values is not None:
            ns, frames, pose, twist = values
            self._offer(1, ns, (frames, pose, twist))

    def _on_wrench(self, data):
        values = self._read(self._read_wrench, data)
        if values is not None:
            ns, frame, force, _ = values
            self._offer(2, ns, (frame, force))

    def _on_imu(self, data):
        values = self._read(self._read_imu, data)
        if values is not None:
            ns, frame, orientation = values
            self._offer(3, ns, (frame, orientation))

    def _read(self, reader, data):
        """Return what ``reader`` makes of a message, or None (logged) if it is not readable."""
        try:
            return reader(data)
        except WireError as exc:
            self.get_logger().warning(str(exc), throttle_duration_sec=1.0)
            return None

    def _check_wiring(self):
        self._hint.check(self._state_seen, self._wiring_text)

    def _wiring_text(self):
        """Say which state topics have sent nothing, and the remapping probably missing."""
        subs = {self.resolve_topic_name(t): self.count_publishers(self.resolve_topic_name(t))
                for t in self._state_topics}
        text = (f'no state after {self._hint.after:g} s on {topics_text(subs, "publishers")}; '
                f'commands go to {self._cmd_pub.topic_name}')
        if self.get_parameter('use_sim_time').value and self.get_clock().now().nanoseconds == 0:
            text += ', and no /clock has come (use_sim_time: is the simulator running?)'
        if self._tilt:
            text += ' (force_tilt waits for imu as well: the simulator needs publish_imu)'
        return (text + '. If the simulator runs, remap the controller to its topics, e.g. '
                + CONTROLLER_REMAPS)

    def _offer(self, slot, ns, values):
        self._state_seen = True
        group = self._sync.add(slot, ns, values)
        if group is not None:
            self._cycle(ns, *group)

    def _arm_index(self, names):
        if names != self._js_names:
            self._js_names = names
            where = {n: i for i, n in enumerate(names)}
            missing = [n for n in self._arm_joints if n not in where]
            self._js_index = None if missing else [where[n] for n in self._arm_joints]
            # The wheels' speeds feed the slip check (traction_control); without them
            # in the message the law runs without it.
            wheels = self.joints[:2]
            self._wheel_index = [where[n] for n in wheels] if all(
                n in where for n in wheels) else None
            self._js_missing = missing
            self._js_duplicates = sorted({n for n in names if names.count(n) > 1}) \
                if len(where) != len(names) else []
        return self._js_index

    def _cycle(self, ns, js, odom, wrench, imu=None):
        """Run one control cycle on a paired state (stamp ``ns``; values as _offer says)."""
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

        now = self._now_ns()
        reason, kind = self._check(ns, now, js, odom, wrench, imu)
        if reason is None and self._law_ns is not None and ns < self._law_ns:
            if self._last_good_time is not None and now < self._last_good_time:
                # Stamps and the clock both went back: the simulator was reset.
                self.get_logger().warning('time went backwards: resetting the law')
                self._flush_state()             # rows of the old run
                self.law.reset()
                self._sync.clear()          # stamps of the old run would linger
            else:
                reason, kind = (f'out-of-order stamp: {(self._law_ns - ns) * 1e-9:.6f} s '
                                'older than the last state used', 'out_of_order')
        if reason is None:
            _, pose, twist = odom
            force = wrench[1]
            offset = self.force_offset
            if offset is not None:
                force = (force[0] - offset[0], force[1] - offset[1], force[2] - offset[2])
            i, j, k = self._js_index
            pos, vel = js[1], js[2]
            arm_pos, arm_vel = (pos[i], pos[j], pos[k]), (vel[i], vel[j], vel[k])
            # Every value used, as received: an infinite quaternion entry can still give
            # a finite yaw, so checking the measurement alone is not enough. A sum of
            # finite floats is finite unless it overflows; only then look at each.
            used = (pose[0], pose[1], pose[3], pose[4], pose[5], pose[6], twist[0],
                    twist[1], twist[5], force[0], force[1], force[2], *arm_pos, *arm_vel)
            try:
                if not math.isfinite(sum(used)) and \
                        not all(math.isfinite(v) for v in used):
                    raise MeasurementError('non-finite value in the state or the wrench')
                wheels = self._wheel_index
                meas = from_sensors(stamp_seconds(ns), pose, twist, arm_pos, arm_vel, force,
                                    self.tool_mass, wheel_rates=None if wheels is None else
                                    (vel[wheels[0]], vel[wheels[1]]),
                                    attitude=None if imu is None else imu[1])
            except (MeasurementError, ArithmeticError) as exc:
                reason, kind = str(exc), 'non_finite'
        if reason is None:
            self._ramp_force(ns)
            self._law_ns = ns
            self._last_reading = (meas.q, meas.q_dot, wrench[1])
            if self._infeasible:
                tau, kind = None, 'infeasible'
                reason = 'task infeasible, zero efforts: ' + '; '.join(self._infeasible)
            else:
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

    def _on_tare(self, request, response):
        """
        Take the sensor's offset from the last state: call with the tool at rest, off the surface.

        The offset is the last raw reading minus what the sensor should read
        there (the tool's weight in the sensor frame); it is removed from every
        later reading, until the next tare or ~/clear_tare. Refused, with the
        reason, when there is no state yet, when the robot moves (a joint or
        base rate above tare_max_speed), or when the reading is more than
        tare_max_offset from the tool's weight (the tool may be pressing on
        something: taking that as the offset would double the real force).
        """
        reason = self._tare_refusal()
        if reason is None:
            q, _, raw = self._last_reading
            offset = [r - e for r, e in zip(raw, sensor_reading_at_rest(
                q, self.tool_mass).tolist())]
            size = math.sqrt(sum(v * v for v in offset))
            if not math.isfinite(size):
                reason = f'offset {offset!r} is not finite'
            elif size > self.tare_max_offset:
                reason = (f"the reading is {size:.3f} N from the tool's weight (more than "
                          f'tare_max_offset {self.tare_max_offset} N): the tool may be in '
                          'contact')
        if reason is not None:
            response.success = False
            response.message = f'tare refused: {reason}; offset kept ({self._offset_text()})'
            self.get_logger().warning(response.message)
            return response
        self.force_offset = tuple(offset)
        response.success = True
        response.message = f'sensor offset taken: {self._offset_text()}'
        self.get_logger().info(response.message)
        return response

    def _tare_refusal(self):
        """Return why no tare can be taken from the last state, or None."""
        if self._last_reading is None:
            return 'no state used yet (tare needs one, tool at rest, off the surface)'
        speed = max(abs(v) for v in self._last_reading[1])
        if not speed <= self.tare_max_speed:
            return (f'the robot moves ({speed:.4f} m/s or rad/s, more than tare_max_speed '
                    f'{self.tare_max_speed})')
        return None

    def _on_clear_tare(self, request, response):
        """Forget the sensor offset: readings are used as they come again."""
        self.force_offset = None
        response.success = True
        response.message = 'sensor offset cleared'
        self.get_logger().info(response.message)
        return response

    def _offset_text(self):
        if self.force_offset is None:
            return 'none'
        return '(' + ', '.join(f'{v:.4f}' for v in self.force_offset) + ') N, sensor frame'

    def _now_ns(self):
        """Return the node clock's time in ns (what get_clock().now() holds, without it)."""
        clock = self.get_clock().handle
        with clock:
            return clock.get_now().nanoseconds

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

    def _check(self, ns, now, js, odom, wrench, imu=None):
        """Return (reason, counter) if the paired state must not be used, else (None, None)."""
        age = (now - ns) * 1e-9
        if age > self.state_timeout or ns < 0:
            return (f'stale state: stamp {age:.3f} s old (state_timeout '
                    f'{self.state_timeout} s; use_sim_time with the simulator?)', 'stale')
        if age < -self.state_timeout:
            return (f'stamp {-age:.3f} s in the future of the node clock (state_timeout '
                    f'{self.state_timeout} s)', 'future')
        if wrench[0] != self.sensor_frame:
            return (f'wrench in frame {wrench[0]!r}, expected '
                    f'{self.sensor_frame!r}', 'wrong_frame')
        if odom[0] != self.odom_frames:
            return (f'odometry of {odom[0][1]!r} in {odom[0][0]!r}, expected '
                    f'{self.odom_frames[1]!r} in {self.odom_frames[0]!r}', 'wrong_frame')
        if imu is not None and imu[0] != self.odom_frames[1]:
            return (f'imu in frame {imu[0]!r}, expected {self.odom_frames[1]!r} (the base '
                    "frame: its orientation is the base's)", 'wrong_frame')
        names, positions, velocities = js
        idx = self._arm_index(names)
        if self._js_duplicates:
            return (f'joint name(s) repeated in joint_states: {", ".join(self._js_duplicates)}',
                    'duplicate_joint')
        if idx is None:
            return (f'joint(s) missing from joint_states: {", ".join(self._js_missing)}',
                    'missing_joint')
        n = len(names)
        if len(positions) != n or len(velocities) != n:
            return (f'joint_states with {n} names, {len(positions)} positions and '
                    f'{len(velocities)} velocities', 'bad_length')
        return None, None

    # -- output --------------------------------------------------------------
    def _publish_command(self, tau):
        self.last_tau = tau
        self._cmd_pub.publish(self._cmd_writer.pack(tau))

    def _publish_telemetry(self, meas, tau):
        """Add this cycle's row of ~/state; publish when state_batch rows are waiting."""
        tel, law = self.law.telemetry, self.law
        q = meas.q.tolist()
        e, e_arm, w_hat, c_hat = tel.e.tolist(), tel.e_arm.tolist(), tel.w_hat.tolist(), \
            tel.c_hat.tolist()
        rows = self._state_rows
        rows += (meas.t, *q, *e, *e_arm,
                 tel.force, self.law.reference.force, tel.force_error,
                 law.alpha_hat, *w_hat, *c_hat,
                 tel.omega_hat, tel.eta, tel.sigma_norm,
                 1.0 if tel.in_contact else 0.0, 1.0 if tel.saturated else 0.0,
                 *tau, *law.reference.path.pose(meas.t),      # the pose tracked, as planned
                 law.reference.lag(meas.t))
        if len(rows) >= self.state_batch * len(STATE_FIELDS):
            self._flush_state()

    def _flush_state(self):
        """Publish the rows of ~/state waiting (one message), if any."""
        rows = self._state_rows
        if not rows:
            return
        self._state_rows = []
        self._last_row = rows[-len(STATE_FIELDS):]      # for /diagnostics, by name
        self._state_pub.publish(self._state_writer.pack(rows))

    def _watchdog(self):
        now = self.get_clock().now().nanoseconds
        if now < self._watch_ns or (self._watch_ns == 0 and self._last_good_time is None):
            # The clock went back (a reset), or sim time has just started (its clock
            # reads 0 until the first /clock): count state_timeout from now.
            self._watch_ns = now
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
            KeyValue(key='parameter_changes_refused', value=str(self._live.refused)),
            KeyValue(key='force_offset', value=self._offset_text()),
            KeyValue(key='reference',
                     value=self.law.reference.summary(self.law.config.auto_pose_tracker)),
            KeyValue(key='governor_rate', value=self._governor_rate()),
            KeyValue(key='start_replans', value=str(self.law.state.replans))]
        if self._last_row is not None:        # the last ~/state row, field by field
            status.values += [KeyValue(key=k, value=v)
                              for k, v in state_key_values(self._last_row)]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = TimeMsg(sec=now // 1_000_000_000, nanosec=now % 1_000_000_000)
        self._diag_pub.publish(msg)

    def _governor_rate(self):
        """Return sigma, the governed clock's rate (1: the path's own pace), or why none."""
        if not self.law.config.reference_governor:
            return 'off'
        clock = self.law.state.clock
        return 'not started' if clock is None else f'{clock[2]:.3g}'

    def destroy_node(self):
        """Publish the rows of ~/state still waiting, then destroy the node."""
        try:
            self._flush_state()
        except Exception:        # noqa: B902 - shutting down: the context may be gone
            pass
        return super().destroy_node()

    @property
    def status(self):
        """Return the current (level, message) of the diagnostics."""
        return self._level, self._message

    @property
    def config(self):
        """Return the Config the law runs with."""
        return self.law.config


def main(args=None):
    """Run the controller node until shutdown; return the exit status."""
    return run_node(ControllerNode, args, name='controller')


if __name__ == '__main__':
    sys.exit(main())
