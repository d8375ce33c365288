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
Frozen reference of the force/motion law: the oracle of test_law_equivalence.

This is mobman_control/law.py as it was at commit 0ee4bc8 (before the law
was hand-specialised for speed), kept verbatim, with the parts of
mobman_control/kinematics.py and mobman_control/chained.py it calls copied
in above it, also verbatim, so that the oracle does not move when those
modules change. The code is unchanged; only the imports differ (``kin``
names this module itself), three docstrings are laid out for pep257 and one
unused local carries a noqa mark. One fix was made since: reset() forgets the
previous q_dot of the differenced acceleration (the paper variant's ||q_ddot||)
as the law's reset() now does; before, the first step after a reset
differenced against the q_dot of before the reset. Do not otherwise edit or
optimise this file: it is the NumPy implementation the fast law must agree
with to float noise.
"""

from dataclasses import dataclass
import math
import sys

from mobman_control.params import Config
import numpy as np

# -- mobman_control/kinematics.py (verbatim, the functions the law calls) ----


@dataclass(frozen=True)
class Geometry:
    """Lengths (m) the law needs; the paper's d, l, r, l1, l2."""

    d: float = 0.5            # axle centre to the theta1 axis
    l: float = 0.5            # half the axle length (wheel track / 2)
    r: float = 0.5            # wheel radius
    l1: float = 0.5           # half length of link 1 (the column is 2 l1)
    l2: float = 0.15          # half length of link 2 (2 l2 = 0.3 m)
    arm_base_height: float = 0.6  # theta1 joint above the ground
    tip_length: float = 0.1   # from the end of the stroke to the tip centre
    tool_mass: float = 0.05   # mass beyond the force sensor (kg)


def chained_coordinates(q):
    """Return zeta_v = T11(q_v) of (6): [theta, x c + y s, -x s + y c]."""
    x, y, th = q[0], q[1], q[2]
    c, s = math.cos(th), math.sin(th)
    return np.array([th, x * c + y * s, -x * s + y * c])


def u_from_q_dot(q, q_dot):
    """Reduced velocity u of (7) from q_dot (the sideways slip is dropped)."""
    th = q[2]
    c, s = math.cos(th), math.sin(th)
    v = -s * q_dot[0] + c * q_dot[1]       # forward speed
    w = q_dot[2]                           # yaw rate
    zeta2 = q[0] * c + q[1] * s
    return np.array([w, v - zeta2 * w, q_dot[3], q_dot[4], q_dot[5]])


def q_dot_map(q):
    """Q(q), 6x5, with q_dot = Q u: q_dot = H(q) T2(q) u of (4), (7)."""
    th = q[2]
    c, s = math.cos(th), math.sin(th)
    zeta2 = q[0] * c + q[1] * s
    m = np.zeros((6, 5))
    m[0, 0], m[0, 1] = -s * zeta2, -s
    m[1, 0], m[1, 1] = c * zeta2, c
    m[2, 0] = 1.0
    m[3, 2] = m[4, 3] = m[5, 4] = 1.0
    return m


def input_matrix_inverse(q, g):
    """Return the inverse of B2 in closed form (det of the base block is -2 l / r^2)."""
    zeta2 = q[0] * math.cos(q[2]) + q[1] * math.sin(q[2])
    bi = np.eye(5)
    k = g.r / (2.0 * g.l)
    bi[0, 0] = -k
    bi[0, 1] = k * (zeta2 + g.l)
    bi[1, 0] = k
    bi[1, 1] = -k * (zeta2 - g.l)
    return bi


def tip_position(q, g):
    """Tip centre chi(q) in the world frame (docs/architecture.md)."""
    x, y, th, th1, th2, th3 = q
    ca, sa = math.cos(th + th1), math.sin(th + th1)
    c2, s2 = math.cos(th2), math.sin(th2)
    reach = 2.0 * g.l2 + th3 + g.tip_length
    return np.array([
        x - g.d * math.sin(th) + reach * c2 * ca,
        y + g.d * math.cos(th) + reach * c2 * sa,
        g.arm_base_height + 2.0 * g.l1 - reach * s2,
    ])


def tip_jacobian_q(q, g):
    """Return d chi / d q, 3x6."""
    th, th1, th2, th3 = q[2], q[3], q[4], q[5]
    ca, sa = math.cos(th + th1), math.sin(th + th1)
    c2, s2 = math.cos(th2), math.sin(th2)
    reach = 2.0 * g.l2 + th3 + g.tip_length
    jq = np.zeros((3, 6))
    jq[0, 0] = 1.0
    jq[1, 1] = 1.0
    # yaw of the arm: theta and theta1 both turn the horizontal reach
    jq[0, 3] = -reach * c2 * sa
    jq[1, 3] = reach * c2 * ca
    jq[0, 2] = -g.d * math.cos(th) + jq[0, 3]
    jq[1, 2] = -g.d * math.sin(th) + jq[1, 3]
    jq[0, 4] = -reach * s2 * ca
    jq[1, 4] = -reach * s2 * sa
    jq[2, 4] = -reach * c2
    jq[0, 5] = c2 * ca
    jq[1, 5] = c2 * sa
    jq[2, 5] = -s2
    return jq


def tip_jacobian_u(q, g):
    """J_zeta = d chi / d zeta in the coordinates of u (3x5): chi_dot = J_zeta u."""
    return tip_jacobian_q(q, g) @ q_dot_map(q)


def wrap_angle(a):
    """Wrap an angle to [-pi, pi)."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


# -- mobman_control/chained.py (verbatim) ------------------------------------


@dataclass(frozen=True)
class BaseReference:
    """The errors, s, A1 of (39), eta_dot and the reference (u1r, u2r) of (28)."""

    e: tuple
    s: tuple
    a1: tuple
    eta_dot: float
    u1r: float
    u2r: float


def base_reference(zeta, zeta_d, ud1, ud2, eta, k0, k1, k2, k3, ud1_dot=0.0):
    """Evaluate (28) and (39) for the base; the heading error is wrapped."""
    e1 = wrap_angle(zeta[0] - zeta_d[0])
    e2 = zeta[1] - zeta_d[1]
    e3 = zeta[2] - zeta_d[2]
    z3 = zeta[2]
    s1, s2, s3 = e1, e2, e3 + k2 * e2 * ud1                            # s of (28)
    a11 = k1 * s1 + s2 * z3 + k2 * ud1 * s3 * z3                        # A1 of (39)
    eta_dot = -k0 * eta - a11                                           # eta of (28)
    u1r = ud1 + eta
    u2r = ud2 - s2 * ud1 - k3 * s3 - k2 * e2 * ud1_dot - k2 * ud1 * ud1 * e3
    return BaseReference((e1, e2, e3), (s1, s2, s3), (a11, s3), eta_dot, u1r, u2r)


def lyapunov_v1(s, eta, k1):
    """V1 = k1 s1^2 / 2 + s2^2 / 2 + s3^2 / 2 + eta^2 / 2."""
    return 0.5 * (k1 * s[0] ** 2 + s[1] ** 2 + s[2] ** 2 + eta ** 2)


# -- mobman_control/law.py (verbatim) ----------------------------------------

kin = sys.modules[__name__]
_EZ = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Reference:
    """The desired motion and force: a circle of the axle centre, arm pose, lambda_d."""

    radius: float = 2.0       # x_d = R cos(w t), y_d = R sin(w t)
    rate: float = 1.0         # w (rad/s); theta_d = w t
    theta1: float = 0.5 * math.pi
    theta2: float = 0.5 * math.pi
    force: float = 10.0       # lambda_d (N)

    def zeta(self, t):
        """zeta_d and u_d = (u_d1, u_d2) of the chained form on the circle."""
        return (self.rate * t, self.radius, 0.0), (self.rate, 0.0)


@dataclass
class Telemetry:
    """Signals of one step, for recording, diagnostics and tuning."""

    e: np.ndarray = None          # zeta - zeta_d (base, 3) ; heading wrapped
    e_arm: np.ndarray = None      # q_a1 - q_a1d (2)
    eta: float = 0.0
    force: float = 0.0            # lambda_h (N)
    force_error: float = 0.0      # e_lambda (N)
    w_hat: np.ndarray = None      # W_hat (2)
    c_hat: np.ndarray = None      # c_hat (5)
    omega_hat: float = 0.0
    sigma_norm: float = 0.0
    in_contact: bool = False
    saturated: bool = False
    tau_unsat: np.ndarray = None  # efforts before saturation (5)
    u: np.ndarray = None          # measured u (5)
    u_ref: np.ndarray = None      # v of (32): the velocity the law tracks (5)
    sigma: np.ndarray = None      # sigma of (31) (5)


class ForceMotionLaw:
    """Chained-form adaptive force/motion control, one call per control period."""

    def __init__(self, config: Config, geometry: kin.Geometry, reference: Reference,
                 dt: float):
        self.geometry = geometry
        self.reference = reference
        self.dt = float(dt)
        self.config = config
        self.reset()

    # -- state -----------------------------------------------------------------
    def reset(self):
        """Set every integrator and estimate to its initial value."""
        cfg = self.config
        self.eta = 0.0                          # (28)
        self.mu = np.zeros(4)                   # mu_dot = u~1, (30)
        self.vartheta = np.zeros(5)             # (29), base entries stay 0
        self.force_integral = 0.0
        self.c_hat = np.array(cfg.c_hat_initial, dtype=float)   # (43)
        self.w_hat = np.full(2, cfg.surface_initial)             # W_hat = [a, a]
        self.omega_hat = 0.0                    # (42)
        self.t_prev = None
        self.l_prev = None
        self.jcal_prev = None
        self.saturated = False
        self.arm_saturated = False
        self.telemetry = Telemetry()
        self._q_dot_prev = None      # added later: reset() forgot the previous q_dot

    def set_config(self, config: Config):
        """Take new gains at the next step; states are kept."""
        self.config = config

    @property
    def alpha_hat(self):
        """Return the surface estimate as the paper's alpha (mean of W_hat)."""
        return float(0.5 * (self.w_hat[0] + self.w_hat[1]))

    # -- the law ---------------------------------------------------------------
    def step(self, meas):
        """Return the five efforts [tau_l, tau_r, tau_1, tau_2, tau_3] for meas."""
        cfg, g, ref = self.config, self.geometry, self.reference
        t, q, q_dot, force = meas.t, meas.q, meas.q_dot, meas.force
        if self.t_prev is None:
            h = self.dt
        else:
            h = min(max(t - self.t_prev, 0.0), 10.0 * self.dt)
        self.t_prev = t

        # Chained form (6)-(8) and the errors of (28).
        zeta = kin.chained_coordinates(q)
        u = kin.u_from_q_dot(q, q_dot)
        zeta_d, (ud1, ud2) = ref.zeta(t)
        k2, k3 = cfg.k2, cfg.k3
        base = base_reference(zeta, zeta_d, ud1, ud2, self.eta, cfg.k0, cfg.k1, k2, k3)
        e1, e2, e3 = base.e
        s3 = base.s[2]  # noqa: F841
        z3 = zeta[2]
        a11, a12 = base.a1                                             # A1 of (39)
        eta_dot = base.eta_dot                                         # (28)
        u1r, u2r = base.u1r, base.u2r                                  # u_bd^1 (28)
        if cfg.bound_references:
            u1r, u2r = self._bound_base_reference(zeta[1], u1r, u2r)
        qa1 = q[3:5]
        qa1d = np.array([ref.theta1, ref.theta2])
        k_a = np.array(cfg.k_a)
        uad = -k_a * (qa1 - qa1d)                                      # u_ad^1 (28)
        ud_1 = np.array([u1r, u2r, uad[0], uad[1]])
        u_1 = u[:4]                                                    # u^1 (17)
        u_tilde = u_1 - ud_1
        k_u = np.array([0.0, 0.0, cfg.k_u1[0], cfg.k_u1[1]])           # K_u (30)
        u_r = ud_1 - k_u * self.mu
        r = u_tilde + k_u * self.mu                                    # (30)

        # Reference rates, analytic from measured velocities (no acceleration).
        e2_dot = z3 * u[0]
        e3_dot = u[1] - ud2
        s3_dot = e3_dot + k2 * ud1 * e2_dot
        ud_1_dot = np.array([eta_dot, -e2_dot * ud1 - k3 * s3_dot - k2 * ud1 * ud1 * e3_dot,
                             -k_a[0] * u[2], -k_a[1] * u[3]])
        u_r_dot = ud_1_dot - k_u * u_tilde

        # Estimated constraint: normal of the estimated surface, J2, L (16), (20).
        chi = kin.tip_position(q, g)
        j_zeta = kin.tip_jacobian_u(q, g)                              # J_zeta
        grad = np.array([2.0 * self.w_hat[0] * chi[0], 2.0 * self.w_hat[1] * chi[1], 1.0])
        grad_norm = math.sqrt(grad @ grad)
        n_hat = grad / grad_norm                                       # rho_hat (S W + C v)
        j2 = n_hat @ j_zeta                                            # J2 + dJ2 (1x5)
        j2a2 = j2[4]
        if abs(j2a2) < 1e-3:                                           # Assumption 2.2
            j2a2 = math.copysign(1e-3, j2a2 if j2a2 != 0.0 else -1.0)
        lmat = np.zeros((5, 4))
        lmat[:4, :4] = np.eye(4)
        lmat[4, :] = -j2[:4] / j2a2                                    # (16)
        jcal = np.zeros(5)
        jcal[4] = -1.0 / j2a2                                          # (19), P1
        if self.l_prev is None:
            l_dot = np.zeros((5, 4))
            jcal_dot = np.zeros(5)
        else:
            l_dot = (lmat - self.l_prev) / h if h > 0.0 else np.zeros((5, 4))
            jcal_dot = (jcal - self.jcal_prev) / h if h > 0.0 else np.zeros(5)
        self.l_prev, self.jcal_prev = lmat, jcal

        # Force: lambda_h, e_lambda, the filter (29).
        lam = math.sqrt(float(force @ force))
        e_lam = lam - ref.force
        in_contact = lam > cfg.contact_threshold
        k_th = np.array([0.0, 0.0, cfg.k_vartheta, cfg.k_vartheta, cfg.k_vartheta])
        vartheta_dot = -k_th * self.vartheta - k_th * j2 * e_lam       # (29)

        # Hybrid signals (31), (32), (35).
        sigma = lmat @ r + self.vartheta                               # (31)
        v_h = lmat @ u_r - self.vartheta                               # (32)
        v_h_dot = l_dot @ u_r + lmat @ u_r_dot - vartheta_dot          # (35)
        sig_norm = math.sqrt(float(sigma @ sigma))

        # Regressor bounds Y_i and the robust adaptive term (38), (43).
        q_dot_norm = math.sqrt(float(q_dot @ q_dot))
        jcal_norm = abs(jcal[4])
        jcal_dot_norm = abs(jcal_dot[4])
        b1, b2 = cfg.b_delta
        y1 = math.sqrt(float(v_h_dot @ v_h_dot)) + (b1 * jcal_dot_norm + b2 * jcal_norm) \
            * q_dot_norm
        # The b1 |J| |q_ddot| term needs a measured acceleration: left out when
        # drop_measured_acceleration (default); the paper variant estimates it
        # by differencing q_dot.
        if not cfg.drop_measured_acceleration:
            y1 += b1 * jcal_norm * self._q_ddot_norm(q_dot, h)
        v_norm = math.sqrt(float(v_h @ v_h))
        zeta_dot = np.array([u[0], z3 * u[0], u[1], u[2], u[3], u[4]])
        y2 = v_norm + b1 * jcal_norm * q_dot_norm
        y3 = math.sqrt(float(zeta_dot @ zeta_dot)) * y2
        ys = np.array([y1, y2, y3, 1.0, 1.0])
        decay = 1.0 / (1.0 + t) ** 2
        rho = decay + (cfg.decay_floor if cfg.adaptive_projection else 0.0)
        leak = decay + (cfg.leak_floor if cfg.adaptive_projection else 0.0)
        beta = np.array(cfg.beta)
        by = beta * ys
        denom = by * sig_norm + rho
        weights = self.c_hat * by * by / denom                       # per i, times sigma
        robust = weights.sum() * sigma                               # (38), P8
        c_growth = np.array(cfg.gamma) * by * by * sig_norm * sig_norm / denom
        c_hat_dot = -leak * self.c_hat + c_growth                      # (43)

        # Surface-error compensation tau_h (40) and omega_hat (42).
        s_phi_norm = 2.0 * max(abs(chi[0]), abs(chi[1]))              # ||S_Phi||
        j_zeta_norm = math.sqrt(float(np.sum(j_zeta * j_zeta)))       # Frobenius bound
        e_f = n_hat * lam - force                                      # (27), P4
        omega_hat_dot = 0.5 * sig_norm * j_zeta_norm * s_phi_norm ** 2  # (42)
        tau_h = np.zeros(5)
        if cfg.use_tau_h:
            sat = np.clip(sigma / cfg.sat_width, -1.0, 1.0)          # Remark 4.2
            gain = 0.5 * j_zeta_norm * (s_phi_norm ** 2 * self.omega_hat + 1.0
                                        + float(e_f @ e_f))
            d_j2 = (n_hat - _EZ) @ j_zeta                             # dJ2^: vs nominal plane
            tau_h = gain * sat + (cfg.k_lambda + 1.0) * d_j2 * e_lam  # (40)

        # Surface estimate: (41) or the force-direction estimator.
        if cfg.surface_from_force:
            w_hat_dot = self._surface_rate_from_force(chi, grad, grad_norm, n_hat, lam,
                                                      e_f, in_contact)
        else:
            s_phi = np.array([[2.0 * chi[0], 0.0], [0.0, 2.0 * chi[1]], [0.0, 0.0]])
            w_hat_dot = (lam / grad_norm) * (s_phi.T @ (j_zeta @ sigma))   # (41)

        # The control (38) in the coordinates of u, then tau = B2^-1 (...).
        a_vec = np.array([a11, a12, 0.0, 0.0, 0.0])                    # (39)
        normal_cmd = -ref.force + cfg.k_lambda * e_lam
        if cfg.force_integral:
            normal_cmd += cfg.k_force_integral * self.force_integral
        feedback = np.array(cfg.k_sigma) * sigma
        f_u = -robust - feedback - a_vec + j2 * normal_cmd - tau_h
        tau = kin.input_matrix_inverse(q, g) @ f_u
        tau_unsat = tau.copy()
        if cfg.saturate_efforts:
            tau, wheel_sat, arm_sat = self._saturate(tau)
        else:
            wheel_sat = arm_sat = False
        saturated = wheel_sat or arm_sat

        # Advance the states (explicit Euler over the measured period).
        aw = cfg.saturate_efforts          # anti-windup switch
        self.eta += h * eta_dot
        if cfg.bound_references:
            self.eta = min(max(self.eta, -cfg.eta_max), cfg.eta_max)
        if not (aw and arm_sat):
            self.mu += h * u_tilde
        self.vartheta += h * vartheta_dot
        if cfg.force_integral and in_contact and not (aw and abs(tau_unsat[4]) >
                                                      cfg.effort_limits[4]):
            self.force_integral += h * e_lam
        if aw and saturated:
            c_hat_dot = np.minimum(c_hat_dot, -leak * self.c_hat)
        self.c_hat += h * c_hat_dot
        self.w_hat += h * w_hat_dot
        self.omega_hat += h * omega_hat_dot
        if cfg.adaptive_projection:
            np.clip(self.c_hat, 0.0, cfg.c_hat_max, out=self.c_hat)
            lo, hi = cfg.surface_bounds
            np.clip(self.w_hat, lo, hi, out=self.w_hat)
            self.omega_hat = min(self.omega_hat, cfg.omega_hat_max)

        tel = self.telemetry
        tel.e = np.array([e1, e2, e3])
        tel.e_arm = qa1 - qa1d
        tel.eta = self.eta
        tel.force = lam
        tel.force_error = e_lam
        tel.w_hat = self.w_hat.copy()
        tel.c_hat = self.c_hat.copy()
        tel.omega_hat = self.omega_hat
        tel.sigma_norm = sig_norm
        tel.in_contact = in_contact
        tel.saturated = saturated
        tel.tau_unsat = tau_unsat
        tel.u = u
        tel.u_ref = v_h
        tel.sigma = sigma
        return tau

    # -- pieces ----------------------------------------------------------------
    def _bound_base_reference(self, zeta2, u1r, u2r):
        """
        Bound the base reference's forward speed and lateral acceleration |v w|.

        The yaw rate w = u1r keeps priority (turning on the spot needs no
        lateral acceleration): the forward speed v = zeta2 u1r + u2r is
        clipped to speed_max and to lateral_accel_max / |w|; u2r follows.
        """
        cfg = self.config
        v = zeta2 * u1r + u2r
        v_max = min(cfg.speed_max, cfg.lateral_accel_max / max(abs(u1r), 1e-9))
        if abs(v) <= v_max:
            return u1r, u2r
        v = math.copysign(v_max, v)
        return u1r, v - zeta2 * u1r

    def _surface_rate_from_force(self, chi, grad, grad_norm, n_hat, lam, e_f, in_contact):
        """
        Damped Gauss-Newton rate on 0.5 |n_hat(W_hat) lambda - F|^2 while in contact.

        The rate is -gamma (J^T J + eps I)^-1 J^T e_f with J = d e_f / d W_hat, so
        both entries of W_hat converge at about gamma whatever chi_x and chi_y;
        eps (1 % of the mean eigenvalue) keeps it bounded where a column of J
        vanishes (chi_x or chi_y near 0).
        """
        if not in_contact:
            return np.zeros(2)
        # d n_hat / d W_hat = (I - n n^T) S_Phi / |grad|, S_Phi columns 2 chi_x e_x, 2 chi_y e_y
        proj = np.eye(3) - np.outer(n_hat, n_hat)
        s_cols = np.array([[2.0 * chi[0], 0.0], [0.0, 2.0 * chi[1]], [0.0, 0.0]])
        jac = lam * (proj @ s_cols) / grad_norm                        # d e_f / d W_hat
        if self.config.surface_isotropic:
            # One alpha: W_hat = [a, a], d e_f / d a is the sum of the two columns.
            col = jac[:, 0] + jac[:, 1]
            rate = -self.config.surface_gain * (col @ e_f) / (col @ col + 1e-12)
            return np.array([rate, rate])
        jtj = jac.T @ jac
        eps = 0.005 * (jtj[0, 0] + jtj[1, 1]) + 1e-12
        jtj[0, 0] += eps
        jtj[1, 1] += eps
        return -self.config.surface_gain * np.linalg.solve(jtj, jac.T @ e_f)

    def _saturate(self, tau):
        """Clip efforts; the two wheels are scaled together to keep their ratio."""
        lim = self.config.effort_limits
        out = tau.copy()
        wheel = max(abs(tau[0]) / lim[0], abs(tau[1]) / lim[1])
        wheel_sat = wheel > 1.0
        if wheel_sat:
            out[0] /= wheel
            out[1] /= wheel
        arm_sat = False
        for i in (2, 3, 4):
            if abs(tau[i]) > lim[i]:
                out[i] = math.copysign(lim[i], tau[i])
                arm_sat = True
        return out, wheel_sat, arm_sat

    def _q_ddot_norm(self, q_dot, h):
        prev = getattr(self, '_q_dot_prev', None)
        self._q_dot_prev = q_dot.copy()
        if prev is None or h <= 0.0:
            return 0.0
        d = (q_dot - prev) / h
        return math.sqrt(float(d @ d))
