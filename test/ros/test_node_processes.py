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
The node processes as ``ros2 run`` starts them: shutdown on a signal, wiring hints.

SIGINT and SIGTERM end them cleanly (status 0, no traceback), tried many
times while the lockstep loop runs (each trial waits for the log lines that
say it runs, not for a wall-clock delay) and alone while waiting for their
peer. Miswired, each says once what it waits for.
"""

import contextlib
import signal
import subprocess
import sys
import threading
import time

from mobman_ros.graph import controller_command
from mobman_ros.graph import sim_command
from mobman_sim.share import package_file
import pytest
from ros_fixtures import domain_id
from ros_fixtures import ros_env

pytestmark = pytest.mark.ros

CONTROLLER = package_file('config', 'controller.yaml')
SCENARIO = package_file('config', 'scenarios', 'paper.yaml')
SIGNALS = {'SIGINT': signal.SIGINT, 'SIGTERM': signal.SIGTERM}
#: What a clean shutdown never prints.
DIRTY = ('Traceback', 'context is invalid', 'Failed to publish', 'RCLError')


class Process:
    """A child process whose output is read line by line as it comes."""

    def __init__(self, argv, env):
        """Start ``argv`` with ``env``; drain its output in a thread."""
        self.proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self.lines = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line)

    def saw(self, words):
        """Return True once a line containing ``words`` has been printed."""
        return any(words in line for line in self.lines)

    def finish(self, timeout=30.0):
        """Wait for the end; return (status, output). Killed (and status None) if it hangs."""
        try:
            status = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            status = None
        self._reader.join(timeout=5.0)
        return status, ''.join(self.lines)


def wait_for(predicate, timeout=60.0):
    """Wait until ``predicate()`` holds (a condition, polled); False on timeout."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True


def assert_clean(status, out):
    """Status 0, and none of the words of an unclean end in the output."""
    assert status == 0, out[-2000:]
    dirty = [w for w in DIRTY if w in out]
    assert not dirty, out[-2000:]


@contextlib.contextmanager
def running_pair(domain):
    """
    Start a controller and a lockstep simulator; yield (controller, sim, results).

    The block runs once the loop does; results gets each process's (status,
    output) when the block ends (both waited for, killed if they hang).
    """
    env = ros_env(domain_id(domain))
    controller = Process(controller_command(CONTROLLER), env)
    sim = Process(sim_command(SCENARIO, ground_truth=False), env)
    results = []
    try:
        assert wait_for(lambda: controller.saw('state ok') and sim.saw('lockstep running')), \
            ''.join(controller.lines + sim.lines)[-2000:]
        yield controller, sim, results
    finally:
        results.extend(p.finish() for p in (controller, sim))


@pytest.mark.parametrize('trial', range(6))
def test_a_running_pair_stops_cleanly_on_a_signal(trial):
    """
    Both nodes in lockstep, signalled: SIGINT and SIGTERM, three times each.

    The simulator first, the controller first, or the simulator alone and the
    controller once the simulator has gone.
    """
    sig = (signal.SIGINT, signal.SIGTERM)[trial % 2]
    with running_pair(24) as (controller, sim, results):
        first, second = (sim, controller) if trial % 3 != 1 else (controller, sim)
        first.proc.send_signal(sig)
        if trial % 3 == 2:
            first.proc.wait(timeout=30.0)
        second.proc.send_signal(sig)
    for status, out in results:
        assert_clean(status, out)


@pytest.mark.parametrize('trial', range(4))
def test_a_running_pair_stops_cleanly_on_ctrl_c_under_launch(trial):
    """
    Each node gets SIGINT twice, a few ms apart, as Ctrl-C on ros2 launch sends it.

    The terminal signals its whole process group, launch then sends each
    node a SIGINT of its own: one request to stop (runtime.SIGNAL_GRACE),
    not an interrupt inside a running callback. The second signal comes
    after 20, 50, 100 or 200 ms (launch forwards it from its event loop).
    """
    with running_pair(25) as (controller, sim, results):
        nodes = (sim, controller) if trial % 2 == 0 else (controller, sim)
        for p in nodes:
            p.proc.send_signal(signal.SIGINT)
        time.sleep((0.02, 0.05, 0.1, 0.2)[trial])
        for p in nodes:
            p.proc.send_signal(signal.SIGINT)
    for status, out in results:
        assert_clean(status, out)


def test_a_second_signal_within_the_grace_is_the_same_request():
    """Within SIGNAL_GRACE of the first, a signal is ignored; after it, it interrupts."""
    from mobman_ros.runtime import StopRequest
    now = [100.0]
    stop = StopRequest(grace=1.0, clock=lambda: now[0])
    try:
        stop._on_signal(signal.SIGINT, None)
        assert stop.requested() and stop.signum == signal.SIGINT
        now[0] = 100.9
        stop._on_signal(signal.SIGINT, None)          # launch's own, just after
        assert stop.signum == signal.SIGINT
        now[0] = 101.2
        with pytest.raises(KeyboardInterrupt):
            stop._on_signal(signal.SIGTERM, None)     # a second request, later
    finally:
        stop.restore()
    patient = StopRequest(second_interrupts=False, grace=1.0, clock=lambda: now[0])
    try:
        patient._on_signal(signal.SIGTERM, None)
        now[0] = 500.0
        patient._on_signal(signal.SIGINT, None)       # mobman-demo: the first counts
        assert patient.signum == signal.SIGTERM
    finally:
        patient.restore()


@pytest.mark.parametrize('which', ['sim', 'controller'])
@pytest.mark.parametrize('name', sorted(SIGNALS))
def test_a_node_alone_stops_cleanly_on_a_signal(which, name):
    """A node waiting for its peer (nothing arrives) ends with status 0 too."""
    argv = sim_command(SCENARIO) if which == 'sim' else controller_command(CONTROLLER)
    node = Process(argv, ros_env(domain_id(26)))
    try:
        assert wait_for(lambda: node.saw('ready')), ''.join(node.lines)
        node.proc.send_signal(SIGNALS[name])
    finally:
        status, out = node.finish()
    assert_clean(status, out)


def test_a_miswired_pair_says_what_it_waits_for():
    """The controller started without remappings: both name the topics and the remapping."""
    env = ros_env(domain_id(27))
    hint = ['-p', 'peer_hint_after:=0.5']
    argv = [sys.executable, '-m', 'mobman_ros.controller_node', '--ros-args', '--params-file',
            CONTROLLER, '-p', 'use_sim_time:=true']               # no remapping
    controller = Process(argv + hint, env)
    sim = Process(sim_command(SCENARIO) + hint, env)
    try:
        assert wait_for(lambda: controller.saw('no state after') and sim.saw('no controller'))
    finally:
        for p in (controller, sim):
            p.proc.send_signal(signal.SIGINT)
        results = [p.finish() for p in (controller, sim)]
    c_out, s_out = results[0][1], results[1][1]
    assert '/joint_states (0 publishers)' in c_out and 'joint_states:=/sim/joint_states' in c_out
    assert '/sim/joint_states (0 subscribers)' in s_out and '/sim/effort_commands' in s_out
    assert c_out.count('no state after') == 1 and s_out.count('no controller') == 1   # once
    for status, out in results:
        assert_clean(status, out)
