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
Every bad --set, --faults or file ends in exit 2 with the key named, in every command.

mobman_experiment.inputs is the one reader; the commands' main() functions
are called directly (no run starts: the inputs are refused first).
"""

from mobman_experiment import bench
from mobman_experiment import cli
from mobman_experiment import demo
from mobman_experiment.inputs import InputError
from mobman_experiment.inputs import load_inputs
from mobman_experiment.inputs import split_overrides
from mobman_sim.share import package_file
import pytest

SCENARIO = package_file('config', 'scenarios', 'paper.yaml')
CONTROLLER = package_file('config', 'controller.yaml')

BAD = [
    (['--faults', '{force_noise_std: abc}'], 'force_noise_std'),
    (['--faults', '{force_bias: [1, 2]}'], 'force_bias'),
    (['--faults', '{state_delay: 1.5}'], 'state_delay'),
    (['--faults', '{no_such_fault: 1}'], 'no_such_fault'),
    (['--faults', '{bump: [2, 1, 3]}'], 'bump'),
    (['--faults', '[1, 2'], 'faults'),
    (['--set', 'k0=abc'], 'k0'),
    (['--set', 'k_sigma=[1, 2]'], 'k_sigma'),
    (['--set', 'surface.alpha=abc'], 'surface.alpha'),
    (['--set', 'no_equals_sign'], 'KEY=VALUE'),
    (['--controller', '/nonexistent/controller.yaml'], 'controller.yaml'),
]


@pytest.mark.parametrize('args, key', BAD, ids=[a[1] for a, _ in BAD])
def test_experiment_refuses_naming_the_key(args, key, tmp_path, capsys):
    """mobman-experiment: exit 2, one line naming the key, nothing run."""
    assert cli.main(args + ['--out', str(tmp_path), '--no-figures', '--no-progress']) == 2
    err = capsys.readouterr().err
    assert err.startswith('mobman-experiment: ') and key in err, err
    assert 'Traceback' not in err
    assert not (tmp_path / 'metrics.json').exists()


@pytest.mark.parametrize('args, key', [b for b in BAD if b[0][0] != '--set'],
                         ids=[a[1] for a, _ in BAD if a[0] != '--set'])
def test_demo_refuses_naming_the_key(args, key, tmp_path, capsys):
    """mobman-demo: the same reader, the same refusal, before any process starts."""
    assert demo.main(args + ['--out', str(tmp_path), '--no-figures', '--no-progress']) == 2
    err = capsys.readouterr().err
    assert err.startswith('mobman-demo: ') and key in err, err


def test_bench_refuses_a_bad_file(tmp_path, capsys):
    """mobman-bench: a broken controller file is refused before any measurement."""
    bad = tmp_path / 'c.yaml'
    bad.write_text('controller:\n  ros__parameters:\n    k0: -1.0\n')
    assert bench.main(['--controller', str(bad), '--no-dds', '--quick']) == 2
    err = capsys.readouterr().err
    assert err.startswith('mobman-bench: ') and 'k0' in err, err


def test_good_inputs_load():
    """The shipped files with an override of each kind load into RunInputs."""
    got = load_inputs(SCENARIO, CONTROLLER, ['k0=4.0', 'surface.alpha=0.06'],
                      '{force_noise_std: 0.5}')
    assert got.config.k0 == 4.0 and got.scenario.surface.alpha == 0.06
    assert got.faults.force_noise_std == 0.5
    assert load_inputs(SCENARIO, CONTROLLER).faults is None


def test_overrides_go_to_their_side():
    """A law parameter by name or controller.NAME, anything else to the scenario."""
    assert split_overrides(['k0=1.5', 'controller.k1=2', 'scenario.dt=0.002',
                            'surface.alpha=0.07']) == (
        {'k0': 1.5, 'k1': 2}, {'dt': 0.002, 'surface.alpha': 0.07})
    with pytest.raises(InputError, match='KEY=VALUE'):
        split_overrides(['=3'])


@pytest.mark.parametrize('niceness', ['-1', '20'])
def test_demo_refuses_a_bag_niceness_out_of_range(niceness, tmp_path, capsys):
    """--bag-niceness is a Linux niceness increment, 0 to 19: anything else, exit 2."""
    assert demo.main(['--bag', '--bag-niceness', niceness, '--out', str(tmp_path),
                      '--no-figures', '--no-progress']) == 2
    err = capsys.readouterr().err
    assert err.startswith('mobman-demo: --bag-niceness') and niceness in err, err
    assert not (tmp_path / 'bag').exists()


def test_demo_refuses_an_unknown_bag_reliability(tmp_path, capsys):
    """--bag-reliability takes reliable or best_effort: anything else, exit 2 naming both."""
    with pytest.raises(SystemExit) as stop:
        demo.main(['--bag', '--bag-reliability', 'lossy', '--out', str(tmp_path)])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert '--bag-reliability' in err and 'best_effort' in err and 'Traceback' not in err
    assert not (tmp_path / 'bag').exists()


@pytest.mark.parametrize('args', [['--recording', '0'], ['--recording', '2', '--duration', '0']])
def test_bench_refuses_a_recording_run_of_nothing(args, capsys):
    """mobman-bench --recording: at least one round of a positive duration."""
    assert bench.main(args) == 2
    assert capsys.readouterr().err.startswith('mobman-bench: --recording')
