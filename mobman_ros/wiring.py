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
A node that waits for its peer says what it waits for, once, then rarely.

Miswired (started without the remappings, another namespace, the peer not
running), a node would otherwise say "ready" and then nothing at all. The
simulator names the topics that have no controller on them; the controller
names the topics it has no state from, how many publishers each has, and
the remappings that are probably missing.
"""

import time

#: The remappings that wire the controller to the simulator /sim.
CONTROLLER_REMAPS = ('-r joint_states:=/sim/joint_states -r odom:=/sim/odom '
                     '-r wrench:=/sim/wrench -r imu:=/sim/imu '
                     "-r '~/effort_commands:=/sim/effort_commands'")


class WiringHint:
    """Log ``message()`` once the peer is missing for ``after`` s (wall), then every ``repeat``."""

    def __init__(self, logger, after, repeat=60.0, clock=time.monotonic):
        """Hint through ``logger``; ``after`` 0 never hints."""
        self._logger = logger
        self.after = after
        self.repeat = repeat
        self._clock = clock
        self._since = None
        self._said_at = None
        self.hints = 0

    def check(self, connected, message):
        """Call periodically: ``connected`` resets the wait; ``message()`` makes the hint."""
        now = self._clock()
        if connected:
            self._since = self._said_at = None
            return
        if self._since is None:
            self._since = now
        if self.after <= 0.0 or now - self._since < self.after:
            return
        if self._said_at is None or now - self._said_at >= self.repeat:
            self._said_at = now
            self.hints += 1
            self._logger.warning(message())


def topics_text(counts, what):
    """Return 'T1 (N what), T2 (M what)' of {topic: count}."""
    return ', '.join(f'{topic} ({n} {what})' for topic, n in counts.items())
