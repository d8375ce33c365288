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

"""The controller's robot and task: parameters of its own, the scenario's numbers."""

from mobman_control.law_setup import controller_values
from mobman_control.law_setup import law_from_values
from mobman_control.law_setup import law_setup
from mobman_control.params import node_schema
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
import pytest

TASK = tuple(s for s in node_schema('controller')
             if s.name.startswith(('robot.', 'desired.')) or s.name == 'control_period')


def test_every_task_value_is_a_read_only_controller_parameter():
    """robot.*, desired.* and control_period: read-only schema entries, scenario names."""
    paper = controller_values(load_scenario(paper_scenario_path()))
    assert {s.name for s in TASK} == set(paper)
    assert all(not s.live and s.scope == 'controller' for s in TASK)


def test_the_defaults_are_the_paper_scenario():
    """A controller started without a task file drives the paper's robot and circle."""
    paper = controller_values(load_scenario(paper_scenario_path()))
    assert {s.name: s.default for s in TASK} == paper


def test_one_description_for_both_sides():
    """An override of the scenario reaches the law through the same values."""
    s = load_scenario(paper_scenario_path(), {'robot.wheel_radius': 0.45,
                                              'desired.force': 12.0})
    geometry, reference, dt = law_setup(s)
    assert geometry.r == 0.45 and reference.force == 12.0 and dt == s.dt
    assert law_from_values(controller_values(s)) == (geometry, reference, dt)


@pytest.mark.parametrize('key, value, words', [
    ('desired.center_x', 1.0, 'desired.center_x'),
    ('desired.center_y', -0.5, 'desired.center_y'),
    ('desired.rate', 0.0, 'desired.rate'),
])
def test_a_task_the_law_cannot_track_is_refused_naming_the_key(key, value, words):
    """A circle off the origin, or one that does not turn: ValueError, before any run."""
    values = controller_values(load_scenario(paper_scenario_path()))
    values[key] = value
    with pytest.raises(ValueError, match=words):
        law_from_values(values)
