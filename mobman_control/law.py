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
The robust adaptive force/motion law of Section 3, for the Section 4 robot.

Equation numbers refer to Li, Ge, Adams, Wijesoma (Automatica 2008);
docs/theory.md states every deviation from the printed text. The law holds
its states explicitly (eta, mu, vartheta, the force integral, c_hat, W_hat,
omega_hat) and advances them by the measured control period in ``step``.
No inertia parameter is used anywhere.
"""

from dataclasses import dataclass
import math
from operator import attrgetter

import numpy as np

from . import kinematics as kin
from .chained import base_terms
from .law_state import LawState
from .measurement import MeasurementError
from .params import Config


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
    approaching: bool = False     # the contact-loss mode is re-approaching the surface
    saturated: bool = False
    tau_unsat: np.ndarray = None  # efforts before saturation (5)
    u: np.ndarray = None          # measured u (5)
    u_ref: np.ndarray = None      # v of (32): the velocity the law tracks (5)
    sigma: np.ndarray = None      # sigma of (31) (5)


class _Gains:
    """
    A Config's values as plain attributes, read once per set_config.

    Config resolves attributes through ``__getattr__``; the law reads some
    forty values per step, so it reads them from this copy instead.
    """

    def __init__(self, config):
        self.__dict__.update(config.as_dict())


_TWO_PI = 2.0 * math.pi


def _clip(x, lo, hi):
    """Return x clipped to [lo, hi] (as np.clip; the builtins min and max are slow)."""
    return lo if x < lo else hi if x > hi else x


# Beyond these the inputs are not a state of this robot (a sensor fault, a
# corrupted message): the law refuses them before touching any state, where
# products of them would otherwise overflow (docs/reliability.md).
PLAUSIBLE_POSITION = 1e4      # |x|, |y| (m)
PLAUSIBLE_ANGLE = 1e6         # |theta| (rad, unwrapped), and |theta1|, |theta2|
PLAUSIBLE_STROKE = 10.0       # |theta3| (m)
PLAUSIBLE_RATE = 1e3          # every entry of q_dot (m/s, rad/s)
PLAUSIBLE_FORCE = 1e5         # every entry of the contact force (N)
PLAUSIBLE_TIME = 1e11         # 0 <= t (s); wall-clock stamps (~1.8e9 s) are plausible


def implausible(t, q, q_dot, force):
    """Return why the inputs cannot be a state of the robot, or None."""
    if not 0.0 <= t <= PLAUSIBLE_TIME:
        return f't = {t!r} s is outside [0, {PLAUSIBLE_TIME:g}]'
    x, y, th, th1, th2, th3 = q
    if not (abs(x) <= PLAUSIBLE_POSITION and abs(y) <= PLAUSIBLE_POSITION):
        return f'base position ({x!r}, {y!r}) beyond {PLAUSIBLE_POSITION:g} m'
    if not (abs(th) <= PLAUSIBLE_ANGLE and abs(th1) <= PLAUSIBLE_ANGLE
            and abs(th2) <= PLAUSIBLE_ANGLE and abs(th3) <= PLAUSIBLE_STROKE):
        return f'joint or heading value beyond its plausible range in q = {q!r}'
    for v in q_dot:
        if not abs(v) <= PLAUSIBLE_RATE:
            return f'a rate of {v!r} is beyond {PLAUSIBLE_RATE:g}'
    for v in force:
        if not abs(v) <= PLAUSIBLE_FORCE:
            return f'a contact force component of {v!r} N is beyond {PLAUSIBLE_FORCE:g} N'
    return None


def _state_field(name, doc):
    """Return a property that reads and writes the field name of the law's state."""
    return property(attrgetter('state.' + name),
                    lambda law, value: setattr(law.state, name, value), doc=doc)


def _floats(v):
    """Return the entries of an array (or any sequence) as a list of floats."""
    return v.tolist() if type(v) is np.ndarray else [float(e) for e in v]


class ForceMotionLaw:
    """
    Chained-form adaptive force/motion control, one call per control period.

    The small-matrix algebra of the law is written out on floats: L is I4
    with one extra row, B2^-1 is the identity but for a 2x2 block, J_zeta has
    three known zeros, and the 2x2 solve of the surface estimator is done in
    closed form. The numbers are those of the matrix form to float noise
    (test/test_law_equivalence.py checks it against the NumPy original).
    """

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
        self.state = LawState.initial(self._config)
        self.telemetry = Telemetry()
        # Telemetry arrays are views of one buffer, rewritten in place each step.
        self._tel_buf = buf = np.zeros(32)
        self._tel_views = (buf[0:3], buf[3:5], buf[5:7], buf[7:12], buf[12:17],
                           buf[17:22], buf[22:27], buf[27:32])

    eta = _state_field('eta', 'Return eta of (28).')
    mu = _state_field('mu', 'Return mu of (30) (4), the integral of u~.')
    vartheta = _state_field('vartheta', 'Return vartheta of (29) (5).')
    force_integral = _state_field('force_integral', 'Return the integral of e_lambda (N s).')
    out_of_contact = _state_field('out_of_contact', 'Return the time out of contact (s).')
    force_filtered = _state_field('force_filtered', 'Return the low-passed force, or None.')
    c_hat = _state_field('c_hat', 'Return c_hat of (43) (5).')
    w_hat = _state_field('w_hat', 'Return the surface estimate W_hat (2).')
    omega_hat = _state_field('omega_hat', 'Return omega_hat of (42).')
    t_prev = _state_field('t_prev', 'Return the time of the last step, or None.')

    @property
    def config(self):
        """Return the gains and options in use."""
        return self._config

    @config.setter
    def config(self, config):
        self._config = config
        self._p = _Gains(config)

    def set_config(self, config: Config):
        """Take new gains at the next step; states are kept."""
        self.config = config

    @property
    def alpha_hat(self):
        """Return the surface estimate as the paper's alpha (mean of W_hat)."""
        w_hat = self.state.w_hat
        return float(0.5 * (w_hat[0] + w_hat[1]))

    @property
    def l_prev(self):
        """Return L of (16) of the last step (5x4), or None before the first."""
        row = self.state.l_row_prev
        if row is None:
            return None
        lmat = np.zeros((5, 4))
        lmat[:4, :4] = np.eye(4)
        lmat[4, :] = row
        return lmat

    @l_prev.setter
    def l_prev(self, lmat):
        self.state.l_row_prev = None if lmat is None else tuple(float(v) for v in lmat[4])

    @property
    def jcal_prev(self):
        """Return Jcal of (19) of the last step (5), or None before the first."""
        jcal4 = self.state.jcal4_prev
        if jcal4 is None:
            return None
        return np.array([0.0, 0.0, 0.0, 0.0, jcal4])

    @jcal_prev.setter
    def jcal_prev(self, jcal):
        self.state.jcal4_prev = None if jcal is None else float(jcal[4])

    # -- the law ---------------------------------------------------------------
    def step(self, meas):
        """Return the five efforts [tau_l, tau_r, tau_1, tau_2, tau_3] for meas."""
        p, g, ref, st = self._p, self.geometry, self.reference, self.state
        t = meas.t
        x, y, th, th1, th2, th3 = _floats(meas.q)
        q_dot = _floats(meas.q_dot)
        dx, dy, dth, dth1, dth2, dth3 = q_dot
        fx, fy, fz = _floats(meas.force)
        why = implausible(t, (x, y, th, th1, th2, th3), q_dot, (fx, fy, fz))
        if why is not None:
            raise MeasurementError('implausible measurement, refused: ' + why)
        if st.t_prev is None:
            h = self.dt
        else:
            h = _clip(t - st.t_prev, 0.0, 10.0 * self.dt)
        st.t_prev = t
        fc = p.force_filter_cutoff
        if fc > 0.0:
            fx, fy, fz = self._filter_force(fx, fy, fz, 1.0 - math.exp(-_TWO_PI * fc * h))

        # Chained form (6)-(8) and the errors of (28).
        c, s = math.cos(th), math.sin(th)
        zeta2 = x * c + y * s                                          # zeta = T11 q_v (6)
        z3 = -x * s + y * c
        u0 = dth                                                       # u of (7)
        u1 = (-s * dx + c * dy) - zeta2 * dth
        u2, u3, u4 = dth1, dth2, dth3
        zeta_d, (ud1, ud2) = ref.zeta(t)
        k2, k3 = p.k2, p.k3
        e1, e2, e3, s3, a11, eta_dot, u1r, u2r = base_terms(           # (28), (39)
            th, zeta2, z3, zeta_d[0], zeta_d[1], zeta_d[2], ud1, ud2, st.eta,
            p.k0, p.k1, k2, k3)
        if p.bound_references:
            u1r, u2r = self._bound_base_reference(zeta2, u1r, u2r)
        ka1, ka2 = p.k_a
        ku1, ku2 = p.k_u1                                              # K_u = diag(0, 0, K_u1)
        ea1, ea2 = th1 - ref.theta1, th2 - ref.theta2                  # q_a1 - q_a1d
        uad1, uad2 = -ka1 * ea1, -ka2 * ea2                            # u_ad^1 (28)
        ut0, ut1, ut2, ut3 = u0 - u1r, u1 - u2r, u2 - uad1, u3 - uad2  # u~ = u^1 - u_d^1
        mu0, mu1, mu2, mu3 = st.mu.tolist()
        ur0, ur1, ur2, ur3 = u1r, u2r, uad1 - ku1 * mu2, uad2 - ku2 * mu3   # u_r (30)
        r0, r1, r2, r3 = ut0, ut1, ut2 + ku1 * mu2, ut3 + ku2 * mu3         # r (30)

        # Reference rates, analytic from measured velocities (no acceleration).
        e2_dot = z3 * u0
        e3_dot = u1 - ud2
        s3_dot = e3_dot + k2 * ud1 * e2_dot
        urd0 = eta_dot                                                 # u_r_dot
        urd1 = -e2_dot * ud1 - k3 * s3_dot - k2 * ud1 * ud1 * e3_dot
        urd2 = -ka1 * u2 - ku1 * ut2
        urd3 = -ka2 * u3 - ku2 * ut3

        # Estimated constraint: normal of the estimated surface, J2, L (16), (20).
        ca, sa = math.cos(th + th1), math.sin(th + th1)
        c2, s2 = math.cos(th2), math.sin(th2)
        (cx, cy, _), jz0, jz1, jz23, jz24 = kin._tip_fast(            # chi, J_zeta
            x, y, c, s, zeta2, ca, sa, c2, s2, th3, g)
        jz00, jz01, jz02, jz03, jz04 = jz0                             # J_zeta rows 0, 1;
        jz10, jz11, jz12, jz13, jz14 = jz1                             # row 2 = [0 0 0 jz23 jz24]
        w1, w2 = st.w_hat.tolist()
        gx, gy = 2.0 * w1 * cx, 2.0 * w2 * cy                          # grad = [gx, gy, 1]
        grad_norm = math.sqrt(gx * gx + gy * gy + 1.0)
        n0, n1, n2 = gx / grad_norm, gy / grad_norm, 1.0 / grad_norm   # rho_hat (S W + C v)
        j2_0 = n0 * jz00 + n1 * jz10                                       # J2 + dJ2 = n J_zeta
        j2_1 = n0 * jz01 + n1 * jz11
        j2_2 = n0 * jz02 + n1 * jz12
        j2_3 = n0 * jz03 + n1 * jz13 + n2 * jz23
        j2_4 = n0 * jz04 + n1 * jz14 + n2 * jz24
        j2a2 = j2_4
        if abs(j2a2) < 1e-3:                                           # Assumption 2.2
            j2a2 = math.copysign(1e-3, j2a2 if j2a2 != 0.0 else -1.0)
        # L = [I4; l] of (16): the identity on u^1 and one row l = -J2_1 / J2_a2
        l0, l1, l2, l3 = -j2_0 / j2a2, -j2_1 / j2a2, -j2_2 / j2a2, -j2_3 / j2a2
        jcal = -1.0 / j2a2                                             # Jcal = [0 0 0 0 jcal] (19)
        prev = st.l_row_prev
        if prev is None or not h > 0.0:
            ld0 = ld1 = ld2 = ld3 = 0.0                                # L_dot: its last row
            jcal_dot = 0.0
        else:
            ld0, ld1 = (l0 - prev[0]) / h, (l1 - prev[1]) / h
            ld2, ld3 = (l2 - prev[2]) / h, (l3 - prev[3]) / h
            jcal_dot = (jcal - st.jcal4_prev) / h
        st.l_row_prev, st.jcal4_prev = (l0, l1, l2, l3), jcal

        # Force: lambda_h, e_lambda, the filter (29).
        lam = math.sqrt(fx * fx + fy * fy + fz * fz)
        e_lam = lam - ref.force
        in_contact = lam > p.contact_threshold
        kv = p.k_vartheta                                     # K_vartheta = diag(0, 0, kv, kv, kv)
        vt0, vt1, vt2, vt3, vt4 = st.vartheta.tolist()
        vd2 = -kv * vt2 - kv * j2_2 * e_lam                              # (29)
        vd3 = -kv * vt3 - kv * j2_3 * e_lam
        vd4 = -kv * vt4 - kv * j2_4 * e_lam

        # Hybrid signals (31), (32), (35).
        sigma = (r0 + vt0, r1 + vt1, r2 + vt2, r3 + vt3,               # (31)
                 l0 * r0 + l1 * r1 + l2 * r2 + l3 * r3 + vt4)
        v_h = (ur0 - vt0, ur1 - vt1, ur2 - vt2, ur3 - vt3,             # (32)
               l0 * ur0 + l1 * ur1 + l2 * ur2 + l3 * ur3 - vt4)
        vhd4 = (ld0 * ur0 + ld1 * ur1 + ld2 * ur2 + ld3 * ur3          # (35)
                + (l0 * urd0 + l1 * urd1 + l2 * urd2 + l3 * urd3)) - vd4
        sg0, sg1, sg2, sg3, sg4 = sigma
        sig_norm = math.sqrt(sg0 * sg0 + sg1 * sg1 + sg2 * sg2 + sg3 * sg3 + sg4 * sg4)

        # Regressor bounds Y_i and the robust adaptive term (38), (43).
        q_dot_norm = math.sqrt(dx * dx + dy * dy + dth * dth + dth1 * dth1 + dth2 * dth2
                               + dth3 * dth3)
        jcal_norm = abs(jcal)
        jcal_dot_norm = abs(jcal_dot)
        b1, b2 = p.b_delta
        vhd_norm = math.sqrt(urd0 * urd0 + urd1 * urd1 + (urd2 - vd2) ** 2
                             + (urd3 - vd3) ** 2 + vhd4 * vhd4)
        y1 = vhd_norm + (b1 * jcal_dot_norm + b2 * jcal_norm) * q_dot_norm
        # The b1 |J| |q_ddot| term needs a measured acceleration: left out when
        # drop_measured_acceleration (default); the paper variant estimates it
        # by differencing q_dot.
        if not p.drop_measured_acceleration:
            y1 += b1 * jcal_norm * self._q_ddot_norm(q_dot, h)
        vh0, vh1, vh2, vh3, vh4 = v_h
        v_norm = math.sqrt(vh0 * vh0 + vh1 * vh1 + vh2 * vh2 + vh3 * vh3 + vh4 * vh4)
        zd1 = z3 * u0                                                  # zeta_dot of (8)
        zeta_dot_norm = math.sqrt(u0 * u0 + zd1 * zd1 + u1 * u1 + u2 * u2 + u3 * u3
                                  + u4 * u4)
        y2 = v_norm + b1 * jcal_norm * q_dot_norm
        y3 = zeta_dot_norm * y2
        decay = 1.0 / (1.0 + t) ** 2
        rho = decay + (p.decay_floor if p.adaptive_projection else 0.0)
        leak = decay + (p.leak_floor if p.adaptive_projection else 0.0)
        c_hat = st.c_hat.tolist()
        weight = 0.0                                                   # sum_i of (38), NOTES 2
        c_hat_dot = [0.0] * 5
        ys = (y1, y2, y3, 1.0, 1.0)
        for i in range(5):
            c_i = c_hat[i]
            by = p.beta[i] * ys[i]
            denom = by * sig_norm + rho
            weight += c_i * by * by / denom
            c_hat_dot[i] = -leak * c_i + p.gamma[i] * by * by * sig_norm * sig_norm / denom  # (43)

        # Surface-error compensation tau_h (40) and omega_hat (42).
        s_phi_norm = 2.0 * (abs(cx) if abs(cx) > abs(cy) else abs(cy))  # ||S_Phi||
        j_zeta_norm = math.sqrt(                                       # Frobenius bound
            jz00 * jz00 + jz01 * jz01 + jz02 * jz02 + jz03 * jz03 + jz04 * jz04
            + jz10 * jz10 + jz11 * jz11 + jz12 * jz12 + jz13 * jz13 + jz14 * jz14
            + jz23 * jz23 + jz24 * jz24)
        ef0, ef1, ef2 = n0 * lam - fx, n1 * lam - fy, n2 * lam - fz    # (27), NOTES 3
        omega_hat_dot = 0.5 * sig_norm * j_zeta_norm * s_phi_norm ** 2  # (42)
        if p.use_tau_h:
            w = p.sat_width
            gain = 0.5 * j_zeta_norm * (s_phi_norm ** 2 * st.omega_hat + 1.0
                                        + (ef0 * ef0 + ef1 * ef1 + ef2 * ef2))
            nz = n2 - 1.0                                              # dJ2^: vs nominal plane
            d_j2 = (n0 * jz00 + n1 * jz10, n0 * jz01 + n1 * jz11, n0 * jz02 + n1 * jz12,
                    n0 * jz03 + n1 * jz13 + nz * jz23, n0 * jz04 + n1 * jz14 + nz * jz24)
            kl1 = p.k_lambda + 1.0
            tau_h = [gain * _clip(sg / w, -1.0, 1.0) + kl1 * dj * e_lam    # (40), Rem. 4.2
                     for sg, dj in zip(sigma, d_j2)]
        else:
            tau_h = (0.0, 0.0, 0.0, 0.0, 0.0)

        # Surface estimate: (41) or the force-direction estimator.
        if p.surface_from_force:
            wd1, wd2 = self._surface_rate_from_force(cx, cy, grad_norm, n0, n1, n2, lam,
                                                     ef0, ef1, ef2, in_contact)
        else:
            k_w = lam / grad_norm                                      # (41): S_Phi^T J_zeta sigma
            wd1 = k_w * (2.0 * cx * (jz00 * sg0 + jz01 * sg1 + jz02 * sg2 + jz03 * sg3
                                     + jz04 * sg4))
            wd2 = k_w * (2.0 * cy * (jz10 * sg0 + jz11 * sg1 + jz12 * sg2 + jz13 * sg3
                                     + jz14 * sg4))

        # The control (38) in the coordinates of u, then tau = B2^-1 (...).
        normal_cmd = -ref.force + p.k_lambda * e_lam
        if p.force_integral:
            normal_cmd += p.k_force_integral * st.force_integral
        # Contact-loss mode: out of contact for longer than contact_loss_delay,
        # the normal channel pushes with lambda_d alone and brakes the tip's
        # speed along the estimated normal, J2 u, to -approach_speed.
        st.out_of_contact = 0.0 if in_contact else st.out_of_contact + h
        approaching = p.contact_loss_mode and st.out_of_contact > p.contact_loss_delay
        if approaching:
            v_n = j2_0 * u0 + j2_1 * u1 + j2_2 * u2 + j2_3 * u3 + j2_4 * u4
            normal_cmd = -ref.force - p.approach_gain * (v_n + p.approach_speed)
        ks0, ks1, ks2, ks3, ks4 = p.k_sigma
        th0, th1_, th2_, th3_, th4 = tau_h
        f0 = -weight * sg0 - ks0 * sg0 - a11 + j2_0 * normal_cmd - th0   # A1 = (a11, s3) (39)
        f1 = -weight * sg1 - ks1 * sg1 - s3 + j2_1 * normal_cmd - th1_
        f2 = -weight * sg2 - ks2 * sg2 + j2_2 * normal_cmd - th2_
        f3 = -weight * sg3 - ks3 * sg3 + j2_3 * normal_cmd - th3_
        f4 = -weight * sg4 - ks4 * sg4 + j2_4 * normal_cmd - th4
        kb = g.r / (2.0 * g.l)                                         # B2^-1: 2x2 base block
        tau = [-kb * f0 + kb * (zeta2 + g.l) * f1, kb * f0 - kb * (zeta2 - g.l) * f1,
               f2, f3, f4]
        tau_unsat = tuple(tau)
        if p.saturate_efforts:
            wheel_sat, arm_sat = self._clip_efforts(tau)
        else:
            wheel_sat = arm_sat = False
        saturated = wheel_sat or arm_sat

        # Advance the states (explicit Euler over the measured period).
        aw = p.saturate_efforts            # anti-windup switch
        eta = st.eta + h * eta_dot
        if p.bound_references:
            eta = _clip(eta, -p.eta_max, p.eta_max)
        st.eta = eta
        if not (aw and arm_sat):
            mu = st.mu
            mu[0], mu[1], mu[2], mu[3] = mu0 + h * ut0, mu1 + h * ut1, mu2 + h * ut2, mu3 + h * ut3
        vt = st.vartheta
        if not approaching:                # (29) holds while re-approaching
            vt[2], vt[3], vt[4] = vt2 + h * vd2, vt3 + h * vd3, vt4 + h * vd4
        if p.force_integral and in_contact and not (aw and abs(tau_unsat[4]) >
                                                    p.effort_limits[4]):
            st.force_integral += h * e_lam
        clamp_growth = aw and saturated
        project = p.adaptive_projection
        c_min, c_max = p.c_hat_min, p.c_hat_max
        for i in range(5):
            c_i, cd = c_hat[i], c_hat_dot[i]
            if clamp_growth and -leak * c_i < cd:
                cd = -leak * c_i
            c_i += h * cd
            if project:
                c_i = _clip(c_i, c_min, c_max)
            c_hat[i] = c_i
        w1 += h * wd1
        w2 += h * wd2
        omega_hat = st.omega_hat + h * omega_hat_dot
        if project:
            lo, hi = p.surface_bounds
            w1, w2 = _clip(w1, lo, hi), _clip(w2, lo, hi)
            if omega_hat > p.omega_hat_max:
                omega_hat = p.omega_hat_max
        ch, wh = st.c_hat, st.w_hat
        ch[0], ch[1], ch[2], ch[3], ch[4] = c_hat
        wh[0], wh[1] = w1, w2
        st.omega_hat = omega_hat

        tel = self.telemetry
        self._tel_buf[:] = (e1, e2, e3, ea1, ea2, w1, w2, *c_hat, *tau_unsat,
                            u0, u1, u2, u3, u4, *v_h, *sigma)
        (tel.e, tel.e_arm, tel.w_hat, tel.c_hat, tel.tau_unsat, tel.u, tel.u_ref,
         tel.sigma) = self._tel_views
        tel.eta = eta
        tel.force = lam
        tel.force_error = e_lam
        tel.omega_hat = omega_hat
        tel.sigma_norm = sig_norm
        tel.in_contact = in_contact
        tel.approaching = approaching
        tel.saturated = saturated
        return np.array(tau)

    # -- pieces ----------------------------------------------------------------
    def _bound_base_reference(self, zeta2, u1r, u2r):
        """
        Bound the base reference's forward speed and lateral acceleration |v w|.

        The yaw rate w = u1r keeps priority (turning on the spot needs no
        lateral acceleration): the forward speed v = zeta2 u1r + u2r is
        clipped to speed_max and to lateral_accel_max / |w|; u2r follows.
        """
        p = self._p
        v = zeta2 * u1r + u2r
        w = abs(u1r) if abs(u1r) > 1e-9 else 1e-9
        v_max = p.lateral_accel_max / w
        if p.speed_max < v_max:
            v_max = p.speed_max
        if abs(v) <= v_max:
            return u1r, u2r
        v = math.copysign(v_max, v)
        return u1r, v - zeta2 * u1r

    def _surface_rate_from_force(self, cx, cy, grad_norm, n0, n1, n2, lam, ef0, ef1, ef2,
                                 in_contact):
        """
        Damped Gauss-Newton rate on 0.5 |n_hat(W_hat) lambda - F|^2 while in contact.

        The rate is -gamma (J^T J + eps I)^-1 J^T e_f with J = d e_f / d W_hat, so
        both entries of W_hat converge at about gamma whatever chi_x and chi_y;
        eps (1 % of the mean eigenvalue) keeps it bounded where a column of J
        vanishes (chi_x or chi_y near 0). The 2x2 system is solved in closed form.
        """
        if not in_contact:
            return 0.0, 0.0
        # d n_hat / d W_hat = (I - n n^T) S_Phi / |grad|, S_Phi columns 2 chi_x e_x, 2 chi_y e_y
        sx, sy = 2.0 * cx, 2.0 * cy
        j00 = lam * ((1.0 - n0 * n0) * sx) / grad_norm                 # d e_f / d W_hat
        j10 = lam * ((0.0 - n1 * n0) * sx) / grad_norm
        j20 = lam * ((0.0 - n2 * n0) * sx) / grad_norm
        j01 = lam * ((0.0 - n0 * n1) * sy) / grad_norm
        j11 = lam * ((1.0 - n1 * n1) * sy) / grad_norm
        j21 = lam * ((0.0 - n2 * n1) * sy) / grad_norm
        gain = self._p.surface_gain
        if self._p.surface_isotropic:
            # One alpha: W_hat = [a, a], d e_f / d a is the sum of the two columns.
            k0, k1, k2 = j00 + j01, j10 + j11, j20 + j21
            col2 = k0 * k0 + k1 * k1 + k2 * k2
            rate = -gain * (k0 * ef0 + k1 * ef1 + k2 * ef2) / (col2 + 1e-12)
            return rate, rate
        a = j00 * j00 + j10 * j10 + j20 * j20                          # J^T J = [[a, b], [b, d]]
        b = j00 * j01 + j10 * j11 + j20 * j21
        d = j01 * j01 + j11 * j11 + j21 * j21
        eps = 0.005 * (a + d) + 1e-12
        a += eps
        d += eps
        r0 = j00 * ef0 + j10 * ef1 + j20 * ef2                         # J^T e_f
        r1 = j01 * ef0 + j11 * ef1 + j21 * ef2
        det = a * d - b * b
        return -gain * ((d * r0 - b * r1) / det), -gain * ((a * r1 - b * r0) / det)

    def _saturate(self, tau):
        """Clip efforts; the two wheels are scaled together to keep their ratio."""
        out = _floats(tau)
        wheel_sat, arm_sat = self._clip_efforts(out)
        return np.array(out), wheel_sat, arm_sat

    def _clip_efforts(self, tau):
        """Saturate the list tau in place as _saturate does; return (wheel_sat, arm_sat)."""
        lim = self._p.effort_limits
        wheel_l, wheel_r = abs(tau[0]) / lim[0], abs(tau[1]) / lim[1]
        wheel = wheel_l if wheel_l > wheel_r else wheel_r
        wheel_sat = wheel > 1.0
        if wheel_sat:
            # The division can leave the larger wheel an ulp above its limit.
            tau[0] = _clip(tau[0] / wheel, -lim[0], lim[0])
            tau[1] = _clip(tau[1] / wheel, -lim[1], lim[1])
        arm_sat = False
        for i in (2, 3, 4):
            if abs(tau[i]) > lim[i]:
                tau[i] = math.copysign(lim[i], tau[i])
                arm_sat = True
        return wheel_sat, arm_sat

    def _filter_force(self, fx, fy, fz, a):
        """
        Low-pass the contact force: F_f += a (F - F_f), a = 1 - exp(-2 pi f_c h).

        The exact step of a first-order lag over the measured period h, so the
        cutoff holds at any rate; the first call starts from the measurement.
        """
        st = self.state
        prev = st.force_filtered
        if prev is not None:
            px, py, pz = prev
            fx, fy, fz = px + a * (fx - px), py + a * (fy - py), pz + a * (fz - pz)
        st.force_filtered = (fx, fy, fz)
        return fx, fy, fz

    def _q_ddot_norm(self, q_dot, h):
        """Return |q_dot - q_dot of the previous call| / h (0 on the first call)."""
        st = self.state
        prev = st.q_dot_prev
        st.q_dot_prev = list(q_dot)
        if prev is None or h <= 0.0:
            return 0.0
        return math.sqrt(sum(((a - b) / h) ** 2 for a, b in zip(q_dot, prev)))
