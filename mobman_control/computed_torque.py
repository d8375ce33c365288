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
The computed-torque baseline: the law's loops with the exact model in place of adaptation.

A reference point for the adaptive law (docs/baselines.md): what exact
knowledge of the plant gives. It keeps the law's chained-form kinematic
loop, its hybrid signal sigma with K_sigma feedback, and its force PI along
the normal, all through mobman_control.law_terms; in place of the robust
adaptive term of (38) it puts the robot's inverse dynamics, computed by
Pinocchio from the robot's URDF, and in place of the surface estimate the
true surface. There is no disturbance estimate. With sigma = u - v, the
reduced dynamics M u_dot + n(q, u) = B2 tau + J2^T lambda and

    B2 tau = M v_dot + n(q, u) - K_sigma sigma - [A1; 0] + J2^T c_n,

the loop is M sigma_dot + K_sigma sigma = -[A1; 0] + J2^T (lambda + c_n):
the law's own error equation with the model term exact (no inertia is
estimated, none is left over).

The model: the URDF's base_link on a planar joint (x, y and the yaw psi =
theta + pi/2; the base neither pitches nor rolls), its wheels, casters and
arm as the file gives them. The nonholonomic constraints are imposed by the
map S(q) from u = [u1, u2, theta1_dot, theta2_dot, theta3_dot] to the
model's velocity (wheels rolling without slip); the reduced inverse dynamics
is S^T rnea(q, S u, S a + S_dot u). Pinocchio is imported only when this
module's law is built.
"""

import math

import numpy as np

from .law import implausible, start_of_step, Telemetry
from .law_state import LawState
from .law_terms import (chained_errors, clip, control_efforts, estimated_constraint,
                        force_terms, hybrid_signals, integrate_filters, low_pass,
                        pose_tracking, saturate, tool_inertia)
from .measurement import MeasurementError
from .params import ConfigError, JOINTS
from .reference import unplanned


def _pinocchio():
    try:
        import pinocchio
    except ImportError:
        raise ConfigError('law: computed_torque needs Pinocchio (pip install pin, the '
                          'version of requirements.txt)') from None
    return pinocchio


class ReducedModel:
    """
    The robot's rigid-body model (Pinocchio) in the law's coordinates u.

    ``urdf``: the URDF as XML text. ``geometry``: the law's Geometry (r and l
    for the rolling constraint). The joint names are the schema's JOINTS.
    """

    def __init__(self, urdf, geometry):
        """Build the model on a planar base; raise ConfigError for a URDF it cannot use."""
        pin = _pinocchio()
        self._pin = pin
        root = pin.JointModelComposite()
        for joint in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()):
            root.addJoint(joint)
        try:
            self.model = pin.buildModelFromXML(urdf, root)
        except (RuntimeError, ValueError) as exc:
            raise ConfigError(f'model_urdf: not a URDF Pinocchio can read: {exc}') from None
        missing = [n for n in JOINTS if not self.model.existJointName(n)]
        if missing:
            raise ConfigError(f'model_urdf: the URDF has no joint(s) {", ".join(missing)}')
        self.data = self.model.createData()
        self.geometry = geometry
        joints = [self.model.joints[self.model.getJointId(n)] for n in JOINTS]
        # (index in q, size in q, index in v) of the wheels and the arm joints
        self._slots = [(j.idx_q, j.nq, j.idx_v) for j in joints]
        self._q = pin.neutral(self.model)

    @property
    def nv(self):
        """Return the size of the model's velocity (3 base + the joints)."""
        return self.model.nv

    def configuration(self, q):
        """Return the model's configuration for q = [x, y, theta, theta1, theta2, theta3]."""
        x, y, th, th1, th2, th3 = (float(v) for v in q)
        out = self._q.copy()
        out[0], out[1], out[2] = x, y, th + 0.5 * math.pi       # psi: base x forward
        for (iq, nq, _), value in zip(self._slots, (0.0, 0.0, th1, th2, th3)):
            if nq == 2:                                         # continuous: cos, sin
                out[iq], out[iq + 1] = math.cos(value), math.sin(value)
            else:
                out[iq] = value
        return out

    def velocity_map(self, q, origin=(0.0, 0.0)):
        """
        Return S(q) (nv x 5): the model's velocity S u for the reduced velocity u.

        The platform moves along f = (-sin theta, cos theta) at v = u2 + zeta2 u1
        and turns at w = u1; each wheel rolls at (v -/+ l w) / r. zeta2 is taken
        about origin, the point the law's chained form is written about.
        """
        g = self.geometry
        x, y, th = float(q[0]) - origin[0], float(q[1]) - origin[1], float(q[2])
        c, s = math.cos(th), math.sin(th)
        zeta2 = x * c + y * s
        out = np.zeros((self.nv, 5))
        out[0, 0], out[0, 1] = -s * zeta2, -s
        out[1, 0], out[1, 1] = c * zeta2, c
        out[2, 0] = 1.0
        (_, _, vl), (_, _, vr), *arm = self._slots
        out[vl, 0], out[vl, 1] = (zeta2 - g.l) / g.r, 1.0 / g.r
        out[vr, 0], out[vr, 1] = (zeta2 + g.l) / g.r, 1.0 / g.r
        for k, (_, _, iv) in enumerate(arm):
            out[iv, 2 + k] = 1.0
        return out

    def velocity_map_rate(self, q, u, origin=(0.0, 0.0)):
        """Return S_dot(q, u) u (nv): the model's acceleration when u_dot = 0."""
        g = self.geometry
        x, y, th = float(q[0]) - origin[0], float(q[1]) - origin[1], float(q[2])
        c, s = math.cos(th), math.sin(th)
        zeta2, z3 = x * c + y * s, -x * s + y * c
        u0, u1 = float(u[0]), float(u[1])
        out = np.zeros(self.nv)                                 # zeta2_dot = zeta3 u1
        out[0] = -u0 * u0 * (z3 * s + zeta2 * c) - c * u0 * u1
        out[1] = u0 * u0 * (z3 * c - zeta2 * s) - s * u0 * u1
        (_, _, vl), (_, _, vr) = self._slots[0], self._slots[1]
        out[vl] = out[vr] = z3 * u0 * u0 / g.r
        return out

    def inverse_dynamics(self, q, u, a, origin=(0.0, 0.0)):
        """Return S^T rnea(q, S u, S a + S_dot u) (5): M a + n(q, u) in u's coordinates."""
        s_map = self.velocity_map(q, origin)
        tau = self._pin.rnea(self.model, self.data, self.configuration(q), s_map @ np.asarray(u),
                             s_map @ np.asarray(a) + self.velocity_map_rate(q, u, origin))
        return s_map.T @ tau

    def mass_matrix(self, q, origin=(0.0, 0.0)):
        """Return the reduced inertia S^T M S (5x5) at q."""
        m = self._pin.crba(self.model, self.data, self.configuration(q))
        m = np.triu(m) + np.triu(m, 1).T
        s_map = self.velocity_map(q, origin)
        return s_map.T @ m @ s_map


def _read(meas):
    """Return t, q, q_dot, force of meas as floats; MeasurementError if implausible."""
    q = tuple(float(v) for v in meas.q)
    q_dot = [float(v) for v in meas.q_dot]
    f = tuple(float(v) for v in meas.force)
    why = implausible(meas.t, q, q_dot, f)
    if why is not None:
        raise MeasurementError('implausible measurement, refused: ' + why)
    return meas.t, q, q_dot, f


def _urdf_text(config, urdf):
    """Return the URDF text: urdf if given, else the file config.model_urdf."""
    if urdf is not None:
        return urdf
    if not config.model_urdf:
        raise ConfigError("model_urdf: the computed_torque law needs the robot's URDF; "
                          "'' is only for a program that hands it over itself")
    try:
        with open(config.model_urdf, encoding='utf-8') as f:
            return f.read()
    except OSError as exc:
        raise ConfigError(f'model_urdf: {config.model_urdf}: {exc.strerror or exc}') from None


class ComputedTorqueLaw:
    """
    The computed-torque baseline, with the interface of ForceMotionLaw.

    urdf: the robot's URDF (XML text; default: the file ``config.model_urdf``);
    surface: the true surface, alpha or the pair W = (w1, w2) of the
    reference's surface model (default: ``config.surface_initial``). The
    estimates of the adaptive law are constants here: c_hat = 0, W_hat = W,
    omega_hat = 0.
    """

    def __init__(self, config, geometry, reference, dt, urdf=None, surface=None):
        """Build the model from the URDF and set every integrator to its initial value."""
        self.geometry = geometry
        self.reference = reference
        self.dt = float(dt)
        self.model = ReducedModel(_urdf_text(config, urdf), geometry)
        w = config.surface_initial if surface is None else surface
        self.w = (float(w), float(w)) if np.ndim(w) == 0 else tuple(float(v) for v in w)
        if len(self.w) != 2:
            raise ConfigError(f'computed_torque: the surface is alpha or (w1, w2), got {w!r}')
        self.config = config
        self.reset()

    def set_config(self, config):
        """Take new gains at the next step; states are kept."""
        self.config = config

    def reset(self):
        """Set every integrator to its initial value; the estimates to their constants."""
        self.state = LawState.initial(self.config)
        self.state.arrays[9:14] = 0.0                          # c_hat
        self.state.arrays[14:16] = self.w                      # W_hat: the true surface
        self.telemetry = Telemetry()
        self.reference = unplanned(self.reference)

    @property
    def eta(self):
        """Return eta of (28)."""
        return self.state.eta

    @property
    def mu(self):
        """Return mu of (30) (4)."""
        return self.state.mu

    @property
    def vartheta(self):
        """Return vartheta of (29) (5)."""
        return self.state.vartheta

    @property
    def force_integral(self):
        """Return the integral of e_lambda (N s)."""
        return self.state.force_integral

    @property
    def c_hat(self):
        """Return the five gains of the robust term: zero, there is no such term."""
        return self.state.c_hat

    @property
    def w_hat(self):
        """Return W_hat (2): the true surface."""
        return self.state.w_hat

    @property
    def omega_hat(self):
        """Return omega_hat: zero."""
        return self.state.omega_hat

    @property
    def alpha_hat(self):
        """Return the surface the law is given as an alpha (the mean of W)."""
        return 0.5 * (self.w[0] + self.w[1])

    def step(self, meas):
        """Return the five efforts [tau_l, tau_r, tau_1, tau_2, tau_3] for meas."""
        p, g, ref, st = self.config, self.geometry, self.reference, self.state
        t, q, q_dot, f = _read(meas)
        ref = self.reference = start_of_step(ref, st, p, q, q_dot, t, g)  # changes 17, 22
        h = self.dt if st.t_prev is None else clip(t - st.t_prev, 0.0, 10.0 * self.dt)
        st.t_prev = t
        if p.force_filter_cutoff > 0.0:
            f = st.force_filtered = low_pass(st.force_filtered, f, p.force_filter_cutoff, h)
        mu, vt = st.mu.tolist(), st.vartheta.tolist()
        (c, s, zeta2, z3, u, e, e_arm, a11, s3, eta_dot, u_t, u_r, r,
         u_r_dot) = chained_errors(q, q_dot, t, ref, st.eta, mu, p)
        (_, jz, _, n, j2, l_row, jcal, l_dot, _) = estimated_constraint(
            q, c, s, zeta2, (self.w[0], self.w[1]), st.l_row_prev, st.jcal4_prev, h, g,
            ref.surface)
        st.l_row_prev, st.jcal4_prev = l_row, jcal
        if p.tool_inertia:                                  # as the adaptive law reads F
            f = tool_inertia(f, jz, u, g.tool_mass)
        lam, e_lam, in_contact, _, vt_dot = force_terms(f, n, j2, vt, ref.force, p)
        sigma, v, v_dot4, sig_norm = hybrid_signals(r, u_r, u_r_dot, l_row, l_dot, vt, vt_dot)
        v_dot = (u_r_dot[0], u_r_dot[1], u_r_dot[2] - vt_dot[0], u_r_dot[3] - vt_dot[1],
                 v_dot4)                                       # v = L u_r - vartheta (32)
        # zeta2 about the point chained_errors took it about (the pose tracker's: p_d(t))
        origin = ref.path.pose(t)[:2] if pose_tracking(ref, t, p) else ref.path.origin
        model = self.model.inverse_dynamics(q, u, v_dot, origin).tolist()
        tau_unsat, st.out_of_contact, approaching = control_efforts(
            sigma, 0.0, a11, s3, j2, u, e_lam, st.force_integral, in_contact,
            st.out_of_contact, h, [-m for m in model], zeta2, ref.force, g, p)
        tau, wheel_sat, arm_sat = (saturate(tau_unsat, p.effort_limits) if p.saturate_efforts
                                   else (tau_unsat, False, False))
        eta, mu, vt, force_integral = integrate_filters(
            h, st.eta, eta_dot, mu, u_t, vt, vt_dot, st.force_integral, e_lam, in_contact,
            approaching, arm_sat, tau_unsat[4], p)
        st.advance(eta, mu, vt, force_integral, (0.0,) * 5, self.w[0], self.w[1], 0.0)
        self._record(e, e_arm, tau_unsat, u, v, sigma, eta, lam, e_lam, sig_norm, in_contact,
                     approaching, wheel_sat or arm_sat)
        return np.array(tau)

    def _record(self, e, e_arm, tau_unsat, u, v, sigma, eta, lam, e_lam, sig_norm,
                in_contact, approaching, saturated):
        """Write the signals of the step into the telemetry."""
        tel = self.telemetry
        tel.e, tel.e_arm = np.array(e), np.array(e_arm)
        tel.w_hat, tel.c_hat = self.state.w_hat.copy(), self.state.c_hat.copy()
        tel.tau_unsat, tel.u, tel.u_ref, tel.sigma = (np.array(tau_unsat), np.array(u),
                                                      np.array(v), np.array(sigma))
        tel.eta, tel.force, tel.force_error, tel.omega_hat = eta, lam, e_lam, 0.0
        tel.sigma_norm, tel.in_contact = sig_norm, in_contact
        tel.approaching, tel.saturated = approaching, saturated
