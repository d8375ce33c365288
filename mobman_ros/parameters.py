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
ROS 2 parameters of both nodes, declared from ``mobman_control.params.SCHEMA``.

One schema gives each parameter its ParameterDescriptor (type, description,
range, read_only for the structural ones). A node declares the entries of
its scopes (:func:`declare_node_parameters`; the controller's law entries
through :class:`LiveConfig`), and the start-up values are checked by the
schema, so a bad value stops the node with a message naming the key.

Changes that ``ros2 param set`` makes to the law go through
:class:`LiveConfig`: rclpy checks read_only, type and scalar ranges first,
then the whole new set is validated with ``make_config`` (array ranges,
sizes and the cross-parameter rules). A refused change leaves every value as
it was; an accepted one is handed to the law at its next cycle.
"""

import array
import math
import threading

from mobman_control.params import check_value
from mobman_control.params import ConfigError
from mobman_control.params import make_config
from mobman_control.params import node_schema
from mobman_control.params import SPECS
from mobman_control.params_docs import range_text
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.msg import SetParametersResult

LAW_SCHEMA = tuple(s for s in node_schema('controller') if s.scope == 'law')

_TYPES = {
    'double': ParameterType.PARAMETER_DOUBLE,
    'bool': ParameterType.PARAMETER_BOOL,
    'int': ParameterType.PARAMETER_INTEGER,
    'string': ParameterType.PARAMETER_STRING,
}
_ARRAY_TYPES = {
    'double': ParameterType.PARAMETER_DOUBLE_ARRAY,
    'string': ParameterType.PARAMETER_STRING_ARRAY,
}


def parameter_type(spec):
    """Return the rcl_interfaces ParameterType constant of a Spec."""
    if spec.size is not None:
        return _ARRAY_TYPES[spec.element]
    return _TYPES[spec.type]


def descriptor(spec):
    """
    Return the ParameterDescriptor of one Spec.

    Scalars get a FloatingPointRange (IntegerRange for ints), which rclpy
    enforces itself; arrays state their size and range in
    ``additional_constraints`` and are checked by ``make_config``.
    Parameters that may not change while the law runs are read_only.
    """
    desc = ParameterDescriptor(
        name=spec.name,
        type=parameter_type(spec),
        description=spec.description,
        read_only=not spec.live,
        additional_constraints=range_text(spec) + (
            '' if spec.live else '; read-only: set at start-up'),
    )
    finite = math.isfinite(spec.lo) and math.isfinite(spec.hi)
    if spec.type == 'double' and finite:
        desc.floating_point_range = [
            FloatingPointRange(from_value=float(spec.lo), to_value=float(spec.hi), step=0.0)]
    elif spec.type == 'int' and finite:
        desc.integer_range = [
            IntegerRange(from_value=int(spec.lo), to_value=int(spec.hi), step=1)]
    return desc


def ros_value(spec, value):
    """Convert a schema value (tuple, float, bool, str) to what declare_parameter takes."""
    if spec.size is not None:
        return [str(v) for v in value] if spec.element == 'string' else [
            float(v) for v in value]
    if spec.type == 'double':
        return float(value)
    return value


def python_value(value):
    """Convert a parameter value from rclpy (array.array, list) to schema form."""
    if isinstance(value, array.array):
        return tuple(float(v) for v in value)
    if isinstance(value, (list, tuple)):
        return tuple(v if isinstance(v, str) else float(v) for v in value)
    return value


def declare_specs(node, specs):
    """
    Declare each Spec on ``node`` with its descriptor and default.

    Values given at start-up (``--ros-args --params-file``, ``-p``,
    ``parameter_overrides``) take precedence over the defaults, as usual.
    """
    node.declare_parameters('', [
        (spec.name, ros_value(spec, spec.default), descriptor(spec)) for spec in specs])


def read_values(node, specs=LAW_SCHEMA):
    """Return the current values of the parameters of ``specs`` on ``node`` as a dict."""
    return {spec.name: python_value(node.get_parameter(spec.name).value) for spec in specs}


def declare_node_parameters(node, node_name):
    """
    Declare the node's own parameters (scope 'controller' or 'sim') and check them.

    Returns the start-up values (schema form) as a dict; raises ConfigError
    naming the first bad key (a string that is not one of its choices, a
    repeated joint name, ...). The node's live ones are checked by the
    schema on every later change too.
    """
    specs = tuple(s for s in node_schema(node_name) if s.scope == node_name)
    declare_specs(node, specs)
    values = {s.name: check_value(s, python_value(node.get_parameter(s.name).value))
              for s in specs}
    by_name = {s.name: s for s in specs}

    def on_set(parameters):
        for p in parameters:
            spec = by_name.get(p.name)
            if spec is not None:
                try:
                    check_value(spec, python_value(p.value))
                except ConfigError as exc:
                    return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return values


class LiveConfig:
    """
    The controller's validated Config, kept in step with the node's parameters.

    This declares the law's entries of the schema (scope ``law``), validates
    the start-up values (raising ConfigError naming the key) and installs the
    parameter callbacks; the node's own entries are declare_node_parameters'.
    The control loop calls :meth:`take` once per cycle: it returns a new
    Config when one was accepted since the last call, else None.
    """

    def __init__(self, node):
        """Declare, validate and watch the law's parameters on ``node``."""
        self._node = node
        self._lock = threading.Lock()
        declare_specs(node, LAW_SCHEMA)
        self._config = make_config(read_values(node))
        self._pending = None
        self.accepted = 0
        self.refused = 0
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._on_post_set)

    @property
    def config(self):
        """Return the last accepted Config (what the law runs with after take())."""
        with self._lock:
            return self._config

    def take(self):
        """Return the Config accepted since the last call, or None."""
        with self._lock:
            pending, self._pending = self._pending, None
        return pending

    def validate(self, parameters):
        """Return None if the parameters may be set together, else the reason."""
        with self._lock:
            values = self._config.as_dict()
        for p in parameters:
            if p.name in SPECS:
                values[p.name] = python_value(p.value)
        try:
            make_config(values)
        except ConfigError as exc:
            return str(exc)
        return None

    def _on_set(self, parameters):
        reason = self.validate(parameters)
        if reason is not None:
            self.refused += 1
            self._node.get_logger().warning(f'parameter change refused: {reason}')
            return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _on_post_set(self, parameters):
        if not any(p.name in SPECS for p in parameters):
            return
        config = make_config(read_values(self._node))
        with self._lock:
            self._config = config
            self._pending = config
        self.accepted += 1
        names = ', '.join(p.name for p in parameters if p.name in SPECS)
        self._node.get_logger().info(f'parameters accepted (next cycle): {names}')
