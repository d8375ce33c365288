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

"""The shipped parameter files and docs tables are what the schema generates."""

import os

from mobman_control.params import load_config
from mobman_control.params import load_parameters
from mobman_control.params import node_schema
from mobman_control.params_docs import shipped_files
from mobman_control.params_docs import with_tables
import pytest
from repo_paths import ROOT


@pytest.mark.parametrize('rel', sorted(shipped_files()))
def test_shipped_file_is_the_generated_one(rel):
    """config/*.yaml are python -m mobman_control.params_docs's output, byte for byte."""
    with open(os.path.join(ROOT, rel), encoding='utf-8') as f:
        assert f.read() == shipped_files()[rel], f'regenerate {rel}'


def test_docs_tables_are_the_generated_ones():
    """docs/ros.md holds the tables the schema makes, for both nodes."""
    with open(os.path.join(ROOT, 'docs', 'ros.md'), encoding='utf-8') as f:
        text = f.read()
    assert with_tables(text) == text, 'regenerate the tables of docs/ros.md'
    for spec in node_schema('controller') + node_schema('sim'):
        assert f'`{spec.name}`' in text


def test_controller_yaml_is_the_default_variant():
    """Every law entry at its default; the node's own at theirs."""
    path = os.path.join(ROOT, 'config', 'controller.yaml')
    assert load_config(path).variant == 'default'
    values = load_parameters(path, 'controller')
    assert set(values) == {s.name for s in node_schema('controller')}
    assert all(values[s.name] == s.default for s in node_schema('controller')
               if s.scope == 'controller')


def test_controller_paper_yaml_is_the_printed_law():
    """Every fix off, the paper's gains."""
    path = os.path.join(ROOT, 'config', 'controller_paper.yaml')
    config = load_config(path)
    assert config.variant == 'paper'
    assert not config.saturate_efforts and config.use_tau_h and config.k0 == 30.0


def test_sim_yaml_holds_every_sim_parameter_at_its_default():
    """config/sim.yaml: the simulator's entries and nothing else."""
    values = load_parameters(os.path.join(ROOT, 'config', 'sim.yaml'), 'sim')
    assert values == {s.name: s.default for s in node_schema('sim')}
