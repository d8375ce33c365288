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

"""Unit tests of the law: Lyapunov decrease, orthogonality (20), bounded output."""

import math

from mobman_control import kinematics as kin
from mobman_control.chained import base_reference, lyapunov_v1
from mobman_control.law import ForceMotionLaw, Reference
from mobman_control.measurement import Measurement
from mobman_control.params import ConfigError, make_config, paper_values
from mobman_control.surface_models import Paraboloid, Plane, Polynomial
import numpy as np
import pytest

G = kin.Geometry()


def test_v1_decreases_along_the_chained_dynamics_with_ideal_tracking():
    """With u = u_bd^1 (u~ = 0), a finite difference of V1 matches (and is <= 0)."""
    rng = np.random.default_rng(10)
    k0, k1, k2, k3 = 5.0, 6.0, 1.0, 1.0
    for _ in range(200):
        zeta = rng.uniform(-3.0, 3.0, 3)
        eta = rng.uniform(-2.0, 2.0)
        t = rng.uniform(0.0, 10.0)
        zeta_d = (t, 2.0, 0.0)
        ref = base_reference(zeta, zeta_d, 1.0, 0.0, eta, k0, k1, k2, k3)
        u1, u2 = ref.u1r, ref.u2r
        h = 1e-7
        # Integrate the chained form (8) and the desired motion one tiny step.
        zeta_next = (zeta[0] + h * u1, zeta[1] + h * zeta[2] * u1, zeta[2] + h * u2)
        ref_next = base_reference(zeta_next, (t + h, 2.0, 0.0), 1.0, 0.0,
                                  eta + h * ref.eta_dot, k0, k1, k2, k3)
        v_dot = (lyapunov_v1(ref_next.s, eta + h * ref.eta_dot, k1)
                 - lyapunov_v1(ref.s, eta, k1)) / h
        s1, s2, s3 = ref.s
        predicted = -k0 * eta ** 2 - k2 * s2 ** 2 - k3 * s3 ** 2
        assert abs(v_dot - predicted) < 1e-4 * (1.0 + abs(predicted))
        assert v_dot <= 1e-6


def _measurement(rng, t=1.0):
    q = np.array([rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5), rng.uniform(-3, 3),
                  rng.uniform(1.2, 1.9), rng.uniform(1.2, 1.9), rng.uniform(0.0, 0.3)])
    q_dot = rng.normal(scale=0.5, size=6)
    force = rng.normal(scale=5.0, size=3) + np.array([0.0, 0.0, 10.0])
    return Measurement(t, q, q_dot, force)


def test_l_is_orthogonal_to_the_estimated_constraint_along_a_trajectory():
    """L^T J2^T = 0 of (20) at every step of a random walk of the state."""
    # The chained loop's coordinates, about the origin (kin.tip_jacobian_u's), from the start.
    config = make_config({'start_maneuver': False, 'auto_pose_tracker': False})
    law = ForceMotionLaw(config, G, Reference(), 1e-3)
    rng = np.random.default_rng(11)
    m = _measurement(rng)
    for k in range(200):
        m = Measurement(m.t + 1e-3, m.q + 1e-3 * m.q_dot, m.q_dot, m.force)
        w = law.w_hat.copy()      # L of this step is built from the estimate before it
        law.step(m)
        chi = kin.tip_position(m.q, G)
        grad = np.array([2 * w[0] * chi[0], 2 * w[1] * chi[1], 1.0])
        j2 = (grad / np.linalg.norm(grad)) @ kin.tip_jacobian_u(m.q, G)
        assert np.abs(law.l_prev.T @ j2).max() < 1e-12


def test_output_is_finite_and_within_limits_for_random_admissible_inputs():
    cfg = make_config()
    rng = np.random.default_rng(12)
    for variant in (cfg, make_config(paper_values()).replace(saturate_efforts=True)):
        law = ForceMotionLaw(variant, G, Reference(), 1e-3)
        lim = np.array(variant.effort_limits)
        for k in range(300):
            tau = law.step(_measurement(rng, t=k * 1e-3))
            assert tau.shape == (5,)
            assert np.all(np.isfinite(tau))
            assert np.all(np.abs(tau) <= lim * (1 + 1e-12))
            assert np.all(np.isfinite(law.c_hat)) and np.all(np.isfinite(law.w_hat))


def test_wheel_saturation_keeps_the_ratio_of_the_two_wheels():
    law = ForceMotionLaw(make_config(), G, Reference(), 1e-3)
    out, wheel_sat, arm_sat = law._saturate(np.array([30.0, -15.0, 1.0, -50.0, 3.0]))
    assert wheel_sat and arm_sat
    assert out[0] == 10.0 and out[1] == -5.0
    assert out[3] == -20.0 and out[2] == 1.0 and out[4] == 3.0


def test_surface_estimate_from_force_direction_converges_on_a_static_contact():
    """With F along the true normal of alpha = 0.05, W_hat goes there from 0.005."""
    cfg = make_config()
    law = ForceMotionLaw(cfg, G, Reference(), 1e-3)
    q = np.array([2.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.2])
    chi = kin.tip_position(q, G)
    alpha = 0.05
    n = np.array([2 * alpha * chi[0], 2 * alpha * chi[1], 1.0])
    force = 10.0 * n / np.linalg.norm(n)
    for k in range(int(10.0 / cfg.surface_gain / 1e-3)):     # ten time constants
        law.step(Measurement(k * 1e-3, q, np.zeros(6), force))
    assert abs(law.w_hat[0] - alpha) < 1e-3 * alpha
    # chi_y = d = 0.5 here: W2 is observable too and converges.
    assert abs(law.w_hat[1] - alpha) < 1e-3 * alpha


@pytest.mark.parametrize('model, truth', [
    (Plane(), (0.03, -0.02)),
    (Paraboloid(1.0, -0.5), (0.05, 0.05)),
    (Polynomial('x2 y2 xy', 0.5, 0.2), (0.04, 0.06, 0.02)),
    (Polynomial('x y', 0.0, 0.0), (0.03, -0.02)),
], ids=['plane', 'paraboloid', 'polynomial_x2_y2_xy', 'polynomial_plane'])
def test_the_estimator_identifies_each_surface_model_from_the_force_direction(model, truth):
    """
    Each model's W from F along its normal, the tip visiting three places in turn.

    One normal gives two equations; a model of three unknowns needs the tip
    to move (persistent excitation), so the tip cycles through the three
    places every 50 ms, for ten time constants of the estimator (sixty for
    three unknowns: each visit moves only the two the normal sees).
    """
    cfg = make_config()
    law = ForceMotionLaw(cfg, G, Reference(surface=model), 1e-3)
    places = []
    for k, x in enumerate((2.0, 2.6, 1.4)):
        q = np.array([x, 0.3 * k, 0.4 * k, 0.5 * math.pi, 0.5 * math.pi, 0.2])
        chi = kin.tip_position(q, G)
        if model.diagonal:
            sx, sy = model.basis(chi[0], chi[1])
            n = np.array([truth[0] * sx, truth[1] * sy, 1.0])
        else:
            ra, rb = model.rows(chi[0], chi[1])
            n = np.array([np.dot(ra, truth), np.dot(rb, truth), 1.0])
        places.append((q, 10.0 * n / np.linalg.norm(n)))
    constants = 60.0 if model.m > 2 else 10.0       # three unknowns converge slower
    for j in range(int(constants / cfg.surface_gain / 1e-3)):
        q, force = places[(j // 50) % 3]
        law.step(Measurement(j * 1e-3, q, np.zeros(6), force))
    estimate = law.state.w_general if law.state.w_general is not None else law.w_hat
    assert tuple(estimate) == pytest.approx(truth, rel=1e-3, abs=1e-6)


def test_contact_loss_mode_starts_after_its_delay_and_holds_the_force_filter():
    """Out of contact for contact_loss_delay: the law re-approaches, vartheta is held."""
    cfg = make_config()
    law = ForceMotionLaw(cfg, G, Reference(), 1e-3)
    q = np.array([2.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.2])
    pressing = np.array([0.0, 0.0, 10.0])
    for k in range(100):
        law.step(Measurement(k * 1e-3, q, np.zeros(6), pressing))
        assert not law.telemetry.approaching
    held = None
    for k in range(100, 160):
        law.step(Measurement(k * 1e-3, q, np.zeros(6), np.zeros(3)))
        out_for = (k - 99) * 1e-3
        if abs(out_for - cfg.contact_loss_delay) > 1e-6:      # (sums of periods round)
            assert law.telemetry.approaching == (out_for > cfg.contact_loss_delay)
        if law.telemetry.approaching:
            if held is None:
                held = law.vartheta.copy()
            assert np.array_equal(law.vartheta, held)
    # The normal command is the speed loop: moving towards the surface at the
    # approach speed asks for less push than standing still.
    n = np.array([2 * law.w_hat[0] * 2.0, 2 * law.w_hat[1] * 0.5, 1.0])
    n /= np.linalg.norm(n)
    stroke = kin.stroke_direction(q)
    still = law.step(Measurement(0.161, q, np.zeros(6), np.zeros(3)))
    q_dot = np.zeros(6)
    q_dot[5] = -cfg.approach_speed / (n @ stroke)      # theta3 rate giving J2 u = -v_app
    moving = law.step(Measurement(0.162, q, q_dot, np.zeros(3)))
    assert moving[4] < still[4]
    law.step(Measurement(0.163, q, np.zeros(6), pressing))
    assert not law.telemetry.approaching


def test_force_filter_is_a_first_order_lag_at_its_cutoff():
    """A force step reaches 1 - exp(-2 pi f_c t) of its size; 0 Hz passes it through."""
    q = np.array([2.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.2])
    step = np.array([0.0, 0.0, 10.0])
    for fc in (0.0, 30.0):
        law = ForceMotionLaw(make_config({'force_filter_cutoff': fc}), G, Reference(), 1e-3)
        law.step(Measurement(0.0, q, np.zeros(6), np.array([0.0, 0.0, 2.0])))
        assert law.telemetry.force == 2.0                  # starts from the measurement
        for k in range(1, 11):
            law.step(Measurement(k * 1e-3, q, np.zeros(6), step))
        expected = 10.0 if fc == 0.0 else 10.0 - 8.0 * math.exp(-2 * math.pi * fc * 0.01)
        assert abs(law.telemetry.force - expected) < 1e-9
    # The lag uses the measured period: one 10 ms step equals ten 1 ms steps.
    law = ForceMotionLaw(make_config({'force_filter_cutoff': 30.0}), G, Reference(), 1e-3)
    law.step(Measurement(0.0, q, np.zeros(6), np.array([0.0, 0.0, 2.0])))
    law.step(Measurement(0.01, q, np.zeros(6), step))   # a period beyond 10 dt is clipped
    assert abs(law.telemetry.force - expected) < 1e-9
    law.reset()
    assert law.force_filtered is None


def test_force_filter_attenuates_sensor_noise():
    """White noise of 2 N per axis at 1 kHz: a 30 Hz filter cuts its RMS about fivefold."""
    rng = np.random.default_rng(3)
    q = np.array([2.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.2])
    rms = {}
    for fc in (0.0, 30.0):
        law = ForceMotionLaw(make_config({'force_filter_cutoff': fc}), G, Reference(), 1e-3)
        rng = np.random.default_rng(3)
        err = []
        for k in range(3000):
            noisy = np.array([0.0, 0.0, 10.0]) + rng.normal(scale=2.0, size=3)
            law.step(Measurement(k * 1e-3, q, np.zeros(6), noisy))
            if k >= 1000:
                err.append(law.force_filtered[2] - 10.0 if fc else noisy[2] - 10.0)
        rms[fc] = math.sqrt(sum(e * e for e in err) / len(err))
    # Discrete first-order lag: var ratio = a / (2 - a), a = 1 - exp(-2 pi 30 / 1000).
    a = 1.0 - math.exp(-2 * math.pi * 30.0 * 1e-3)
    assert abs(rms[30.0] / rms[0.0] - math.sqrt(a / (2.0 - a))) < 0.05


def test_c_hat_lower_projection_bound_holds():
    """Leakage takes c_hat_3 (its regressor is small here) below 0.6, unless c_hat_min = 0.6."""
    q = np.array([2.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, 0.2])
    force = np.array([0.0, 0.0, 10.0])
    low = {}
    for c_min in (0.0, 0.6):
        law = ForceMotionLaw(make_config({'c_hat_min': c_min}), G, Reference(), 1e-3)
        for k in range(3000):
            law.step(Measurement(k * 1e-2, q, np.zeros(6), force))
        low[c_min] = float(law.c_hat.min())
        assert np.all(law.c_hat >= c_min)
    assert low[0.0] < 0.5
    assert low[0.6] == 0.6


def test_c_hat_min_above_c_hat_max_is_refused():
    """The cross-parameter rule names the key."""
    with pytest.raises(ConfigError, match='c_hat_min'):
        make_config({'c_hat_min': 5.0, 'c_hat_max': 2.0})


@pytest.mark.parametrize('th3, held', [(0.001, True), (0.1, False), (0.299, True)])
def test_the_force_integral_holds_on_a_stroke_end(th3, held):
    """In contact within integral_stop_band of 0 or the stroke, the integral does not move."""
    q = np.array([2.0, 0.0, 0.0, 0.5 * math.pi, 0.5 * math.pi, th3])
    force = np.array([0.0, 0.0, 25.0])                    # 15 N over lambda_d = 10 N
    moved = {}
    for band in (0.002, 0.0):
        law = ForceMotionLaw(make_config({'integral_stop_band': band,
                                          'start_maneuver': False}),
                             G, Reference.circle(), 0.001)
        for k in range(3):
            law.step(Measurement(t=0.001 * k, q=q, q_dot=np.zeros(6), force=force))
        moved[band] = law.force_integral != 0.0
    assert moved[0.0]
    assert moved[0.002] == (not held)
