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
The controller's parameters: descriptors from the schema, live changes, refusals.

Every change goes through the node's own parameter services (what
``ros2 param set`` calls), from another node of the same graph.
"""

import math

from mobman_control.params import load_config
from mobman_control.params import make_config
from mobman_control.params import node_schema
from mobman_control.params import SCHEMA
from mobman_ros.controller_node import ControllerNode
from mobman_ros.parameters import descriptor
from mobman_ros.parameters import read_values
from mobman_sim.share import package_file
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter
from ros_fixtures import controller_and_client
from ros_fixtures import domain_id
from ros_fixtures import get_parameters
from ros_fixtures import ros_context
from ros_fixtures import ros_env
from ros_fixtures import set_parameters

pytestmark = pytest.mark.ros

CONFIG = package_file('config', 'controller.yaml')


@pytest.fixture(scope='module')
def graph():
    """Yield (executor, controller, client) on a domain of this module."""
    with controller_and_client(domain_id(1), 'param_client') as graph:
        yield graph


def test_descriptors_follow_the_schema():
    """Types, descriptions, ranges and read_only come from params.SCHEMA."""
    for spec in SCHEMA:
        d = descriptor(spec)
        assert d.description == spec.description
        assert d.read_only == (not spec.live)
        if spec.type == 'double':
            assert d.type == ParameterType.PARAMETER_DOUBLE
            assert d.floating_point_range[0].from_value == spec.lo
            assert d.floating_point_range[0].to_value == spec.hi
        elif spec.type == 'bool':
            assert d.type == ParameterType.PARAMETER_BOOL
        elif spec.type == 'int':
            assert d.type == ParameterType.PARAMETER_INTEGER
            assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (
                spec.lo, spec.hi)
        elif spec.type == 'string':
            assert d.type == ParameterType.PARAMETER_STRING
            assert all(c in d.additional_constraints for c in spec.choices)
        elif spec.element == 'string':
            assert d.type == ParameterType.PARAMETER_STRING_ARRAY
            assert str(spec.size) in d.additional_constraints
        else:
            assert d.type == ParameterType.PARAMETER_DOUBLE_ARRAY
            assert str(spec.size) in d.additional_constraints


def test_declared_with_defaults_and_config_file_matches(graph):
    """The node declares every schema parameter; the YAML file gives the same config."""
    _, controller, _ = graph
    for spec in node_schema('controller'):
        assert controller.has_parameter(spec.name)
    assert make_config(read_values(controller)).as_dict() == load_config(CONFIG).as_dict()


def test_params_file_sets_values_at_start_up():
    """--params-file in the ros__parameters layout keyed by node name is loaded."""
    args = ['--ros-args', '--params-file', CONFIG, '-p', 'k0:=12.5', '-p',
            'k_sigma:=[1.0, 2.0, 3.0, 4.0, 5.0]']
    with ros_context(domain_id(2)) as context:
        node = ControllerNode(context=context, cli_args=args)
        try:
            assert node.config.k0 == 12.5
            assert node.config.k_sigma == (1.0, 2.0, 3.0, 4.0, 5.0)
            assert node.config.k1 == load_config(CONFIG).k1
        finally:
            node.destroy_node()


def test_invalid_start_up_value_is_refused_with_the_key():
    """A cross-parameter violation at start-up stops the node and names the key."""
    args = ['--ros-args', '-p', 'surface_initial:=0.9']
    with ros_context(domain_id(3)) as context:
        with pytest.raises(ValueError, match='surface_initial'):
            ControllerNode(context=context, cli_args=args)


def test_live_change_is_accepted_and_reaches_the_law_next_cycle(graph):
    """ros2 param set /controller k0 40.0: accepted, applied at the next cycle."""
    executor, controller, client = graph
    before = controller.law.config
    (res,) = set_parameters(executor, client, '/controller', {'k0': 40.0})
    assert res.successful, res.reason
    assert get_parameters(executor, client, '/controller', ['k0']) == [40.0]
    assert controller.law.config is before          # not half-way through a cycle
    pending = controller._live.take()
    assert pending is not None and pending.k0 == 40.0
    controller.law.set_config(pending)
    (res,) = set_parameters(executor, client, '/controller',
                            {'k_sigma': [10.0, 8.0, 5.0, 5.0, 5.0]})
    assert res.successful, res.reason
    assert controller._live.take().k_sigma == (10.0, 8.0, 5.0, 5.0, 5.0)


@pytest.mark.parametrize('name, value, words', [
    ('k0', 1e6, 'out of range'),                               # scalar range (rclpy)
    ('k0', 5, 'type'),                                         # an integer for a double
    ('k_sigma', [1.0, -2.0, 1.0, 1.0, 1.0], 'k_sigma'),        # array range (schema)
    ('k_sigma', [1.0, 1.0], 'k_sigma'),                        # array size (schema)
    ('surface_bounds', [0.4, 0.2], 'surface_bounds'),          # cross-parameter rule
    ('surface_bounds', [0.1, 0.2], 'surface_initial'),         # cross rule, other key
    ('surface_initial', 0.02, 'read-only'),                    # structural: read_only
    ('c_hat_initial', [2.0] * 5, 'read-only'),
    ('robot.wheel_radius', 0.4, 'read-only'),
])
def test_refused_change_keeps_the_old_values(graph, name, value, words):
    """A refused value gives a reason; parameters and the law's config are unchanged."""
    executor, controller, client = graph
    controller.law.set_config(controller._live.take() or controller.law.config)
    law_config = controller.law.config.as_dict()
    params_before = read_values(controller)
    (res,) = set_parameters(executor, client, '/controller', {name: value})
    assert not res.successful
    assert words.lower() in res.reason.lower(), res.reason
    assert read_values(controller) == params_before
    assert controller._live.take() is None
    assert controller.law.config.as_dict() == law_config


def test_atomic_set_is_all_or_nothing(graph):
    """A valid and an invalid value together: neither is applied."""
    executor, controller, client = graph
    k1 = controller.get_parameter('k1').value
    (res,) = set_parameters(executor, client, '/controller',
                            {'k1': k1 + 1.0, 'surface_bounds': [0.3, 0.1]}, atomically=True)
    assert not res.successful and 'surface_bounds' in res.reason
    assert controller.get_parameter('k1').value == k1
    (res,) = set_parameters(executor, client, '/controller',
                            {'surface_bounds': [0.001, 0.4], 'k1': k1 + 1.0},
                            atomically=True)
    assert res.successful, res.reason
    cfg = controller._live.take()
    assert cfg.k1 == k1 + 1.0 and cfg.surface_bounds == (0.001, 0.4)


def test_bool_and_node_parameters(graph):
    """Switches change live; state_timeout has its own range."""
    executor, controller, client = graph
    (res,) = set_parameters(executor, client, '/controller', {'use_tau_h': True})
    assert res.successful and controller._live.take().use_tau_h is True
    (res,) = set_parameters(executor, client, '/controller', {'state_timeout': -1.0})
    assert not res.successful
    (res,) = set_parameters(executor, client, '/controller', {'state_timeout': 0.5})
    assert res.successful
    assert math.isclose(controller.get_parameter('state_timeout').value, 0.5)


@pytest.mark.parametrize('node, name, value', [
    ('sim', 'mode', 'bogus'), ('sim', 'wire_format', 'xml'),
    ('controller', 'wire_format', 'json'),
    ('controller', 'joints', ['a', 'a', 'b', 'c', 'd']),
    ('sim', 'joints', ['wheel_left_joint', 'arm_joint_1']),
])
def test_a_bad_node_parameter_stops_the_node_naming_it(node, name, value):
    """Strings out of their choices, a joint list of the wrong size or with repeats."""
    from mobman_ros.sim_node import SimNode
    cls = SimNode if node == 'sim' else ControllerNode
    with ros_context(domain_id(7)) as context:
        with pytest.raises(ValueError, match=name):
            cls(context=context, parameter_overrides=[Parameter(name, value=value)])


@pytest.mark.parametrize('module, args, key', [
    ('mobman_ros.sim_node', ['-p', 'mode:=bogus'], 'mode'),
    ('mobman_ros.controller_node', ['-p', 'wire_format:=xml'], 'wire_format'),
    ('mobman_ros.controller_node', ['-p', 'state_timeout:=-1.0'], 'state_timeout'),
])
def test_a_node_that_cannot_start_says_why_without_a_traceback(module, args, key):
    """As ros2 run starts it: one logged line naming the key, exit status 2."""
    import subprocess
    import sys
    proc = subprocess.run([sys.executable, '-m', module, '--ros-args'] + args,
                          env=ros_env(domain_id(8)), capture_output=True, text=True,
                          timeout=60)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 2, out
    assert key in out and 'not started' in out, out
    assert 'Traceback' not in out, out
