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
Each equation group of the law (mobman_control/law_terms.py), called directly.

Every group is checked against numbers computed another way: NumPy matrices
where the law writes the algebra out on floats (J_zeta, L, B2), finite
differences where it differentiates analytically, the paper's formulas
where it fuses them. Then LawState: reset() gives back the initial state.
"""

import copy
import dataclasses
import math
import pickle

from mobman_control import kinematics as kin
from mobman_control import law_terms as terms
from mobman_control.law import ForceMotionLaw, Reference
from mobman_control.law_state import LawState
from mobman_control.measurement import Measurement
from mobman_control.params import make_config, paper_values
from mobman_control.surface_models import estimated_height
from mobman_control.surface_models import Paraboloid
from mobman_control.surface_models import Plane
from mobman_control.surface_models import Polynomial
from mobman_control.surface_models import rate_from_force_general
import numpy as np
import pytest

G = kin.Geometry()
REF = Reference()
PARABOLOID = Paraboloid()    # the paper's surface about the origin: S_Phi = 2 diag(chi_x, chi_y)
DEFAULT = make_config()
PAPER = make_config(paper_values())


def _close(a, b, tol=1e-12):
    np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float),
                               rtol=tol, atol=tol)


def _random_state(rng):
    """Return an admissible q, a q_dot without side slip (q_dot = Q(q) u) and that u."""
    q = np.array([rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5), rng.uniform(-3.0, 3.0),
                  rng.uniform(1.2, 1.9), rng.uniform(1.2, 1.9), rng.uniform(0.0, 0.3)])
    u = rng.normal(scale=0.5, size=5)
    return q, kin.q_dot_map(q) @ u, u


def _l_matrix(l_row):
    """Return L = [I4; l] of (16) (5x4)."""
    return np.vstack([np.eye(4), np.asarray(l_row, dtype=float)])


def _j_zeta(jz):
    """Return J_zeta (3x5) from the law's (row0, row1, j23, j24)."""
    row0, row1, j23, j24 = jz
    return np.array([row0, row1, [0.0, 0.0, 0.0, j23, j24]])


# -- chained form (6)-(8), (28), (30), (39) ---------------------------------------

def test_chained_errors_match_the_matrix_form_and_the_paper():
    rng = np.random.default_rng(1)
    p = PAPER
    ka, ku = np.array(p.k_a), np.array(p.k_u1)
    for _ in range(200):
        q, q_dot, u = _random_state(rng)
        t, eta, mu = rng.uniform(0.0, 20.0), rng.uniform(-1.0, 1.0), rng.normal(size=4)
        (c, s, zeta2, z3, u_law, e, e_arm, a11, s3, eta_dot, u_t, u_r, r,
         u_r_dot) = terms.chained_errors(tuple(q), q_dot.tolist(), t, REF, eta, mu, p)
        assert (c, s) == (math.cos(q[2]), math.sin(q[2]))
        _close((zeta2, z3), kin.chained_coordinates(q)[1:])               # (6)
        _close(u_law, kin.u_from_q_dot(q, q_dot))                         # (7)
        _close(u_law, u, 1e-9)                                            # no side slip
        # (28), (39) on the circle: zeta_d = (w t, R, 0), u_d = (w, 0)
        e1 = (q[2] - REF.path.rate * t + math.pi) % (2.0 * math.pi) - math.pi
        e2, e3 = zeta2 - REF.path.radius, z3
        _close(e, (e1, e2, e3), 1e-9)
        _close(e_arm, (q[3] - REF.theta1, q[4] - REF.theta2))
        ud1, k2 = REF.path.rate, p.k2
        _close(s3, e3 + k2 * e2 * ud1)
        _close(a11, p.k1 * e1 + e2 * z3 + k2 * ud1 * s3 * z3, 1e-9)
        _close(eta_dot, -p.k0 * eta - a11, 1e-9)
        u_d = np.array([ud1 + eta, -e2 * ud1 - p.k3 * s3 - k2 * ud1 * ud1 * e3,
                        *(-ka * np.array(e_arm))])
        _close(u_t, u[:4] - u_d, 1e-9)                                    # u~ = u^1 - u_d^1
        k_mu = np.array([0.0, 0.0, ku[0] * mu[2], ku[1] * mu[3]])         # K_u mu
        _close(u_r, u_d - k_mu, 1e-9)                                     # (30)
        _close(r, u[:4] - np.array(u_r), 1e-9)                            # r = u^1 - u_r


def test_reference_rate_is_the_derivative_of_u_r_along_the_motion():
    """u_r_dot, analytic from the measured velocities, is d u_r / dt along (8) and (30)."""
    rng = np.random.default_rng(2)
    p, d = PAPER, 1e-6
    for _ in range(100):
        q, q_dot, _ = _random_state(rng)
        t, eta, mu = rng.uniform(0.0, 20.0), rng.uniform(-1.0, 1.0), rng.normal(size=4)
        out = terms.chained_errors(tuple(q), q_dot.tolist(), t, REF, eta, mu, p)
        eta_dot, u_t, u_r_dot = out[9], out[10], out[13]

        def u_r_at(k):
            """Return u_r with every state moved by k d along its rate."""
            q_k = q + k * d * q_dot
            mu_k = np.asarray(mu) + k * d * np.array(u_t)
            res = terms.chained_errors(tuple(q_k), q_dot.tolist(), t + k * d, REF,
                                       eta + k * d * eta_dot, mu_k, p)
            return np.array(res[11])

        _close(u_r_dot, (u_r_at(1) - u_r_at(-1)) / (2.0 * d), 1e-6)


def test_bounded_references_respect_speed_and_lateral_acceleration():
    rng = np.random.default_rng(3)
    for _ in range(500):
        zeta2, u1r, u2r = rng.normal(scale=3.0, size=3)
        b1, b2 = terms.bound_base_reference(zeta2, u1r, u2r, 2.5, 3.0)
        assert b1 == u1r                                                  # yaw rate first
        v = zeta2 * b1 + b2
        assert abs(v) <= 2.5 + 1e-12 and abs(v * b1) <= 3.0 + 1e-12
        if abs(zeta2 * u1r + u2r) <= min(2.5, 3.0 / max(abs(u1r), 1e-9)):
            assert (b1, b2) == (u1r, u2r)


# -- the estimated constraint (16), (19), (20) ------------------------------------

def test_estimated_constraint_normal_j2_and_l_perpendicular():
    rng = np.random.default_rng(4)
    for _ in range(200):
        q, _, _ = _random_state(rng)
        w1, w2 = rng.uniform(0.001, 0.5, 2)
        c, s = math.cos(q[2]), math.sin(q[2])
        zeta2 = q[0] * c + q[1] * s
        l_prev, jcal_prev, h = tuple(rng.normal(size=4)), rng.normal(), 1e-3
        ((cx, cy), jz, grad_norm, n, j2, l_row, jcal, l_dot,
         jcal_dot) = terms.estimated_constraint(tuple(q), c, s, zeta2, (w1, w2), l_prev,
                                                jcal_prev, h, G, PARABOLOID)
        _close((cx, cy), 2.0 * kin.tip_position(q, G)[:2])                # s = 2 chi
        j_zeta = _j_zeta(jz)
        _close(j_zeta, kin.tip_jacobian_u(q, G), 1e-12)
        grad = np.array([w1 * cx, w2 * cy, 1.0])                          # of the estimate
        _close(grad_norm, np.linalg.norm(grad))
        _close(n, grad / np.linalg.norm(grad))
        _close(j2, np.array(n) @ j_zeta)                                  # J2 = n J_zeta
        assert abs(j2[4]) >= 1e-3                                         # no floor here
        assert np.abs(np.array(j2) @ _l_matrix(l_row)).max() < 1e-12     # J2 L = 0 (20)
        _close(jcal, -1.0 / j2[4])                                        # (19)
        _close(l_dot, (np.array(l_row) - l_prev) / h, 1e-9)
        _close(jcal_dot, (jcal - jcal_prev) / h, 1e-9)


def test_constraint_rates_are_zero_on_the_first_step_and_at_h_zero():
    q = (2.0, 0.1, 0.05, 1.5, 1.5, 0.1)
    c, s = math.cos(q[2]), math.sin(q[2])
    for l_prev, jcal_prev, h in ((None, None, 1e-3), ((1.0, 2.0, 3.0, 4.0), 5.0, 0.0)):
        out = terms.estimated_constraint(q, c, s, q[0] * c + q[1] * s, (0.05, 0.05), l_prev,
                                         jcal_prev, h, G, PARABOLOID)
        assert out[7] == (0.0, 0.0, 0.0, 0.0) and out[8] == 0.0


def test_j2_a2_is_floored_when_the_stroke_is_horizontal():
    """theta2 = 0 on a flat estimate: J2_a2 = 0, floored to -1e-3 (Assumption 2.2)."""
    q = (1.0, 0.5, 0.3, 1.5, 0.0, 0.1)
    c, s = math.cos(q[2]), math.sin(q[2])
    out = terms.estimated_constraint(q, c, s, q[0] * c + q[1] * s, (0.0, 0.0), None, None,
                                     1e-3, G, PARABOLOID)
    j2, l_row, jcal = out[4], out[5], out[6]
    assert j2[4] == 0.0 and jcal == 1000.0
    _close(l_row, np.array(j2[:4]) / 1e-3)


# -- force error and the filter (29) ----------------------------------------------

def test_force_terms():
    rng = np.random.default_rng(5)
    p = DEFAULT
    for _ in range(200):
        f = rng.normal(scale=8.0, size=3)
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        j2, vt = rng.normal(size=5), rng.normal(size=5)
        lam, e_lam, in_contact, e_f, vt_dot = terms.force_terms(
            tuple(f), tuple(n), tuple(j2), vt.tolist(), REF.force, p)
        _close(lam, np.linalg.norm(f))
        _close(e_lam, np.linalg.norm(f) - REF.force)
        assert in_contact == (lam > p.contact_threshold)
        _close(e_f, n * lam - f)                                          # (27)
        _close(vt_dot, -p.k_vartheta * (vt[2:] + j2[2:] * e_lam))        # (29), arm entries


# -- the hybrid signals (31)-(35) -------------------------------------------------

def test_hybrid_signals_are_the_matrix_products():
    rng = np.random.default_rng(6)
    for _ in range(200):
        r, u_r, u_r_dot, l_row, l_dot = (rng.normal(size=4) for _ in range(5))
        vt = rng.normal(size=5)                 # the law keeps vt[0] = vt[1] = 0; not needed
        vt_dot = rng.normal(size=3)
        sigma, v, v_dot4, sig_norm = terms.hybrid_signals(
            tuple(r), tuple(u_r), tuple(u_r_dot), tuple(l_row), tuple(l_dot), vt.tolist(),
            tuple(vt_dot))
        lm, lm_dot = _l_matrix(l_row), np.vstack([np.zeros((4, 4)), l_dot])
        assert sigma[:4] == tuple(r + vt[:4])                             # (31): exactly
        _close(sigma, lm @ r + vt)                                        # sigma = L r + vt
        _close(v, lm @ u_r - vt)                                          # (32)
        _close(v_dot4, (lm_dot @ u_r + lm @ u_r_dot)[4] - vt_dot[2])     # (35)
        _close(sig_norm, np.linalg.norm(sigma))


# -- the regressor bounds and the robust adaptive term (38), (43) -----------------

@pytest.mark.parametrize('config', [
    DEFAULT.replace(beta=(0.5, 1.0, 1.5, 2.0, 2.5), gamma=(0.1, 0.2, 0.3, 0.4, 0.5),
                    b_delta=(0.7, 1.3)),
    PAPER.replace(b_delta=(0.7, 1.3))], ids=['default', 'paper'])
def test_robust_term_weight_and_c_hat_rate(config):
    rng = np.random.default_rng(7)
    p = config
    b1, b2 = p.b_delta
    beta, gamma = np.array(p.beta), np.array(p.gamma)
    for _ in range(200):
        q_dot, q_dot_prev = rng.normal(size=6), rng.normal(size=6)
        u, v, c_hat = rng.normal(size=5), rng.normal(size=5), rng.uniform(0.1, 3.0, 5)
        u_r_dot, vt_dot = rng.normal(size=4), rng.normal(size=3)
        z3, jcal, jcal_dot, v_dot4 = rng.normal(size=4)
        sig_norm, t, h = rng.uniform(0.0, 2.0), rng.uniform(0.0, 30.0), 1e-3
        weight, c_hat_dot, leak = terms.robust_term(
            q_dot.tolist(), q_dot_prev.tolist(), h, tuple(u), z3, jcal, jcal_dot,
            tuple(u_r_dot), tuple(vt_dot), v_dot4, tuple(v), c_hat.tolist(), sig_norm, t, p)
        v_dot = np.array([u_r_dot[0], u_r_dot[1], u_r_dot[2] - vt_dot[0],
                          u_r_dot[3] - vt_dot[1], v_dot4])
        qd_norm = np.linalg.norm(q_dot)
        y1 = np.linalg.norm(v_dot) + (b1 * abs(jcal_dot) + b2 * abs(jcal)) * qd_norm
        if not p.drop_measured_acceleration:
            y1 += b1 * abs(jcal) * np.linalg.norm((q_dot - q_dot_prev) / h)
        y2 = np.linalg.norm(v) + b1 * abs(jcal) * qd_norm
        zeta_dot = np.array([u[0], z3 * u[0], u[1], u[2], u[3], u[4]])    # (8)
        ys = np.array([y1, y2, np.linalg.norm(zeta_dot) * y2, 1.0, 1.0])
        floor = p.adaptive_projection
        rho = 1.0 / (1.0 + t) ** 2 + (p.decay_floor if floor else 0.0)
        _close(leak, 1.0 / (1.0 + t) ** 2 + (p.leak_floor if floor else 0.0))
        b = beta * ys
        _close(weight, np.sum(c_hat * b ** 2 / (b * sig_norm + rho)), 1e-10)
        _close(c_hat_dot, -leak * c_hat + gamma * b ** 2 * sig_norm ** 2 / (b * sig_norm + rho),
               1e-10)


def test_differenced_acceleration():
    a, b = [1.0, 2.0, 3.0, 0.0, -1.0, 0.5], [0.5, 2.5, 3.0, 0.1, -1.0, 0.0]
    _close(terms.differenced_norm(a, b, 0.01), np.linalg.norm(np.subtract(a, b)) / 0.01)
    assert terms.differenced_norm(a, None, 0.01) == 0.0
    assert terms.differenced_norm(a, b, 0.0) == 0.0


# -- tau_h (40), omega_hat (42) and the surface estimate (41) ---------------------

def _contact_geometry(rng):
    q, _, _ = _random_state(rng)
    c, s = math.cos(q[2]), math.sin(q[2])
    w1, w2 = rng.uniform(0.001, 0.5, 2)
    return terms.estimated_constraint(tuple(q), c, s, q[0] * c + q[1] * s, (w1, w2), None,
                                      None, 1e-3, G, PARABOLOID), (w1, w2)


def test_omega_hat_rate_and_tau_h():
    rng = np.random.default_rng(8)
    for use_tau_h in (False, True):
        p = DEFAULT.replace(use_tau_h=use_tau_h)
        for _ in range(100):
            ((cx, cy), jz, _, n, _, _, _, _, _), _ = _contact_geometry(rng)
            sigma, e_f = rng.normal(scale=0.1, size=5), rng.normal(size=3)
            e_lam, omega_hat = rng.normal(), rng.uniform(0.0, 1.0)
            sig_norm = np.linalg.norm(sigma)
            omega_hat_dot, tau_h = terms.surface_compensation(
                terms.s_phi_norm((cx, cy), True), jz, tuple(n), tuple(e_f), tuple(sigma),
                sig_norm, e_lam, omega_hat, p)
            j_zeta = _j_zeta(jz)
            jz_norm, s_phi = np.linalg.norm(j_zeta), max(abs(cx), abs(cy))
            _close(omega_hat_dot, 0.5 * sig_norm * jz_norm * s_phi ** 2)  # (42)
            if not use_tau_h:
                assert tuple(tau_h) == (0.0,) * 5
                continue
            gain = 0.5 * jz_norm * (s_phi ** 2 * omega_hat + 1.0 + e_f @ e_f)
            d_j2 = (np.array(n) - [0.0, 0.0, 1.0]) @ j_zeta               # vs the nominal plane
            _close(tau_h, gain * np.clip(sigma / p.sat_width, -1.0, 1.0)
                   + (p.k_lambda + 1.0) * d_j2 * e_lam)                   # (40), Remark 4.2


def test_tool_inertia_adds_m_w_cross_v_tip():
    """F + m (w e_z x v_tip), v_tip = J_zeta u from the tip's Jacobian (kinematics)."""
    rng = np.random.default_rng(11)
    for _ in range(50):
        q, q_dot, u = _random_state(rng)
        c, s = math.cos(q[2]), math.sin(q[2])
        jz = terms.estimated_constraint(tuple(q), c, s, q[0] * c + q[1] * s, (0.05, 0.05), None,
                                        None, 1e-3, G, PARABOLOID)[1]
        f = rng.normal(size=3)
        v_tip = kin.tip_jacobian_u(q, G) @ u
        expected = f + 0.3 * np.cross([0.0, 0.0, u[0]], v_tip)
        _close(terms.tool_inertia(tuple(f), jz, tuple(u), 0.3), expected, 1e-12)
    assert terms.tool_inertia((1.0, 2.0, 3.0), jz, tuple(u), 0.0) == (1.0, 2.0, 3.0)


def test_surface_rate_41():
    rng = np.random.default_rng(9)
    for _ in range(100):
        ((cx, cy), jz, grad_norm, _, _, _, _, _, _), _ = _contact_geometry(rng)
        sigma, lam = rng.normal(size=5), rng.uniform(0.0, 20.0)
        s_phi = np.array([[cx, 0.0], [0.0, cy], [0.0, 0.0]])
        _close(terms.surface_rate_41(cx, cy, jz, grad_norm, lam, tuple(sigma)),
               lam / grad_norm * s_phi.T @ _j_zeta(jz) @ sigma)


def _normal(w, sx, sy):
    grad = np.array([w[0] * sx, w[1] * sy, 1.0])
    return grad / np.linalg.norm(grad)


@pytest.mark.parametrize('isotropic', [False, True])
def test_surface_rate_from_force_is_damped_gauss_newton(isotropic):
    """The rate against a finite-difference Jacobian of e_f = n(W) lambda - F."""
    rng = np.random.default_rng(10)
    gain, d = 10.0, 1e-7
    for _ in range(100):
        ((cx, cy), _, grad_norm, n, _, _, _, _, _), w = _contact_geometry(rng)
        lam = rng.uniform(2.0, 20.0)
        force = _normal(np.array(w) * rng.uniform(0.5, 1.5, 2), cx, cy) * lam
        e_f = np.array(n) * lam - force
        rate = terms.surface_rate_from_force(cx, cy, grad_norm, tuple(n), lam, tuple(e_f),
                                             True, gain, isotropic)
        jac = np.column_stack([(_normal(w + d * k, cx, cy) - _normal(w - d * k, cx, cy))
                               * lam / (2.0 * d) for k in np.eye(2)])
        if isotropic:
            col = jac @ [1.0, 1.0]
            expected = np.full(2, -gain * (col @ e_f) / (col @ col + 1e-12))
        else:
            jtj = jac.T @ jac
            jtj += (0.005 * np.trace(jtj) + 1e-12) * np.eye(2)
            expected = -gain * np.linalg.solve(jtj, jac.T @ e_f)
        _close(rate, expected, 1e-5 * (1.0 + np.abs(expected).max()))
        assert terms.surface_rate_from_force(cx, cy, grad_norm, tuple(n), lam, tuple(e_f),
                                             False, gain, isotropic) == (0.0, 0.0)


# -- the control (38), B2^-1, the contact-loss mode, saturation -------------------

def _control_inputs(rng):
    q, _, u = _random_state(rng)
    zeta2 = q[0] * math.cos(q[2]) + q[1] * math.sin(q[2])
    return (q, zeta2, rng.normal(size=5), rng.uniform(0.0, 3.0), rng.normal(), rng.normal(),
            rng.normal(size=5), u, rng.normal(), rng.normal(), rng.normal(size=5))


def test_control_efforts_map_back_through_b2():
    """B2 tau gives f of (38); the wheels' forward force is f1, their yaw moment f0 - zeta2 f1."""
    rng = np.random.default_rng(11)
    p = DEFAULT
    for _ in range(200):
        (q, zeta2, sigma, weight, a11, s3, j2, u, e_lam, f_int,
         tau_h) = _control_inputs(rng)
        tau, out_of_contact, approaching = terms.control_efforts(
            tuple(sigma), weight, a11, s3, tuple(j2), tuple(u), e_lam, f_int, True, 0.5,
            1e-3, tuple(tau_h), zeta2, REF.force, G, p)
        assert (out_of_contact, approaching) == (0.0, False)
        normal = -REF.force + p.k_lambda * e_lam + p.k_force_integral * f_int
        f = (-(weight + np.array(p.k_sigma)) * sigma - [a11, s3, 0.0, 0.0, 0.0]
             + j2 * normal - tau_h)
        _close(kin.input_matrix(q, G) @ np.array(tau), f, 1e-10)
        forward = (tau[0] + tau[1]) / G.r
        yaw = G.l * (tau[1] - tau[0]) / G.r
        _close((forward, yaw), (f[1], f[0] - zeta2 * f[1]), 1e-10)
        _close(tau[2:], f[2:])


def test_the_arm_takes_the_robust_weight_up_to_its_cap_the_base_all_of_it():
    """arm_weight_max caps the weight on theta1, theta2, theta3 of (38) only; 0: no cap."""
    rng = np.random.default_rng(14)
    for k in range(200):
        cap = 0.8 if k % 2 else 0.0
        p = DEFAULT.replace(arm_weight_max=cap)
        (q, zeta2, sigma, weight, a11, s3, j2, u, e_lam, f_int,
         tau_h) = _control_inputs(rng)
        tau = terms.control_efforts(
            tuple(sigma), weight, a11, s3, tuple(j2), tuple(u), e_lam, f_int, True, 0.5,
            1e-3, tuple(tau_h), zeta2, REF.force, G, p)[0]
        normal = -REF.force + p.k_lambda * e_lam + p.k_force_integral * f_int
        w = np.array([weight, weight] + [min(weight, cap) if cap else weight] * 3)
        f = (-(w + np.array(p.k_sigma)) * sigma - [a11, s3, 0.0, 0.0, 0.0]
             + j2 * normal - tau_h)
        _close(kin.input_matrix(q, G) @ np.array(tau), f, 1e-10)


def test_contact_loss_mode_starts_after_its_delay():
    rng = np.random.default_rng(12)
    p = DEFAULT.replace(force_integral=False)
    (q, zeta2, sigma, weight, a11, s3, j2, u, e_lam, f_int, tau_h) = _control_inputs(rng)
    out_of_contact, h = 0.0, 1e-3
    for k in range(1, 40):
        tau, out_of_contact, approaching = terms.control_efforts(
            tuple(sigma), weight, a11, s3, tuple(j2), tuple(u), e_lam, f_int, False,
            out_of_contact, h, tuple(tau_h), zeta2, REF.force, G, p)
        _close(out_of_contact, k * h, 1e-9)
        assert approaching == (out_of_contact > p.contact_loss_delay)
        if approaching:
            normal = -REF.force - p.approach_gain * (j2 @ u + p.approach_speed)
        else:
            normal = -REF.force + p.k_lambda * e_lam
        # tau_3 is f4 of (38): the normal channel enters through J2_a2
        _close(tau[4], -(weight + p.k_sigma[4]) * sigma[4] + j2[4] * normal - tau_h[4], 1e-10)
    off = p.replace(contact_loss_mode=False)
    assert not terms.control_efforts(
        tuple(sigma), weight, a11, s3, tuple(j2), tuple(u), e_lam, f_int, False, 1.0, h,
        tuple(tau_h), zeta2, REF.force, G, off)[2]
    assert terms.control_efforts(
        tuple(sigma), weight, a11, s3, tuple(j2), tuple(u), e_lam, f_int, True, 1.0, h,
        tuple(tau_h), zeta2, REF.force, G, p)[1:] == (0.0, False)


def test_saturation_keeps_the_wheel_ratio_and_clips_the_arm():
    limits = (10.0, 10.0, 20.0, 20.0, 30.0)
    rng = np.random.default_rng(13)
    for _ in range(500):
        tau = tuple(rng.normal(scale=25.0, size=5))
        out, wheel_sat, arm_sat = terms.saturate(tau, limits)
        assert all(abs(o) <= lim for o, lim in zip(out, limits))
        scale = max(abs(tau[0]) / 10.0, abs(tau[1]) / 10.0)
        assert wheel_sat == (scale > 1.0)
        if wheel_sat:
            _close(out[:2], np.array(tau[:2]) / scale)                    # ratio kept
            assert max(abs(out[0]), abs(out[1])) == pytest.approx(10.0)
        else:
            assert out[:2] == tau[:2]
        assert arm_sat == any(abs(a) > lim for a, lim in zip(tau[2:], limits[2:]))
        _close(out[2:], np.clip(tau[2:], -np.array(limits[2:]), limits[2:]))


# -- the integration: explicit Euler, anti-windup, projection ---------------------

def test_integrate_filters_euler_and_anti_windup():
    p = DEFAULT                                  # saturate_efforts, bound_references
    h, mu, u_t = 0.01, (0.1, 0.2, 0.3, 0.4), (1.0, -1.0, 2.0, -2.0)
    vt, vt_dot = (0.0, 0.0, 0.5, 0.6, 0.7), (1.0, 2.0, 3.0)
    eta, mu1, vt1, fi = terms.integrate_filters(h, 0.5, 3.0, mu, u_t, vt, vt_dot, 1.0, 2.0,
                                                True, False, False, 0.0, p)
    _close(eta, 0.5 + h * 3.0)
    _close(mu1, np.add(mu, np.multiply(h, u_t)))
    _close(vt1, (0.0, 0.0, 0.5 + h, 0.6 + 2 * h, 0.7 + 3 * h))
    _close(fi, 1.0 + h * 2.0)
    # eta is bounded; mu holds while the arm saturates; vartheta while re-approaching;
    # the force integral out of contact and while tau_3 is beyond its limit
    eta, mu1, vt1, fi = terms.integrate_filters(h, 1.99, 50.0, mu, u_t, vt, vt_dot, 1.0, 2.0,
                                                False, True, True, 0.0, p)
    assert (eta, mu1, vt1, fi) == (p.eta_max, mu, vt, 1.0)
    assert terms.integrate_filters(h, 0.0, 0.0, mu, u_t, vt, vt_dot, 1.0, 2.0, True, False,
                                   False, 31.0, p)[3] == 1.0
    # without saturate_efforts no anti-windup, without bound_references no bound on eta
    loose = p.replace(saturate_efforts=False, bound_references=False)
    eta, mu1, _, fi = terms.integrate_filters(h, 1.99, 50.0, mu, u_t, vt, vt_dot, 1.0, 2.0,
                                              True, False, True, 31.0, loose)
    _close((eta, fi), (1.99 + h * 50.0, 1.0 + h * 2.0))
    _close(mu1, np.add(mu, np.multiply(h, u_t)))


def test_integrate_estimates_projects_to_the_bounds():
    p = DEFAULT                                  # adaptive_projection, saturate_efforts
    WB = p.surface_bounds                        # noqa: N806 - the paraboloid's interval
    h, leak = 0.1, 0.5
    rng = np.random.default_rng(15)
    for _ in range(100):                         # each entry below, inside or above
        c_hat = rng.uniform(0.0, 101.0, 5)
        c_hat_dot = rng.normal(scale=20.0, size=5)
        c_new = terms.integrate_estimates(h, tuple(c_hat), tuple(c_hat_dot), leak, 0.1, 0.1,
                                          (0.0, 0.0), 0.0, 0.0, False, WB, p)[0]
        _close(c_new, np.clip(c_hat + h * c_hat_dot, p.c_hat_min, p.c_hat_max))
    c_hat, c_hat_dot = (0.5, 1.0, 99.5, 2.0, 3.0), (-5.0, 1.0, 10.0, 2.0, -1.0)
    lo, hi = p.surface_bounds
    c_new, w1, w2, omega = terms.integrate_estimates(
        h, c_hat, c_hat_dot, leak, 0.45, 0.01, (1.0, -1.0), 0.95, 2.0, False, WB, p)
    assert c_new[0] == p.c_hat_min and c_new[2] == p.c_hat_max
    assert (w1, w2, omega) == (hi, lo, p.omega_hat_max)
    assert terms.integrate_estimates(h, c_hat, c_hat_dot, leak, 0.01, 0.45, (-1.0, 1.0), 0.5,
                                     2.0, False, WB, p)[1:] == (lo, hi, 0.7)
    # saturated: c_hat may decay by its leakage but not grow
    c_new = terms.integrate_estimates(h, c_hat, c_hat_dot, leak, 0.1, 0.1, (0.0, 0.0), 0.0,
                                      0.0, True, WB, p)[0]
    grow = np.minimum(c_hat_dot, -leak * np.array(c_hat))
    _close(c_new, np.clip(np.add(c_hat, h * grow), p.c_hat_min, p.c_hat_max))
    # without projection nothing is clipped
    free = p.replace(adaptive_projection=False)
    c_new, w1, w2, omega = terms.integrate_estimates(
        h, c_hat, c_hat_dot, leak, 0.45, 0.01, (1.0, -1.0), 0.95, 2.0, False, WB, free)
    _close(c_new, np.add(c_hat, np.multiply(h, c_hat_dot)))
    _close((w1, w2, omega), (0.55, -0.09, 1.15))


def test_low_pass_is_a_first_order_lag():
    f = (1.0, -2.0, 10.0)
    assert terms.low_pass(None, f, 5.0, 1e-3) == f                       # starts from F
    prev, cutoff, h, n = (0.0, 0.0, 0.0), 5.0, 1e-3, 32                 # about one 1/(2 pi f_c)
    for _ in range(n):
        prev = terms.low_pass(prev, f, cutoff, h)
    _close(prev, np.multiply(f, 1.0 - math.exp(-2.0 * math.pi * cutoff * h * n)), 1e-12)


# -- the state ----------------------------------------------------------------------

def _states_equal(a, b):
    """Return the fields in which two LawStates differ."""
    differ = []
    for field in dataclasses.fields(LawState):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            same = np.array_equal(x, y)
        else:
            same = x == y
        if not same:
            differ.append(field.name)
    return differ


def _measurements(n):
    """Return n measurements: pressing the surface, then out of contact."""
    rng = np.random.default_rng(14)
    q = np.array([2.0, 0.1, 0.05, 0.5 * math.pi, 0.5 * math.pi, 0.1])
    out = []
    for k in range(n):
        force = np.array([0.3, -0.2, 10.0]) if k < n // 2 else np.zeros(3)
        out.append(Measurement(1.0 + k * 1e-3, q + 1e-3 * k, rng.normal(scale=0.3, size=6),
                               force))
    return out


def test_reset_restores_the_initial_state():
    cfg = PAPER.replace(force_filter_cutoff=30.0, contact_loss_mode=True)
    law = ForceMotionLaw(cfg, G, REF, 1e-3)
    meas = _measurements(100)
    fresh = [law.step(m).tobytes() for m in meas]
    # every state has moved (the force integral is off in the paper variant; the
    # polynomial surface's W_hat is None on the paper's paraboloid; the traction
    # factor needs wheel speeds, which these measurements do not carry:
    # test_traction.py resets it; the paper variant has no governed clock and no
    # re-planned start: test_governor.py resets them)
    assert set(_states_equal(law.state, LawState.initial(cfg))) == {
        f.name for f in dataclasses.fields(LawState)} - {'force_integral', 'w_general',
                                                         'traction', 'clock', 'replans'}
    law.reset()
    assert _states_equal(law.state, LawState.initial(cfg)) == []
    assert _states_equal(law.state, ForceMotionLaw(cfg, G, REF, 1e-3).state) == []
    assert law.state.q_dot_prev is None
    # and the steps after a reset are those of a fresh law, bit for bit
    assert [law.step(m).tobytes() for m in meas] == fresh


def test_state_arrays_are_views_of_one_buffer_and_keep_their_identity():
    law = ForceMotionLaw(DEFAULT, G, REF, 1e-3)
    st = law.state
    held = law.c_hat, law.w_hat, law.mu, law.vartheta
    for arr in held:
        assert type(arr) is np.ndarray and np.shares_memory(arr, st.arrays)
    before = law.c_hat.copy()
    law.step(_measurements(2)[0])
    assert all(a is b for a, b in zip((law.c_hat, law.w_hat, law.mu, law.vartheta), held))
    assert not np.array_equal(law.c_hat, before)
    law.w_hat[:] = (0.2, 0.3)                   # callers may write the estimate in place
    assert st.arrays[14:].tolist() == [0.2, 0.3] and law.alpha_hat == 0.25
    law.mu = [1.0, 2.0, 3.0, 4.0]               # setting copies into the state's array
    assert law.mu is held[2] and law.state.mu.tolist() == [1.0, 2.0, 3.0, 4.0]
    st.advance(0.1, (1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 2.0, 2.0, 2.0), 3.0, (4.0,) * 5, 5.0,
               6.0, 7.0)
    assert st.arrays.tolist() == [1.0] * 4 + [0.0, 0.0, 2.0, 2.0, 2.0] + [4.0] * 5 + [5.0, 6.0]
    assert (law.eta, law.force_integral, law.omega_hat) == (0.1, 3.0, 7.0)


def test_a_copied_state_keeps_its_arrays_as_views():
    """copy.deepcopy and pickle of a LawState give a state that steps as the original."""
    meas = _measurements(60)
    law = ForceMotionLaw(DEFAULT, G, REF, 1e-3)
    for m in meas[:20]:
        law.step(m)
    for twin in (copy.deepcopy(law.state), pickle.loads(pickle.dumps(law.state))):
        assert twin.arrays is not law.state.arrays
        for name in ('mu', 'vartheta', 'c_hat', 'w_hat'):
            assert np.shares_memory(getattr(twin, name), twin.arrays)
        assert _states_equal(twin, law.state) == []
    other = ForceMotionLaw(DEFAULT, G, REF, 1e-3)
    other.state = copy.deepcopy(law.state)
    other.reference = law.reference          # as planned at the first step, clock and all
    for m in meas[20:]:
        assert law.step(m).tobytes() == other.step(m).tobytes()
    assert _states_equal(law.state, other.state) == []


def test_a_polynomial_surface_is_its_terms_gradient_and_its_general_estimator():
    """S_Phi rows of x2 y2 xy; the m x m Gauss-Newton rate against a numeric Jacobian."""
    model = Polynomial('x2 y2 xy', 1.0, -0.5)
    rng = np.random.default_rng(12)
    for _ in range(30):
        q, _, _ = _random_state(rng)
        c, s = math.cos(q[2]), math.sin(q[2])
        w = tuple(rng.uniform(-0.1, 0.1, 3))
        (ra, rb), jz, grad_norm, n, *_ = terms.estimated_constraint(
            tuple(q), c, s, q[0] * c + q[1] * s, w, None, None, 1e-3, G, model)
        dx, dy = np.array(kin.tip_position(q, G)[:2]) - (1.0, -0.5)
        _close((ra, rb), ((2 * dx, 0.0, dy), (0.0, 2 * dy, dx)))
        grad = np.array([np.dot(ra, w), np.dot(rb, w), 1.0])
        _close(n, grad / np.linalg.norm(grad))
        lam = rng.uniform(2.0, 20.0)
        truth = np.array(w) + rng.normal(scale=0.02, size=3)

        def normal(wv, ra=ra, rb=rb):
            g = np.array([np.dot(ra, wv), np.dot(rb, wv), 1.0])
            return g / np.linalg.norm(g)
        e_f = np.array(n) * lam - normal(truth) * lam
        d = 1e-7
        jac = np.column_stack([(normal(np.array(w) + d * k) - normal(np.array(w) - d * k))
                               * lam / (2 * d) for k in np.eye(3)])
        jtj = jac.T @ jac
        jtj += (0.01 * np.trace(jtj) / 3 + 1e-12) * np.eye(3)
        expected = -10.0 * np.linalg.solve(jtj, jac.T @ e_f)
        rate = rate_from_force_general((ra, rb), grad_norm, n, lam, tuple(e_f), 10.0)
        _close(rate, expected, 1e-5 * (1.0 + np.abs(expected).max()))
        assert terms.s_phi_norm((ra, rb), False) == pytest.approx(
            np.linalg.norm(np.array([ra, rb]), 2))


@pytest.mark.parametrize('model, w, height', [
    (Paraboloid(1.0, -0.5), (0.05, 0.03),
     lambda x, y: -(0.05 * (x - 1.0) ** 2 + 0.03 * (y + 0.5) ** 2)),
    (Plane(), (0.03, -0.02), lambda x, y: -(0.03 * x - 0.02 * y)),
    (Polynomial('x2 y2 xy', 0.5, 0.0), (0.04, 0.06, 0.02),
     lambda x, y: -(0.04 * (x - 0.5) ** 2 + 0.06 * y * y + 0.02 * (x - 0.5) * y)),
], ids=['paraboloid', 'plane', 'polynomial'])
def test_the_estimated_height_is_the_model_through_the_point_touched(model, w, height):
    """The height is z_touched + S(touched) W - S(x, y) W: the model through the tip."""
    through = (1.7, 0.4, 0.9)
    z = estimated_height(model, w, through)
    assert z(1.7, 0.4) == pytest.approx(0.9)
    for x, y in ((0.0, 0.0), (2.5, -1.0), (-1.0, 3.0)):
        assert z(x, y) == pytest.approx(0.9 + height(x, y) - height(1.7, 0.4))
