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

"""The CPU time a process has used, from /proc (no rclpy: mobman-demo and the bench read it)."""

import os


def cpu_seconds(pid):
    """Return the CPU time (user + system, s) process pid has used so far, or None off Linux."""
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as f:
            fields = f.read().rsplit(')', 1)[1].split()
    except (OSError, IndexError):
        return None
    # after the command's ')', the state is field 3: utime and stime are fields 14 and 15
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
