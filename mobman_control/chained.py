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
The kinematic loops of the base: the chained form's (28), (39), and a pose tracker.

Chained form, n_v = 3 (p = 1): with e = zeta - zeta_d, s = [e1, e2, e3 +
k2 e2 u_d1], the eta filter and the velocity reference u_bd^1 make
V1 = k1 s1^2/2 + s2^2/2 + s3^2/2 + eta^2/2 decrease as
dV1/dt = -k0 eta^2 - k2 u_d1^2 s2^2 - k3 s3^2 + u~^T A1: zeta_2 converges
only while the reference turns (u_d1 != 0).

Pose tracker (beyond the paper, for paths that stop turning): the path's
position error in the robot's frame, e_f forwards and e_l to the left, and
e_th = theta_d - theta, with v_r = v_d cos e_th + k_x e_f and
w_r = w_d + v_d k_y e_l + k_th sin e_th make
V = (e_f^2 + e_l^2) / 2 + (1 - cos e_th) / k_y decrease as
dV/dt = -k_x e_f^2 - (k_th / k_y) sin^2 e_th + u~^T A1, with
A1 = (-e_f zeta_2 - sin(e_th) / k_y, -e_f) in the chained u; it needs
forward motion (v_d != 0) to steer e_l, and no turning.
"""

from dataclasses import dataclass
import math

from .kinematics import wrap_angle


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
    e1, e2, e3, s3, a11, eta_dot, u1r, u2r = base_terms(
        zeta[0], zeta[1], zeta[2], zeta_d[0], zeta_d[1], zeta_d[2], ud1, ud2, eta,
        k0, k1, k2, k3, ud1_dot)
    return BaseReference((e1, e2, e3), (e1, e2, s3), (a11, s3), eta_dot, u1r, u2r)


def base_terms(z1, z2, z3, zd1, zd2, zd3, ud1, ud2, eta, k0, k1, k2, k3, ud1_dot=0.0):
    """
    Evaluate (28) and (39) on floats: the law's hot path.

    Return (e1, e2, e3, s3, a11, eta_dot, u1r, u2r); s1 = e1, s2 = e2 and
    A1 = (a11, s3).
    """
    e1 = wrap_angle(z1 - zd1)
    e2 = z2 - zd2
    e3 = z3 - zd3
    s1, s2, s3 = e1, e2, e3 + k2 * e2 * ud1                            # s of (28)
    a11 = k1 * s1 + s2 * z3 + k2 * ud1 * s3 * z3                        # A1 of (39)
    eta_dot = -k0 * eta - a11                                           # eta of (28)
    u1r = ud1 + eta
    u2r = ud2 - s2 * ud1 - k3 * s3 - k2 * e2 * ud1_dot - k2 * ud1 * ud1 * e3
    return e1, e2, e3, s3, a11, eta_dot, u1r, u2r


def lyapunov_v1(s, eta, k1):
    """V1 = k1 s1^2 / 2 + s2^2 / 2 + s3^2 / 2 + eta^2 / 2."""
    return 0.5 * (k1 * s[0] ** 2 + s[1] ** 2 + s[2] ** 2 + eta ** 2)


def pose_tracker_terms(x, y, th, zeta2, zeta2_dot, u0, u1, pose_d, vel_d, acc_d, kx, ky,
                       kth):
    """
    Evaluate the pose tracker on floats: its reference in the chained u and its rate.

    x, y, th: the robot (odom frame); zeta2 and its rate: the chained
    coordinate the law's u_2 = v - zeta2 u_1 is taken with; u0, u1: the
    measured u_1, u_2 of (7); pose_d, vel_d, acc_d: (x_d, y_d, theta_d),
    (v_d, w_d), (v_d_dot, w_d_dot) of the path. Return (a11, a12, u1r, u2r,
    u1r_dot, u2r_dot): A1 = (a11, a12), u_r^1 = (w_r, v_r - zeta2 w_r) and
    its rate from the measured velocities.
    """
    xd, yd, thd = pose_d
    vd, wd = vel_d
    ad, wd_dot = acc_d
    c, s = math.cos(th), math.sin(th)
    dx, dy = xd - x, yd - y
    ef, el = -s * dx + c * dy, -c * dx - s * dy                         # robot frame
    eth = wrap_angle(thd - th)
    sin_e, cos_e = math.sin(eth), math.cos(eth)
    v = u1 + zeta2 * u0                                                 # forward speed
    ef_dot = u0 * el - v + vd * cos_e
    el_dot = -u0 * ef + vd * sin_e
    eth_dot = wd - u0
    wr = wd + vd * ky * el + kth * sin_e
    vr = vd * cos_e + kx * ef
    wr_dot = wd_dot + ad * ky * el + vd * ky * el_dot + kth * cos_e * eth_dot
    vr_dot = ad * cos_e - vd * sin_e * eth_dot + kx * ef_dot
    u2r = vr - zeta2 * wr                                               # u_2 = v - zeta2 u_1
    u2r_dot = vr_dot - zeta2_dot * wr - zeta2 * wr_dot
    return -ef * zeta2 - sin_e / ky, -ef, wr, u2r, wr_dot, u2r_dot


def pose_tracker_v(x, y, th, pose_d, ky):
    """V = (e_f^2 + e_l^2) / 2 + (1 - cos e_th) / k_y of the pose tracker."""
    xd, yd, thd = pose_d
    return 0.5 * ((xd - x) ** 2 + (yd - y) ** 2) + (1.0 - math.cos(thd - th)) / ky
