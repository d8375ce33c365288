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

"""Helpers of the ROS 2 tests: isolated contexts, spinning with timeouts."""

import contextlib
import os
import time

from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.srv import GetParameters
from rcl_interfaces.srv import SetParameters
from rcl_interfaces.srv import SetParametersAtomically
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

# Discovery stays on this machine; each test module picks its own domain.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

#: A lockstep simulator in a test waits for every command however loaded the host
#: is (lockstep_timeout 0): a step taken without one would change the run.
WAIT_FOR_EVERY_COMMAND = Parameter('lockstep_timeout', value=0.0)


def domain_id(offset):
    """Return a ROS_DOMAIN_ID for this process and a module-specific offset (0-29)."""
    return 100 + (os.getpid() % 100) + offset % 30


def ros_env(domain):
    """Return os.environ for a child process on ``domain`` (localhost discovery)."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


@contextlib.contextmanager
def ros_context(domain):
    """Yield an initialised rclpy Context on ``domain``; always shut it down."""
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        yield context
    finally:
        context.try_shutdown()


@contextlib.contextmanager
def executor_with(context, *nodes):
    """Yield a SingleThreadedExecutor holding ``nodes``; destroy them after."""
    executor = SingleThreadedExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    try:
        yield executor
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown(timeout_sec=1.0)


@contextlib.contextmanager
def controller_and_client(domain, client_name):
    """Yield (executor, controller, client): a ControllerNode and a plain node on domain."""
    from mobman_ros.controller_node import ControllerNode
    from rclpy.node import Node
    with ros_context(domain) as context:
        controller = ControllerNode(context=context)
        client = Node(client_name, context=context)
        with executor_with(context, controller, client) as executor:
            yield executor, controller, client


def spin_until(executor, predicate, timeout=5.0, step=0.01):
    """Spin until ``predicate()`` is true; return it (False on timeout)."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=step)
    return True


def spin_for(executor, seconds, step=0.005):
    """Spin for ``seconds`` of wall time."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=step)


def call(executor, client, request, timeout=5.0):
    """Call a service through ``client`` and return its response (or raise)."""
    assert client.wait_for_service(timeout_sec=timeout), f'{client.srv_name} not available'
    future = client.call_async(request)
    assert spin_until(executor, future.done, timeout), f'{client.srv_name} timed out'
    return future.result()


def set_parameters(executor, node, target, values, atomically=False):
    """
    Set parameters of node ``target`` through its parameter service (as ros2 param).

    ``values`` maps names to Python values; returns the list of
    SetParametersResult (one, for ``atomically``).
    """
    msgs = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
    if atomically:
        client = node.create_client(SetParametersAtomically,
                                    f'{target}/set_parameters_atomically')
        req = SetParametersAtomically.Request(parameters=msgs)
        results = [call(executor, client, req).result]
    else:
        client = node.create_client(SetParameters, f'{target}/set_parameters')
        req = SetParameters.Request(parameters=msgs)
        results = list(call(executor, client, req).results)
    node.destroy_client(client)
    return results


def get_parameters(executor, node, target, names):
    """Return the values of parameters of node ``target`` through its service."""
    client = node.create_client(GetParameters, f'{target}/get_parameters')
    values = call(executor, client, GetParameters.Request(names=list(names))).values
    node.destroy_client(client)
    return [Parameter.from_parameter_msg(ParameterMsg(name=n, value=v)).value
            for n, v in zip(names, values)]


def run_over_ros_logged(scenario, controller, steps, domain, folder, timeout=90.0):
    """Return run_over_ros's (recorder, info); on failure print the nodes' logs first."""
    from mobman_experiment.demo import run_over_ros
    try:
        return run_over_ros(scenario, controller, steps, domain_id=domain, timeout=timeout,
                            log_dir=str(folder))
    except Exception:
        for name in ('sim', 'controller'):
            path = os.path.join(folder, name + '.log')
            if os.path.exists(path):
                print(f'--- {name}.log\n' + open(path).read())
        raise
