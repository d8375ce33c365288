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

"""The default law closed around the simulator converges on the paper scenario."""

import math

from mobman_control.params import load_config
from mobman_control.start_maneuver import StartManeuver
from mobman_experiment.runner import run
from mobman_sim.scenario import load_scenario
from mobman_sim.share import package_file as default_path
import numpy as np
import pytest


@pytest.fixture(scope='module')
def result():
    scenario = load_scenario(default_path('config', 'scenarios', 'paper.yaml'))
    config = load_config(default_path('config', 'controller.yaml'))
    return run(scenario, config, duration=14.0)


def test_converges_to_the_paper_targets(result):
    a = result.recorder.as_arrays()
    last = a['t'] > a['t'][-1] - 2.0
    pos = math.sqrt(np.mean(a['e_x'][last] ** 2 + a['e_y'][last] ** 2))
    heading = math.sqrt(np.mean(a['e_theta'][last] ** 2))
    arm = math.sqrt(np.mean((a['e_theta1'][last] ** 2 + a['e_theta2'][last] ** 2) / 2))
    force = math.sqrt(np.mean((a['force'][last] - 10.0) ** 2))
    force_true = math.sqrt(np.mean((a['force_true'][last] - 10.0) ** 2))
    assert pos < 0.02 and heading < 0.02 and arm < 0.01
    assert force < 0.5 and force_true < 0.5
    # The paper's initial state is pi/2 off the path's heading and rolling backwards:
    # the start maneuver (docs/theory.md, change 17) turns the base onto the path
    # (theta from pi/2 to 0 by t = 6 s) and the base stays within 0.15 m of it (the
    # path from t = 0 swung it 1.7 m off the circle).
    assert isinstance(result.law.reference.path.inner, StartManeuver)     # on its clock
    assert a['theta'][0] == pytest.approx(0.5 * math.pi)
    assert abs(a['theta_d'][0] - a['theta'][0]) < 1e-9
    at6 = np.searchsorted(a['t'], 6.0)
    assert abs(a['theta_d'][at6] - 0.5 * math.pi) > 1.0
    assert math.sqrt(np.max(a['e_x'] ** 2 + a['e_y'] ** 2)) < 0.15


def test_estimate_contact_and_limits(result):
    s = result.recorder.summary()
    assert not s['diverged']
    assert s['contact_lost_s'] == 0.0 and s['contact_lost_true_s'] == 0.0
    alpha_hat = result.law.alpha_hat
    assert abs(alpha_hat - 0.05) <= 0.1 * 0.05
    # From 10 % of the true value: the estimate really moved.
    assert alpha_hat > 0.04
    limits = np.array(result.law.config.effort_limits)
    assert np.all(np.array(s['max_abs_torque']) <= limits + 1e-9)
    assert s['max_tilt_rad'] < 0.1
