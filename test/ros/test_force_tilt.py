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
force_tilt over DDS: the simulator's ~/imu paired with the state, as in process.

The controller with force_tilt waits for the base's attitude (sensor_msgs/Imu)
with each state; mobman-demo's graph turns the simulator's publish_imu on
for it. The run over two processes must record what the in-process runner
does, float for float, and the attitude must change the run (it is used).
"""

import os

from mobman_control.law_setup import law_setup
from mobman_control.params import load_config
from mobman_experiment.demo import fill_recorder
from mobman_experiment.runner import run
from mobman_sim.scenario import load_scenario
from mobman_sim.share import package_file
import numpy as np
import pytest
from ros_fixtures import domain_id
from ros_fixtures import run_over_ros_logged

pytestmark = pytest.mark.ros

SCENARIO = package_file('config', 'scenarios', 'paper.yaml')
DURATION = 1.0


@pytest.fixture(scope='module')
def tilted(tmp_path_factory):
    """Run DURATION s over DDS with force_tilt; return (recorder of it, scenario, config)."""
    folder = tmp_path_factory.mktemp('force_tilt')
    text = open(package_file('config', 'controller.yaml')).read()
    assert text.count('force_tilt: false') == 1
    controller = os.path.join(folder, 'controller_tilt.yaml')
    with open(controller, 'w') as f:
        f.write(text.replace('force_tilt: false', 'force_tilt: true'))
    scenario, config = load_scenario(SCENARIO), load_config(controller)
    assert config.force_tilt
    steps = int(round(DURATION / scenario.dt))
    recorder, _ = run_over_ros_logged(SCENARIO, controller, steps, domain_id(32), folder)
    _, reference, dt = law_setup(scenario)
    rec = fill_recorder(recorder.ordered(steps), reference, dt, config.contact_threshold)
    return rec, scenario, config


def test_the_tilted_run_over_dds_is_the_in_process_one(tilted):
    rec, scenario, config = tilted
    result = run(scenario, config, duration=DURATION, record_every=10)
    a, b = rec.as_matrix(), result.recorder.as_matrix()
    assert a.shape == b.shape
    assert np.array_equal(a, b, equal_nan=True), np.nanmax(np.abs(a - b))


def test_the_attitude_changes_the_run(tilted):
    """Without force_tilt the same second differs: the IMU's attitude reached the law."""
    rec, scenario, config = tilted
    level = run(scenario, load_config(package_file('config', 'controller.yaml')),
                duration=DURATION, record_every=10)
    a, b = rec.as_matrix(), level.recorder.as_matrix()
    assert a.shape == b.shape
    assert not np.array_equal(a, b, equal_nan=True)
