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
The runner's hot path gives the numbers of the NumPy path it replaced, bit for bit.

The reference functions below are the code that read_sensors and
from_sensors ran before the float fast path; the in-process runner, the
simulator node and the controller node must feed the law the same floats.
"""

import math

from mobman_control.law import ForceMotionLaw
from mobman_control.law_setup import law_setup
from mobman_control.measurement import (contact_force_world, from_sensors,
                                        MeasurementError, yaw_from_quaternion)
from mobman_control.params import load_config
from mobman_experiment.recorder import Recorder
from mobman_experiment.runner import desired_q, measurement_of, run
from mobman_sim.scenario import load_scenario
from mobman_sim.sensors import read_sensors, SensorReadings
from mobman_sim.share import package_file as default_path
from mobman_sim.world import EFFORT_JOINTS, World
import numpy as np
import pybullet as pb
import pytest

NAN, INF = float('nan'), float('inf')


def scenario():
    """Return the paper scenario."""
    return load_scenario(default_path('config', 'scenarios', 'paper.yaml'))


def config():
    """Return the default controller configuration."""
    return load_config(default_path('config', 'controller.yaml'))


def bits(values):
    """Return the bytes of float64 values: equal bits, -0.0 and NaN payloads included."""
    return np.asarray(values, dtype=np.float64).tobytes()


def reference_from_sensors(t, base_pose, base_twist, arm_positions, arm_velocities,
                           sensor_force, tool_mass):
    """Return from_sensors as it was written on NumPy arrays (t, q, q_dot, force)."""
    x, y, _, qx, qy, qz, qw = base_pose
    psi = yaw_from_quaternion(qx, qy, qz, qw)
    theta = psi - 0.5 * math.pi
    vf, vl, wz = base_twist[0], base_twist[1], base_twist[5]
    cpsi, spsi = math.cos(psi), math.sin(psi)
    q = np.array([x, y, theta, arm_positions[0], arm_positions[1], arm_positions[2]])
    q_dot = np.array([cpsi * vf - spsi * vl, spsi * vf + cpsi * vl, wz,
                      arm_velocities[0], arm_velocities[1], arm_velocities[2]])
    force = contact_force_world(q, sensor_force, tool_mass)
    values = np.concatenate((q, q_dot, force, [t]))
    if not np.all(np.isfinite(values)):
        raise MeasurementError('non-finite value in the state or the wrench')
    return float(t), q, q_dot, force


def reference_read_sensors(world):
    """Return read_sensors as it was written on world.state()'s arrays."""
    st = world.state()
    x, y, theta = float(st.q[0]), float(st.q[1]), float(st.q[2])
    psi = theta + 0.5 * math.pi
    c, s = math.cos(psi), math.sin(psi)
    vx, vy = float(st.q_dot[0]), float(st.q_dot[1])
    pose = (x, y, float(world.scenario.robot.wheel_radius),
            0.0, 0.0, math.sin(0.5 * psi), math.cos(0.5 * psi))
    twist = (c * vx + s * vy, -s * vx + c * vy, 0.0, 0.0, 0.0, float(st.q_dot[2]))
    positions = (float(st.wheel_angles[0]), float(st.wheel_angles[1]),
                 float(st.q[3]), float(st.q[4]), float(st.q[5]))
    velocities = (float(st.wheel_rates[0]), float(st.wheel_rates[1]),
                  float(st.q_dot[3]), float(st.q_dot[4]), float(st.q_dot[5]))
    t = int(round(st.t * 1e9)) / 1e9
    return SensorReadings(
        t=t, base_pose=pose, base_twist=twist, joint_names=EFFORT_JOINTS,
        joint_positions=positions, joint_velocities=velocities,
        joint_efforts=tuple(float(v) for v in st.applied_efforts),
        wrench_force=tuple(float(v) for v in st.sensor_force),
        wrench_torque=tuple(float(v) for v in st.sensor_torque),
        base_orientation=tuple(pb.getBasePositionAndOrientation(
            world.robot_id, physicsClientId=world._cid)[1]))


def random_inputs(rng, n):
    """Yield n from_sensors argument tuples over wide ranges, with zeros and signs."""
    for k in range(n):
        scale = 10.0 ** rng.uniform(-12, 4, 8)
        x, y = (rng.standard_normal(2) * scale[0]).tolist()
        if k % 3:       # odometry as the simulator writes it: a yaw quaternion
            half = 0.5 * rng.uniform(-50.0, 50.0)
            quat = (0.0, 0.0, math.sin(half), math.cos(half))
        else:           # or any quaternion
            quat = tuple(rng.standard_normal(4).tolist())
        twist = tuple((rng.standard_normal(6) * scale[1]).tolist())
        arm = tuple(rng.uniform(-20.0, 20.0, 2).tolist()) + (float(rng.normal() * scale[2]),)
        rates = tuple((rng.standard_normal(3) * scale[3]).tolist())
        force = tuple((rng.standard_normal(3) * scale[4]).tolist())
        if k % 7 == 0:  # exact zeros and negative zeros where the sensors give them
            force = (0.0, -0.0, 0.0) if k % 2 else (-0.0, 0.0, -0.0)
            rates = (0.0, -0.0, 0.0)
        t = round(float(rng.uniform(0.0, 100.0)) * 1e9) / 1e9
        yield t, (x, y, 0.5) + quat, twist, arm, rates, force, 0.05


def test_from_sensors_matches_the_numpy_original_bit_for_bit():
    rng = np.random.default_rng(20260101)
    for args in random_inputs(rng, 20000):
        t, q, q_dot, force = reference_from_sensors(*args)
        m = from_sensors(*args)
        assert m.t == t
        assert type(m.q) is np.ndarray and m.q.shape == (6,)
        got = (bits(m.q), bits(m.q_dot), bits(m.force))
        assert got == (bits(q), bits(q_dot), bits(force)), args


def test_from_sensors_refuses_non_finite_values_as_before():
    good = (1.0, (1.0, 2.0, 0.5, 0.0, 0.0, 0.6, 0.8), (0.1, 0.2, 0.0, 0.0, 0.0, 0.3),
            (1.5, 1.4, 0.05), (0.1, -0.1, 0.01), (1.0, 2.0, -10.0), 0.05)
    # Every value that reaches the measurement, as NaN and as inf.
    slots = [(0, None), (1, 0), (1, 1), (2, 0), (2, 1), (2, 5), (3, 0), (3, 1), (3, 2),
             (4, 0), (4, 1), (4, 2), (5, 0), (5, 1), (5, 2)]
    for bad in (NAN, INF, -INF):
        for arg, i in slots:
            args = list(good)
            if i is None:
                args[arg] = bad
            else:
                v = list(args[arg])
                v[i] = bad
                args[arg] = tuple(v)
            with pytest.raises(ValueError) as new:
                from_sensors(*args)
            with pytest.raises(ValueError) as old:
                reference_from_sensors(*args)
            assert type(new.value) is type(old.value), (bad, arg, i)
    # Finite values whose sum overflows are still finite values.
    big = (1e308, 1e308, 0.5, 0.0, 0.0, 0.6, 0.8)
    m = from_sensors(1.0, big, *good[2:])
    assert bits(m.q) == bits(reference_from_sensors(1.0, big, *good[2:])[1])


def drive(world, steps, rng):
    """Step the world with random efforts; yield after every step."""
    for _ in range(steps):
        world.apply_efforts(rng.uniform(-20.0, 20.0, 5) * [1.0, 1.0, 1.0, 1.0, 0.5])
        world.step()
        yield


def test_read_sensors_and_world_fast_methods_match_the_originals():
    rng = np.random.default_rng(3)
    with World(scenario()) as world:
        assert read_sensors(world) == reference_read_sensors(world)   # at reset
        for _ in drive(world, 300, rng):
            r = read_sensors(world)
            assert r == reference_read_sensors(world)
            assert bits(r.base_pose + r.base_twist) == bits(
                reference_read_sensors(world).base_pose
                + reference_read_sensors(world).base_twist)
            t, row, applied = world.sensor_values()
            st = world.state()
            assert t == st.t
            assert bits(row + applied) == bits(np.concatenate(
                (st.q, st.q_dot, st.wheel_angles, st.wheel_rates, st.sensor_force,
                 st.sensor_torque, st.applied_efforts)))
            assert world.read_contact_truth() == world.contact_truth()


def test_set_efforts_is_apply_efforts_without_the_array():
    with World(scenario()) as a, World(scenario()) as b:
        for tau in ([100.0, -100.0, 5.0, -1e3, 1e3], np.array([1.0, 2.0, 3.0, 4.0, 5.0]),
                    (1, 2, 3, 4, 5), np.array([1e308, 1e308, 0.0, 0.0, -1e308])):
            assert b.set_efforts(tau) is None
            np.testing.assert_array_equal(a.apply_efforts(tau), b.state().applied_efforts)
            a.step()
            b.step()
            assert bits(a.sensor_values()[1]) == bits(b.sensor_values()[1])
        before = b.sensor_values()[2]
        for bad in ([0.0, NAN, 0.0, 0.0, 0.0], np.array([0.0, 0.0, INF, 0.0, 0.0]),
                    [0.0, 0.0, 0.0]):
            with pytest.raises(ValueError):
                b.set_efforts(bad)
            assert b.sensor_values()[2] == before


def reference_run(sc, cfg, duration):
    """Return the Recorder of the runner's loop as written before the fast path."""
    geometry, reference, dt = law_setup(sc)
    law = ForceMotionLaw(cfg, geometry, reference, dt)
    rec = Recorder(dt, record_every=1, contact_threshold=cfg.contact_threshold)
    with World(sc) as world:
        for _ in range(int(round(duration / dt))):
            meas = measurement_of(read_sensors(world), geometry.tool_mass, cfg.force_tilt)
            tau = law.step(meas)
            if not np.all(np.isfinite(tau)):
                tau = np.zeros(5)
            world.apply_efforts(tau)
            normal_force, tilt = world.contact_truth()
            gt = {'force': normal_force, 'in_contact': normal_force > 0.0, 'tilt': tilt,
                  'alpha': sc.surface.alpha}
            rec.record(meas.t, meas.q, desired_q(law.reference, meas.t), law.telemetry.force,
                       reference.force, law.alpha_hat, tau, law.c_hat, law.omega_hat,
                       law.eta, truth=gt)
            world.step()
    return rec


def test_runner_matches_the_reference_loop_bit_for_bit():
    sc, cfg = scenario(), config()
    ref = reference_run(sc, cfg, 1.0).as_matrix()
    got = run(sc, cfg, duration=1.0, record_every=1).recorder.as_matrix()
    assert ref.shape == got.shape
    assert bits(ref) == bits(got)
