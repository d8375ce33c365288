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

"""Fault injection and sweep files: refusals, semantics, a tiny sweep."""

import json
import os

from mobman_experiment.sweep import case_job, load_sweep, run_sweep, SweepError
from mobman_sim.sensor_faults import FaultError, FaultInjector, faults_from_dict
from mobman_sim.sensors import SensorReadings
import pytest
from repo_paths import ROOT


def _readings(t, force=(1.0, 2.0, 3.0)):
    return SensorReadings(t=t, base_pose=(0.0,) * 7, base_twist=(0.0,) * 6,
                          joint_names=(), joint_positions=(0.0,) * 5,
                          joint_velocities=(0.0,) * 5, joint_efforts=(0.0,) * 5,
                          wrench_force=force, wrench_torque=(0.0,) * 3)


@pytest.mark.parametrize('raw, key', [
    ({'nope': 1}, 'nope'), ({'force_noise_std': -1.0}, 'force_noise_std'),
    ({'force_bias': [1.0]}, 'force_bias'), ({'force_drop': [2.0, 1.0]}, 'force_drop'),
    ({'bump': [1.0, 2.0]}, 'bump'), ({'state_loss': 1.0}, 'state_loss'),
    ({'state_delay': 1.5}, 'state_delay')])
def test_bad_faults_are_refused_naming_the_key(raw, key):
    with pytest.raises(FaultError, match=key):
        faults_from_dict(raw)


def test_drop_freeze_bias_and_noise():
    inj = FaultInjector(faults_from_dict({'force_drop': [1.0, 2.0], 'force_freeze': [3.0, 4.0],
                                          'force_bias': [0.5, 0.0, 0.0]}))
    assert inj(_readings(0.5)).wrench_force == (1.5, 2.0, 3.0)
    assert inj(_readings(1.5)).wrench_force == (0.0, 0.0, 0.0)
    assert inj(_readings(2.5, (4.0, 4.0, 4.0))).wrench_force == (4.5, 4.0, 4.0)
    assert inj(_readings(3.5, (9.0, 9.0, 9.0))).wrench_force == (4.5, 4.0, 4.0)
    assert inj(_readings(4.5, (9.0, 9.0, 9.0))).wrench_force == (9.5, 9.0, 9.0)
    a = FaultInjector(faults_from_dict({'force_noise_std': 1.0, 'seed': 3}))
    b = FaultInjector(faults_from_dict({'force_noise_std': 1.0, 'seed': 3}))
    fa = [a(_readings(0.0)).wrench_force for _ in range(200)]
    assert fa == [b(_readings(0.0)).wrench_force for _ in range(200)]
    xs = [f[0] - 1.0 for f in fa]
    mean = sum(xs) / len(xs)
    std = (sum((x - mean) ** 2 for x in xs) / len(xs)) ** 0.5
    assert abs(mean) < 0.25 and 0.8 < std < 1.2


def test_delay_and_loss():
    inj = FaultInjector(faults_from_dict({'state_delay': 3}))
    out = [inj(_readings(0.001 * k)) for k in range(10)]
    assert out[:3] == [None, None, None]
    assert [r.t for r in out[3:]] == [0.001 * k for k in range(7)]
    inj = FaultInjector(faults_from_dict({'state_loss': 0.3, 'seed': 5}))
    lost = sum(inj(_readings(0.0)) is None for _ in range(2000))
    assert lost == inj.lost and 480 < lost < 720


def test_bump_pushes_only_inside_its_window():
    inj = FaultInjector(faults_from_dict({'bump': [1.0, 1.2, 40.0]}))
    assert inj.tool_push(0.99) is None and inj.tool_push(1.2) is None
    assert inj.tool_push(1.1) == (0.0, 0.0, 40.0)


def test_sweep_files_are_checked(tmp_path):
    for text, what in (('cases: 3', 'list'), ('cases: [{faults: {}}]', 'name'),
                       ('cases: [{name: a}, {name: a}]', 'twice'),
                       ('cases: [{name: a, colour: red}]', 'colour'),
                       ('cases: [{name: a}]\nextra: 1', 'extra'),
                       ('cases: [{name: a, faults: {state_loss: 2.0}}]', 'state_loss'),
                       ('cases: [{name: a, scenario: nope.yaml}]', 'scenario file nope.yaml')):
        path = tmp_path / 'bad.yaml'
        path.write_text(text)
        with pytest.raises((SweepError, FaultError), match=what):
            load_sweep(str(path))
    for name in ('ablation.yaml', 'faults.yaml'):
        duration, cases = load_sweep(os.path.join(ROOT, 'config', 'sweeps', name))
        assert duration == 20.0 and len(cases) > 10


def test_a_case_runs_on_its_own_scenario_file():
    """scenario: FILE (config/scenarios/) gives the case that file's mapping, not the sweep's."""
    paper = os.path.join(ROOT, 'config', 'scenarios', 'paper.yaml')
    controller = os.path.join(ROOT, 'config', 'controller.yaml')
    case = {'name': 'eight', 'scenario': 'figure_eight.yaml'}
    job = case_job(case, 0.2, {'not': 'used'}, paper, controller)
    assert job[1]['desired']['path'] == 'lemniscate'
    assert case_job({'name': 'paper'}, 0.2, {'the': 'sweep'}, paper, controller)[1] == \
        {'the': 'sweep'}


def test_a_tiny_sweep_writes_its_table(tmp_path):
    path = tmp_path / 'sweep.yaml'
    path.write_text('duration: 0.2\ncases:\n  - name: nominal\n'
                    '  - name: noisy\n    faults: {force_noise_std: 0.5}\n'
                    '  - name: printed law\n    controller: controller_paper.yaml\n')
    out = tmp_path / 'out'
    text = run_sweep(str(path), str(out), os.path.join(ROOT, 'config', 'scenarios', 'paper.yaml'),
                     os.path.join(ROOT, 'config', 'controller.yaml'), jobs=1)
    assert text.count('\n') == 4 and '| noisy |' in text
    data = json.loads((out / 'sweep.json').read_text())
    assert set(data) == {'nominal', 'noisy', 'printed law'}
    assert data['printed law']['variant'] == 'paper'
    assert data['nominal']['sim_seconds'] == pytest.approx(0.2)
    assert (out / 'noisy' / 'metrics.json').exists()
