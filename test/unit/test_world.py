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

"""Tests of the simulated world: torque control, rolling, sensing, determinism."""

import hashlib
import math
import struct

from mobman_sim.model_figure import robot_com
from mobman_sim.robot_description import platform_layout
from mobman_sim.scenario import load_scenario, paper_scenario_path
from mobman_sim.world import World, WorldState
import numpy as np
import pybullet as pb
import pytest

HALF_PI = 0.5 * math.pi
G = 9.81


def scenario(**over):
    """Return the paper scenario with dotted overrides (``a__b`` for ``a.b``)."""
    return load_scenario(paper_scenario_path(),
                         {k.replace('__', '.'): v for k, v in over.items()})


def on_circle(**over):
    """Return a scenario that starts on the desired circle with its velocity."""
    base = {'initial__x': 2.0, 'initial__y': 0.0, 'initial__theta': 0.0,
            'initial__x_dot': 0.0, 'initial__y_dot': 2.0, 'initial__theta_dot': 1.0,
            'disturbance__enabled': False}
    base.update(over)
    return scenario(**base)


def fix_base(world):
    """Weld the base to the world where it stands (for joint-level tests)."""
    cid, rid = world.client_id, world.robot_id
    pos, orn = pb.getBasePositionAndOrientation(rid, physicsClientId=cid)
    return pb.createConstraint(rid, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                               pos, childFrameOrientation=orn, physicsClientId=cid)


def arm_hold(s, th3=None, push=None):
    """Return arm efforts: PD on theta1, theta2; theta3 PD or a constant push."""
    q, qd = s.q, s.q_dot
    t1 = 400.0 * (HALF_PI - q[3]) - 40.0 * qd[3]
    t2 = 400.0 * (HALF_PI - q[4]) - 40.0 * qd[4]
    if push is not None:
        t3 = push
    else:
        t3 = 2000.0 * (th3 - q[5]) - 60.0 * qd[5] - 0.55 * G * math.sin(q[4])
    return [t1, t2, t3]


class WheelSpeedPI:
    """A wheel-speed PI loop in torque mode (what a motor drive would do)."""

    def __init__(self, rates, kp=40.0, ki=400.0, dt=0.001):
        """Track the [left, right] wheel ``rates``."""
        self.rates, self.kp, self.ki, self.dt = rates, kp, ki, dt
        self.integral = [0.0, 0.0]

    def __call__(self, s):
        """Return the wheel torques for state ``s``."""
        out = []
        for i in range(2):
            e = self.rates[i] - s.wheel_rates[i]
            self.integral[i] += e * self.dt
            out.append(self.kp * e + self.ki * self.integral[i])
        return out


def circle_rates(sc):
    """Return the [left, right] wheel rates of the desired circle."""
    r, half = sc.robot.wheel_radius, sc.robot.half_axle
    v, w = sc.desired.radius * sc.desired.rate, sc.desired.rate
    return ((v - half * w) / r, (v + half * w) / r)


def contract_sensor_rotation(q):
    """Return the sensor rotation the contract (docs/architecture.md) gives."""
    a = q[2] + q[3]
    z = np.array([math.cos(q[4]) * math.cos(a), math.cos(q[4]) * math.sin(a),
                  -math.sin(q[4])])
    x = np.array([-math.sin(q[4]) * math.cos(a), -math.sin(q[4]) * math.sin(a),
                  -math.cos(q[4])])
    return np.column_stack((x, np.cross(z, x), z))


def contract_tip(q, sc):
    """Return the tip position chi of the contract's formula."""
    r = sc.robot
    f = np.array([-math.sin(q[2]), math.cos(q[2]), 0.0])
    a = q[2] + q[3]
    shoulder = (np.array([q[0], q[1], r.arm_base_height + 2 * r.l1])
                + r.arm_offset * f)
    reach = 2 * r.l2 + q[5] + r.tool_length
    return shoulder + reach * np.array([math.cos(q[4]) * math.cos(a),
                                        math.cos(q[4]) * math.sin(a), -math.sin(q[4])])


def sensor_normal_force(world, s, g):
    """Return the normal force derived from the sensor, as the contract says."""
    f = contract_sensor_rotation(s.q) @ s.sensor_force - world.tool_mass * np.array(
        [0.0, 0.0, -G])
    return float(f @ g.contact_normal)


def test_reset_gives_the_paper_initial_state():
    with World(scenario()) as w:
        s = w.state()
        assert s.t == 0.0 and w.dt == 0.001
        np.testing.assert_allclose(s.q, [2.0, 0.0, HALF_PI, HALF_PI, HALF_PI, 0.1],
                                   atol=1e-12)
        np.testing.assert_allclose(s.q_dot, [0.5, 0, 0, 0, 0, 0], atol=1e-12)
        # theta = pi/2: forward is (-1, 0); x_dot = +0.5 rolls backwards.
        np.testing.assert_allclose(s.wheel_rates, [-1.0, -1.0], atol=1e-12)
        np.testing.assert_array_equal(s.sensor_force, np.zeros(3))
        g = w.ground_truth()
        np.testing.assert_allclose(g.tip_position, [1.5, 0.0, 1.05], atol=1e-6)
        assert abs(w.surface.phi(g.tip_position)) < 1e-6
        for _ in range(50):
            w.step()
        s = w.state()
        assert s.t == pytest.approx(0.05, abs=1e-12)
        assert s.q_dot[0] > 0.45
        # Rolling: backwards at 0.5 m/s is wheel rate -1 rad/s.
        np.testing.assert_allclose(s.wheel_rates, -s.q_dot[0] / 0.5, atol=0.02)
        w.reset()
        s = w.state()
        assert s.t == 0.0
        np.testing.assert_allclose(s.q_dot[:3], [0.5, 0.0, 0.0], atol=1e-12)


def test_efforts_saturate_at_the_physical_limits():
    with World(scenario()) as w:
        applied = w.apply_efforts([100.0, -100.0, 5.0, -1e3, 1e3])
        np.testing.assert_array_equal(applied, [20.0, -20.0, 5.0, -30.0, 50.0])
        w.step()
        np.testing.assert_array_equal(w.state().applied_efforts, applied)
        with pytest.raises(ValueError):
            w.apply_efforts([0.0, 0.0, float('nan'), 0.0, 0.0])
        with pytest.raises(ValueError):
            w.apply_efforts([0.0, 0.0, 0.0])
        with pytest.raises(ValueError):
            w.apply_efforts(np.array([0.0, float('inf'), 0.0, 0.0, 0.0]))
        with pytest.raises(ValueError):
            w.apply_efforts(np.zeros(4))
        # Finite values whose sum overflows are still accepted, then clipped.
        np.testing.assert_array_equal(w.apply_efforts(np.array([1e308, 1e308, 0, 0, -1e308])),
                                      [20.0, 20.0, 0.0, 0.0, -50.0])
        np.testing.assert_array_equal(w.apply_efforts(np.array([1, 2, 3, 4, 5])),
                                      [1.0, 2.0, 3.0, 4.0, 5.0])
        # State arrays are fresh on every call.
        s1, s2 = w.state(), w.state()
        s1.q[0] += 1.0
        assert s2.q[0] == s1.q[0] - 1.0
        assert repr(s2).startswith('WorldState(t=')


def test_default_motors_are_off():
    # A joint started moving keeps its speed when no effort is applied.
    with World(scenario(initial__theta3=0.0, initial__x_dot=0.0,
                        initial__theta1_dot=1.0, disturbance__enabled=False)) as w:
        fix_base(w)
        for _ in range(300):
            w.step()
        assert w.state().q_dot[3] == pytest.approx(1.0, rel=1e-3)


def test_joint_torque_gives_the_inertia_predicted_acceleration():
    sc = scenario(initial__theta3=0.0, initial__x_dot=0.0, disturbance__enabled=False)
    r = sc.robot
    # About the vertical theta1 axis, links 2, 3 and the tool hang on the axis.
    i_theta1 = r.link1_inertia + 0.02 * r.link2_inertia + 0.02 * r.link3_inertia + 1e-5
    # About the theta2 axis at theta3 = 0 (link 3's COM 0.15 m, tool's 0.38 m out).
    i_theta2 = (r.link2_inertia + r.link3_inertia + r.link3_mass * 0.15 ** 2
                + 1e-4 + r.tool_mass * (2 * r.l2 + r.tool_length - r.tip_radius) ** 2)
    m_theta3 = r.link3_mass + r.tool_mass
    cases = [(2, 5.0, 5.0 / i_theta1), (3, 4.0, 4.0 / i_theta2),
             (4, 3.0, 3.0 / m_theta3 + G)]
    for joint, effort, expected in cases:
        with World(sc) as w:
            fix_base(w)
            tau = [0.0] * 5
            tau[joint] = effort
            w.apply_efforts(tau)
            for _ in range(20):
                w.step()
            acc = w.state().q_dot[joint + 1] / w.t
            assert acc == pytest.approx(expected, rel=0.01), joint


def test_q_is_the_axle_centre_and_the_tip_follows_the_contract():
    sc = scenario()
    with World(sc) as w:
        for k in range(400):
            s = w.state()
            w.apply_efforts([3.0, -2.0] + arm_hold(s, th3=0.05 + 1e-4 * k))
            w.step()
        s = w.state()
        cid, rid = w.client_id, w.robot_id
        left = pb.getLinkState(rid, w.link_index['wheel_left_link'], 0, 1,
                               physicsClientId=cid)[4]
        right = pb.getLinkState(rid, w.link_index['wheel_right_link'], 0, 1,
                                physicsClientId=cid)[4]
        mid = 0.5 * (np.array(left) + np.array(right))
        np.testing.assert_allclose(s.q[:2], mid[:2], atol=1e-6)
        axle = np.array(left) - np.array(right)
        # The axle (left - right) points left of f = (-sin, cos): (-cos, -sin).
        heading = math.atan2(-axle[1], -axle[0])
        assert s.q[2] == pytest.approx(heading + 2 * math.pi * round(
            (s.q[2] - heading) / (2 * math.pi)), abs=1e-6)
        g = w.ground_truth()
        np.testing.assert_allclose(g.tip_position, contract_tip(s.q, sc), atol=2e-4)
        np.testing.assert_allclose(g.sensor_rotation, contract_sensor_rotation(s.q),
                                   atol=2e-3)


def test_nonholonomic_constraint_holds_on_the_circle():
    sc = on_circle(initial__theta3=0.0)
    rates = circle_rates(sc)
    worst_side, worst_radius = 0.0, 0.0
    wheels = WheelSpeedPI(rates)
    with World(sc) as w:
        for _ in range(3000):
            s = w.state()
            w.apply_efforts(wheels(s) + arm_hold(s, th3=0.0))
            w.step()
            x, y, th = s.q[:3]
            xd, yd = s.q_dot[:2]
            side = xd * math.cos(th) + yd * math.sin(th)
            forward = -xd * math.sin(th) + yd * math.cos(th)
            worst_side = max(worst_side, abs(side) / abs(forward))
            worst_radius = max(worst_radius, abs(math.hypot(x, y) - 2.0) / 2.0)
        assert w.state().q[2] == pytest.approx(3.0, abs=0.05)
    assert worst_side < 0.01
    assert worst_radius < 0.02


def test_sensor_reads_the_static_contact_force():
    sc = scenario(initial__x_dot=0.0, disturbance__enabled=False)
    push = 8.0
    with World(sc) as w:
        for _ in range(1500):
            s = w.state()
            hold = [-50.0 * s.wheel_rates[0] - 200 * s.wheel_angles[0],
                    -50.0 * s.wheel_rates[1] - 200 * s.wheel_angles[1]]
            w.apply_efforts(hold + arm_hold(s, push=push))
            w.step()
        s, g = w.state(), w.ground_truth()
        assert g.in_contact
        lam = sensor_normal_force(w, s, g)
        assert lam == pytest.approx(g.normal_force, rel=0.01)
        # Statics along the stroke: lambda (n . d) = push + weight of link 3 and tool.
        d = contract_sensor_rotation(s.q)[:, 2]
        weight = (sc.robot.link3_mass + sc.robot.tool_mass) * G * (-d[2])
        assert g.normal_force * float(g.contact_normal @ -d) == pytest.approx(
            push + weight, rel=0.01)
        assert np.degrees(np.arccos(g.contact_normal @ g.surface_normal)) < 0.2


def test_sensor_reads_the_contact_force_while_driving_the_circle():
    sc = on_circle(initial__theta3=0.2)
    rates = circle_rates(sc)
    errors, forces = [], []
    wheels = WheelSpeedPI(rates)
    with World(sc) as w:
        for k in range(2500):
            s = w.state()
            w.apply_efforts(wheels(s) + arm_hold(s, push=5.0))
            w.step()
            if k >= 500:
                s, g = w.state(), w.ground_truth()
                assert g.in_contact
                errors.append(sensor_normal_force(w, s, g) - g.normal_force)
                forces.append(g.normal_force)
    forces = np.array(forces)
    assert forces.min() > 8.0
    assert np.max(np.abs(errors) / forces) < 0.01


def test_same_inputs_give_identical_states_bit_for_bit():
    sc = scenario()
    worlds = [World(sc), World(sc)]
    try:
        rng = np.random.default_rng(7)
        inputs = rng.uniform(-5.0, 5.0, size=(600, 5))
        traces = [[], []]
        # Interleaved: two clients in one process must not interfere.
        for u in inputs:
            for w, tr in zip(worlds, traces):
                w.apply_efforts(u)
                w.step()
                s = w.state()
                tr.append(np.concatenate([s.q, s.q_dot, s.sensor_force, s.sensor_torque]))
        a, b = np.array(traces[0]), np.array(traces[1])
        assert np.array_equal(a, b)
        assert np.ptp(a[:, 0]) > 0.01
        # reset() replays the same run.
        w = worlds[0]
        w.reset()
        replay = []
        for u in inputs:
            w.apply_efforts(u)
            w.step()
            s = w.state()
            replay.append(np.concatenate([s.q, s.q_dot, s.sensor_force, s.sensor_torque]))
        assert np.array_equal(np.array(replay), a)
    finally:
        for w in worlds:
            w.close()


# sha256 over every WorldState field of 3000 ticks of the paper scenario under
# fingerprint_efforts(k), recorded with the World of commit 4d89517 (before the
# tick was optimised), PyBullet 3.2.7. A change of paper.yaml or of the World's
# physics changes it: recompute it with the World of that commit, never from the
# code under test.
FINGERPRINT = 'bcfca18bc676a474b369d577c3969761c9145bc75c629b52913ba1e72c07a7bb'
FINGERPRINT_Q = ['0x1.4207e27865bdcp+1', '-0x1.65727e89d3670p-4', '0x1.82fb5bdf5a5c8p+0',
                 '0x1.4322d64e7b690p+1', '0x1.8077d940a95cap+0', '0x1.83ac0a73d0807p-3']


def fingerprint_efforts(k):
    """Return the fixed effort sequence of the fingerprint run (tool pushing)."""
    return [3.0 * math.sin(0.004 * k), -2.0 * math.cos(0.003 * k) + 1.0,
            4.0 * math.sin(0.01 * k), 2.0 * math.cos(0.007 * k),
            5.0 + 3.0 * math.sin(0.02 * k)]


@pytest.mark.parametrize('as_array', [False, True])
def test_states_match_the_recorded_fingerprint_bit_for_bit(as_array):
    h = hashlib.sha256()
    with World(scenario()) as w:
        for k in range(3000):
            s = w.state()
            for a in (s.q, s.q_dot, s.wheel_angles, s.wheel_rates, s.applied_efforts,
                      s.sensor_force, s.sensor_torque):
                h.update(a.tobytes())
            h.update(struct.pack('<d', s.t))
            u = fingerprint_efforts(k)
            w.apply_efforts(np.array(u) if as_array else u)
            w.step()
        s = w.state()
    assert isinstance(s, WorldState) and isinstance(s.q, np.ndarray)
    assert np.linalg.norm(s.sensor_force) > 1.0  # the tool is in contact
    assert [float(v).hex() for v in s.q] == FINGERPRINT_Q
    assert h.hexdigest() == FINGERPRINT


def test_wheel_loads_and_tilt_at_rest():
    sc = scenario(initial__x_dot=0.0, initial__theta3=0.0, disturbance__enabled=False)
    with World(sc) as w:
        for _ in range(500):
            s = w.state()
            w.apply_efforts([-20 * s.wheel_rates[0], -20 * s.wheel_rates[1]]
                            + arm_hold(s, th3=0.0))
            w.step()
        g = w.ground_truth()
        total = (sc.robot.platform_mass + sc.robot.link1_mass + sc.robot.link2_mass
                 + sc.robot.link3_mass + sc.robot.tool_mass) * G
        support = g.wheel_loads.sum() + g.caster_loads.sum()
        assert support == pytest.approx(total, rel=1e-3)
        # Pitch balance about the axle fixes the wheels' share (the outriggers
        # clear the ground); the left/right split of a four-point support is
        # statically indeterminate, so only its symmetry is checked loosely.
        masses = [(m, pos[0]) for _, m, pos in platform_layout(sc.robot)]
        masses += [(sc.robot.link1_mass + sc.robot.link2_mass + sc.robot.link3_mass
                    + sc.robot.tool_mass, sc.robot.arm_offset)]
        x_com = sum(m * x for m, x in masses) / sum(m for m, _ in masses)
        expected = total * (1.0 - x_com / sc.robot.front_caster_x)
        assert g.wheel_loads.sum() == pytest.approx(expected, rel=0.005)
        assert g.wheel_loads[0] == pytest.approx(g.wheel_loads[1], rel=0.1)
        # The rear outriggers clear the ground at rest.
        np.testing.assert_array_equal(g.caster_loads[2:], [0.0, 0.0])
        assert abs(g.roll) < 1e-3 and abs(g.pitch) < 1e-3


def test_robot_com_of_the_figure_is_the_simulated_one():
    sc = scenario()
    with World(sc) as w:
        cid, rid = w.client_id, w.robot_id
        mass = pb.getDynamicsInfo(rid, -1, physicsClientId=cid)[0]
        moment = mass * np.array(pb.getBasePositionAndOrientation(rid, physicsClientId=cid)[0])
        for j in range(pb.getNumJoints(rid, physicsClientId=cid)):
            m = pb.getDynamicsInfo(rid, j, physicsClientId=cid)[0]
            com = pb.getLinkState(rid, j, computeForwardKinematics=1, physicsClientId=cid)[0]
            mass += m
            moment += m * np.array(com)
        com = moment / mass
        s = w.state()
    # theta = pi/2 at t = 0: forward is -x.
    ahead = -(com[0] - s.q[0])
    assert (mass, ahead, com[2]) == pytest.approx(robot_com(sc.robot, sc.initial.theta3),
                                                  abs=1e-9)
    # The counterweighted chassis puts the robot's COM within 0.1 m of the axle.
    assert 0.0 < ahead < 0.1


def test_disturbance_is_the_papers_force():
    with World(scenario()) as w:
        np.testing.assert_allclose(w.disturbance_force(0.0), [0.0, 0.5, 0.0])
        np.testing.assert_allclose(w.disturbance_force(HALF_PI), [0.5, 0.0, 0.0],
                                   atol=1e-15)
    with World(scenario(disturbance__enabled=False)) as w:
        np.testing.assert_array_equal(w.disturbance_force(1.0), np.zeros(3))
