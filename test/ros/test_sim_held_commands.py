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
The realtime simulator counts the steps that ran on a held command.

The test takes the wall-clock timer away from the simulator and steps it
itself, so which step had a fresh command is what the test makes it, not
what the host's load makes it.
"""

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from mobman_ros.sim_node import HeldSteps
from mobman_ros.sim_node import SimNode
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_fixtures import domain_id
from ros_fixtures import executor_with
from ros_fixtures import ros_context
from ros_fixtures import spin_until
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.ros

COMMAND = [0.5, 0.5, 0.0, 0.0, 1.0]


def test_held_steps_is_a_sliding_window():
    """The share counts the steps so far, then only the last ``size``."""
    w = HeldSteps(4)
    assert (w.share, w.count) == (0.0, 0)
    w.add(True)
    assert (w.share, w.count) == (1.0, 1)
    for held in (False, False, False):
        w.add(held)
    assert (w.share, w.count) == (0.25, 4)
    w.add(False)                       # the held step leaves the window
    assert (w.share, w.count) == (0.0, 4)
    w.add(True)
    w.add(True)
    assert w.share == 0.5


@pytest.fixture
def driven_sim():
    """Yield (executor, sim, probe): a realtime sim whose steps the test takes."""
    with ros_context(domain_id(28)) as context:
        sim = SimNode(context=context, parameter_overrides=[
            Parameter('mode', value='realtime'), Parameter('command_timeout', value=0.0),
            Parameter('held_command_window', value=0.01),          # 10 steps
            Parameter('held_command_warn_share', value=0.25)])
        sim.step_timer.cancel()
        probe = Node('held_probe', context=context)
        probe.pub = probe.create_publisher(Float64MultiArray, '/sim/effort_commands', 10)
        probe.diagnostics = []
        probe.create_subscription(DiagnosticArray, '/diagnostics', lambda m: [
            probe.diagnostics.append(s) for s in m.status if 'simulator' in s.name], 10)
        with executor_with(context, sim, probe) as executor:
            assert spin_until(executor, lambda: probe.pub.get_subscription_count() > 0)
            yield executor, sim, probe


def command_then_step(executor, sim, probe):
    """Send one command, wait until the simulator has it, step once (a fresh step)."""
    n = sim.counters['commands']
    probe.pub.publish(Float64MultiArray(data=COMMAND))
    assert spin_until(executor, lambda: sim.counters['commands'] > n), 'command not received'
    sim._realtime_tick()


def values(status):
    return {kv.key: kv.value for kv in status.values}


def test_realtime_counts_steps_on_a_held_command_and_warns(driven_sim):
    """Held steps are counted; their share of the window turns the status WARN and back."""
    executor, sim, probe = driven_sim
    for _ in range(3):                 # no controller yet: zero efforts, held
        sim._realtime_tick()
    assert sim.counters['held_command_steps'] == 3
    command_then_step(executor, sim, probe)
    sim._realtime_tick()               # the same command again: held
    c = sim.counters
    assert (c['steps'], c['held_command_steps'], c['commands']) == (5, 4, 1)
    status = sim.diagnostic_status()
    assert status.level == DiagnosticStatus.WARN
    assert 'held command' in status.message and 'held_command_warn_share' in status.message
    kv = values(status)
    assert (kv['held_command_steps'], kv['held_command_share'],
            kv['held_command_window_steps']) == ('4', '0.8000', '5')

    for _ in range(10):                # a window of fresh steps: the share is 0 again
        command_then_step(executor, sim, probe)
    status = sim.diagnostic_status()
    assert status.level == DiagnosticStatus.OK, status.message
    kv = values(status)
    assert (kv['held_command_steps'], kv['held_command_share'],
            kv['held_command_window_steps']) == ('4', '0.0000', '10')

    sim._realtime_tick()
    sim._realtime_tick()               # 2 of 10 held: under the share of 0.25
    assert sim.diagnostic_status().level == DiagnosticStatus.OK
    sim._realtime_tick()               # 3 of 10: above it
    assert sim.diagnostic_status().level == DiagnosticStatus.WARN

    sim._publish_diagnostics()         # what /diagnostics carries
    assert spin_until(executor, lambda: probe.diagnostics), 'no diagnostics'
    published = probe.diagnostics[-1]
    assert published.level == DiagnosticStatus.WARN
    assert values(published)['held_command_share'] == '0.3000'


def test_the_warn_share_is_a_live_parameter(driven_sim):
    """held_command_warn_share set while running changes the level at once."""
    executor, sim, probe = driven_sim
    sim._realtime_tick()                                   # 1 of 1 held
    assert sim.diagnostic_status().level == DiagnosticStatus.WARN
    sim.set_parameters([Parameter('held_command_warn_share', value=1.0)])
    assert sim.held_warn_share == 1.0
    assert sim.diagnostic_status().level == DiagnosticStatus.OK
