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
The fast law agrees with the frozen NumPy reference (test/law_reference.py).

Both implementations are driven with the same measurements: random admissible
ones with irregular periods, and those of a short closed loop on the World
(the world is stepped with the reference's efforts, so both laws see one
trajectory). Efforts, every state and every telemetry field must agree to
float noise, for both shipped configurations with each switch flipped.
"""

import math

import law_reference
from mobman_control import kinematics as kin
from mobman_control.law import ForceMotionLaw, Reference
from mobman_control.law_setup import law_setup
from mobman_control.measurement import Measurement
from mobman_control.params import LAW_SCHEMA, load_config
from mobman_experiment.runner import measurement_of
from mobman_sim.scenario import load_scenario
from mobman_sim.sensors import read_sensors
from mobman_sim.share import package_file as default_path
from mobman_sim.world import World
import numpy as np
import pytest

RTOL = 1e-9
ATOL = 1e-9
# The contact-loss mode, the lower bound on c_hat, the force filter, the
# tool's inertia, the start maneuver, the pose tracker under auto, the
# traction limit, the reference governor, the start's stroke check, the
# integral's hold at a stroke end and the cap on the arm's robust weight came
# after the frozen reference: they are off in every comparison here
# (test_law.py, test_law_terms.py, test_start_maneuver.py, test_traction.py
# and test_governor.py test them).
AFTER_REFERENCE = {'contact_loss_mode': False, 'c_hat_min': 0.0, 'force_filter_cutoff': 0.0,
                   'tool_inertia': False, 'start_maneuver': False, 'auto_pose_tracker': False,
                   'traction_control': False, 'reference_governor': False,
                   'start_stroke_check': False, 'integral_stop_band': 0.0,
                   'arm_weight_max': 0.0}
SWITCHES = tuple(s.name for s in LAW_SCHEMA if s.type == 'bool'
                 and s.name not in ('contact_loss_mode', 'tool_inertia', 'start_maneuver',
                                    'auto_pose_tracker', 'traction_control',
                                    'reference_governor', 'start_stroke_check'))
STATES = ('eta', 'mu', 'vartheta', 'force_integral', 'c_hat', 'w_hat', 'omega_hat',
          'alpha_hat', 't_prev')
TELEMETRY = ('e', 'e_arm', 'eta', 'force', 'force_error', 'w_hat', 'c_hat', 'omega_hat',
             'sigma_norm', 'in_contact', 'saturated', 'tau_unsat', 'u', 'u_ref', 'sigma')


def _configs():
    out = []
    for name in ('controller.yaml', 'controller_paper.yaml'):
        base = load_config(default_path('config', name), overrides=AFTER_REFERENCE)
        out.append((name, base))
        for switch in SWITCHES:
            flipped = base.replace(**{switch: not getattr(base, switch)})
            out.append((f'{name}:{switch}={getattr(flipped, switch)}', flipped))
    return out


CONFIGS = _configs()
IDS = [c[0] for c in CONFIGS]


def _snapshot(law, tau):
    """Flatten the efforts, every state and every telemetry field of one step."""
    assert isinstance(tau, np.ndarray) and tau.shape == (5,)
    tel = law.telemetry
    parts = [tau] + [getattr(law, n) for n in STATES]
    parts.append(np.full(20, np.nan) if law.l_prev is None else law.l_prev)
    parts += [getattr(tel, n) for n in TELEMETRY]
    return np.hstack([np.ravel(np.asarray(p, dtype=float)) for p in parts])


def _labels(law):
    """Name each entry of _snapshot, for the failure message."""
    tel = law.telemetry
    names = ['tau'] * 5
    for n in STATES:
        names += [n] * np.size(getattr(law, n))
    names += ['l_prev'] * 20
    for n in TELEMETRY:
        names += ['telemetry.' + n] * np.size(getattr(tel, n))
    return names


class _Trace:
    """Snapshots of the fast and the reference law, compared at the end."""

    def __init__(self, fast, ref):
        self.fast, self.ref = fast, ref
        self.a, self.b = [], []

    def step(self, m):
        tau_fast, tau_ref = self.fast.step(m), self.ref.step(m)
        self.a.append(_snapshot(self.fast, tau_fast))
        self.b.append(_snapshot(self.ref, tau_ref))
        return tau_ref

    def check(self, what):
        a, b = np.array(self.a), np.array(self.b)
        same_nan = np.isnan(a) == np.isnan(b)
        bad = ~same_nan | (np.abs(a - b) > ATOL + RTOL * np.abs(b))
        bad &= ~(np.isnan(a) & np.isnan(b))
        if bad.any():
            k, i = np.argwhere(bad)[0]
            name = _labels(self.ref)[i]
            raise AssertionError(f'{what}: {name} differs first at step {k}: '
                                 f'fast {a[k, i]!r}, reference {b[k, i]!r}')


def _pair(config, geometry=None, reference=None, dt=1e-3):
    geometry = geometry or kin.Geometry()
    reference = reference or Reference()
    return (ForceMotionLaw(config, geometry, reference, dt),
            law_reference.ForceMotionLaw(config, geometry, reference, dt))


def _random_measurements(rng, n):
    """Yield a random walk of admissible measurements with irregular periods."""
    t = 1.0                      # stays >= 0 (the law refuses negative stamps)
    q = np.array([2.0, 0.1, 0.05, 0.5 * math.pi, 0.5 * math.pi, 0.1])
    for k in range(n):
        # mostly 1 ms; sometimes a repeated stamp, a long gap (clipped) or a step back
        t += rng.choice([1e-3, 1e-3, 1e-3, 0.0, 2.5e-3, 0.05, -1e-3])
        q_dot = rng.normal(scale=0.5, size=6)
        q = q + 1e-3 * q_dot
        if k % 50 == 0:          # now and then jump to a random admissible pose
            q = np.array([rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5),
                          rng.uniform(-3, 3), rng.uniform(1.2, 1.9), rng.uniform(1.2, 1.9),
                          rng.uniform(0.0, 0.3)])
        if rng.random() < 0.2:   # out of contact
            force = rng.normal(scale=0.2, size=3)
        else:
            force = rng.normal(scale=5.0, size=3) + np.array([0.0, 0.0, 10.0])
        yield Measurement(t, q.copy(), q_dot, force)


@pytest.mark.parametrize('name,config', CONFIGS, ids=IDS)
def test_random_measurements_agree(name, config):
    fast, ref = _pair(config)
    trace = _Trace(fast, ref)
    rng = np.random.default_rng(20)
    for k, m in enumerate(_random_measurements(rng, 400)):
        if k == 200:                         # a live change of gains keeps the states
            changed = config.replace(k_lambda=0.8, k0=config.k0 * 1.5)
            fast.set_config(changed)
            ref.set_config(changed)
        if k == 300:
            fast.reset()
            ref.reset()
        trace.step(m)
    trace.check(name)


def test_saturation_and_large_efforts_agree():
    """Huge velocity errors drive every effort into its limit; both laws clip alike."""
    for name, config in CONFIGS:
        trace = _Trace(*_pair(config))
        rng = np.random.default_rng(21)
        for k in range(100):
            if k % 25 == 0:
                # On such inputs the paper variant's unprojected estimates run away
                # within tens of steps (efforts of 1e11); rounding is then amplified
                # without bound, so both laws restart now and then.
                trace.fast.reset()
                trace.ref.reset()
            q = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3),
                          rng.uniform(0.5, 2.5), rng.uniform(0.5, 2.5), rng.uniform(0, 0.3)])
            m = Measurement(k * 1e-3, q, rng.normal(scale=20.0, size=6),
                            rng.normal(scale=50.0, size=3))
            trace.step(m)
        trace.check(name)


def test_saturate_helper_agrees():
    fast, ref = _pair(CONFIGS[0][1])
    rng = np.random.default_rng(22)
    for _ in range(200):
        tau = rng.normal(scale=25.0, size=5)
        a, b = fast._saturate(tau), ref._saturate(tau)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:] == b[1:]


@pytest.fixture(scope='module')
def scenario():
    return load_scenario(default_path('config', 'scenarios', 'paper.yaml'))


@pytest.mark.parametrize('name', ['controller.yaml', 'controller_paper.yaml'])
def test_closed_loop_on_the_world_agrees(scenario, name):
    """One second of the paper scenario; the world follows the reference's efforts."""
    config = load_config(default_path('config', name), overrides=AFTER_REFERENCE)
    geometry, reference, dt = law_setup(scenario)
    trace = _Trace(*_pair(config, geometry, reference, dt))
    with World(scenario) as world:
        for _ in range(int(round(1.0 / dt))):
            tau_ref = trace.step(measurement_of(read_sensors(world), geometry.tool_mass))
            world.apply_efforts(tau_ref if np.all(np.isfinite(tau_ref)) else np.zeros(5))
            world.step()
    trace.check(name)
