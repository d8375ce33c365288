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
The kinematic loop of the chained form for n_v = 3 (p = 1): (28), (39).

With e = zeta - zeta_d, s = [e1, e2, e3 + k2 e2 u_d1], the eta filter and
the velocity reference u_bd^1 make V1 = k1 s1^2/2 + s2^2/2 + s3^2/2 + eta^2/2
decrease as dV1/dt = -k0 eta^2 - k2 u_d1^2 s2^2 - k3 s3^2 + u~^T A1.
"""

from dataclasses import dataclass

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
