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
its states explicitly in a LawState (law_state.py: eta, mu, vartheta, the
force integral, c_hat, W_hat, omega_hat and what it differences against the
previous step) and advances them by the measured control period in
``step``, which chains the equation groups of law_terms.py. No inertia
parameter is used anywhere.
"""

from dataclasses import dataclass
from operator import attrgetter
import struct

import numpy as np

from . import kinematics as kin
from .governor import govern
from .governor import Governed
from .law_state import LawState
from .law_terms import (chained_errors, clip, control_efforts, estimated_constraint,
                        force_terms, hybrid_signals, integrate_estimates, integrate_filters,
                        integrate_surface_general, low_pass, robust_term, s_phi_norm, saturate,
                        surface_compensation, surface_rate_41, surface_rate_41_general,
                        surface_rate_from_force, tool_inertia)
from .measurement import MeasurementError
from .params import Config
from .reference import entered
from .reference import governed
from .reference import Reference
from .reference import resumed
from .reference import start_limits
from .reference import unplanned
from .start_maneuver import grip_limits
from .start_maneuver import StartManeuver
from .start_maneuver import tip_push
from .start_maneuver import tolerant_margin
from .surface_models import rate_from_force_general
from .traction import traction_scale
from .traction import wheel_slip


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


# Writes the 32 telemetry floats into its buffer (as buf[:] = values, in half the time).
_pack_telemetry = struct.Struct('32d').pack_into


def start_of_step(ref, st, p, q, q_dot, t, g=None):
    """
    Return the reference of this step: entered from the robot's state at the first one.

    At the first step (st.t_prev None) with p.start_maneuver, the path is
    entered from the measured state (docs/theory.md, change 17); given the
    Geometry g, with p.start_stroke_check, the maneuver keeps the stroke
    that st's estimated surface predicts (start_maneuver.stroke_margin,
    change 22), on that surface scaled by 1/k, 1 and k (k =
    p.start_stroke_tolerance, start_maneuver.tolerant_margin) and with
    p.start_detour among detours too (change 28). With
    p.reference_governor the path is put on a clock that waits for the
    robot (change 20; its rate is set here at every later
    step from the base's distance to its reference). When the pose tracker
    of the start hands over to ref.tracker, zeta is taken about the path's
    origin from then on, and L of (16) with it: its rates restart (st's
    previous L and Jcal are dropped).
    """
    if st.t_prev is None:
        if p.start_maneuver:
            margin = None
            if g is not None and p.start_stroke_check:
                margin = tolerant_margin(q, g, ref.surface, st.surface_estimate,
                                         (ref.theta1, ref.theta2), p.start_stroke_margin,
                                         p.start_stroke_tolerance)
            ref = within_grip(lambda limits: entered(ref, q, q_dot, t, limits, margin,
                                                     p.start_detour), ref, st, p, q, t, g)
        if p.reference_governor:
            ref = governed(ref, t)
            st.clock = ref.path.state()
        st.planned_at = t
        return ref
    path = ref.path
    governing = type(path) is Governed
    if governing:
        path.set_state(st.clock)
    if ref.clock(st.t_prev) < ref.start_until <= ref.clock(t) and not ref.pose_tracked(
            p.auto_pose_tracker):
        st.l_row_prev = st.jcal4_prev = None
    if governing:
        h = t - st.t_prev
        far = govern(path, q[0], q[1], t, h if h > 0.0 else 0.0, p.governor_deadband,
                     p.governor_scale, p.governor_bandwidth, p.governor_rate_limit)
        if st.planned_at is None:                                # a state made elsewhere
            st.planned_at = t
        if 0.0 < p.replan_distance < far and t - st.planned_at >= p.replan_hold:
            ref = within_grip(lambda limits: resumed(ref, q, q_dot, t, limits),  # 25
                              ref, st, p, q, t, g)
            st.planned_at = t
            st.replans += 1
            if not ref.pose_tracked(p.auto_pose_tracker):
                st.l_row_prev = st.jcal4_prev = None
        st.clock = ref.path.state()
    return ref


def within_grip(plan, ref, st, p, q, t, g):
    """
    Return plan(limits), a reference planned now, with the limits the grip leaves its start.

    The limits are gripped_limits' (change 26); with p.start_grip_along, the
    push is then taken along the start that plan made too (the poses of its
    pieces, StartManeuver.poses), and where that leaves less, the start is
    planned again with those limits (change 30). The poses are the first
    plan's: slower limits keep its pieces' angles and distances, and a plan
    the stroke check chooses anew is not scored a third time.
    """
    limits = gripped_limits(ref, st, p, q, t, g)
    planned = plan(limits)
    if not p.start_grip_along:
        return planned
    start = planned.path.inner if type(planned.path) is Governed else planned.path
    if not isinstance(start, StartManeuver):
        return planned
    along = gripped_limits(ref, st, p, q, t, g, start.poses())
    return planned if along == limits else plan(along)


def gripped_limits(ref, st, p, q, t, g, along=()):
    """
    Return the StartLimits of a start planned now: p's, within the wheels' grip (change 26).

    With p.start_grip, a Geometry g and ref.grip, the accelerations are
    scaled to what the grip leaves once the push of lambda_d on the tip is
    held (start_maneuver.grip_limits), the push taken on st's estimated
    surface where the tip is, where it will be on the reference now and
    with the base at the poses along (x, y, theta; change 30).
    """
    limits = start_limits(p)
    if not p.start_grip or g is None or ref.grip is None:
        return limits
    poses = ((q[0], q[1], q[2]), ref.path.pose(t), *along)
    push = tip_push(q, g, ref.surface, st.surface_estimate, (ref.theta1, ref.theta2),
                    ref.force, poses)
    return grip_limits(limits, ref.grip, ref.force, push)


def at_stroke_end(th3, stroke, band):
    """
    Return True when theta3 is within band of an end of [0, stroke] (and band > 0).

    There the end stop, not tau_3, sets the force: the force integral holds
    (integral_stop_band), as it does while tau_3 saturates.
    """
    return band > 0.0 and (th3 < band or th3 > stroke - band)


def limit_traction(tau, st, q, q_dot, wheel_rates, h, g, p):
    """Return tau with the wheel torques times st.traction, updated from the wheels' slip."""
    slip = wheel_slip(wheel_rates, *kin.base_velocity(q, q_dot), g.r, g.l)
    st.traction = s = traction_scale(st.traction, slip, h, p.slip_threshold,
                                     p.traction_decay, p.traction_recovery, p.traction_floor)
    if s == 1.0:
        return tau
    return [tau[0] * s, tau[1] * s, *tau[2:]]


def _state_field(name, doc):
    """Return a property that reads and writes the field name of the law's state."""
    return property(attrgetter('state.' + name),
                    lambda law, value: setattr(law.state, name, value), doc=doc)


def _state_array(name, doc):
    """Return a property for the state's array name; setting it copies into the array."""
    def set_array(law, value):
        getattr(law.state, name)[:] = value
    return property(attrgetter('state.' + name), set_array, doc=doc)


def _floats(v):
    """Return the entries of an array (or any sequence) as a list of floats."""
    return v.tolist() if type(v) is np.ndarray else [float(e) for e in v]


def _read(meas):
    """Return t, q (tuple), q_dot (list) and the force (tuple) of meas; refuse implausible ones."""
    t = meas.t
    x, y, th, th1, th2, th3 = _floats(meas.q)
    dx, dy, dth, dth1, dth2, dth3 = q_dot = _floats(meas.q_dot)
    fx, fy, fz = _floats(meas.force)
    q, f = (x, y, th, th1, th2, th3), (fx, fy, fz)
    why = implausible(t, q, q_dot, f)
    if why is not None:
        raise MeasurementError('implausible measurement, refused: ' + why)
    return t, q, q_dot, f


class ForceMotionLaw:
    """
    Chained-form adaptive force/motion control, one call per control period.

    ``step`` reads the measurement, then evaluates the equation groups of
    law_terms.py in order (each a pure function of floats and tuples) and
    hands the integrated states to its LawState. The small-matrix algebra
    of the law is written out on floats: L is I4 with one extra row, B2^-1
    is the identity but for a 2x2 block, J_zeta has three known zeros, and
    the 2x2 solve of the surface estimator is done in closed form. The
    numbers are those of the matrix form to float noise
    (test/unit/test_law_equivalence.py checks it against the NumPy original).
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
        self.state = LawState.initial(self._config, self._reference.surface)
        self._reference = unplanned(self._reference)
        self.telemetry = Telemetry()
        # Telemetry arrays are views of one buffer, rewritten in place each step.
        self._tel_buf = buf = np.zeros(32)
        self._tel_views = (buf[0:3], buf[3:5], buf[5:7], buf[7:12], buf[12:17],
                           buf[17:22], buf[22:27], buf[27:32])

    eta = _state_field('eta', 'Return eta of (28).')
    mu = _state_array('mu', 'Return mu of (30) (4), the integral of u~.')
    vartheta = _state_array('vartheta', 'Return vartheta of (29) (5).')
    force_integral = _state_field('force_integral', 'Return the integral of e_lambda (N s).')
    out_of_contact = _state_field('out_of_contact', 'Return the time out of contact (s).')
    force_filtered = _state_field('force_filtered', 'Return the low-passed force, or None.')
    c_hat = _state_array('c_hat', 'Return c_hat of (43) (5).')
    w_hat = _state_array('w_hat', 'Return the surface estimate W_hat (2).')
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
        self._w_bounds = self._reference.surface.bounds(*config.surface_bounds)

    @property
    def reference(self):
        """Return the task tracked: path, arm pose, lambda_d, surface model, base loop."""
        return self._reference

    @reference.setter
    def reference(self, reference):
        self._reference = reference
        if hasattr(self, '_p'):
            self._w_bounds = reference.surface.bounds(*self._p.surface_bounds)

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
        t, q, q_dot, f = _read(meas)
        ref = self._reference = start_of_step(ref, st, p, q, q_dot, t, g)
        h = self.dt if st.t_prev is None else clip(t - st.t_prev, 0.0, 10.0 * self.dt)
        st.t_prev = t
        if p.force_filter_cutoff > 0.0:
            f = st.force_filtered = low_pass(st.force_filtered, f, p.force_filter_cutoff, h)
        mu, vt, c_hat = st.mu.tolist(), st.vartheta.tolist(), st.c_hat.tolist()
        w1, w2 = st.w_hat.tolist()
        general = st.w_general is not None                  # a polynomial surface
        (c, s, zeta2, z3, u, e, e_arm, a11, s3, eta_dot, u_t, u_r, r,              # (28), (39)
         u_r_dot) = chained_errors(q, q_dot, t, ref, st.eta, mu, p)
        (s_phi, jz, grad_norm, n, j2, l_row, jcal, l_dot,                      # (16)-(20)
         jcal_dot) = estimated_constraint(q, c, s, zeta2, st.w_general if general else (w1, w2),
                                          st.l_row_prev, st.jcal4_prev, h, g, ref.surface)
        st.l_row_prev, st.jcal4_prev = l_row, jcal
        if p.tool_inertia:
            f = tool_inertia(f, jz, u, g.tool_mass)
        lam, e_lam, in_contact, e_f, vt_dot = force_terms(f, n, j2, vt, ref.force, p)  # (29)
        sigma, v, v_dot4, sig_norm = hybrid_signals(r, u_r, u_r_dot, l_row, l_dot, vt,
                                                    vt_dot)                       # (31)-(35)
        weight, c_hat_dot, leak = robust_term(                                    # (38), (43)
            q_dot, st.q_dot_prev, h, u, z3, jcal, jcal_dot, u_r_dot, vt_dot, v_dot4, v, c_hat,
            sig_norm, t, p)
        if not p.drop_measured_acceleration:
            st.q_dot_prev = q_dot
        omega_hat_dot, tau_h = surface_compensation(                              # (40), (42)
            s_phi_norm(s_phi, not general), jz, n, e_f, sigma, sig_norm, e_lam, st.omega_hat,
            p)
        w_hat_dot = self._surface_rate(s_phi, jz, grad_norm, n, lam, e_f, in_contact, sigma,
                                       general)
        tau_unsat, st.out_of_contact, approaching = control_efforts(                # (38)
            sigma, weight, a11, s3, j2, u, e_lam, st.force_integral, in_contact,
            st.out_of_contact, h, tau_h, zeta2, ref.force, g, p)
        tau, wheel_sat, arm_sat = (saturate(tau_unsat, p.effort_limits) if p.saturate_efforts
                                   else (tau_unsat, False, False))
        if p.traction_control and meas.wheel_rates is not None:     # change 19
            tau = limit_traction(tau, st, q, q_dot, meas.wheel_rates, h, g, p)
            wheel_sat = wheel_sat or st.traction < 1.0
        eta, mu, vt, force_integral = integrate_filters(               # explicit Euler
            h, st.eta, eta_dot, mu, u_t, vt, vt_dot, st.force_integral, e_lam,
            in_contact and not at_stroke_end(q[5], g.stroke, p.integral_stop_band),
            approaching, arm_sat, tau_unsat[4], p)
        c_hat, w1, w2, omega_hat = integrate_estimates(
            h, c_hat, c_hat_dot, leak, w1, w2, (0.0, 0.0) if general else w_hat_dot,
            st.omega_hat, omega_hat_dot, wheel_sat or arm_sat, self._w_bounds, p)
        if general:
            w = st.w_general = integrate_surface_general(
                h, st.w_general, w_hat_dot, self._w_bounds, p.adaptive_projection)
            w1, w2 = w[0], w[-1] if len(w) == 1 else w[1]          # shown as W_hat (2)
        st.advance(eta, mu, vt, force_integral, c_hat, w1, w2, omega_hat)
        self._record(e, e_arm, w1, w2, c_hat, tau_unsat, u, v, sigma, eta, lam, e_lam,
                     omega_hat, sig_norm, in_contact, approaching, wheel_sat or arm_sat)
        return np.array(tau)

    def _surface_rate(self, s_phi, jz, grad_norm, n, lam, e_f, in_contact, sigma, general):
        """Return the rate of W_hat: from the force direction (the default) or by (41)."""
        p = self._p
        if not general:
            sx, sy = s_phi
            return (surface_rate_from_force(sx, sy, grad_norm, n, lam, e_f, in_contact,
                                            p.surface_gain, p.surface_isotropic)
                    if p.surface_from_force else
                    surface_rate_41(sx, sy, jz, grad_norm, lam, sigma))     # or (41)
        if not p.surface_from_force:
            return surface_rate_41_general(s_phi, jz, grad_norm, lam, sigma)
        if not in_contact:
            return (0.0,) * len(s_phi[0])
        return rate_from_force_general(s_phi, grad_norm, n, lam, e_f, p.surface_gain)

    def _record(self, e, e_arm, w1, w2, c_hat, tau_unsat, u, v, sigma, eta, lam, e_lam,
                omega_hat, sig_norm, in_contact, approaching, saturated):
        """Write the signals of the step into the telemetry (its arrays in place)."""
        tel = self.telemetry
        _pack_telemetry(self._tel_buf, 0, *e, *e_arm, w1, w2, *c_hat, *tau_unsat, *u, *v,
                        *sigma)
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

    def _saturate(self, tau):
        """Clip efforts; the two wheels are scaled together to keep their ratio."""
        out, wheel_sat, arm_sat = saturate(_floats(tau), self._p.effort_limits)
        return np.array(out), wheel_sat, arm_sat
