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
mobman-bench --quick --json writes every figure of the issue (no timing asserted).

The loop over DDS is skipped here (--no-dds): its keys must then be null
with a reason. Nothing is compared with a time budget; the machine is shared.
"""

import json
import math
import subprocess
import sys

from mobman_experiment.bench import DTS_MS, KEYS
import pytest

DDS_KEYS = ('dds_rtf', 'dds_cycle_ms_p50', 'dds_cycle_ms_p99', 'dds_cycle_ms_max',
            'dds_to_inprocess_ratio')


@pytest.fixture(scope='module')
def figures(tmp_path_factory):
    path = tmp_path_factory.mktemp('bench') / 'bench.json'
    out = subprocess.run([sys.executable, '-m', 'mobman_experiment.bench', '--quick',
                          '--no-dds', '--json', str(path)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert 'law' in out.stdout and 'goals:' in out.stdout
    with open(path, encoding='utf-8') as f:
        return json.load(f)


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def test_every_key_of_the_issue_is_there(figures):
    for key in KEYS:
        assert key in figures, key


def test_in_process_figures_are_numbers(figures):
    for key in KEYS:
        if key in DDS_KEYS or key == 'rtf_by_dt':
            continue
        assert _number(figures[key]) and figures[key] > 0.0, key
    assert sorted(figures['rtf_by_dt']) == sorted(f'{dt:g}' for dt in DTS_MS)
    assert all(_number(v) and v > 0.0 for v in figures['rtf_by_dt'].values())
    shares = (figures['share_physics'], figures['share_law'], figures['share_other'])
    assert all(0.0 <= s <= 1.0 for s in shares)
    assert math.isclose(sum(shares), 1.0)


def test_dds_is_null_with_a_reason_when_not_measured(figures):
    for key in DDS_KEYS:
        assert figures[key] is None or _number(figures[key]), key
    if figures['dds_rtf'] is None:
        assert all(figures[key] is None for key in DDS_KEYS)
        assert isinstance(figures['dds_reason'], str) and figures['dds_reason']


def test_machine_and_goals_are_recorded(figures):
    m = figures['machine']
    assert m['nproc'] >= 1 and m['cpu'] and m['python'] and m['pybullet']
    assert len(figures['goals']) == 5
    assert figures['quick'] is True and 'memory_note' in figures
