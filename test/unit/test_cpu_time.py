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

"""A process's CPU time from /proc, and the demo's CPU per step of the loop."""

import os
import sys
import time

from mobman_experiment.demo import loop_cpu_per_step
from mobman_ros.cpu_time import cpu_seconds
import pytest


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='/proc is Linux')
def test_cpu_seconds_follows_the_processes_own_cpu_time():
    """What /proc says this process used agrees with time.process_time (10 ms ticks)."""
    before = cpu_seconds(os.getpid())
    end = time.process_time() + 0.2
    while time.process_time() < end:
        pass
    spent = cpu_seconds(os.getpid()) - before
    assert spent == pytest.approx(0.2, abs=0.05)


def test_cpu_seconds_of_no_such_process_is_none():
    assert cpu_seconds(2 ** 22 + 1) is None          # above Linux's largest pid


def test_the_cpu_per_step_is_the_difference_of_two_marks_over_their_steps():
    cpu = {'first': (10, {'sim': 1.0, 'controller': 2.0}),
           'last': (1010, {'sim': 1.25, 'controller': 2.1})}
    assert loop_cpu_per_step(cpu) == pytest.approx({'sim': 250.0, 'controller': 100.0})


@pytest.mark.parametrize('cpu', [
    {}, {'first': (10, {'sim': 1.0})},
    {'first': (10, {'sim': 1.0}), 'last': (10, {'sim': 1.0})},
    {'first': (10, {'sim': None}), 'last': (20, {'sim': 2.0})}])
def test_without_two_marks_and_their_readings_there_is_no_figure(cpu):
    assert loop_cpu_per_step(cpu) is None
