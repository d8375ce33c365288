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
What an observer of the lockstep loop subscribes to, and what it reads there.

* :func:`subscribe_rows`: the controller's ``~/state`` and the simulator's
  ``~/ground_truth`` (reliable, deep queues), each message handed on as its
  rows (:func:`rows_of`), one per control step: the demo's recorder.
* :class:`CycleObserver`: raw (serialised) subscriptions of the simulator's
  odometry and of the controller's effort commands, best effort, noting when
  each arrives: the benchmark's cycle times.

The callbacks given are plain Python callables; nothing here knows what
they do with the rows.
"""

import struct
import time

from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from std_msgs.msg import Float64MultiArray

from .cdr import stamp_of_cdr

#: Queue depth of the recorded topics (reliable: no row is dropped by the observer).
ROWS_DEPTH = 10000
#: Queue depth of the timing subscriptions (best effort: they never hold the loop back).
TIMING_DEPTH = 1000


def rows_of(msg):
    """
    Return the rows of a ~/state or ~/ground_truth message (one, or one per batched step).

    A batch has the layout [steps, fields]: its last dim's size is the row length.
    """
    data = msg.data
    dims = msg.layout.dim
    if len(dims) < 2:
        return [data]
    n = dims[-1].size
    return [data[i:i + n] for i in range(0, len(data), n)]


def subscribe_rows(node, on_state, on_truth, controller='/controller', sim='/sim'):
    """
    Subscribe ``node`` to ``controller``/state and ``sim``/ground_truth.

    ``on_state(rows)`` and ``on_truth(rows)`` get the rows of each message
    (:func:`rows_of`). Returns (state subscription, truth subscription).
    """
    qos = QoSProfile(depth=ROWS_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
    state_sub = node.create_subscription(Float64MultiArray, controller + '/state',
                                         lambda msg: on_state(rows_of(msg)), qos)
    truth_sub = node.create_subscription(Float64MultiArray, sim + '/ground_truth',
                                         lambda msg: on_truth(rows_of(msg)), qos)
    return state_sub, truth_sub


class CycleObserver:
    """
    Arrival times of the simulator's odometry and of the controller's commands.

    Both subscriptions are raw (serialised bytes): the odometry's stamp is read
    from its CDR header (:func:`mobman_ros.cdr.stamp_of_cdr`), the command is
    not read at all, so the observer costs the loop no Python message objects.
    Times are ``time.perf_counter()`` at the callback.
    """

    def __init__(self):
        """Start with nothing seen."""
        self.state_at = {}      # stamp (ns) -> first arrival of its odometry
        self.command_at = {}    # stamp (ns) -> first command after it
        self.order = []         # stamps in order of arrival
        self.current = None

    def attach(self, node, sim='/sim'):
        """Subscribe ``node`` to ``sim``/odom and ``sim``/effort_commands; return the latter."""
        qos = QoSProfile(depth=TIMING_DEPTH, reliability=ReliabilityPolicy.BEST_EFFORT)
        node.create_subscription(Odometry, sim + '/odom', self.on_odom, qos, raw=True)
        return node.create_subscription(Float64MultiArray, sim + '/effort_commands',
                                        self.on_command, qos, raw=True)

    def on_odom(self, data):
        """Note the first arrival of a state (its odometry's stamp)."""
        now = time.perf_counter()
        try:
            stamp = stamp_of_cdr(data)
        except (ValueError, struct.error):
            return
        if stamp not in self.state_at:
            self.state_at[stamp] = now
            self.order.append(stamp)
            self.current = stamp

    def on_command(self, data):
        """Note the first command after the newest state."""
        now = time.perf_counter()
        if self.current is not None and self.current not in self.command_at:
            self.command_at[self.current] = now
