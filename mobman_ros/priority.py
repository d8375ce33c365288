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
A recorder's CPU priority below the control loop's (Linux niceness), without rclpy.

The lockstep loop's processes wait on each other's messages; a recorder that
takes a core when one of them wakes makes every step later. A recorder lowers
its own priority once its threads exist (:func:`yield_cpu`): the loop goes
first, the recorder still gets what is left (docs/outputs.md).
"""

import os

#: How much a recorder lowers its own CPU priority (nice) below the control loop's.
RECORDER_NICENESS = 5
#: The lowest priority Linux has (niceness 19).
NICEST = 19


def yield_cpu(increment):
    """
    Lower the CPU priority of every thread of this process by ``increment``; return the niceness.

    A recorder calls it once its middleware threads exist, so that the
    control loop's processes, at the default priority, run first when both
    want a core (docs/outputs.md, what recording costs). Linux keeps a
    niceness per thread, so each thread of /proc/self/task is lowered;
    threads made afterwards inherit their maker's. Raising a priority again
    needs privileges, so this is one-way. Where there is no /proc (not
    Linux), the calling thread alone is lowered. Returns None if the system
    refused.
    """
    try:
        tasks = [int(t) for t in os.listdir('/proc/self/task')]
    except OSError:
        tasks = None
    try:
        if tasks is None:
            return os.nice(increment)
        for tid in tasks:
            try:
                now = os.getpriority(os.PRIO_PROCESS, tid)
                os.setpriority(os.PRIO_PROCESS, tid, min(NICEST, now + increment))
            except ProcessLookupError:      # a thread that has ended meanwhile
                continue
        return os.getpriority(os.PRIO_PROCESS, 0)
    except (OSError, AttributeError):
        return None
