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
How a mobman node runs: its executor, its spin loop, its start-up and shutdown.

Every process of the package that spins nodes (the two executables, the
demo's observer, the benchmark) takes its executor from
:func:`make_executor` and spins with :func:`spin`; the executables run
through :func:`run_node`.
"""

import gc
import signal
import time

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

#: Exit status of a node that refused to start (a bad parameter, scenario or file).
EXIT_BAD_CONFIGURATION = 2


def make_executor(context=None):
    """Return rclpy's EventsExecutor (lower latency), or a SingleThreadedExecutor."""
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return rclpy.executors.SingleThreadedExecutor(context=context)
    return EventsExecutor(context=context)


def spin(executor, until=None, period=0.1):
    """
    Spin until shutdown (or until ``until()`` is true), back in Python every ``period`` s.

    EventsExecutor.spin ignores SIGINT here, so the loop returns to Python
    regularly. Each call runs every callback that comes within its period
    (a future that never completes): about 7 us less per callback than one
    spin_once each.
    """
    never = Future()
    context = executor.context
    while context.ok() and (until is None or not until()):
        executor.spin_until_future_complete(never, timeout_sec=period)


def run_node(node_class, args=None, name=None):
    """
    Init rclpy, run one node of node_class until shutdown, clean up; return the exit status.

    A node that cannot start (a bad parameter, scenario or file: the
    ValueError, OSError or rclpy ParameterException its constructor raises)
    is reported in one logged line naming the cause, without a traceback, and
    the status is EXIT_BAD_CONFIGURATION; otherwise 0.

    Once the node is built, everything made so far (modules, the node, its
    world) is moved out of the garbage collector's way (``gc.freeze``): a full
    collection then no longer walks tens of thousands of objects in the middle
    of a control step.
    """
    # SIGINT and SIGTERM ask the spin loop to stop; the node is destroyed and the
    # context shut down only after the last callback has returned, so no timer or
    # subscription of the node ever runs on a context that is gone (rclpy's own
    # handlers shut the context down under a running callback). A second signal
    # interrupts at once, unless it comes within SIGNAL_GRACE of the first.
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = StopRequest()
    node = None
    try:
        try:
            node = node_class()
        except (ValueError, OSError, ParameterException) as exc:
            rclpy.logging.get_logger(name or node_class.__name__).fatal(
                f'not started: {exc}')
            return EXIT_BAD_CONFIGURATION
        executor = make_executor()
        executor.add_node(node)
        gc.collect()
        gc.freeze()
        spin(executor, until=stop.requested)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        # The handlers stay through the clean-up: a signal within SIGNAL_GRACE of the
        # first is still the same request. Then the process only exits: a late one
        # (launch's own SIGINT after the terminal's) is ignored, for with Python's
        # handlers back, or none while the interpreter finalises, it would end the
        # process by the signal (status -2) instead of 0.
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for s in StopRequest.SIGNALS:
            signal.signal(s, signal.SIG_IGN)
    return 0


#: Signals within this long (s) of the first are the same request to stop: Ctrl-C
#: on ``ros2 launch`` reaches every process of the terminal's group, and launch then
#: sends each node a SIGINT of its own, a few milliseconds later.
SIGNAL_GRACE = 1.0


class StopRequest:
    """
    SIGINT and SIGTERM as a request to stop a loop, which checks :meth:`requested`.

    With ``second_interrupts`` (a node's spin loop) a signal that comes more
    than ``grace`` s after the first raises KeyboardInterrupt (a person's
    second Ctrl-C, launch's SIGTERM after its own time-out); those within
    ``grace`` are the same request. Without (mobman-demo, whose clean-up
    must not be cut short) later signals are ignored: the first one counts.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self, second_interrupts=True, grace=SIGNAL_GRACE, clock=time.monotonic):
        """Install the handlers (the previous ones come back with restore())."""
        self.signum = None
        self._at = None
        self._second_interrupts = second_interrupts
        self._grace = grace
        self._clock = clock
        self._previous = {s: signal.signal(s, self._on_signal) for s in self.SIGNALS}

    def _on_signal(self, signum, frame):
        now = self._clock()
        if self.signum is None:
            self.signum, self._at = signum, now
        elif self._second_interrupts and now - self._at > self._grace:
            raise KeyboardInterrupt

    def requested(self):
        """Return True once a signal has asked to stop."""
        return self.signum is not None

    def restore(self):
        """Put the previous signal handlers back."""
        for s, handler in self._previous.items():
            signal.signal(s, handler)
