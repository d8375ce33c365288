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

from diagnostic_msgs.msg import DiagnosticStatus
from mobman_control.law_setup import law_setup
from mobman_control.params import load_config
from mobman_experiment.demo import fill_recorder
from mobman_experiment.runner import run
from mobman_ros.controller_node import ControllerNode
from mobman_sim.scenario import load_scenario
from mobman_sim.sensors import read_sensors
from mobman_sim.share import package_file
from mobman_sim.world import World
import numpy as np
import pytest
from rclpy.parameter import Parameter
from ros_fixtures import domain_id
from ros_fixtures import executor_with
from ros_fixtures import ros_context
from ros_fixtures import run_over_ros_logged
from ros_fixtures import spin_for
from ros_fixtures import spin_until
from test_nodes import connected
from test_nodes import GRAPH_START_NS
from test_nodes import next_stamp
from test_nodes import Probe
from test_nodes import send_and_wait
from test_nodes import set_graph_time

pytestmark = pytest.mark.ros

SCENARIO = package_file('config', 'scenarios', 'paper.yaml')
DURATION = 1.0


@pytest.fixture(scope='module')
def tilted(tmp_path_factory):
    """Run DURATION s over DDS with force_tilt (the default): (recorder, scenario, config)."""
    folder = tmp_path_factory.mktemp('force_tilt')
    controller = package_file('config', 'controller.yaml')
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
    level = run(scenario, load_config(package_file('config', 'controller.yaml'),
                                      overrides={'force_tilt': False}),
                duration=DURATION, record_every=10)
    a, b = rec.as_matrix(), level.recorder.as_matrix()
    assert a.shape == b.shape
    assert not np.array_equal(a, b, equal_nan=True)


@pytest.fixture
def readings():
    """Return the sensor readings of the paper scenario at t = 0 (its attitude too)."""
    with World(load_scenario(SCENARIO)) as world:
        return read_sensors(world)


@pytest.fixture
def tilt_graph():
    """Yield (executor, controller, probe): a controller with force_tilt on /probe/*."""
    with ros_context(domain_id(33)) as context:
        args = ['--ros-args'] + [a for t in ('joint_states', 'odom', 'wrench', 'imu')
                                 for a in ('-r', f'{t}:=/probe/{t}')]
        sim_time = [Parameter('use_sim_time', value=True)]
        controller = ControllerNode(context=context, cli_args=args, parameter_overrides=[
            *sim_time, Parameter('force_tilt', value=True)])
        probe = Probe(context, parameter_overrides=sim_time)   # each state set with its Imu
        set_graph_time(controller, probe, GRAPH_START_NS)
        with executor_with(context, controller, probe) as executor:
            assert spin_until(executor, connected(probe.js_pub, probe.odom_pub,
                                                  probe.wrench_pub, probe.imu_pub))
            assert spin_until(executor, lambda: controller._cmd_pub.get_subscription_count())
            yield executor, controller, probe


def test_a_controller_with_force_tilt_answers_a_state_with_its_imu(tilt_graph, readings):
    executor, controller, probe = tilt_graph
    tau = send_and_wait(executor, probe, readings)
    assert any(v != 0.0 for v in tau) and controller.cycles == 1


def test_without_its_imu_the_state_waits_and_the_hint_says_why(tilt_graph, readings):
    """No Imu for a stamp: no answer; the wiring hint names imu and publish_imu."""
    executor, controller, probe = tilt_graph
    for _ in range(3):
        probe.publish_state(readings, stamp=next_stamp(probe), imu_frame=None)
        spin_for(executor, 0.1)
    assert probe.commands == [] and controller.cycles == 0
    text = controller._wiring_text()
    assert '/probe/imu' in text and 'publish_imu' in text


@pytest.mark.parametrize('kwargs, kind, words', [
    ({'imu_frame': 'imu_link'}, 'wrong_frame', "imu in frame 'imu_link'"),
    ({'attitude': (0.0, 0.0, 0.0, 2.0)}, 'non_finite', 'not a unit quaternion'),
])
def test_a_bad_imu_is_refused_with_its_reason(tilt_graph, readings, kwargs, kind, words):
    """Zero efforts, the counter, the reason; a good set after it is answered."""
    executor, controller, probe = tilt_graph
    assert send_and_wait(executor, probe, readings, **kwargs) == [0.0] * 5
    assert controller.refused[kind] == 1
    level, message = controller.status
    assert level == DiagnosticStatus.ERROR and words in message, message
    assert controller.cycles == 0
    tau = send_and_wait(executor, probe, readings)
    assert any(v != 0.0 for v in tau) and controller.cycles == 1
