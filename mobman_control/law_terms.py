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
The equation groups of the force/motion law of Section 3, as pure functions.

ForceMotionLaw.step (law.py) calls them in order, once per control period.
Each takes signals as floats and tuples, and ``p``, the gains and switches
under their Config names (a Config, or the law's plain copy of one); it
returns a tuple and changes nothing. Equation numbers refer to Li, Ge,
Adams, Wijesoma (Automatica 2008); docs/theory.md states every deviation
from the printed text.

Indices count from 0: u = (u0, .., u4) is the paper's u = [u_1, u_2,
theta1_dot, theta2_dot, theta3_dot] of (7), u^1 its first four entries, and
J2 = (j2_0, .., j2_4), of which j2_4 is the paper's J_2a2. The matrix
algebra is written out on floats: L = [I4; l] is kept as its last row l,
Jcal = [0 0 0 0 jcal] as jcal, B2^-1 as its 2x2 base block, J_zeta as its
rows 0 and 1 and the two nonzero entries of row 2. The order of every float
operation is part of the law's numbers: keep it when editing.
"""

import math

from . import kinematics as kin
from .chained import base_terms
from .chained import pose_tracker_terms
from .kinematics import wrap_angle
from .surface_models import spectral_norm

_TWO_PI = 2.0 * math.pi


def clip(x, lo, hi):
    """Return x clipped to [lo, hi] (as np.clip; the builtins min and max are slow)."""
    return lo if x < lo else hi if x > hi else x


def low_pass(prev, f, cutoff, h):
    """
    Low-pass the contact force: F_f += a (F - F_f), a = 1 - exp(-2 pi f_c h).

    The exact step of a first-order lag over the measured period h, so the
    cutoff holds at any rate; with no previous value it starts from f.
    """
    if prev is None:
        return f
    a = 1.0 - math.exp(-_TWO_PI * cutoff * h)
    px, py, pz = prev
    fx, fy, fz = f
    return px + a * (fx - px), py + a * (fy - py), pz + a * (fz - pz)


def bound_base_reference(zeta2, u1r, u2r, speed_max, lateral_accel_max):
    """
    Bound the base reference's forward speed and lateral acceleration |v w|.

    The yaw rate w = u1r keeps priority (turning on the spot needs no
    lateral acceleration): the forward speed v = zeta2 u1r + u2r is
    clipped to speed_max and to lateral_accel_max / |w|; u2r follows.
    """
    v = zeta2 * u1r + u2r
    w = abs(u1r) if abs(u1r) > 1e-9 else 1e-9
    v_max = lateral_accel_max / w
    if speed_max < v_max:
        v_max = speed_max
    if abs(v) <= v_max:
        return u1r, u2r
    v = math.copysign(v_max, v)
    return u1r, v - zeta2 * u1r


def pose_tracking(ref, t, p):
    """Return True when the pose tracker is the base loop at t (else the chained loop (28))."""
    return ref.pose_tracked(p.auto_pose_tracker) or ref.clock(t) < ref.start_until


def chained_errors(q, q_dot, t, ref, eta, mu, p):
    """
    Evaluate the chained form (6)-(8) and the errors and references of (28), (30), (39).

    q, q_dot: the measured state (6 each); ref: the task (a Reference:
    ref.path gives q_d and the chained reference about ref.path.origin,
    ref.tracker the base loop, ref.theta1, ref.theta2 the arm pose); eta: the
    filter of (28); mu: the integral of u~ (4). Return (c, s, zeta2, zeta3,
    u, e, e_arm, a11, a12, eta_dot, u_t, u_r, r, u_r_dot): cos and sin of
    theta, zeta2 and zeta3 of (6) about the path's origin, u of (7), the
    errors e = zeta - zeta_d (heading wrapped) and e_arm = q_a1 - q_a1d, the
    base loop's A1 = (a11, a12) ((39): a12 = s3), eta_dot, and the 4-tuples
    u~ = u^1 - u_d^1, u_r and r of (30) and the rate of u_r, analytic from
    the measured velocities.
    """
    x, y, th, th1, th2, _ = q
    dx, dy, dth, dth1, dth2, dth3 = q_dot
    path = ref.path
    tracking = pose_tracking(ref, t, p)
    pose_d = path.pose(t) if tracking else None
    ox, oy = pose_d[:2] if tracking else path.origin                   # see _pose_tracker_loop
    xo, yo = x - ox, y - oy                                            # about the origin
    c, s = math.cos(th), math.sin(th)
    zeta2 = xo * c + yo * s                                            # zeta = T11 q_v (6)
    z3 = -xo * s + yo * c
    u0 = dth                                                           # u of (7)
    u1 = (-s * dx + c * dy) - zeta2 * dth
    if tracking:
        e, a11, a12, eta_dot, u1r, u2r, urd0, urd1 = _pose_tracker_loop(
            x, y, th, zeta2, z3, u0, u1, t, path, pose_d, eta, p)
    else:
        e, a11, a12, eta_dot, u1r, u2r, urd0, urd1 = _chained_loop(
            th, zeta2, z3, u0, u1, t, ref.path, eta, p)
    if p.bound_references:
        u1r, u2r = bound_base_reference(zeta2, u1r, u2r, p.speed_max, p.lateral_accel_max)
    ka1, ka2 = p.k_a
    ku1, ku2 = p.k_u1                                                  # K_u = diag(0, 0, K_u1)
    ea1, ea2 = th1 - ref.theta1, th2 - ref.theta2                      # q_a1 - q_a1d
    uad1, uad2 = -ka1 * ea1, -ka2 * ea2                                # u_ad^1 (28)
    ut0, ut1, ut2, ut3 = u0 - u1r, u1 - u2r, dth1 - uad1, dth2 - uad2  # u~ = u^1 - u_d^1
    mu2, mu3 = mu[2], mu[3]
    u_r = (u1r, u2r, uad1 - ku1 * mu2, uad2 - ku2 * mu3)               # u_r (30)
    r = (ut0, ut1, ut2 + ku1 * mu2, ut3 + ku2 * mu3)                   # r (30)
    u_r_dot = (urd0, urd1, -ka1 * dth1 - ku1 * ut2, -ka2 * dth2 - ku2 * ut3)
    return (c, s, zeta2, z3, (u0, u1, dth1, dth2, dth3), e, (ea1, ea2), a11, a12,
            eta_dot, (ut0, ut1, ut2, ut3), u_r, r, u_r_dot)


def _chained_loop(th, zeta2, z3, u0, u1, t, path, eta, p):
    """
    Return the chained form's base loop (28), (39): e, A1, eta_dot, u_r^1 and its rate.

    For any smooth reference: e2_dot = zeta3 u1 - zeta_d3 u_d1, and the rate
    of u_2r carries u_d1_dot, u_d1_ddot and u_d2_dot (zero on a circle about
    its centre, which leaves the paper's expressions).
    """
    zeta_d, (ud1, ud2), ud1_dot = path.chained(t)
    ud2_dot = path.chained_rates(t)[1]
    ud1_ddot = path.yaw_jerk(t)
    k2, k3 = p.k2, p.k3
    e1, e2, e3, s3, a11, eta_dot, u1r, u2r = base_terms(               # (28), (39)
        th, zeta2, z3, zeta_d[0], zeta_d[1], zeta_d[2], ud1, ud2, eta, p.k0, p.k1, k2, k3,
        ud1_dot)
    e2_dot = z3 * u0 - zeta_d[2] * ud1                                 # zeta_dot of (8)
    e3_dot = u1 - ud2
    s3_dot = e3_dot + k2 * ud1 * e2_dot + k2 * e2 * ud1_dot
    u2r_dot = ((-e2_dot * ud1 - k3 * s3_dot - k2 * ud1 * ud1 * e3_dot)
               + (ud2_dot - e2 * ud1_dot - k2 * e2_dot * ud1_dot - k2 * e2 * ud1_ddot
                  - 2.0 * k2 * ud1 * ud1_dot * e3))
    return (e1, e2, e3), a11, s3, eta_dot, u1r, u2r, eta_dot + ud1_dot, u2r_dot


def _pose_tracker_loop(x, y, th, zeta2, z3, u0, u1, t, path, pose_d, eta, p):
    """
    Return the pose tracker's base loop (chained.pose_tracker_terms) in _chained_loop's form.

    The tracker needs no chained form, so its zeta is taken about the moving
    desired point p_d(t): zeta2 and zeta3 are then the position error in the
    robot's frame, and u_2 = v - zeta2 u_1 stays close to the forward speed
    however far the path runs from any fixed point (about a fixed origin
    zeta2 grows with the distance and the sigma loop's yaw gain with its
    square). zeta_d = (theta_d, 0, 0), so e = (theta - theta_d, zeta2,
    zeta3), and zeta2 moves at zeta3 u_1 + v_d sin(theta_d - theta). eta is
    not used and decays at k0.
    """
    vel_d = path.velocity(t)
    e = (wrap_angle(th - pose_d[2]), zeta2, z3)
    zeta2_dot = z3 * u0 + vel_d[0] * math.sin(pose_d[2] - th)
    a11, a12, u1r, u2r, urd0, urd1 = pose_tracker_terms(
        x, y, th, zeta2, zeta2_dot, u0, u1, pose_d, vel_d, path.acceleration(t),
        p.k_x, p.k_y, p.k_theta)
    return e, a11, a12, -p.k0 * eta, u1r, u2r, urd0, urd1


def estimated_constraint(q, c, s, zeta2, w, l_prev, jcal_prev, h, g, surface):
    """
    Return the estimated constraint: J_zeta, the normal, J2 (20), L (16), Jcal (19).

    The estimated surface is Phi = z + S(chi) W_hat + C (surface_models;
    W_hat = w, a tuple). A diagonal model (paraboloid, plane) has
    S_Phi = diag(s_x, s_y) at the tip (the paper's paraboloid: s = 2 chi) and
    grad = [w1 s_x, w2 s_y, 1]; a polynomial has the two rows (a, b) of a
    full S_Phi and grad = [a . w, b . w, 1]. The unit normal is
    n = grad / |grad| and J2 = n J_zeta (the paper's J2 + dJ2_hat). L = [I4; l]
    with l = -J2_1 / J2_a2 makes J2 L = 0: the columns of L span the
    motions along the estimated surface. Jcal = [0 0 0 0 jcal], jcal =
    -1 / J2_a2; |J2_a2| is floored at 1e-3 (Assumption 2.2). The rates of l
    and jcal are differences over h against the previous step's l_prev and
    jcal_prev, zero on the first step or when h is 0. c, s, zeta2: from
    chained_errors; g: the Geometry; surface: the model. Return (s_phi, jz,
    grad_norm, n, j2, l, jcal, l_dot, jcal_dot) with s_phi = (s_x, s_y) or
    the rows (a, b), and jz = (row0, row1, j23, j24) of J_zeta (row 2 is
    [0 0 0 j23 j24]).
    """
    x, y, th, th1, th2, th3 = q
    ca, sa = math.cos(th + th1), math.sin(th + th1)
    c2, s2 = math.cos(th2), math.sin(th2)
    (cx, cy, _), jz0, jz1, jz23, jz24 = kin._tip_fast(                # chi, J_zeta
        x, y, c, s, zeta2, ca, sa, c2, s2, th3, g)
    jz00, jz01, jz02, jz03, jz04 = jz0
    jz10, jz11, jz12, jz13, jz14 = jz1
    if surface.diagonal:
        s_phi = sx, sy = surface.basis(cx, cy)                         # S_Phi (16)
        gx, gy = w[0] * sx, w[1] * sy                                  # grad = [gx, gy, 1]
    else:
        s_phi = ra, rb = surface.rows(cx, cy)
        gx = sum(a * wk for a, wk in zip(ra, w))
        gy = sum(b * wk for b, wk in zip(rb, w))
    grad_norm = math.sqrt(gx * gx + gy * gy + 1.0)
    n0, n1, n2 = gx / grad_norm, gy / grad_norm, 1.0 / grad_norm       # rho_hat (S W + C v)
    j2_0 = n0 * jz00 + n1 * jz10                                       # J2 + dJ2 = n J_zeta
    j2_1 = n0 * jz01 + n1 * jz11
    j2_2 = n0 * jz02 + n1 * jz12
    j2_3 = n0 * jz03 + n1 * jz13 + n2 * jz23
    j2_4 = j2a2 = n0 * jz04 + n1 * jz14 + n2 * jz24
    if abs(j2a2) < 1e-3:                                               # Assumption 2.2
        j2a2 = math.copysign(1e-3, j2a2 if j2a2 != 0.0 else -1.0)
    l0, l1, l2, l3 = -j2_0 / j2a2, -j2_1 / j2a2, -j2_2 / j2a2, -j2_3 / j2a2   # l of (16)
    jcal = -1.0 / j2a2                                                 # (19)
    if l_prev is None or not h > 0.0:
        l_dot, jcal_dot = (0.0, 0.0, 0.0, 0.0), 0.0
    else:
        l_dot = ((l0 - l_prev[0]) / h, (l1 - l_prev[1]) / h, (l2 - l_prev[2]) / h,
                 (l3 - l_prev[3]) / h)
        jcal_dot = (jcal - jcal_prev) / h
    return (s_phi, (jz0, jz1, jz23, jz24), grad_norm, (n0, n1, n2),
            (j2_0, j2_1, j2_2, j2_3, j2_4), (l0, l1, l2, l3), jcal, l_dot, jcal_dot)


def tool_inertia(f, jz, u, tool_mass):
    """
    Return the contact force with the tool's centripetal inertia put back: F + m (w x v_tip).

    The sensor between arm and tool reads F - m a_tool (the weight is taken
    out by the measurement); on a turning base the tool's acceleration is
    mostly w x v_tip, w = u_1 the yaw rate and v_tip = J_zeta u the tip's
    velocity (rows 0 and 1 of jz). At 2 m/s on the 2 m circle this is
    0.1 N across the surface, 0.6 degrees of the force's direction: more
    than a 2 degree plane's slope can spare.
    """
    fx, fy, fz = f
    (j00, j01, j02, j03, j04), (j10, j11, j12, j13, j14) = jz[0], jz[1]
    u0, u1, u2, u3, u4 = u
    vx = j00 * u0 + j01 * u1 + j02 * u2 + j03 * u3 + j04 * u4
    vy = j10 * u0 + j11 * u1 + j12 * u2 + j13 * u3 + j14 * u4
    return fx - tool_mass * u0 * vy, fy + tool_mass * u0 * vx, fz


def force_terms(f, n, j2, vartheta, lam_d, p):
    """
    Return lambda_h, e_lambda, the force vector error (27) and the filter rate (29).

    f: the measured contact force (3); n: the estimated normal; vartheta (5).
    Return (lam, e_lam, in_contact, e_f, vartheta_dot): lam = |F|, e_lam =
    lam - lambda_d, in_contact when lam > contact_threshold, e_f = n lam - F,
    and the rates of the three arm entries of vartheta, K_vartheta =
    diag(0, 0, kv, kv, kv): vartheta_dot = -K_vartheta (vartheta + J2^T e_lam).
    """
    fx, fy, fz = f
    n0, n1, n2 = n
    lam = math.sqrt(fx * fx + fy * fy + fz * fz)
    e_lam = lam - lam_d
    kv = p.k_vartheta
    vt2, vt3, vt4 = vartheta[2], vartheta[3], vartheta[4]
    vd = (-kv * vt2 - kv * j2[2] * e_lam,                              # (29)
          -kv * vt3 - kv * j2[3] * e_lam,
          -kv * vt4 - kv * j2[4] * e_lam)
    return (lam, e_lam, lam > p.contact_threshold,
            (n0 * lam - fx, n1 * lam - fy, n2 * lam - fz), vd)          # (27), P4


def hybrid_signals(r, u_r, u_r_dot, l_row, l_dot, vartheta, vartheta_dot):
    """
    Return the hybrid signals sigma (31), v (32) and the last entry of v_dot (35).

    sigma = L r + vartheta and v = L u_r - vartheta, with L = [I4; l_row];
    v_dot = L_dot u_r + L u_r_dot - vartheta_dot, of which only the last
    entry needs L. Return (sigma, v, v_dot4, |sigma|).
    """
    r0, r1, r2, r3 = r
    ur0, ur1, ur2, ur3 = u_r
    urd0, urd1, urd2, urd3 = u_r_dot
    l0, l1, l2, l3 = l_row
    ld0, ld1, ld2, ld3 = l_dot
    vt0, vt1, vt2, vt3, vt4 = vartheta
    sigma = (r0 + vt0, r1 + vt1, r2 + vt2, r3 + vt3,                   # (31)
             l0 * r0 + l1 * r1 + l2 * r2 + l3 * r3 + vt4)
    v = (ur0 - vt0, ur1 - vt1, ur2 - vt2, ur3 - vt3,                   # (32)
         l0 * ur0 + l1 * ur1 + l2 * ur2 + l3 * ur3 - vt4)
    v_dot4 = (ld0 * ur0 + ld1 * ur1 + ld2 * ur2 + ld3 * ur3            # (35)
              + (l0 * urd0 + l1 * urd1 + l2 * urd2 + l3 * urd3)) - vartheta_dot[2]
    sg0, sg1, sg2, sg3, sg4 = sigma
    return sigma, v, v_dot4, math.sqrt(sg0 * sg0 + sg1 * sg1 + sg2 * sg2 + sg3 * sg3
                                       + sg4 * sg4)


def differenced_norm(q_dot, q_dot_prev, h):
    """Return |q_dot - q_dot_prev| / h, the paper variant's |q_ddot| (0 on the first call)."""
    if q_dot_prev is None or h <= 0.0:
        return 0.0
    return math.sqrt(sum(((a - b) / h) ** 2 for a, b in zip(q_dot, q_dot_prev)))


def robust_term(q_dot, q_dot_prev, h, u, z3, jcal, jcal_dot, u_r_dot, vartheta_dot, v_dot4,
                v, c_hat, sig_norm, t, p):
    """
    Return the robust adaptive term of (38) with its regressor bounds, and c_hat_dot (43).

    The bounds: Y1 = |v_dot| + (b1 |Jcal_dot| + b2 |Jcal|) |q_dot| (+ b1 |Jcal|
    |q_ddot| unless drop_measured_acceleration, |q_ddot| differenced against
    the previous step's q_dot_prev over h: a measured acceleration closes an
    algebraic loop, P8), Y2 = |v| + b1 |Jcal| |q_dot|, Y3 = |zeta_dot| Y2,
    Y4 = Y5 = 1, with (b1, b2) = b_delta of Assumption 2.4. With b_i = beta_i
    Y_i, rho_i = 1/(1+t)^2 and the leakage h_i = 1/(1+t)^2 (plus decay_floor
    and leak_floor with adaptive_projection): weight = sum_i c_hat_i b_i^2 /
    (b_i |sigma| + rho_i), the term being -weight sigma (P8), and
    c_hat_i_dot = -h_i c_hat_i + gamma_i b_i^2 |sigma|^2 / (b_i |sigma| + rho_i).
    Return (weight, c_hat_dot, leak).
    """
    dx, dy, dth, dth1, dth2, dth3 = q_dot
    q_dot_norm = math.sqrt(dx * dx + dy * dy + dth * dth + dth1 * dth1 + dth2 * dth2
                           + dth3 * dth3)
    jcal_norm = abs(jcal)
    b1, b2 = p.b_delta
    urd0, urd1, urd2, urd3 = u_r_dot
    vhd_norm = math.sqrt(urd0 * urd0 + urd1 * urd1 + (urd2 - vartheta_dot[0]) ** 2
                         + (urd3 - vartheta_dot[1]) ** 2 + v_dot4 * v_dot4)
    y1 = vhd_norm + (b1 * abs(jcal_dot) + b2 * jcal_norm) * q_dot_norm
    if not p.drop_measured_acceleration:
        y1 += b1 * jcal_norm * differenced_norm(q_dot, q_dot_prev, h)
    vh0, vh1, vh2, vh3, vh4 = v
    v_norm = math.sqrt(vh0 * vh0 + vh1 * vh1 + vh2 * vh2 + vh3 * vh3 + vh4 * vh4)
    u0, u1, u2, u3, u4 = u
    zd1 = z3 * u0                                                      # zeta_dot of (8)
    zeta_dot_norm = math.sqrt(u0 * u0 + zd1 * zd1 + u1 * u1 + u2 * u2 + u3 * u3 + u4 * u4)
    y2 = v_norm + b1 * jcal_norm * q_dot_norm
    decay = 1.0 / (1.0 + t) ** 2
    rho = decay + (p.decay_floor if p.adaptive_projection else 0.0)
    leak = decay + (p.leak_floor if p.adaptive_projection else 0.0)
    # b_i = beta_i Y_i and the denominators, the sum over i written out
    c0, c1, c2, c3, c4 = c_hat
    beta0, beta1, beta2, beta3, beta4 = p.beta
    gamma0, gamma1, gamma2, gamma3, gamma4 = p.gamma
    by0, by1, by2, by3, by4 = beta0 * y1, beta1 * y2, beta2 * (zeta_dot_norm * y2), beta3, beta4
    d0, d1, d2 = by0 * sig_norm + rho, by1 * sig_norm + rho, by2 * sig_norm + rho
    d3, d4 = by3 * sig_norm + rho, by4 * sig_norm + rho
    weight = (0.0 + c0 * by0 * by0 / d0 + c1 * by1 * by1 / d1 + c2 * by2 * by2 / d2  # (38)
              + c3 * by3 * by3 / d3 + c4 * by4 * by4 / d4)
    c_hat_dot = (-leak * c0 + gamma0 * by0 * by0 * sig_norm * sig_norm / d0,          # (43)
                 -leak * c1 + gamma1 * by1 * by1 * sig_norm * sig_norm / d1,
                 -leak * c2 + gamma2 * by2 * by2 * sig_norm * sig_norm / d2,
                 -leak * c3 + gamma3 * by3 * by3 * sig_norm * sig_norm / d3,
                 -leak * c4 + gamma4 * by4 * by4 * sig_norm * sig_norm / d4)
    return weight, c_hat_dot, leak


def surface_compensation(s_phi_norm, jz, n, e_f, sigma, sig_norm, e_lam, omega_hat, p):
    """
    Return the rate of omega_hat (42) and the surface-error compensation tau_h (40).

    omega_hat_dot = |sigma| |J_zeta| |S_Phi|^2 / 2 with the Frobenius norm of
    J_zeta and |S_Phi| = s_phi_norm (s_phi_norm below; 2 max(|chi_x|,
    |chi_y|) on the paraboloid). tau_h is zero unless
    use_tau_h; then tau_h_i = gain sat(sigma_i / sat_width) + (K_lambda + 1)
    dJ2_i e_lam (Remark 4.2), gain = |J_zeta| (|S_Phi|^2 omega_hat + 1
    + |e_f|^2) / 2, dJ2 the estimated normal's J2 less the nominal plane's
    (n = e_z). Return (omega_hat_dot, tau_h).
    """
    jz0, jz1, jz23, jz24 = jz
    jz00, jz01, jz02, jz03, jz04 = jz0
    jz10, jz11, jz12, jz13, jz14 = jz1
    j_zeta_norm = math.sqrt(                                           # Frobenius bound
        jz00 * jz00 + jz01 * jz01 + jz02 * jz02 + jz03 * jz03 + jz04 * jz04
        + jz10 * jz10 + jz11 * jz11 + jz12 * jz12 + jz13 * jz13 + jz14 * jz14
        + jz23 * jz23 + jz24 * jz24)
    omega_hat_dot = 0.5 * sig_norm * j_zeta_norm * s_phi_norm ** 2     # (42)
    if not p.use_tau_h:
        return omega_hat_dot, (0.0, 0.0, 0.0, 0.0, 0.0)
    ef0, ef1, ef2 = e_f
    n0, n1, n2 = n
    w = p.sat_width
    gain = 0.5 * j_zeta_norm * (s_phi_norm ** 2 * omega_hat + 1.0
                                + (ef0 * ef0 + ef1 * ef1 + ef2 * ef2))
    nz = n2 - 1.0                                                      # dJ2^: vs nominal plane
    d_j2 = (n0 * jz00 + n1 * jz10, n0 * jz01 + n1 * jz11, n0 * jz02 + n1 * jz12,
            n0 * jz03 + n1 * jz13 + nz * jz23, n0 * jz04 + n1 * jz14 + nz * jz24)
    kl1 = p.k_lambda + 1.0
    return omega_hat_dot, [gain * clip(sg / w, -1.0, 1.0) + kl1 * dj * e_lam    # (40)
                           for sg, dj in zip(sigma, d_j2)]


def s_phi_norm(s_phi, diagonal):
    """Return ||S_Phi||: max(|s_x|, |s_y|) of a diagonal one, else its largest singular value."""
    if diagonal:
        sx, sy = s_phi
        return abs(sx) if abs(sx) > abs(sy) else abs(sy)
    return spectral_norm(s_phi)


def surface_rate_41_general(rows, jz, grad_norm, lam, sigma):
    """Return (41) for a full S_Phi: lambda_h / |grad| (a_k J0 sigma + b_k J1 sigma)."""
    (jz00, jz01, jz02, jz03, jz04), (jz10, jz11, jz12, jz13, jz14) = jz[0], jz[1]
    sg0, sg1, sg2, sg3, sg4 = sigma
    k_w = lam / grad_norm
    j0 = jz00 * sg0 + jz01 * sg1 + jz02 * sg2 + jz03 * sg3 + jz04 * sg4
    j1 = jz10 * sg0 + jz11 * sg1 + jz12 * sg2 + jz13 * sg3 + jz14 * sg4
    return tuple(k_w * (a * j0 + b * j1) for a, b in zip(*rows))


def surface_rate_41(sx, sy, jz, grad_norm, lam, sigma):
    """Return the rate of W_hat by (41): lambda_h / |grad| S_Phi^T J_zeta sigma."""
    sg0, sg1, sg2, sg3, sg4 = sigma
    (jz00, jz01, jz02, jz03, jz04), (jz10, jz11, jz12, jz13, jz14) = jz[0], jz[1]
    k_w = lam / grad_norm
    return (k_w * (sx * (jz00 * sg0 + jz01 * sg1 + jz02 * sg2 + jz03 * sg3
                         + jz04 * sg4)),
            k_w * (sy * (jz10 * sg0 + jz11 * sg1 + jz12 * sg2 + jz13 * sg3
                         + jz14 * sg4)))


def surface_rate_from_force(sx, sy, grad_norm, n, lam, e_f, in_contact, gain, isotropic):
    """
    Return a damped Gauss-Newton rate on 0.5 |n_hat(W_hat) lambda - F|^2 in contact.

    The rate is -gain (J^T J + eps I)^-1 J^T e_f with J = d e_f / d W_hat, so
    both entries of W_hat converge at about gain whatever chi_x and chi_y;
    eps (1 % of the mean eigenvalue) keeps it bounded where a column of J
    vanishes (s_x or s_y near 0: the tip above the paraboloid's axis). The
    2x2 system is solved in closed form. isotropic: one alpha, W_hat = [a, a].
    """
    if not in_contact:
        return 0.0, 0.0
    n0, n1, n2 = n
    ef0, ef1, ef2 = e_f
    # d n_hat / d W_hat = (I - n n^T) S_Phi / |grad|, S_Phi columns s_x e_x, s_y e_y
    j00 = lam * ((1.0 - n0 * n0) * sx) / grad_norm                     # d e_f / d W_hat
    j10 = lam * ((0.0 - n1 * n0) * sx) / grad_norm
    j20 = lam * ((0.0 - n2 * n0) * sx) / grad_norm
    j01 = lam * ((0.0 - n0 * n1) * sy) / grad_norm
    j11 = lam * ((1.0 - n1 * n1) * sy) / grad_norm
    j21 = lam * ((0.0 - n2 * n1) * sy) / grad_norm
    if isotropic:
        # One alpha: W_hat = [a, a], d e_f / d a is the sum of the two columns.
        k0, k1, k2 = j00 + j01, j10 + j11, j20 + j21
        col2 = k0 * k0 + k1 * k1 + k2 * k2
        rate = -gain * (k0 * ef0 + k1 * ef1 + k2 * ef2) / (col2 + 1e-12)
        return rate, rate
    a = j00 * j00 + j10 * j10 + j20 * j20                              # J^T J = [[a, b], [b, d]]
    b = j00 * j01 + j10 * j11 + j20 * j21
    d = j01 * j01 + j11 * j11 + j21 * j21
    eps = 0.005 * (a + d) + 1e-12
    a += eps
    d += eps
    r0 = j00 * ef0 + j10 * ef1 + j20 * ef2                             # J^T e_f
    r1 = j01 * ef0 + j11 * ef1 + j21 * ef2
    det = a * d - b * b
    return -gain * ((d * r0 - b * r1) / det), -gain * ((a * r1 - b * r0) / det)


def control_efforts(sigma, weight, a11, s3, j2, u, e_lam, force_integral, in_contact,
                    out_of_contact, h, tau_h, zeta2, lam_d, g, p):
    """
    Return the control (38) in u's coordinates, with the contact-loss mode, as B2^-1 f.

    f = -weight sigma - K_sigma sigma - [A1; 0] + J2^T c_n - tau_h with the
    normal channel c_n = -lambda_d + K_lambda e_lam (+ k_force_integral
    times the force integral, if force_integral). In the contact-loss mode
    (contact_loss_mode, out of contact for longer than contact_loss_delay)
    c_n = -lambda_d - approach_gain (J2 u + approach_speed): it pushes with
    lambda_d alone and brakes the tip's speed along the estimated normal to
    -approach_speed. f1 is the platform's forward force F and f0 = M +
    zeta2 F with M its yaw moment; B2^-1 turns them into the wheel torques
    with F = (tau_l + tau_r) / r and M = l (tau_r - tau_l) / r. Return
    (tau, out_of_contact, approaching): tau unsaturated (5), the time out of
    contact advanced by h, and whether the contact-loss mode is on.
    """
    sg0, sg1, sg2, sg3, sg4 = sigma
    j2_0, j2_1, j2_2, j2_3, j2_4 = j2
    out_of_contact = 0.0 if in_contact else out_of_contact + h
    approaching = p.contact_loss_mode and out_of_contact > p.contact_loss_delay
    if approaching:
        u0, u1, u2, u3, u4 = u
        v_n = j2_0 * u0 + j2_1 * u1 + j2_2 * u2 + j2_3 * u3 + j2_4 * u4
        normal_cmd = -lam_d - p.approach_gain * (v_n + p.approach_speed)
    else:
        normal_cmd = -lam_d + p.k_lambda * e_lam
        if p.force_integral:
            normal_cmd += p.k_force_integral * force_integral
    ks0, ks1, ks2, ks3, ks4 = p.k_sigma
    th0, th1, th2, th3, th4 = tau_h
    f0 = -weight * sg0 - ks0 * sg0 - a11 + j2_0 * normal_cmd - th0    # A1 = (a11, s3) (39)
    f1 = -weight * sg1 - ks1 * sg1 - s3 + j2_1 * normal_cmd - th1
    kb = g.r / (2.0 * g.l)                                             # B2^-1: 2x2 base block
    cap = p.arm_weight_max                                             # change 24; 0: none
    wa = weight if cap <= 0.0 or weight <= cap else cap
    return ((-kb * f0 + kb * (zeta2 + g.l) * f1, kb * f0 - kb * (zeta2 - g.l) * f1,
             -wa * sg2 - ks2 * sg2 + j2_2 * normal_cmd - th2,
             -wa * sg3 - ks3 * sg3 + j2_3 * normal_cmd - th3,
             -wa * sg4 - ks4 * sg4 + j2_4 * normal_cmd - th4),
            out_of_contact, approaching)


def saturate(tau, limits):
    """
    Clip the efforts to limits; the two wheels are scaled together to keep their ratio.

    Return (tau, wheel_saturated, arm_saturated).
    """
    t0, t1, t2, t3, t4 = tau
    lim0, lim1, lim2, lim3, lim4 = limits
    wheel_l, wheel_r = abs(t0) / lim0, abs(t1) / lim1
    wheel = wheel_l if wheel_l > wheel_r else wheel_r
    wheel_sat = wheel > 1.0
    if wheel_sat:
        # The division can leave the larger wheel an ulp above its limit.
        t0 = clip(t0 / wheel, -lim0, lim0)
        t1 = clip(t1 / wheel, -lim1, lim1)
    arm_sat = False
    if abs(t2) > lim2:
        t2, arm_sat = math.copysign(lim2, t2), True
    if abs(t3) > lim3:
        t3, arm_sat = math.copysign(lim3, t3), True
    if abs(t4) > lim4:
        t4, arm_sat = math.copysign(lim4, t4), True
    return (t0, t1, t2, t3, t4), wheel_sat, arm_sat


def integrate_filters(h, eta, eta_dot, mu, u_t, vartheta, vartheta_dot, force_integral,
                      e_lam, in_contact, approaching, arm_sat, tau3_unsat, p):
    """
    Advance eta (28), mu (30), vartheta (29) and the force integral by explicit Euler.

    With bound_references eta is clipped to +-eta_max. Anti-windup (with
    saturate_efforts): mu holds while the arm saturates (arm_sat), the force
    integral while tau_3 before saturation (tau3_unsat) is beyond its limit.
    The force integral grows only in contact, and only if force_integral;
    vartheta holds in the contact-loss mode (approaching). Return (eta,
    mu (4), vartheta (5), force_integral).
    """
    aw = p.saturate_efforts                                           # anti-windup switch
    eta = eta + h * eta_dot
    if p.bound_references:
        eta = clip(eta, -p.eta_max, p.eta_max)
    if not (aw and arm_sat):
        mu0, mu1, mu2, mu3 = mu
        mu = (mu0 + h * u_t[0], mu1 + h * u_t[1], mu2 + h * u_t[2], mu3 + h * u_t[3])
    if not approaching:                                               # (29) holds re-approaching
        vt0, vt1, vt2, vt3, vt4 = vartheta
        vartheta = (vt0, vt1, vt2 + h * vartheta_dot[0], vt3 + h * vartheta_dot[1],
                    vt4 + h * vartheta_dot[2])
    if p.force_integral and in_contact and not (aw and abs(tau3_unsat) > p.effort_limits[4]):
        force_integral += h * e_lam
    return eta, mu, vartheta, force_integral


def integrate_estimates(h, c_hat, c_hat_dot, leak, w1, w2, w_hat_dot, omega_hat,
                        omega_hat_dot, saturated, w_bounds, p):
    """
    Advance c_hat (43), W_hat and omega_hat (42) by explicit Euler, with projection.

    Anti-windup (with saturate_efforts): while an effort saturates, c_hat
    may decay by its leakage but not grow. With adaptive_projection c_hat
    is clipped to [c_hat_min, c_hat_max], W_hat to w_bounds (the surface
    model's interval from surface_bounds) and
    omega_hat to at most omega_hat_max. Return (c_hat (5), w1, w2, omega_hat).
    """
    c0, c1, c2, c3, c4 = c_hat
    cd0, cd1, cd2, cd3, cd4 = c_hat_dot
    if p.saturate_efforts and saturated:                              # decay, never grow
        cd0 = -leak * c0 if -leak * c0 < cd0 else cd0
        cd1 = -leak * c1 if -leak * c1 < cd1 else cd1
        cd2 = -leak * c2 if -leak * c2 < cd2 else cd2
        cd3 = -leak * c3 if -leak * c3 < cd3 else cd3
        cd4 = -leak * c4 if -leak * c4 < cd4 else cd4
    c0, c1, c2, c3, c4 = c0 + h * cd0, c1 + h * cd1, c2 + h * cd2, c3 + h * cd3, c4 + h * cd4
    project = p.adaptive_projection
    if project:                                                       # clip, written out
        lo, hi = p.c_hat_min, p.c_hat_max
        c0 = lo if c0 < lo else hi if c0 > hi else c0
        c1 = lo if c1 < lo else hi if c1 > hi else c1
        c2 = lo if c2 < lo else hi if c2 > hi else c2
        c3 = lo if c3 < lo else hi if c3 > hi else c3
        c4 = lo if c4 < lo else hi if c4 > hi else c4
    w1 += h * w_hat_dot[0]
    w2 += h * w_hat_dot[1]
    omega_hat = omega_hat + h * omega_hat_dot
    if project:
        lo, hi = w_bounds
        w1 = lo if w1 < lo else hi if w1 > hi else w1
        w2 = lo if w2 < lo else hi if w2 > hi else w2
        if omega_hat > p.omega_hat_max:
            omega_hat = p.omega_hat_max
    return (c0, c1, c2, c3, c4), w1, w2, omega_hat


def integrate_surface_general(h, w, w_dot, bounds, project):
    """Advance a polynomial surface's W_hat (m entries) by explicit Euler, projected to bounds."""
    lo, hi = bounds
    out = tuple(wk + h * dk for wk, dk in zip(w, w_dot))
    return tuple(clip(wk, lo, hi) for wk in out) if project else out
