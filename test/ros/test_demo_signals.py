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
mobman-demo stopped by a signal while its two nodes run: everything ends cleanly.

SIGINT or SIGTERM to the demo alone (``kill``), or to its whole process
group (Ctrl-C in a terminal; the nodes run in a session of their own, so
only the demo gets it): the demo stops both nodes, each exits with
status 0 and no traceback, the demo says so and exits with 128 + the
signal, and the bag of a ``--bag`` run is closed (its metadata.yaml
written). Each trial waits for the log line that says the loop runs, not for
a wall-clock delay.
"""

import os
import signal
import subprocess
import sys
import time

import pytest
from ros_fixtures import domain_id
from ros_fixtures import ros_env
import yaml

pytestmark = pytest.mark.ros

DIRTY = ('Traceback', 'context is invalid', 'Failed to publish', 'RCLError')


def _running(out):
    path = os.path.join(out, 'sim.log')
    return os.path.exists(path) and 'lockstep running' in open(path).read()


@pytest.mark.parametrize('trial', range(6))
def test_a_signalled_demo_stops_both_nodes_cleanly(tmp_path, trial):
    """SIGINT, SIGTERM in turn; to the demo alone or to its group; with a bag every other time."""
    sig = (signal.SIGINT, signal.SIGTERM)[trial % 2]
    to_group = trial in (2, 3, 5)
    bag = trial % 2 == 0 or trial == 5
    out = str(tmp_path / 'demo')
    argv = [sys.executable, '-m', 'mobman_experiment.demo', '--duration', '600',
            '--out', out, '--no-figures', '--no-progress', '--timeout', '300',
            '--domain-id', str(domain_id(13))] + (['--bag'] if bag else [])
    proc = subprocess.Popen(argv, env=ros_env(domain_id(13)), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120.0
        while not _running(out):
            assert proc.poll() is None, proc.communicate()[0]
            assert time.monotonic() < deadline, 'the loop did not start'
            time.sleep(0.05)
        if to_group:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        output, _ = proc.communicate(timeout=120.0)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    name = signal.Signals(sig).name
    assert proc.returncode == 128 + sig, output
    assert f'stopped by {name}; the nodes exited with status sim 0, controller 0' in output
    logs = {n: open(os.path.join(out, f'{n}.log')).read() for n in ('sim', 'controller')}
    for text in [output, *logs.values()]:
        assert not [w for w in DIRTY if w in text], text[-2000:]
    if bag:
        with open(os.path.join(out, 'bag', 'metadata.yaml')) as f:
            meta = yaml.safe_load(f)['rosbag2_bagfile_information']
        assert meta['message_count'] > 0
