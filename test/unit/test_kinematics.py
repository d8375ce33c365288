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

"""The controller's kinematics against independent numerics."""

import math

from mobman_control import kinematics as kin
import numpy as np
import pytest

G = kin.Geometry()


def _random_q(rng):
    q = rng.uniform(-3.0, 3.0, 6)
    q[3:5] = rng.uniform(0.3, 2.8, 2)
    q[5] = rng.uniform(0.0, 0.3)
    return q


def test_chained_form_matches_the_real_kinematics():
    """zeta_dot of (8) equals the finite difference of T1(q) along q_dot = Q u."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = _random_q(rng)
        u = rng.normal(size=5)
        q_dot = kin.q_dot_map(q) @ u
        # The nonholonomic constraint of Section 4 holds for q_dot = Q u.
        assert abs(q_dot[0] * math.cos(q[2]) + q_dot[1] * math.sin(q[2])) < 1e-12
        h = 1e-6
        z_plus = kin.chained_coordinates(q + h * q_dot)
        z_minus = kin.chained_coordinates(q - h * q_dot)
        z_dot_fd = (z_plus - z_minus) / (2 * h)
        z = kin.chained_coordinates(q)
        z_dot = np.array([u[0], z[2] * u[0], u[1]])
        np.testing.assert_allclose(z_dot_fd, z_dot, atol=1e-6)
        # u_from_q_dot inverts Q.
        np.testing.assert_allclose(kin.u_from_q_dot(q, q_dot), u, atol=1e-12)


def test_tip_jacobian_matches_finite_differences():
    rng = np.random.default_rng(2)
    for _ in range(30):
        q = _random_q(rng)
        jq = kin.tip_jacobian_q(q, G)
        fd = np.zeros((3, 6))
        h = 1e-6
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            fd[:, i] = (kin.tip_position(q + dq, G) - kin.tip_position(q - dq, G)) / (2 * h)
        np.testing.assert_allclose(jq, fd, atol=1e-8)
        u = rng.normal(size=5)
        chi_dot = kin.tip_jacobian_u(q, G) @ u
        q_dot = kin.q_dot_map(q) @ u
        fd_u = (kin.tip_position(q + h * q_dot, G) - kin.tip_position(q - h * q_dot, G)) / (2 * h)
        np.testing.assert_allclose(chi_dot, fd_u, atol=1e-8)


def test_input_matrix_is_invertible_and_maps_wheels_as_the_geometry_says():
    rng = np.random.default_rng(3)
    for _ in range(30):
        q = _random_q(rng)
        b = kin.input_matrix(q, G)
        bi = kin.input_matrix_inverse(q, G)
        np.testing.assert_allclose(b @ bi, np.eye(5), atol=1e-12)
        assert abs(np.linalg.det(b[:2, :2]) + 2 * G.l / G.r ** 2) < 1e-12
    # Equal wheel torques: pure forward force 2 tau / r, no yaw moment; the power
    # along u equals the power of the forward force and yaw moment.
    q = np.array([1.2, -0.7, 0.4, 1.5, 1.5, 0.1])
    tau = np.array([1.0, 1.0, 0.0, 0.0, 0.0])
    u = np.array([0.3, -0.2, 0.0, 0.0, 0.0])
    v, w = kin.base_velocity_from_u(q, u)
    power_u = (kin.input_matrix(q, G) @ tau) @ u
    assert power_u == pytest.approx(2.0 / G.r * v, abs=1e-12)
    tau = np.array([-1.0, 1.0, 0.0, 0.0, 0.0])
    power_u = (kin.input_matrix(q, G) @ tau) @ u
    assert power_u == pytest.approx(2.0 * G.l / G.r * w, abs=1e-12)


def test_sensor_frame_is_a_rotation_with_z_along_the_stroke():
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = _random_q(rng)
        rot = kin.sensor_rotation(q)
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        np.testing.assert_allclose(rot[:, 2], kin.stroke_direction(q), atol=1e-12)
    q = np.array([0.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.1])
    np.testing.assert_allclose(kin.sensor_rotation(q)[:, 2], [0.0, 0.0, -1.0], atol=1e-12)


def test_wrap_angle():
    for a in (-7.0, -math.pi, -1.0, 0.0, 2.0, math.pi, 9.5):
        w = kin.wrap_angle(a)
        assert -math.pi <= w < math.pi
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-12)
        assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-12)
