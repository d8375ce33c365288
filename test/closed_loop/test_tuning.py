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

"""The tuning study (mobman_experiment.tuning): a tiny study end to end, and its refusals."""

import json

from mobman_experiment.tuning import load_study
from mobman_experiment.tuning import main
from mobman_experiment.tuning import StudyError
from mobman_sim.share import package_file
import pytest
import yaml


def _write(tmp_path, doc):
    path = tmp_path / 'study.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def test_a_tiny_study_runs_every_variant_on_the_same_cases(tmp_path, capsys):
    """Two variants of one group and a second group sharing the default: three outputs."""
    path = _write(tmp_path, {'samples': 2, 'seed': 3, 'duration': 0.3, 'groups': {
        'force loop': [{'name': 'default'}, {'name': 'k_lambda 1', 'set': ['k_lambda=1.0']}],
        'other': [{'name': 'default again'}]}})
    out = tmp_path / 'out'
    assert main(['--study', path, '--out', str(out), '--jobs', '1', '--no-progress']) == 0
    assert '| force loop | k_lambda 1 |' in capsys.readouterr().out
    doc = json.loads((out / 'tuning.json').read_text())
    rows = doc['groups']['force loop']
    assert [r['name'] for r in rows] == ['default', 'k_lambda 1']
    for r in rows + doc['groups']['other']:
        assert r['cases'] == 2 and sum(r[k] for k in ('passed', 'failed', 'diverged', 'tipped',
                                                      'infeasible')) <= 2
    # The default ran once: the second group's row is the first group's, to the bit.
    assert {k: v for k, v in doc['groups']['other'][0].items() if k != 'name'} == \
        {k: v for k, v in rows[0].items() if k != 'name'}
    assert sorted(p.name for p in (out / 'runs' / 'force_loop').iterdir()) == \
        ['default', 'k_lambda_1']
    assert not (out / 'runs' / 'other').exists()            # its default had run
    for name in ('tuning_force_loop.png', 'tuning_other.png', 'tuning.md'):
        assert (out / name).stat().st_size > 0


def test_the_shipped_study_loads():
    """config/sweeps/tuning.yaml: every group has a default (no set) and variants."""
    study = load_study(package_file('config', 'sweeps', 'tuning.yaml'))
    assert study['samples'] >= 16 and study['envelope'].endswith('standard.yaml')
    for variants in study['groups'].values():
        assert variants[0]['set'] == [] and all(v['set'] for v in variants[1:])


@pytest.mark.parametrize('doc, key', [
    ({'samples': 2, 'seed': 0}, 'groups'),
    ({'samples': 0, 'seed': 0, 'groups': {'g': [{'name': 'a'}]}}, 'samples'),
    ({'samples': 2, 'seed': -1, 'groups': {'g': [{'name': 'a'}]}}, 'seed'),
    ({'samples': 2, 'seed': 0, 'groups': {'g': []}}, 'groups.g'),
    ({'samples': 2, 'seed': 0, 'groups': {'g': [{'set': ['k0=1']}]}}, r'groups.g\[0\]'),
])
def test_bad_studies_name_the_key(tmp_path, doc, key):
    """A study without groups, with a bad count, or a variant without a name is refused."""
    with pytest.raises(StudyError, match=key):
        load_study(_write(tmp_path, doc))


def test_a_bad_set_value_exits_2_naming_it(tmp_path, capsys):
    """An unknown parameter in a variant's set is refused by the envelope, exit 2."""
    path = _write(tmp_path, {'samples': 1, 'seed': 0, 'duration': 0.1, 'groups': {
        'g': [{'name': 'bad', 'set': ['k_nope=1.0']}]}})
    assert main(['--study', path, '--out', str(tmp_path / 'o'), '--no-progress']) == 2
    assert 'k_nope' in capsys.readouterr().err
