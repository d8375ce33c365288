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

"""What both nodes' main() do: an executor, a spin that stops on Ctrl-C, cleanup."""

import rclpy
from rclpy.executors import ExternalShutdownException


def make_executor():
    """Return the EventsExecutor of rclpy (lower latency), or a SingleThreadedExecutor."""
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return rclpy.executors.SingleThreadedExecutor()
    return EventsExecutor()


def spin(executor):
    """Spin until shutdown; a loop of spin_once, since EventsExecutor.spin ignores SIGINT."""
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.1)


def run_node(node_class, args=None):
    """Init rclpy, run one node of node_class until shutdown, clean up."""
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        executor = make_executor()
        executor.add_node(node)
        spin(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
