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
The law near its singularities and far outside its operating range.

States with the stroke horizontal (J_2a2 near 0), the prismatic joint at
and beyond its stroke limits, the surface estimate at its bounds with the
tip far out (|grad Phi| large; it is never below 1), u_d1 = 0, huge
velocities and forces, zero force; then random admissible states and
random inadmissible but moderate ones (hypothesis). Property, for
config/controller.yaml and config/controller_paper.yaml, both with
saturate_efforts: five finite efforts within effort_limits and finite
states after every step.

Inputs beyond the law's plausibility bounds (absurd but finite values whose
products would overflow) are refused with MeasurementError before any state
changes; the controller node then publishes zeros (test_bad_input.py).
"""

import math

from conftest import examples
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
from mobman_control.law import ForceMotionLaw
from mobman_control.law import implausible
from mobman_control.law import Reference
from mobman_control.law_setup import law_setup
from mobman_control.measurement import Measurement
from mobman_control.measurement import MeasurementError
from mobman_control.params import load_config
from mobman_control.paths import PathError
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
from mobman_sim.share import package_file
import numpy as np
import pytest

GEOMETRY, REFERENCE, DT = law_setup(load_scenario(paper_scenario_path()))
CONFIGS = {name: load_config(package_file('config', name), overrides={'saturate_efforts': True})
           for name in ('controller.yaml', 'controller_paper.yaml')}
ULP = 0.0   # the wheel scaling clips exactly (test_wheel_scaling_stays_within_the_limit)
HALF_PI = 0.5 * math.pi
NOMINAL_Q = (2.0, 0.0, HALF_PI, HALF_PI, HALF_PI, 0.1)
NOMINAL_F = (0.0, 0.0, 10.0)


def measurement(t, q=NOMINAL_Q, q_dot=(0.0,) * 6, force=NOMINAL_F):
    """Return a Measurement of floats."""
    return Measurement(float(t), np.array(q, dtype=float), np.array(q_dot, dtype=float),
                       np.array(force, dtype=float))


def states(law):
    """Return every state of the law as one list of floats."""
    out = [law.eta, law.omega_hat, law.force_integral]
    out += law.mu.tolist() + law.vartheta.tolist() + law.c_hat.tolist() + law.w_hat.tolist()
    if law.l_prev is not None:
        out += law.l_prev[4].tolist() + [law.jcal_prev[4]]
    return out


def assert_bounded(law, tau):
    """Check five finite efforts within effort_limits and finite states."""
    limits = law.config.effort_limits
    tau = tau.tolist()
    assert len(tau) == 5
    assert all(math.isfinite(v) for v in tau), tau
    assert all(abs(v) <= lim * (1.0 + ULP) for v, lim in zip(tau, limits)), (tau, limits)
    bad = [v for v in states(law) if not math.isfinite(v)]
    assert not bad, bad


def step_checked(law, meas):
    """
    Step the law: bounded efforts, or a refusal of an implausible input.

    The law refuses (MeasurementError) only inputs beyond its plausibility
    bounds (law.implausible), and then leaves every state as it was.
    """
    before = states(law)
    try:
        tau = law.step(meas)
    except MeasurementError:
        assert implausible(meas.t, meas.q.tolist(), meas.q_dot.tolist(),
                           meas.force.tolist()) is not None
        assert states(law) == before
        return None
    assert_bounded(law, tau)
    return tau


def run(config, q=NOMINAL_Q, q_dot=(0.0,) * 6, force=NOMINAL_F, steps=50, reference=REFERENCE,
        t0=0.0, w_hat=None):
    """Step a fresh law ``steps`` times on one state; check every step; return the law."""
    law = ForceMotionLaw(config, GEOMETRY, reference, DT)
    if w_hat is not None:
        law.w_hat[:] = w_hat
    for k in range(steps):
        step_checked(law, measurement(t0 + k * DT, q, q_dot, force))
    return law


def with_q(**changes):
    """Return NOMINAL_Q with some of x, y, theta, theta1, theta2, theta3 changed."""
    names = ('x', 'y', 'theta', 'theta1', 'theta2', 'theta3')
    return tuple(changes.get(n, v) for n, v in zip(names, NOMINAL_Q))


config_names = pytest.mark.parametrize('name', sorted(CONFIGS))


@config_names
@pytest.mark.parametrize('theta3', [0.0, 0.3, -0.01, 0.31, -0.3, 1.0])
def test_prismatic_joint_at_and_beyond_its_stroke(name, theta3):
    """theta3 at 0 and 0.3 m (the limits) and beyond them: bounded."""
    run(CONFIGS[name], q=with_q(theta3=theta3))


@config_names
@pytest.mark.parametrize('theta2', [0.0, 1e-12, -1e-9, math.pi, math.pi - 1e-9, 2 * math.pi])
def test_stroke_horizontal_j2a2_near_zero(name, theta2):
    """theta2 near 0 or pi: the stroke is horizontal, J_2a2 -> 0 (guarded at 1e-3)."""
    law = run(CONFIGS[name], q=with_q(theta2=theta2), steps=5)
    assert abs(law.jcal_prev[4]) <= 1e3 * (1.0 + 1e-9)     # -1 / J_2a2, floored


@config_names
@pytest.mark.parametrize('w, x, y', [
    ('lo', 2.0, 0.0), ('hi', 2.0, 0.0), ('hi', 1e3, 1e3), ('hi', -1e4, 1e4), ('lo', 1e5, 0.0),
    ('hi', 0.0, 0.0)])
def test_surface_gradient_at_the_estimate_bounds_and_tip_far_out(name, w, x, y):
    """W_hat at a bound, the tip near the axis (|grad Phi| = 1) or far out (huge)."""
    config = CONFIGS[name]
    lo, hi = config.surface_bounds
    run(config, q=with_q(x=x, y=y), w_hat=(lo, lo) if w == 'lo' else (hi, hi))


@config_names
@pytest.mark.parametrize('rate', [1e-12, -1e-12, 1e-300])
def test_reference_rate_to_zero(name, rate):
    """u_d1 -> 0 (the circle's rate tiny): the chained form loses its excitation."""
    run(CONFIGS[name], reference=Reference.circle(radius=2.0, rate=rate), steps=200)


def test_a_circle_that_does_not_turn_is_refused():
    """Rate 0 is no circle: refused where the path is built, naming the key."""
    with pytest.raises(PathError, match='^rate: must not be 0'):
        Reference.circle(radius=2.0, rate=0.0)


@config_names
@pytest.mark.parametrize('q_dot', [(1e3,) * 6, (-1e6,) * 6, (0.0, 0.0, 1e6, 0.0, 0.0, 0.0),
                                   (0.0, 0.0, 0.0, 0.0, 0.0, -1e6), (1e9, -1e9, 0, 0, 0, 0)])
def test_huge_velocities(name, q_dot):
    """Velocities far beyond what the robot can do: saturated, finite."""
    run(CONFIGS[name], q_dot=q_dot, steps=20)


@config_names
@pytest.mark.parametrize('force', [(0.0, 0.0, 0.0), (0.0, 0.0, 1e-300), (1e6, 1e6, 1e6),
                                   (0.0, 0.0, -1e9), (1e9, 0.0, 0.0)])
def test_zero_and_huge_force(name, force):
    """No contact at all, and forces no sensor reports."""
    run(CONFIGS[name], force=force, steps=20)


@config_names
def test_ill_conditioned_base_far_from_the_circle(name):
    """zeta2 huge (B2^-1 scales f1 by zeta2 +- l): the wheel pair is scaled, finite."""
    run(CONFIGS[name], q=with_q(x=1e6, y=-1e6, theta=0.3), q_dot=(1.0, 1.0, 1.0, 0, 0, 0))


@config_names
def test_long_time_and_a_time_step_of_zero(name):
    """Large t (decay terms vanish) and repeated or backward times (h = 0)."""
    law = run(CONFIGS[name], t0=1e7, steps=10)
    for t in (1e7, 1e7, 5.0):
        step_checked(law, measurement(t))


def admissible():
    """Return a strategy of measurements near the operating range."""
    angle = st.floats(-2 * math.pi, 2 * math.pi)
    rate = st.floats(-5.0, 5.0)
    return st.builds(
        lambda x, y, th, th1, th2, th3, qd, f: (
            (x, y, th, th1, th2, th3), qd, f),
        st.floats(-5.0, 5.0), st.floats(-5.0, 5.0), angle, angle, angle,
        st.floats(-0.05, 0.35), st.tuples(*[rate] * 6),
        st.tuples(*[st.floats(-200.0, 200.0)] * 3))


def inadmissible():
    """Return a strategy of finite measurements far outside it (up to 1e6)."""
    big = st.one_of(st.floats(-1e6, 1e6), st.sampled_from([0.0, 1e6, -1e6, 1e-300]))
    return st.builds(lambda q, qd, f: (q, qd, f), st.tuples(*[big] * 6),
                     st.tuples(*[big] * 6), st.tuples(*[big] * 3))


@settings(max_examples=examples(80), deadline=None)
@given(name=st.sampled_from(sorted(CONFIGS)), t0=st.floats(0.0, 600.0),
       seq=st.lists(admissible(), min_size=1, max_size=8))
def test_random_admissible_states(name, t0, seq):
    """A sequence of random admissible states: bounded after every step."""
    law = ForceMotionLaw(CONFIGS[name], GEOMETRY, REFERENCE, DT)
    for k, (q, q_dot, force) in enumerate(seq):
        step_checked(law, measurement(t0 + k * DT, q, q_dot, force))


@settings(max_examples=examples(80), deadline=None)
@given(name=st.sampled_from(sorted(CONFIGS)), t0=st.floats(0.0, 1e6),
       seq=st.lists(inadmissible(), min_size=1, max_size=8),
       dts=st.lists(st.sampled_from([0.0, DT, 1e-9, 0.5]), min_size=8, max_size=8))
def test_random_inadmissible_finite_states(name, t0, seq, dts):
    """Finite states far from any the robot reaches, irregular periods: still bounded."""
    law = ForceMotionLaw(CONFIGS[name], GEOMETRY, REFERENCE, DT)
    t = t0
    for (q, q_dot, force), h in zip(seq, dts):
        t += h
        step_checked(law, measurement(t, q, q_dot, force))


# -- defects of law.py at absurd inputs (the node resets the law and sends zeros) ---------
def refused(law, meas):
    """Check that the law refuses meas with MeasurementError and keeps its states."""
    before = states(law)
    with pytest.raises(MeasurementError, match='implausible'):
        law.step(meas)
    assert states(law) == before


@pytest.mark.parametrize('t', [-1.0, -1e-9, 1e155])
def test_time_outside_its_range_is_refused(t):
    """A negative stamp, or t = 1e155 s (where (1 + t)^2 would overflow), is refused."""
    law = ForceMotionLaw(CONFIGS['controller.yaml'], GEOMETRY, REFERENCE, DT)
    law.step(measurement(0.0))
    refused(law, measurement(t))
    assert_bounded(law, law.step(measurement(DT)))     # and the next good state works


@pytest.mark.parametrize('name', sorted(CONFIGS))
@pytest.mark.parametrize('q, q_dot, force', [
    (with_q(x=1e51, y=1e51), (0.0,) * 6, NOMINAL_F),     # products of these overflow
    (with_q(x=1e160, y=1e160), (0.0,) * 6, NOMINAL_F),
    (with_q(theta3=1e171), (0.0,) * 6, NOMINAL_F),
    (NOMINAL_Q, (1e77,) * 6, NOMINAL_F),
    (NOMINAL_Q, (1e200,) * 6, NOMINAL_F),
    (NOMINAL_Q, (0.0,) * 6, (1e78, 1e78, 1e78)),
])
def test_absurd_inputs_are_refused_before_any_state_changes(name, q, q_dot, force):
    """Inputs whose products overflow are refused; the law then carries on."""
    law = ForceMotionLaw(CONFIGS[name], GEOMETRY, REFERENCE, DT)
    law.step(measurement(0.0))
    refused(law, measurement(DT, q, q_dot, force))
    assert_bounded(law, law.step(measurement(2 * DT)))


def test_the_plausibility_bounds_are_far_from_the_robot():
    """A fast, far, hard-pressed but real state is not refused."""
    assert implausible(1.8e9, (5e3, -5e3, 1e5, 10.0, -10.0, 1.0), (100.0,) * 6,
                       (1e4, -1e4, 1e4)) is None
    assert implausible(0.0, NOMINAL_Q, (0.0,) * 6, NOMINAL_F) is None
    assert 'nan' in implausible(math.nan, NOMINAL_Q, (0.0,) * 6, NOMINAL_F)


def test_wheel_scaling_stays_within_the_limit():
    """The wheel pair scaled to a 7.3 N m limit must not exceed it (7.300000000000001)."""
    config = CONFIGS['controller.yaml'].replace(effort_limits=(7.3, 7.3, 20.0, 20.0, 30.0))
    law = ForceMotionLaw(config, GEOMETRY, REFERENCE, DT)
    tau, wheel_sat, _ = law._saturate(np.array([4516560.223535729, 1.0, 0.0, 0.0, 0.0]))
    assert wheel_sat
    assert abs(tau[0]) <= 7.3, repr(tau[0])
