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
The inputs of a run: scenario and controller files, ``--set`` overrides, faults.

mobman-experiment, its sweeps, mobman-demo and mobman-bench read what a
user gives them here, and only here: every bad file, key or value becomes an
:class:`InputError` whose message names it, which the commands print as
``PROG: message`` before exiting with status 2.
"""

from dataclasses import dataclass
import math
import sys

from mobman_control.law_setup import law_setup
from mobman_control.params import ConfigError
from mobman_control.params import load_config
from mobman_control.params import SPECS
from mobman_control.reference import check_reachable
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import ScenarioError
from mobman_sim.sensor_faults import FaultError
from mobman_sim.sensor_faults import faults_from_dict
from mobman_sim.sensor_faults import parse_faults
import yaml


class InputError(ValueError):
    """A bad input file, key or value (the message names it)."""


@dataclass(frozen=True)
class RunInputs:
    """What a run is made of: the scenario, the law's Config and the faults (or None)."""

    scenario: object
    config: object
    faults: object


def split_overrides(pairs):
    """
    Split KEY=VALUE strings into (controller overrides, scenario overrides).

    A key is a controller parameter by its name (``k0``, or ``controller.k0``)
    or a scenario value by its dotted key (``surface.alpha``, or
    ``scenario.surface.alpha``); the value is read as YAML.
    """
    controller, scenario = {}, {}
    for pair in pairs:
        if not isinstance(pair, str):
            raise InputError(f'--set expects KEY=VALUE strings, got {pair!r}')
        key, sep, text = pair.partition('=')
        if not sep or not key:
            raise InputError(f'--set expects KEY=VALUE, got {pair!r}')
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise InputError(f'--set {key}: the value is not valid YAML: {exc}') from None
        if key.startswith('controller.'):
            controller[key[len('controller.'):]] = value
        elif key.startswith('scenario.'):
            scenario[key[len('scenario.'):]] = value
        elif key in SPECS:
            controller[key] = value
        else:
            scenario[key] = value
    return controller, scenario


def check_duration(value, where, error=InputError):
    """Return a run's duration (s) as a float; ``error`` (naming ``where``) if it is not one."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            0.0 < value < math.inf):
        raise error(f'{where}: expected a positive number of seconds, got {value!r}')
    return float(value)


def read_faults(faults):
    """Return the Faults of YAML text or a mapping (None for none); InputError if bad."""
    try:
        if faults is None or isinstance(faults, str):
            return parse_faults(faults)
        f = faults_from_dict(faults)
        return f if f.active else None
    except FaultError as exc:
        raise InputError(str(exc)) from None


def load_inputs(scenario_path, controller_path, sets=(), faults=None):
    """
    Load and check everything a run needs; return RunInputs.

    ``sets`` are KEY=VALUE strings (``--set``); ``faults`` is YAML text or a
    mapping of fault keys. Raises InputError naming the bad file, key or value.
    """
    c_over, s_over = split_overrides(sets)
    fault_set = read_faults(faults)
    try:
        scenario = load_scenario(scenario_path, s_over)
        config = load_config(controller_path, overrides=c_over)
    except (ConfigError, ScenarioError) as exc:
        raise InputError(str(exc)) from None
    except OSError as exc:
        raise InputError(f'{exc.filename or exc}: {exc.strerror or exc}') from None
    try:      # the controller's task, from the scenario's desired section: before any run
        _, reference, _ = law_setup(scenario)
        check_reachable(reference.path, config.speed_max, config.lateral_accel_max)
    except ValueError as exc:
        raise InputError(f'{scenario_path}: {exc}') from None
    return RunInputs(scenario, config, fault_set)


def usage_error(prog, exc):
    """Print ``prog: exc`` to stderr; return the exit status of a usage error (2)."""
    print(f'{prog}: {exc}', file=sys.stderr)
    return 2
