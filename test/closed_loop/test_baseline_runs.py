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
The two baselines closed around the simulator for 6 s (docs/baselines.md).

The robot starts on its task (on the circle at its speed, the tip on the
surface), so the runs are short. The computed-torque law, given the true
plant, holds every target; the PD law (the default law without its
adaptation) does not: starting on the task, with its surface estimate frozen
at the initial 0.005, it pushes along the wrong normal and its arm misses
the 0.01 rad target (0.042 rad RMS; at K_a = I, before theory.md's change
29, its arm was 0.30 rad off, its force error 2.5 N RMS and the tip left
the surface). Its position error is within the target, as
docs/baselines.md reports. Both stay safe. The comparison of the three
(mobman_experiment.baselines) runs for a fraction of a second.
"""

import json

from mobman_control.params import load_config
from mobman_experiment.baselines import CONTROLLERS, effort_energy, EFFORTS
from mobman_experiment.baselines import main as baselines_main
from mobman_experiment.runner import run
from mobman_sim.scenario import load_scenario
from mobman_sim.share import package_file
import numpy as np
import pytest

ON_TASK = {'initial.theta': 0.0, 'initial.x_dot': 0.0, 'initial.y_dot': 2.0,
           'initial.theta_dot': 1.0}


def _run(controller):
    scenario = load_scenario(package_file('config', 'scenarios', 'paper.yaml'), ON_TASK)
    return run(scenario, load_config(package_file('config', controller)), duration=6.0)


@pytest.fixture(scope='module')
def computed_torque():
    return _run('controller_computed_torque.yaml')


@pytest.fixture(scope='module')
def pd():
    return _run('controller_pd.yaml')


def _safe(result):
    m = result.metrics
    assert not m['diverged'] and m['torques_within_limits'] and m['max_tilt_rad'] < 0.1


def test_computed_torque_holds_every_motion_and_force_target(computed_torque):
    """Over t = 1-6 s: position, heading, arm and true force within the paper's targets."""
    m = computed_torque.metrics
    _safe(computed_torque)
    assert m['rms_position_error_m'] <= 0.02 and m['rms_heading_error_rad'] <= 0.02
    assert m['rms_arm_error_rad'] <= 0.01 and m['rms_force_error_true_n'] <= 0.5
    assert m['contact_lost_true_s'] == 0.0
    assert computed_torque.law.alpha_hat == 0.05      # given, never estimated
    assert np.all(computed_torque.law.c_hat == 0.0)


def test_pd_does_not_hold_the_task_it_starts_on(pd):
    """Without adaptation the arm misses its target by more than twice and alpha_hat stays put."""
    m = pd.metrics
    _safe(pd)
    assert m['rms_arm_error_rad'] > 0.02 and m['rms_position_error_m'] <= 0.02
    assert m['final_alpha_hat'] == 0.005             # frozen at surface_initial
    assert np.all(pd.law.c_hat == 0.0)


def test_the_effort_energy_is_the_integral_of_each_effort_squared():
    """Constant efforts over 1 s, sampled every 10 ms: tau^2 x 1 s each."""
    t = np.arange(100) * 0.01
    arrays = {'t': t, **{k: np.full(100, v) for k, v in zip(EFFORTS, (1.0, -2.0, 0.0, 3.0, 4.0))}}
    assert effort_energy(arrays) == pytest.approx([1.0, 4.0, 0.0, 9.0, 16.0])


def test_the_comparison_writes_its_table_and_figures(tmp_path):
    """A 0.3 s comparison: one entry per controller, with every metric and the energies."""
    assert baselines_main(['--duration', '0.3', '--out', str(tmp_path)]) == 0
    with open(tmp_path / 'baselines.json', encoding='utf-8') as f:
        table = json.load(f)
    assert [m['controller'] for m in table.values()] == [c[1] for c in CONTROLLERS]
    for m in table.values():
        assert len(m['effort_energy']) == 5 and 'rms_position_error_m' in m
    for name in ('tracking', 'force', 'effort'):
        assert (tmp_path / f'baseline_{name}.png').stat().st_size > 10000


def test_the_comparison_refuses_a_bad_key(capsys):
    """A --set of an unknown key exits 2 naming it, no traceback."""
    assert baselines_main(['--duration', '0.1', '--set', 'k_nope=1.0', '--out', '/tmp']) == 2
    assert 'k_nope' in capsys.readouterr().err
