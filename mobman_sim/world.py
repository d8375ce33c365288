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
The simulated world: the robot, the ground and the work surface in PyBullet.

Usage::

    with World(scenario) as world:
        while world.t < scenario.duration:
            s = world.state()
            world.apply_efforts(law(s))
            world.step()

Conventions are those of docs/architecture.md: ``q = [x, y, theta, theta1,
theta2, theta3]`` with ``(x, y)`` the axle centre and ``theta`` the paper's
heading (forward axis ``(-sin theta, cos theta)``); efforts
``[tau_l, tau_r, tau_1, tau_2, tau_3]``; the sensor wrench is the one the tool
applies to the sensor, in the ``tip_ft_sensor`` frame.
"""

from dataclasses import dataclass
import math
import os
import tempfile

from mobman_sim.robot_description import generate_urdf, link_inertias
from mobman_sim.surface import Surface
import numpy as np
import pybullet as pb

EFFORT_JOINTS = ('wheel_left_joint', 'wheel_right_joint', 'arm_joint_1',
                 'arm_joint_2', 'arm_joint_3')
SENSOR_JOINT = 'tip_ft_sensor_joint'
WHEEL_LINKS = ('wheel_left_link', 'wheel_right_link')
CASTER_LINKS = ('caster_front_left_link', 'caster_front_right_link',
                'caster_rear_left_link', 'caster_rear_right_link')
TOOL_LINK = 'tip_ft_sensor'

_PI = math.pi
_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi
# The per-tick PyBullet calls, bound once (the tick is a hot loop; see the
# "Cost" section of docs/model.md). physicsClientId is passed positionally.
_get_base_pose = pb.getBasePositionAndOrientation
_get_base_velocity = pb.getBaseVelocity
_get_joint_states = pb.getJointStates
_get_contact_points = pb.getContactPoints
_set_motors = pb.setJointMotorControlArray
_apply_force = pb.applyExternalForce
_step_simulation = pb.stepSimulation
_TORQUE_CONTROL = pb.TORQUE_CONTROL
_WORLD_FRAME = pb.WORLD_FRAME
_from_iter = np.fromiter
_FLOAT64 = np.dtype(np.float64)
_acos, _atan2, _sin, _cos = math.acos, math.atan2, math.sin, math.cos
_isfinite = math.isfinite
_new_object = object.__new__
_set_attribute = object.__setattr__


@dataclass(frozen=True)
class WorldState:
    """
    What the robot's own sensors give at time ``t`` (fresh arrays per call).

    ``q``, ``q_dot``: paper coordinates (6); ``wheel_angles``, ``wheel_rates``
    [left, right]; ``applied_efforts`` (5) the saturated efforts of the last
    step; ``sensor_force`` / ``sensor_torque`` (3 each) the wrench the tool
    applies to the sensor, in the sensor frame, torque about the sensor
    origin (zero before the first step).
    """

    t: float
    q: np.ndarray
    q_dot: np.ndarray
    wheel_angles: np.ndarray
    wheel_rates: np.ndarray
    applied_efforts: np.ndarray
    sensor_force: np.ndarray
    sensor_torque: np.ndarray


@dataclass(frozen=True)
class GroundTruth:
    """
    What only the simulator knows, for tests and plots (world frame, SI).

    ``normal_force``: total tip-surface normal force (>= 0);
    ``contact_force``: the contact force on the tip (3);
    ``contact_point``: force-weighted contact point on the surface (3, NaN
    when not in contact); ``surface_normal``: unit normal of the exact Phi
    at that point; ``contact_normal``: the simulated surface's contact normal;
    ``tip_position``: the tip point chi of the simulated robot;
    ``sensor_rotation``: 3x3 world rotation of the sensor frame;
    ``roll``/``pitch``: base tilt (rad, about the base x and y axes);
    ``wheel_loads`` [left, right] and ``caster_loads`` [fl, fr, rl, rr]:
    ground normal forces (N).
    """

    t: float
    in_contact: bool
    normal_force: float
    contact_force: np.ndarray
    contact_point: np.ndarray
    surface_normal: np.ndarray
    contact_normal: np.ndarray
    tip_position: np.ndarray
    sensor_rotation: np.ndarray
    roll: float
    pitch: float
    wheel_loads: np.ndarray
    caster_loads: np.ndarray


class World:
    """One PyBullet world (its own DIRECT client) built from a Scenario."""

    def __init__(self, scenario):
        """Build the world and put it in the scenario's initial state."""
        self.scenario = scenario
        self.surface = Surface(scenario.surface)
        self._dt = float(scenario.dt)
        self._limits = np.array(scenario.effort_limits.as_list(), dtype=float)
        self._limit_list = [float(v) for v in self._limits]
        self._neg_limit_list = [-v for v in self._limit_list]
        self._clip = tuple(zip(self._neg_limit_list, self._limit_list))
        d = scenario.disturbance
        # (amplitude, frequency) of the base disturbance, None when off.
        self._disturbance = ((d.amplitude, d.frequency)
                             if d.enabled and d.amplitude > 0.0 else None)
        self._cid = pb.connect(pb.DIRECT)
        self._closed = False
        try:
            self._build()
            self._saved = None
            self.reset()
        except Exception:
            self.close()
            raise

    # -- construction -------------------------------------------------------

    def _build(self):
        sc, cid = self.scenario, self._cid
        r = sc.robot
        pb.resetSimulation(physicsClientId=cid)
        pb.setGravity(0.0, 0.0, -sc.gravity, physicsClientId=cid)
        pb.setTimeStep(self._dt, physicsClientId=cid)
        pb.setPhysicsEngineParameter(numSolverIterations=sc.solver_iterations,
                                     deterministicOverlappingPairs=1,
                                     physicsClientId=cid)
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        self.ground_id = pb.createMultiBody(0.0, plane, physicsClientId=cid)
        fd, path = tempfile.mkstemp(suffix='.urdf', prefix='mobman_')
        try:
            with os.fdopen(fd, 'w', encoding='utf-8') as f:
                f.write(generate_urdf(r))
            flags = pb.URDF_USE_IMPLICIT_CYLINDER | pb.URDF_USE_INERTIA_FROM_FILE
            self.robot_id = pb.loadURDF(path, [0, 0, r.wheel_radius], flags=flags,
                                        physicsClientId=cid)
        finally:
            os.unlink(path)
        self.surface_id = self.surface.create_body(pb, cid)

        self.joint_index = {}
        self.link_index = {'base_link': -1}
        for j in range(pb.getNumJoints(self.robot_id, physicsClientId=cid)):
            info = pb.getJointInfo(self.robot_id, j, physicsClientId=cid)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
        self._effort_idx = [self.joint_index[n] for n in EFFORT_JOINTS]
        self._read_idx = tuple(self._effort_idx + [self.joint_index[SENSOR_JOINT]])
        self._tool = self.link_index[TOOL_LINK]
        self._wheels = [self.link_index[n] for n in WHEEL_LINKS]
        self._casters = [self.link_index[n] for n in CASTER_LINKS]

        for link in self.link_index.values():
            pb.changeDynamics(self.robot_id, link, linearDamping=0.0, angularDamping=0.0,
                              maxJointVelocity=1000.0, physicsClientId=cid)
            if link != self._tool:
                pb.setCollisionFilterPair(self.robot_id, self.surface_id, link, -1, 0,
                                          physicsClientId=cid)
        for link in self._wheels:
            pb.changeDynamics(self.robot_id, link, lateralFriction=r.wheel_friction,
                              rollingFriction=0.0, spinningFriction=0.0,
                              physicsClientId=cid)
        for link in self._casters:
            pb.changeDynamics(self.robot_id, link, lateralFriction=0.0,
                              rollingFriction=0.0, spinningFriction=0.0,
                              physicsClientId=cid)
        tool_kw = {}
        s = sc.surface
        if s.contact_stiffness > 0.0:
            tool_kw = {'contactStiffness': s.contact_stiffness,
                       'contactDamping': s.contact_damping}
        pb.changeDynamics(self.robot_id, self._tool, lateralFriction=0.0,
                          rollingFriction=0.0, spinningFriction=0.0,
                          physicsClientId=cid, **tool_kw)
        pb.changeDynamics(self.ground_id, -1, lateralFriction=r.ground_friction,
                          rollingFriction=0.0, spinningFriction=0.0, physicsClientId=cid)
        pb.changeDynamics(self.surface_id, -1, lateralFriction=0.0, rollingFriction=0.0,
                          spinningFriction=0.0, physicsClientId=cid)
        # Default velocity motors off: the joints are torque driven.
        n = len(self._effort_idx)
        pb.setJointMotorControlArray(self.robot_id, self._effort_idx, pb.VELOCITY_CONTROL,
                                     targetVelocities=[0.0] * n, forces=[0.0] * n,
                                     physicsClientId=cid)
        pb.enableJointForceTorqueSensor(self.robot_id, self.joint_index[SENSOR_JOINT], 1,
                                        physicsClientId=cid)
        # base_link frame (axle centre) relative to the base COM frame.
        self._com_offset = (r.chassis_com_x, 0.0, 0.0)
        self._com_x = float(r.chassis_com_x)
        tool_mass, tool_com = link_inertias(r)['tool'][:2]
        self._tool_com_z = float(tool_com[2])
        self.tool_mass = tool_mass

    # -- public API ---------------------------------------------------------

    @property
    def t(self):
        """Return the simulated time (s) since the last reset."""
        return self._t

    @property
    def dt(self):
        """Return the fixed step (s)."""
        return self._dt

    @property
    def effort_limits(self):
        """Return the physical effort limits [tau_l, tau_r, tau_1, tau_2, tau_3]."""
        return self._limits.copy()

    @property
    def client_id(self):
        """Return the PyBullet physicsClientId of this world."""
        return self._cid

    def reset(self):
        """Put the world in the scenario's initial state; t = 0."""
        if self._saved is None:
            self._place_initial()
            self._saved = pb.saveState(physicsClientId=self._cid)
        else:
            pb.restoreState(stateId=self._saved, physicsClientId=self._cid)
        self._t = 0.0
        self._steps = 0
        self._applied = (0.0,) * 5
        self._tool_push = None
        self._theta = None
        self._read()
        # The sensor reads zero before the first step (the paper's lambda(0)).
        self._row = self._row[:16] + (0.0,) * 6

    def apply_efforts(self, tau):
        """
        Set the efforts for the next step; return them as saturated.

        ``tau = [tau_l, tau_r, tau_1, tau_2, tau_3]`` (N m, N m, N m, N m, N).
        Each is clipped to the world's physical limit and held for the
        following ``step()`` calls until changed.
        """
        self.set_efforts(tau)
        return np.array(self._applied)

    def set_efforts(self, tau):
        """
        Do what apply_efforts does, without building the returned array.

        For a closed loop that does not look at the saturated efforts; raises
        ValueError (and keeps the previous efforts) as apply_efforts does.
        """
        if type(tau) is np.ndarray and tau.dtype is _FLOAT64 and tau.shape == (5,):
            vals = tau.tolist()     # the same Python floats as float(v), faster
        else:
            try:
                vals = [float(v) for v in tau]
            except TypeError:
                raise ValueError('efforts must be 5 finite numbers, got %r' % (tau,))
            if len(vals) != 5:
                raise ValueError('efforts must be 5 finite numbers, got %r' % (tau,))
        # A sum of five finite numbers is finite unless it overflows; only
        # then (or with a NaN or inf among them) check one by one.
        if not _isfinite(vals[0] + vals[1] + vals[2] + vals[3] + vals[4]):
            if not all(_isfinite(v) for v in vals):
                raise ValueError('efforts must be 5 finite numbers, got %r' % (tau,))
        # Clipped one by one, written out (a hot path); a tuple, as state()
        # and sensor_values() hand it out as it is.
        v0, v1, v2, v3, v4 = vals
        (l0, h0), (l1, h1), (l2, h2), (l3, h3), (l4, h4) = self._clip
        self._applied = (l0 if v0 < l0 else h0 if v0 > h0 else v0,
                         l1 if v1 < l1 else h1 if v1 > h1 else v1,
                         l2 if v2 < l2 else h2 if v2 > h2 else v2,
                         l3 if v3 < l3 else h3 if v3 > h3 else v3,
                         l4 if v4 < l4 else h4 if v4 > h4 else v4)

    def step(self):
        """Advance one dt with the current efforts and the base disturbance."""
        cid, rid = self._cid, self.robot_id
        _set_motors(rid, self._effort_idx, _TORQUE_CONTROL, forces=self._applied,
                    physicsClientId=cid)
        if self._disturbance is not None:
            amplitude, frequency = self._disturbance
            w = frequency * self._t
            _apply_force(rid, -1, [amplitude * _sin(w), amplitude * _cos(w), 0.0],
                         self._axle, _WORLD_FRAME, cid)
        if self._tool_push is not None:
            com = pb.getLinkState(rid, self._tool, physicsClientId=cid)[0]
            _apply_force(rid, self._tool, self._tool_push, com, _WORLD_FRAME, cid)
        _step_simulation(cid)
        self._steps += 1
        self._t = self._steps * self._dt
        self._read()

    def push_tool(self, force=None):
        """
        Push the tool with a world-frame force (N) at every step until cleared.

        A fault injector: a bump that lifts the tip off the surface. None clears.
        """
        if force is None:
            self._tool_push = None
            return
        f = [float(v) for v in force]
        if len(f) != 3 or not all(math.isfinite(v) for v in f):
            raise ValueError('push_tool expects 3 finite numbers, got %r' % (force,))
        self._tool_push = f

    def disturbance_force(self, t=None):
        """Return the base disturbance force (world frame, N) at time t."""
        d = self.scenario.disturbance
        t = self._t if t is None else t
        if not d.enabled:
            return np.zeros(3)
        w = d.frequency * t
        return np.array([d.amplitude * math.sin(w), d.amplitude * math.cos(w), 0.0])

    def state(self):
        """Return the current WorldState."""
        a = _from_iter(self._row + self._applied, float, 27)
        # The frozen dataclass's __init__ sets its eight fields one by one
        # through object.__setattr__; filling __dict__ at once gives the same
        # object (same type, fields, equality) at a third of the cost.
        st = _new_object(WorldState)
        _set_attribute(st, '__dict__', {
            't': self._t, 'q': a[0:6], 'q_dot': a[6:12], 'wheel_angles': a[12:14],
            'wheel_rates': a[14:16], 'applied_efforts': a[22:27],
            'sensor_force': a[16:19], 'sensor_torque': a[19:22]})
        return st

    def sensor_values(self):
        """
        Return (t, row, applied): the numbers of state() as tuples of floats.

        ``row`` holds q (6), q_dot (6), wheel angles (2) and rates (2), sensor
        force (3) and torque (3) in that order; ``applied`` the saturated
        efforts (5). The same floats as state()'s arrays, without building
        them (for read_sensors and the in-process runner, once a step).
        """
        return self._t, self._row, self._applied

    def ground_truth(self):
        """Return the GroundTruth of the current state."""
        cid = self._cid
        cps = pb.getContactPoints(self.robot_id, self.surface_id, self._tool, -1,
                                  physicsClientId=cid)
        force = np.zeros(3)
        point = np.zeros(3)
        total = 0.0
        for cp in cps:
            fn = cp[9]
            total += fn
            force += fn * np.asarray(cp[7])
            point += fn * np.asarray(cp[6])
        in_contact = total > 0.0
        if in_contact:
            point /= total
            n_sim = force / np.linalg.norm(force)
            n_true = self.surface.normal(point[0], point[1])
        else:
            point[:] = np.nan
            n_sim = np.full(3, np.nan)
            n_true = np.full(3, np.nan)
        ls = pb.getLinkState(self.robot_id, self._tool, computeForwardKinematics=1,
                             physicsClientId=cid)
        rot = np.array(pb.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
        tip = np.asarray(ls[4]) + rot @ np.array([0.0, 0.0, self.scenario.robot.tool_length])
        _, orn = pb.getBasePositionAndOrientation(self.robot_id, physicsClientId=cid)
        roll, pitch, _ = pb.getEulerFromQuaternion(orn)
        return GroundTruth(t=self._t, in_contact=bool(in_contact), normal_force=float(total),
                           contact_force=force, contact_point=point, surface_normal=n_true,
                           contact_normal=n_sim, tip_position=tip, sensor_rotation=rot,
                           roll=roll, pitch=pitch,
                           wheel_loads=self._loads(self._wheels),
                           caster_loads=self._loads(self._casters))

    def contact_truth(self):
        """
        Return (normal_force, tilt): the cheap part of ground_truth for every step.

        normal_force is the total tip-surface normal force (N, >= 0); tilt the
        angle of the base's z axis from the vertical (rad).
        """
        cid = self._cid
        total = 0.0
        for cp in pb.getContactPoints(self.robot_id, self.surface_id, self._tool, -1,
                                      physicsClientId=cid):
            total += cp[9]
        _, orn = pb.getBasePositionAndOrientation(self.robot_id, physicsClientId=cid)
        czz = 1.0 - 2.0 * (orn[0] * orn[0] + orn[1] * orn[1])
        return total, math.acos(min(1.0, max(-1.0, czz)))

    @property
    def base_orientation(self):
        """Return the base's orientation (qx, qy, qz, qw) in the world: an IMU's reading."""
        return self._orn

    def read_contact_truth(self):
        """
        Return contact_truth() of the state read by the last step() or reset().

        The same numbers, cheaper: the tilt comes from the base orientation
        that step() already read, so only the contact points are queried.
        Valid while PyBullet's state is changed by nothing but this world's
        step() and reset() (the in-process runner); otherwise use
        contact_truth().
        """
        total = 0.0
        for cp in _get_contact_points(self.robot_id, self.surface_id, self._tool, -1,
                                      self._cid):
            total += cp[9]
        orn = self._orn
        qx, qy = orn[0], orn[1]
        czz = 1.0 - 2.0 * (qx * qx + qy * qy)
        return total, _acos(min(1.0, max(-1.0, czz)))

    def close(self):
        """Disconnect this world's PyBullet client (idempotent)."""
        if not self._closed:
            self._closed = True
            try:
                pb.disconnect(physicsClientId=self._cid)
            except pb.error:
                pass

    def __enter__(self):
        """Return self for ``with World(s) as w``."""
        return self

    def __exit__(self, *exc):
        """Close the world."""
        self.close()
        return False

    def __del__(self):
        """Close on garbage collection if still open."""
        try:
            self.close()
        except Exception:  # noqa: B902 - interpreter shutdown
            pass

    # -- internals ----------------------------------------------------------

    def _loads(self, links):
        out = np.zeros(len(links))
        for i, link in enumerate(links):
            for cp in pb.getContactPoints(self.robot_id, self.ground_id, link, -1,
                                          physicsClientId=self._cid):
                out[i] += cp[9]
        return out

    def _place_initial(self):
        sc, cid = self.scenario, self._cid
        ini, r = sc.initial, sc.robot
        psi = ini.theta + math.pi / 2
        orn = pb.getQuaternionFromEuler([0.0, 0.0, psi])
        c, s = math.cos(psi), math.sin(psi)
        off = np.array([c * self._com_offset[0], s * self._com_offset[0], 0.0])
        axle = np.array([ini.x, ini.y, r.wheel_radius])
        w = ini.theta_dot
        v_com = np.array([ini.x_dot, ini.y_dot, 0.0]) + np.cross([0.0, 0.0, w], off)
        pb.resetBasePositionAndOrientation(self.robot_id, (axle + off).tolist(), orn,
                                           physicsClientId=cid)
        pb.resetBaseVelocity(self.robot_id, v_com.tolist(), [0.0, 0.0, w],
                             physicsClientId=cid)
        v = -ini.x_dot * math.sin(ini.theta) + ini.y_dot * math.cos(ini.theta)
        rates = [(v - r.half_axle * w) / r.wheel_radius,
                 (v + r.half_axle * w) / r.wheel_radius,
                 ini.theta1_dot, ini.theta2_dot, ini.theta3_dot]
        values = [0.0, 0.0, ini.theta1, ini.theta2, ini.theta3]
        for j, q0, v0 in zip(self._effort_idx, values, rates):
            pb.resetJointState(self.robot_id, j, q0, v0, physicsClientId=cid)

    def _read(self):
        cid, rid = self._cid, self.robot_id
        pos, orn = _get_base_pose(rid, cid)
        lin, ang = _get_base_velocity(rid, cid)
        qx, qy, qz, qw = orn
        self._orn = orn                     # for read_contact_truth's tilt
        # Rotation of the COM offset (base x axis) and the yaw of the base.
        r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
        r10 = 2.0 * (qx * qy + qz * qw)
        r20 = 2.0 * (qx * qz - qy * qw)
        ox = self._com_x
        o0, o1, o2 = r00 * ox, r10 * ox, r20 * ox
        ax, ay, az = pos[0] - o0, pos[1] - o1, pos[2] - o2
        self._axle = [ax, ay, az]
        wx, wy, wz = ang
        # v_axle = v_com + w x (axle - com) = v_com - w x off
        vx = lin[0] - (wy * o2 - wz * o1)
        vy = lin[1] - (wz * o0 - wx * o2)
        raw = _atan2(r10, r00) - _HALF_PI
        prev = self._theta
        if prev is None:
            prev = self.scenario.initial.theta
        theta = prev + ((raw - prev + _PI) % _TWO_PI - _PI)    # unwrapped
        self._theta = theta
        j0, j1, j2, j3, j4, j5 = _get_joint_states(rid, self._read_idx, cid)
        f = j5[2]
        # PyBullet reports the wrench the sensor applies to the tool at the
        # tool's COM; the sensor sees the opposite, taken about its origin:
        # M_origin = M_com + r_com x F with r_com = (0, 0, cz).
        fx, fy, fz = -f[0], -f[1], -f[2]
        cz = self._tool_com_z
        # q, q_dot, wheel angles and rates, sensor force and torque: the
        # first 22 values of state()'s array (the applied efforts follow).
        self._row = (ax, ay, theta, j2[0], j3[0], j4[0],
                     vx, vy, wz, j2[1], j3[1], j4[1],
                     j0[0], j1[0], j0[1], j1[1],
                     fx, fy, fz, -f[3] - cz * fy, -f[4] + cz * fx, -f[5])
