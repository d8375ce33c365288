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

"""The task file mobman-demo hands the controller node, for each kind of law."""

from mobman_experiment.demo import write_controller_task
from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import load_scenario
from mobman_sim.share import package_file
import pytest
import yaml

pytestmark = pytest.mark.ros

SCENARIO = package_file('config', 'scenarios', 'circle_offset.yaml')


def _values(path):
    with open(path, encoding='utf-8') as f:
        return yaml.safe_load(f)['controller']['ros__parameters']


def test_the_task_is_the_scenarios_and_the_adaptive_law_gets_no_model(tmp_path):
    values = _values(write_controller_task(SCENARIO, str(tmp_path / 'task.yaml'),
                                           package_file('config', 'controller.yaml')))
    assert values['desired.center_x'] == 3.0 and values['surface.model'] == 'paraboloid'
    assert 'model_urdf' not in values and not (tmp_path / 'model.urdf').exists()


def test_computed_torque_is_handed_the_true_plant(tmp_path):
    """As mobman-experiment does: the scenario's URDF beside the task, and its alpha."""
    ct = package_file('config', 'controller_computed_torque.yaml')
    values = _values(write_controller_task(SCENARIO, str(tmp_path / 'task.yaml'), ct))
    scenario = load_scenario(SCENARIO)
    assert values['model_urdf'] == str(tmp_path / 'model.urdf')
    assert (tmp_path / 'model.urdf').read_text() == generate_urdf(scenario.robot)
    assert values['surface_initial'] == scenario.surface.alpha
