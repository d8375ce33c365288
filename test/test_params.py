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

"""The shipped controller files are the schema's two variants."""

import os

from mobman_control.params import load_config, paper_values, SCHEMA, to_yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _body(path):
    with open(path, encoding='utf-8') as f:
        lines = f.read().splitlines()
    return lines[lines.index('controller:'):]


def test_controller_yaml_is_the_default_variant():
    path = os.path.join(ROOT, 'config', 'controller.yaml')
    assert load_config(path).variant == 'default'
    assert _body(path) == to_yaml({s.name: s.default for s in SCHEMA}).splitlines()


def test_controller_paper_yaml_is_the_printed_law():
    path = os.path.join(ROOT, 'config', 'controller_paper.yaml')
    config = load_config(path)
    assert config.variant == 'paper'
    assert not config.saturate_efforts and config.use_tau_h and config.k0 == 30.0
    assert _body(path) == to_yaml(paper_values()).splitlines()
