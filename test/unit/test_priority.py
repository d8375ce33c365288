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

"""A recorder's CPU priority: every thread of its process lowered, later ones too."""

import json
import os
import subprocess
import sys

import pytest

SCRIPT = r"""
import json, os, threading
from mobman_ros.priority import yield_cpu

def nice(tid):
    return os.getpriority(os.PRIO_PROCESS, tid)

ready, done = threading.Event(), threading.Event()
tids = {}

def worker(name):
    tids[name] = threading.get_native_id()
    ready.set()
    done.wait()

first = threading.Thread(target=worker, args=('before',))
first.start()
ready.wait()
base = {'main': nice(threading.get_native_id()), 'before': nice(tids['before'])}
now = yield_cpu(3)
ready.clear()
later = threading.Thread(target=worker, args=('after',))
later.start()
ready.wait()
out = {'base': base, 'returned': now, 'main': nice(threading.get_native_id()),
       'before': nice(tids['before']), 'after': nice(tids['after'])}
done.set()
first.join()
later.join()
print(json.dumps(out))
"""


@pytest.mark.skipif(not os.path.isdir('/proc/self/task'), reason='per-thread niceness: Linux')
def test_every_thread_is_lowered_and_a_later_one_inherits_it():
    """Run in a process of its own: a priority lowered cannot be raised again."""
    done = subprocess.run([sys.executable, '-c', SCRIPT], capture_output=True, text=True,
                          check=True)
    got = json.loads(done.stdout)
    want = min(19, got['base']['main'] + 3)
    assert got['returned'] == want and got['main'] == want and got['after'] == want
    assert got['before'] == min(19, got['base']['before'] + 3)
