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
The simulator's fault-injection mode (parameter ``faults``) over DDS.

A bad value is refused naming the key; lost states do not stall lockstep
and the faulted run is the in-process loop with the same injector, bit for
bit; a force bias and a state delay reach the published messages exactly.
Every wait has a timeout.
"""

import subprocess
import sys

from geometry_msgs.msg import WrenchStamped
from mobman_control.law import ForceMotionLaw
from mobman_control.law_setup import law_setup
from mobman_control.params import load_config
from mobman_experiment.runner import measurement_of
from mobman_ros.controller_node import ControllerNode
from mobman_ros.interface import STATE_FIELDS
from mobman_ros.sim_node import SimNode
from mobman_sim.scenario import load_scenario
from mobman_sim.sensor_faults import FaultInjector
from mobman_sim.sensor_faults import faults_from_dict
from mobman_sim.sensor_faults import parse_faults
from mobman_sim.sensors import read_sensors
from mobman_sim.share import package_file
from mobman_sim.world import World
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_fixtures import domain_id
from ros_fixtures import executor_with
from ros_fixtures import ros_context
from ros_fixtures import ros_env
from ros_fixtures import spin_until
from ros_fixtures import WAIT_FOR_EVERY_COMMAND
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.ros

SCENARIO = package_file('config', 'scenarios', 'paper.yaml')
CONTROLLER = package_file('config', 'controller.yaml')
SIM_REMAPS = ['--ros-args', '-r', 'joint_states:=/sim/joint_states', '-r', 'odom:=/sim/odom',
              '-r', 'wrench:=/sim/wrench', '-r', 'imu:=/sim/imu',
              '-r', '~/effort_commands:=/sim/effort_commands']


@pytest.mark.parametrize('text, match', [
    ('{state_loss: 1.5}', r'faults\.state_loss'),
    ('{state_delay: 1.5}', r'faults\.state_delay'),
    ('{force_bias: [1.0, 2.0]}', r'faults\.force_bias'),
    ('{force_bias: [a, b, c]}', r'faults\.force_bias'),
    ('{force_bias: 3.0}', r'faults\.force_bias'),
    ('{force_noise_std: abc}', r'faults\.force_noise_std'),
    ('{force_drop: [1.0, x]}', r'faults\.force_drop'),
    ('{bump: [0.2, 0.1, 5.0]}', r'faults\.bump'),
    ('{seed: true}', r'faults\.seed'),
    ('{state_los: 0.2}', r'unknown key.*state_los'),
    ('[0.2]', r'faults: expected a mapping'),
    ('{state_loss: [', r'faults: not valid YAML'),
])
def test_bad_faults_value_is_refused_naming_the_key(text, match):
    """parse_faults (and so the node) refuses it with a ValueError naming the key."""
    with pytest.raises(ValueError, match=match):
        parse_faults(text)


def test_empty_faults_are_the_nominal_node():
    """'' and {} mean no injector; a mapping gives the Faults of faults_from_dict."""
    assert parse_faults('') is None and parse_faults('{}') is None
    assert parse_faults('{seed: 3}') is None                  # nothing goes wrong
    assert parse_faults('{force_noise_std: 0.5, state_loss: 0.2}') == faults_from_dict(
        {'force_noise_std': 0.5, 'state_loss': 0.2})
    with ros_context(domain_id(4)) as context:
        sim = SimNode(context=context, parameter_overrides=[Parameter('mode', value='realtime')])
        try:
            assert sim._inject is None and 'faulted_steps' not in sim.counters
        finally:
            sim.destroy_node()


def test_sim_refuses_to_start_with_a_bad_faults_value():
    """A node given a bad value does not start; the error names the key."""
    with ros_context(domain_id(5)) as context:
        with pytest.raises(ValueError, match=r'faults\.state_loss: must be in \[0, 1\)'):
            SimNode(context=context, parameter_overrides=[
                Parameter('faults', value='{state_loss: 2.0}')])
    proc = subprocess.run(
        [sys.executable, '-m', 'mobman_ros.sim_node', '--ros-args', '-p',
         "faults:='{force_bias: [1.0, 2.0]}'"], env=ros_env(domain_id(5)),
        capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2
    assert 'faults.force_bias: expected 3 numbers' in proc.stderr, proc.stderr
    assert 'Traceback' not in proc.stdout + proc.stderr, proc.stderr
    assert 'sim ready' not in proc.stdout + proc.stderr


def reference_taus(faults_text, steps):
    """Return the law's efforts of the in-process loop with the same injector, per state."""
    scenario = load_scenario(SCENARIO)
    config = load_config(CONTROLLER)
    geometry, reference, dt = law_setup(scenario)
    law = ForceMotionLaw(config, geometry, reference, dt)
    inject = FaultInjector(parse_faults(faults_text))
    taus, tau = [], np.zeros(5)
    with World(scenario) as world:
        for _ in range(steps):
            r = read_sensors(world)
            world.push_tool(inject.tool_push(r.t))
            received = inject(r)
            if received is not None:
                tau = law.step(measurement_of(received, geometry.tool_mass, config.force_tilt))
                taus.append(tau)
            world.apply_efforts(tau)
            world.step()
    return np.array(taus)


def test_lost_states_do_not_stall_lockstep_and_the_run_is_the_runners():
    """
    With state_loss the controller answers fewer states than steps, nothing waits.

    The sim steps at once through a lost step with the held command, so the
    efforts the controller publishes are those of the in-process loop with the
    same FaultInjector, bit for bit.
    """
    text = '{state_loss: 0.2, force_noise_std: 0.3, seed: 7}'
    with ros_context(domain_id(6)) as context:
        sim = SimNode(context=context, parameter_overrides=[Parameter('faults', value=text),
                                                            WAIT_FOR_EVERY_COMMAND])
        controller = ControllerNode(
            context=context, cli_args=SIM_REMAPS + ['--params-file', CONTROLLER],
            parameter_overrides=[Parameter('use_sim_time', value=True)])
        rec = Node('state_recorder', context=context)
        states = []
        rec.create_subscription(Float64MultiArray, '/controller/state',
                                lambda m: states.append(list(m.data)), 10000)
        with executor_with(context, sim, controller, rec) as executor:
            assert spin_until(executor, lambda: sim.world.t >= 0.3 - 1e-9, 25.0), \
                f'lockstep stalled at t = {sim.world.t}'
            steps = sim.counters['steps']
            assert spin_until(executor, lambda: len(states) >= controller.cycles, 2.0)
            c = sim.counters
            assert c['lockstep_timeouts'] == 0 and c['command_timeouts'] == 0
            assert 0.1 * steps < c['faulted_steps'] < 0.3 * steps
            assert c['states_lost'] == c['faulted_steps']
            assert c['states_lost'] == sim._inject.lost
            assert controller.cycles < steps
            assert abs(controller.cycles + c['faulted_steps'] - steps) <= 1
            assert sum(controller.refused.values()) == 0, controller.refused
    i, j = STATE_FIELDS.index('tau_l'), STATE_FIELDS.index('tau_3') + 1
    tau = np.array([s[i:j] for s in states])
    ref = reference_taus(text, steps)
    n = min(len(tau), len(ref))
    assert n >= controller.cycles - 1
    assert np.array_equal(tau[:n], ref[:n]), np.abs(tau[:n] - ref[:n]).max()


class Answerer(Node):
    """
    A stand-in controller: answers each state stamp once with zero efforts.

    At each wrench it records the stamp and force published beside the sim's
    clock and what its world reads at that moment (the sim waits for the
    answer, so the world is still at the step that published it).
    """

    def __init__(self, context, sim):
        """Subscribe to the sim's state topics, publish to its command topic."""
        super().__init__('answerer', context=context)
        self.sim = sim
        self.rows = []                     # (stamp ns, clock ns, published, true force)
        self.pub = self.create_publisher(Float64MultiArray, '/sim/effort_commands', 1)
        self.subs = [self.create_subscription(JointState, '/sim/joint_states',
                                              lambda m: None, 1),
                     self.create_subscription(Odometry, '/sim/odom', lambda m: None, 1),
                     self.create_subscription(WrenchStamped, '/sim/wrench', self._on_wrench, 1)]

    def _on_wrench(self, msg):
        ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if self.rows and self.rows[-1][0] == ns:
            return                         # sent again while waiting: answered already
        clock = self.sim._clock_msg.clock
        f = msg.wrench.force
        self.rows.append((ns, clock.sec * 1_000_000_000 + clock.nanosec, (f.x, f.y, f.z),
                          read_sensors(self.sim.world).wrench_force))
        self.pub.publish(Float64MultiArray(data=[0.0] * 5))


def run_answered(faults, steps, domain):
    """Run the sim in lockstep with ``faults`` for ``steps`` steps; return (sim counters, rows)."""
    with ros_context(domain) as context:
        sim = SimNode(context=context, parameter_overrides=[Parameter('faults', value=faults),
                                                            WAIT_FOR_EVERY_COMMAND])
        answerer = Answerer(context, sim)
        with executor_with(context, sim, answerer) as executor:
            assert spin_until(executor, lambda: sim.counters['steps'] >= steps, 20.0), \
                f'lockstep stalled at step {sim.counters["steps"]}'
            return dict(sim.counters), list(answerer.rows), sim.dt


def test_force_bias_is_added_to_the_published_wrench():
    """The published wrench is the true one plus force_bias; stamps are the sim clock."""
    bias = (1.5, -2.0, 0.25)
    counters, rows, _ = run_answered(f'{{force_bias: {list(bias)}}}', 50, domain_id(7))
    assert counters['faulted_steps'] == 0 and counters['lockstep_timeouts'] == 0
    assert len(rows) >= 50
    for ns, clock_ns, published, true in rows:
        assert ns == clock_ns
        assert np.subtract(published, true) == pytest.approx(bias, abs=1e-9)
        assert published != true


def test_state_delay_stamps_lag_the_sim_clock_by_the_delay():
    """
    state_delay d: every published stamp is d steps behind /clock, with that step's data.

    The first d steps publish no state: the sim steps through them without waiting.
    """
    d = 3
    counters, rows, dt = run_answered(f'{{state_delay: {d}}}', 40, domain_id(8))
    dt_ns = round(dt * 1e9)
    assert counters['faulted_steps'] == d and counters['lockstep_timeouts'] == 0
    assert counters['states_delayed'] >= 40 - d
    assert [clock_ns - ns for ns, clock_ns, _, _ in rows] == [d * dt_ns] * len(rows)
    assert rows[0][0] == 0 and rows[0][1] == d * dt_ns
    true_at = {clock_ns: true for _, clock_ns, _, true in rows}
    checked = 0
    for ns, _, published, _ in rows:
        if ns in true_at:                  # the step's own true force, d steps later
            assert published == true_at[ns]
            checked += 1
    assert checked >= len(rows) - d


def test_demo_refuses_bad_faults_before_starting_a_process(tmp_path, capsys):
    """mobman-demo --faults with a bad value exits 2 naming the key; nothing is written."""
    from mobman_experiment import demo
    out = tmp_path / 'demo'
    assert demo.main(['--faults', '{state_loss: 1.5}', '--out', str(out), '--no-figures']) == 2
    assert 'faults.state_loss' in capsys.readouterr().err
    assert not out.exists()


def test_demo_faults_over_dds_record_what_the_runner_records(tmp_path):
    """
    mobman-demo --faults: the simulator node injects, the rows equal mobman-experiment's.

    Force noise and a sensor bias reach the controller on every step, so the
    two-process run and the in-process run with the same faults record
    the same floats (docs/reliability.md, the same faults over DDS).
    """
    from mobman_experiment import demo
    from mobman_experiment.recorder import read_csv
    from mobman_experiment.runner import run
    text = '{force_noise_std: 0.5, force_bias: [0.3, 0.0, 0.0], seed: 4}'
    out = tmp_path / 'demo'
    code = demo.main(['--faults', text, '--out', str(out), '--no-figures', '--no-progress',
                      '--duration', '0.3', '--timeout', '90',
                      '--domain-id', str(domain_id(23))])
    assert code == 0, (out / 'sim.log').read_text() if (out / 'sim.log').exists() else code
    assert 'faults:' in (out / 'sim_params.yaml').read_text()
    ros = read_csv(str(out / 'timeseries.csv'))
    result = run(load_scenario(SCENARIO), load_config(CONTROLLER), duration=0.3,
                 faults=faults_from_dict({'force_noise_std': 0.5, 'force_bias': [0.3, 0.0, 0.0],
                                          'seed': 4}))
    mine = result.recorder.as_arrays()
    assert set(ros) == set(mine)
    for key in mine:
        assert np.array_equal(ros[key], mine[key], equal_nan=True), key
    assert not np.array_equal(ros['force'], run(load_scenario(SCENARIO),
                                                load_config(CONTROLLER),
                                                duration=0.3).recorder.as_arrays()['force'])
