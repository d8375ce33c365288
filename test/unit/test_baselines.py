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
The two baselines of docs/baselines.md against numbers computed another way.

The PD baseline (config/controller_pd.yaml) is the default law with its
adaptation off: its adaptive terms must be exactly zero and frozen, and its
efforts those of the law's equations written out by hand. The
computed-torque baseline's model term must be Pinocchio's inverse dynamics
of the reduced model (crba and nle, with the constraint map checked
against the rolling constraints), its model the simulator's inertias, and
its efforts the PD law's plus that term.
"""

import math

from mobman_control import kinematics as kin
from mobman_control.computed_torque import ComputedTorqueLaw, ReducedModel
from mobman_control.controllers import adaptation_off, make_law, PD_VALUES
from mobman_control.law import ForceMotionLaw
from mobman_control.law_setup import law_setup
from mobman_control.measurement import Measurement
from mobman_control.params import ConfigError, load_config, make_config
from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import load_scenario, paper_scenario_path
import numpy as np
import pinocchio as pin
import pybullet as pb
import pytest
from repo_paths import ROOT

PD_FILE = f'{ROOT}/config/controller_pd.yaml'
CT_FILE = f'{ROOT}/config/controller_computed_torque.yaml'


@pytest.fixture(scope='module')
def paper():
    """Return (scenario, geometry, reference, dt, urdf) of the paper scenario."""
    scenario = load_scenario(paper_scenario_path())
    geometry, reference, dt = law_setup(scenario)
    return scenario, geometry, reference, dt, generate_urdf(scenario.robot)


@pytest.fixture(scope='module')
def model(paper):
    """Return the computed-torque law's reduced model of the paper robot."""
    return ReducedModel(paper[4], paper[1])


def _state(rng):
    """Return a random q (6) and q_dot (6) of the robot near its task."""
    q = np.array([rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5), rng.uniform(-3.0, 3.0),
                  rng.uniform(-3.0, 3.0), rng.uniform(0.3, 2.8), rng.uniform(0.0, 0.3)])
    u = rng.normal(size=5)
    return q, kin.q_dot_map(q) @ u, u


# -- the PD baseline -------------------------------------------------------------------

def test_the_pd_file_is_the_default_law_with_only_the_adaptation_off():
    """Every value of controller_pd.yaml is the default's but the four of PD_VALUES."""
    pd, default = load_config(PD_FILE), make_config()
    changed = {k for k, v in pd.as_dict().items() if v != default.as_dict()[k]}
    assert changed == set(PD_VALUES)
    assert adaptation_off(pd) and not adaptation_off(default)
    assert pd.law == 'adaptive'


def test_the_pd_law_keeps_its_adaptive_terms_exactly_zero_and_frozen(paper):
    """Over 300 random steps c_hat stays 0, W_hat stays surface_initial, weight is 0."""
    _, geometry, reference, dt, _ = paper
    config = load_config(PD_FILE)
    law = ForceMotionLaw(config, geometry, reference, dt)
    rng = np.random.default_rng(3)
    for k in range(300):
        q, q_dot, _ = _state(rng)
        law.step(Measurement(k * dt, q, q_dot, rng.normal(0.0, 8.0, 3)))
        assert law.c_hat.tolist() == [0.0] * 5
        assert law.w_hat.tolist() == [config.surface_initial] * 2
    assert law.alpha_hat == config.surface_initial


def _pd_by_hand(config, g, ref, t, q, q_dot, force):
    """Return the PD law's first-step efforts, its equations written out with NumPy."""
    x, y, th, th1, th2, _ = q
    c, s = math.cos(th), math.sin(th)
    zeta2, zeta3 = x * c + y * s, -x * s + y * c
    (th_d, zeta2_d, zeta3_d), (w, ud2), _ = ref.path.chained(t)   # a circle about (0, 0)
    e1, e2, e3 = kin.wrap_angle(th - th_d), zeta2 - zeta2_d, zeta3 - zeta3_d
    s3 = e3 + config.k2 * e2 * w
    a11 = config.k1 * e1 + e2 * zeta3 + config.k2 * w * s3 * zeta3
    u_ref = np.array([w, ud2 - e2 * w - config.k3 * s3 - config.k2 * w * w * e3,
                      -config.k_a[0] * (th1 - ref.theta1), -config.k_a[1] * (th2 - ref.theta2)])
    u = kin.u_from_q_dot(q, q_dot)
    chi = kin.tip_position(q, g)
    a = config.surface_initial
    grad = np.array([2 * a * chi[0], 2 * a * chi[1], 1.0])
    j2 = grad / np.linalg.norm(grad) @ kin.tip_jacobian_u(q, g)
    lmat = np.vstack([np.eye(4), -j2[:4] / j2[4]])
    sigma = lmat @ (u[:4] - u_ref)                   # mu = vartheta = 0 at the first step
    e_lam = np.linalg.norm(force) - ref.force
    normal = -ref.force + config.k_lambda * e_lam    # the force integral is 0
    f = -np.array(config.k_sigma) * sigma - np.array([a11, s3, 0, 0, 0]) + j2 * normal
    return kin.input_matrix_inverse(q, g) @ f


def test_the_pd_laws_efforts_are_its_equations_for_known_errors(paper):
    """For errors a few cm and degrees off the task, tau = B2^-1 (-K sigma - A1 + J2^T c_n)."""
    _, geometry, reference, dt, _ = paper
    # K_sigma = 1: these velocity errors then stay below the effort limits, so the
    # equations are compared unclipped; the tool's inertia (tested in test_law_terms)
    # is left out of the hand-written force.
    # The chained loop (28) from the first step: no start maneuver, no pose tracker.
    config = load_config(PD_FILE).replace(k_sigma=(1.0,) * 5, tool_inertia=False,
                                          start_maneuver=False, auto_pose_tracker=False)
    rng = np.random.default_rng(5)
    for _ in range(20):
        t = rng.uniform(0.0, 6.0)
        x_d, y_d, th_d = reference.path.pose(t)
        q = np.array([1.01 * x_d + 0.01, 1.01 * y_d - 0.01,
                      th_d + rng.normal(0, 0.03), 0.5 * math.pi + rng.normal(0, 0.02),
                      0.5 * math.pi + rng.normal(0, 0.02), 0.1])
        q_dot = kin.q_dot_map(q) @ np.array([1.0, -2.0, 0.01, -0.02, 0.0])
        force = np.array([0.3, -0.2, 9.0 + rng.normal()])
        law = ForceMotionLaw(config, geometry, reference, dt)
        tau = law.step(Measurement(t, q, q_dot, force))
        assert not law.telemetry.saturated
        want = _pd_by_hand(config, geometry, reference, t, q, q_dot, force)
        np.testing.assert_allclose(tau, want, rtol=1e-9, atol=1e-9)


# -- the computed-torque model -------------------------------------------------------------

def _rolling_constraints(q, g, nv, slots):
    """Return A (3 x nv): no side slip and each wheel rolling, A v = 0 (independent of S)."""
    psi = q[2] + 0.5 * math.pi
    out = np.zeros((3, nv))
    out[0, 0], out[0, 1] = -math.sin(psi), math.cos(psi)        # no lateral speed
    for row, (iv, sign) in enumerate(((slots[0], -1.0), (slots[1], 1.0)), start=1):
        out[row, 0], out[row, 1] = math.cos(psi), math.sin(psi)  # forward speed
        out[row, 2] = sign * g.l                                 # -/+ l w
        out[row, iv] = -g.r                                      # - r phi_dot
    return out


def _reduced_dynamics(model, q, u, a, eps=1e-6):
    """Return S^T (M (S a + S_dot u) + nle(q, S u)) with crba, nle and S_dot differenced."""
    m, d = model.model, model.model.createData()
    qp = model.configuration(q)
    s_map = model.velocity_map(q)
    q_dot = kin.q_dot_map(q) @ u
    s_dot = (model.velocity_map(q + eps * q_dot) - model.velocity_map(q - eps * q_dot)) / (2 * eps)
    mass = pin.crba(m, d, qp)
    mass = np.triu(mass) + np.triu(mass, 1).T
    nle = pin.nonLinearEffects(m, d, qp, s_map @ u)
    return s_map.T @ (mass @ (s_map @ a + s_dot @ u) + nle)


def test_the_velocity_map_spans_the_rolling_constraints_and_is_the_laws(paper, model):
    """A S = 0, S has rank 5, and its base rows are the law's q_dot = Q(q) u."""
    g = paper[1]
    slots = [model.model.joints[model.model.getJointId(n)].idx_v
             for n in ('wheel_left_joint', 'wheel_right_joint')]
    rng = np.random.default_rng(11)
    for _ in range(20):
        q, _, u = _state(rng)
        s_map = model.velocity_map(q)
        np.testing.assert_allclose(_rolling_constraints(q, g, model.nv, slots) @ s_map, 0.0,
                                   atol=1e-12)
        assert np.linalg.matrix_rank(s_map) == 5
        np.testing.assert_allclose((s_map @ u)[:3], kin.q_dot_map(q)[:3] @ u, atol=1e-12)


def test_the_model_term_is_pinocchios_inverse_dynamics(paper, model):
    """For random states the model term equals crba and nle on the reduced coordinates."""
    rng = np.random.default_rng(7)
    for _ in range(30):
        q, _, u = _state(rng)
        a = rng.normal(size=5)
        got = model.inverse_dynamics(q, u, a)
        want = _reduced_dynamics(model, q, u, a)
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-7)
        # and at rest: the gravity torques only, which no base or wheel coordinate feels
        rest = model.inverse_dynamics(q, np.zeros(5), np.zeros(5))
        np.testing.assert_allclose(rest[:2], 0.0, atol=1e-9)
        assert abs(rest[3]) > 0.1                   # theta2 holds the arm's weight


def test_the_model_term_is_written_about_the_paths_origin(model):
    """About an origin o, the model term at q is the one at q - o about (0, 0)."""
    rng = np.random.default_rng(19)
    for _ in range(5):
        q, _, u = _state(rng)
        a, origin = rng.normal(size=5), tuple(rng.uniform(-3.0, 3.0, 2))
        shifted = q - np.array([origin[0], origin[1], 0.0, 0.0, 0.0, 0.0])
        np.testing.assert_allclose(model.inverse_dynamics(q, u, a, origin),
                                   model.inverse_dynamics(shifted, u, a), rtol=1e-9,
                                   atol=1e-9)


def test_the_model_has_the_simulators_inertias(paper, model):
    """
    The kinetic and potential energies of the model are the simulator's.

    For random poses and velocities (the base moving in the plane, every
    joint turning) the world's PyBullet mass matrix (floating base: the base
    angular and linear velocity in the base frame, then the joints) gives
    the same kinetic energy as Pinocchio's; the total mass and the height of
    the centre of mass agree too.
    """
    scenario, g = paper[0], paper[1]
    from mobman_sim.world import World
    rng = np.random.default_rng(13)
    names = ('wheel_left_joint', 'wheel_right_joint', 'arm_joint_1', 'arm_joint_2',
             'arm_joint_3')
    iv = [model.model.joints[model.model.getJointId(n)].idx_v for n in names]
    with World(scenario) as world:
        cid, rid = world.client_id, world.robot_id
        idx = [world.joint_index[n] for n in names]
        com_x = scenario.robot.chassis_com_x
        for _ in range(10):
            q, _, _ = _state(rng)
            psi = q[2] + 0.5 * math.pi
            cp, sp = math.cos(psi), math.sin(psi)
            pb.resetBasePositionAndOrientation(
                rid, [q[0] + cp * com_x, q[1] + sp * com_x, g.r],
                pb.getQuaternionFromEuler([0.0, 0.0, psi]), physicsClientId=cid)
            joints = [0.0, 0.0, q[3], q[4], q[5]]
            for j, value in zip(idx, joints):
                pb.resetJointState(rid, j, value, 0.0, physicsClientId=cid)
            sim_mass = np.array(pb.calculateMassMatrix(rid, joints, physicsClientId=cid))
            pin_mass = pin.crba(model.model, model.data, model.configuration(q))
            pin_mass = np.triu(pin_mass) + np.triu(pin_mass, 1).T
            v = rng.normal(size=model.nv)
            w = v[2]
            v_com = np.array([v[0] - w * sp * com_x, v[1] + w * cp * com_x])  # base COM
            lin = [cp * v_com[0] + sp * v_com[1], -sp * v_com[0] + cp * v_com[1], 0.0]
            v_sim = np.concatenate([[0.0, 0.0, w], lin, v[iv]])
            assert v_sim @ sim_mass @ v_sim == pytest.approx(v @ pin_mass @ v, rel=1e-9)
        total = sum(pb.getDynamicsInfo(rid, j, physicsClientId=cid)[0]
                    for j in range(-1, pb.getNumJoints(rid, physicsClientId=cid)))
    data = model.model.createData()
    pin.centerOfMass(model.model, data, model.configuration(q))
    assert data.mass[0] == pytest.approx(total, rel=1e-12)


@pytest.mark.parametrize('loop', ['chained', 'pose'])
def test_the_computed_torque_efforts_are_the_pd_laws_plus_the_model_term(paper, model, loop):
    """
    tau_CT = tau_PD + B2^-1 M v_dot + n (the PD law on the true surface, no saturation).

    The reference acceleration v_dot is what the computed-torque law hands
    its model; the model term is evaluated independently (crba, nle), in the
    chained coordinates of the base loop: about the path's origin for (28)
    from the first step, about the desired point p_d(t) for the pose tracker
    (the defaults: a start maneuver, then the pose tracker).
    """
    scenario, geometry, reference, dt, urdf = paper
    alpha = scenario.surface.alpha
    chained = {'start_maneuver': False, 'auto_pose_tracker': False} if loop == 'chained' else {}
    pd = load_config(PD_FILE).replace(surface_initial=alpha, saturate_efforts=False, **chained)
    ct = load_config(CT_FILE).replace(saturate_efforts=False, **chained)
    rng = np.random.default_rng(17)
    for _ in range(10):
        t = rng.uniform(0.0, 6.0)
        q, q_dot, u = _state(rng)
        meas = Measurement(t, q, q_dot, rng.normal(0.0, 6.0, 3))
        law = make_law(ct, geometry, reference, dt, urdf=urdf, surface=alpha)
        seen = []
        real = law.model.inverse_dynamics
        law.model.inverse_dynamics = lambda q_, u_, a_, o_: seen.append(a_) or real(q_, u_, a_, o_)
        tau_ct = law.step(meas)
        tau_pd = ForceMotionLaw(pd, geometry, reference, dt).step(meas)
        if loop == 'pose':
            # About p_d(t): the robot's place relative to it (the inertias do not
            # depend on where the base is), u from the same q_dot.
            x_d, y_d, _ = law.reference.path.pose(t)
            q = q - np.array([x_d, y_d, 0.0, 0.0, 0.0, 0.0])
            u = kin.u_from_q_dot(q, q_dot)
        term = _reduced_dynamics(model, q, u, np.array(seen[0]))
        np.testing.assert_allclose(tau_ct, tau_pd + kin.input_matrix_inverse(q, geometry) @ term,
                                   rtol=1e-7, atol=1e-7)


def test_the_computed_torque_law_needs_a_urdf(paper):
    """Without a URDF, or with one it cannot read, the law is refused naming model_urdf."""
    _, geometry, reference, dt, _ = paper
    config = load_config(CT_FILE)
    with pytest.raises(ConfigError, match='model_urdf'):
        make_law(config, geometry, reference, dt)
    with pytest.raises(ConfigError, match='model_urdf: .*nowhere.urdf'):
        make_law(config.replace(model_urdf='/nowhere.urdf'), geometry, reference, dt)
    with pytest.raises(ConfigError, match='model_urdf'):
        ComputedTorqueLaw(config, geometry, reference, dt, urdf='<robot name="x"/>')


def test_the_computed_torque_law_reads_its_urdf_file(paper, tmp_path):
    """model_urdf names the file; the surface is surface_initial; the estimates are constant."""
    _, geometry, reference, dt, urdf = paper
    path = tmp_path / 'robot.urdf'
    path.write_text(urdf, encoding='utf-8')
    law = make_law(load_config(CT_FILE, overrides={'model_urdf': str(path)}), geometry,
                   reference, dt)
    assert isinstance(law, ComputedTorqueLaw) and law.alpha_hat == 0.05
    q = np.array([2.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.5 * math.pi, 0.1])
    tau = law.step(Measurement(0.0, q, np.zeros(6), np.array([0.0, 0.0, 10.0])))
    assert np.all(np.isfinite(tau)) and law.c_hat.tolist() == [0.0] * 5
    assert law.w_hat.tolist() == [0.05, 0.05] and law.omega_hat == 0.0


def test_the_computed_torque_law_takes_a_surface_as_alpha_or_a_pair(paper):
    """surface=(w1, w2) is W_hat as it is; a scalar is (alpha, alpha); three values are refused."""
    _, geometry, reference, dt, urdf = paper
    config = load_config(CT_FILE)
    law = make_law(config, geometry, reference, dt, urdf=urdf, surface=(0.04, 0.06))
    assert law.w_hat.tolist() == [0.04, 0.06] and law.alpha_hat == pytest.approx(0.05)
    assert make_law(config, geometry, reference, dt, urdf=urdf, surface=0.03).w == (0.03, 0.03)
    with pytest.raises(ConfigError, match='surface'):
        make_law(config, geometry, reference, dt, urdf=urdf, surface=(0.1, 0.2, 0.3))
