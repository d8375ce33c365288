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
Kinematics of the Section 4 robot as the controller knows it.

No inertia parameter appears here: only lengths. Coordinates follow
docs/architecture.md: q = [x, y, theta, theta1, theta2, theta3] with the
platform's forward axis (-sin theta, cos theta), and the reduced velocity
u = [u1, u2, theta1_dot, theta2_dot, theta3_dot] of the chained form (8).

The public functions take arrays and return arrays; the private ``_fast``
variants take and return plain floats for the law's hot path (one call per
control period) and give the same numbers.
"""

from dataclasses import dataclass
import math

import numpy as np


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
    stroke: float = 0.3       # theta3 travel: [0, stroke] (m)


def chained_coordinates(q):
    """Return zeta_v = T11(q_v) of (6): [theta, x c + y s, -x s + y c]."""
    x, y, th = q[0], q[1], q[2]
    c, s = math.cos(th), math.sin(th)
    return np.array([th, x * c + y * s, -x * s + y * c])


def base_velocity_from_u(q, u):
    """Forward speed and yaw rate v_b = T21 u_b: v = zeta2 u1 + u2, w = u1."""
    zeta2 = q[0] * math.cos(q[2]) + q[1] * math.sin(q[2])
    return zeta2 * u[0] + u[1], u[0]


def base_velocity(q, q_dot):
    """Return (v, w): the forward speed along (-sin theta, cos theta) and the yaw rate."""
    th = q[2]
    return -math.sin(th) * q_dot[0] + math.cos(th) * q_dot[1], q_dot[2]


def u_from_q_dot(q, q_dot):
    """Reduced velocity u of (7) from q_dot (the sideways slip is dropped)."""
    th = q[2]
    v, w = base_velocity(q, q_dot)         # forward speed, yaw rate
    zeta2 = q[0] * math.cos(th) + q[1] * math.sin(th)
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


def input_matrix(q, g):
    """
    B2 of (9), 5x5: generalised forces along u from tau.

    tau = [tau_l, tau_r, tau_1, tau_2, tau_3]. Each wheel pushes the
    platform forward with tau / r and turns it with -/+ l tau / r (the
    printed B_v has rank 1; see docs/theory.md P13). B2 = T2^T H^T B.
    """
    zeta2 = q[0] * math.cos(q[2]) + q[1] * math.sin(q[2])
    b = np.eye(5)
    # rows: u1 = zeta2 * (forward force) + (yaw moment), u2 = forward force
    b[0, 0] = (zeta2 - g.l) / g.r
    b[0, 1] = (zeta2 + g.l) / g.r
    b[1, 0] = 1.0 / g.r
    b[1, 1] = 1.0 / g.r
    return b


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


def stroke_direction(q):
    """Return the unit vector along link 2 and the prismatic stroke (shoulder to tip)."""
    th, th1, th2 = q[2], q[3], q[4]
    c2, s2 = math.cos(th2), math.sin(th2)
    return np.array([c2 * math.cos(th + th1), c2 * math.sin(th + th1), -s2])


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


def sensor_rotation(q):
    """
    Rotation from the force sensor frame to the world frame.

    The sensor's z axis is the stroke direction; its x axis is the
    direction in which theta2 moves the tip (d stroke / d theta2), and
    y = z cross x completes the frame. At theta2 = pi/2 the sensor z axis
    points down.
    """
    th, th1, th2 = float(q[2]), float(q[3]), float(q[4])
    ca, sa = math.cos(th + th1), math.sin(th + th1)
    c2, s2 = math.cos(th2), math.sin(th2)
    z0, z1, z2 = c2 * ca, c2 * sa, -s2
    x0, x1, x2 = -s2 * ca, -s2 * sa, -c2
    # y = z cross x, written out (np.cross costs ~50 us per call on 3-vectors)
    y0, y1, y2 = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0
    return np.array([[x0, y0, z0], [x1, y1, z1], [x2, y2, z2]])


def wrap_angle(a):
    """Wrap an angle to [-pi, pi)."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


# -- float variants for the law's hot path -------------------------------------

def _tip_fast(x, y, c, s, zeta2, ca, sa, c2, s2, th3, g):
    """
    Return chi and the entries of J_zeta = J_q Q from floats (no arrays).

    c, s are cos, sin of theta; ca, sa of theta + theta1; c2, s2 of theta2.
    J_zeta (3x5) has row 2 = [0, 0, 0, j23, j24]; rows 0 and 1 are returned
    whole: chi, (j00..j04), (j10..j14), j23, j24. Same numbers as
    tip_position and tip_jacobian_u.
    """
    reach = 2.0 * g.l2 + th3 + g.tip_length
    rc2 = reach * c2
    chi = (x - g.d * s + rc2 * ca, y + g.d * c + rc2 * sa,
           g.arm_base_height + 2.0 * g.l1 - reach * s2)
    # d chi / d q (tip_jacobian_q): theta and theta1 turn the horizontal reach
    jq03 = -reach * c2 * sa
    jq13 = reach * c2 * ca
    jq02 = -g.d * c + jq03
    jq12 = -g.d * s + jq13
    # times Q(q) of q_dot_map: column u1 = (-s zeta2, c zeta2, 1), column u2 = (-s, c, 0)
    row0 = (-s * zeta2 + jq02, -s, jq03, -reach * s2 * ca, c2 * ca)
    row1 = (c * zeta2 + jq12, c, jq13, -reach * s2 * sa, c2 * sa)
    return chi, row0, row1, -reach * c2, -s2
