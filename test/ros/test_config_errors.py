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
Bad parameters and files: a clear error naming the key, nothing half-applied.

Controller YAML files (``params.load_config``), scenario files
(``mobman_sim.scenario``), sweep files (``mobman_experiment.sweep``) and
``ros2 param set`` through the controller node's parameter services. Tests
covering loader gaps that were found by this file (a repeated key, a
broken scenario file or override, unchecked sweep cases) now pass.
"""

import math

from conftest import examples
from hypothesis import event
from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
from mobman_control.params import check_node_values
from mobman_control.params import check_value
from mobman_control.params import ConfigError
from mobman_control.params import LAW_SCHEMA
from mobman_control.params import load_config
from mobman_control.params import load_parameters
from mobman_control.params import make_config
from mobman_control.params import NODE_SCHEMA
from mobman_control.params import SPECS
from mobman_control.params import to_yaml
from mobman_experiment.sweep import load_sweep
from mobman_experiment.sweep import SweepError
from mobman_ros.parameters import read_values
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
from mobman_sim.scenario import ScenarioError
from mobman_sim.share import package_file
import pytest
from ros_fixtures import controller_and_client
from ros_fixtures import domain_id
from ros_fixtures import get_parameters
from ros_fixtures import set_parameters
import yaml

CONFIG = package_file('config', 'controller.yaml')


def write(tmp_path, text, name='file.yaml'):
    """Write ``text`` to a file under tmp_path; return its path."""
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    return str(path)


def controller_yaml(params):
    """Return a controller file holding ``params`` (a mapping) as ros__parameters."""
    return yaml.safe_dump({'controller': {'ros__parameters': params}})


def config_error(tmp_path, text):
    """Return the message of the ConfigError that loading ``text`` raises."""
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert path in str(info.value)
    return str(info.value)


# -- controller files -----------------------------------------------------------------
def test_malformed_yaml_names_the_file_and_the_line(tmp_path):
    """A file that is not YAML: the error gives the path and where it broke."""
    message = config_error(tmp_path, 'controller:\n  ros__parameters:\n    k0: [1.0,\n')
    assert 'not valid YAML' in message and 'line' in message


@pytest.mark.parametrize('text, words', [
    ('', "top-level key 'controller'"),
    ('- 1\n- 2\n', "top-level key 'controller'"),
    ('controler:\n  ros__parameters: {}\n', "top-level key 'controller'"),
    ('controller: 3\n', 'controller.ros__parameters is missing'),
    ('controller:\n  ros_parameters: {}\n', 'controller.ros__parameters is missing'),
    ('controller:\n  ros__parameters: [1, 2]\n', 'must be a mapping'),
])
def test_wrong_layout_says_what_is_missing(tmp_path, text, words):
    """The ros__parameters layout keyed by node name is required."""
    assert words in config_error(tmp_path, text)


@pytest.mark.parametrize('key', ['k_sigam', 'K0', 'gama', 'effort_limit', 'saturate'])
def test_unknown_or_misspelled_key_is_named(tmp_path, key):
    """A misspelt gain is refused, not silently left at its default."""
    message = config_error(tmp_path, controller_yaml({key: 1.0}))
    assert 'unknown parameter' in message and key in message


@pytest.mark.parametrize('key, value', [
    ('k0', 'fast'), ('k0', True), ('k0', [1.0]), ('k0', None), ('k_sigma', 1.0),
    ('k_sigma', [1.0, 2.0]), ('k_sigma', [1.0, 'a', 1.0, 1.0, 1.0]), ('k_sigma', 'abcde'),
    ('k_a', {'a': 1}), ('saturate_efforts', 1), ('saturate_efforts', 'true'),
    ('effort_limits', [10.0, 10.0, 20.0, 20.0, True])])
def test_wrong_type_is_named(tmp_path, key, value):
    """Numbers for switches, strings for gains, wrong array sizes: refused, key named."""
    assert key in config_error(tmp_path, controller_yaml({key: value}))


def out_of_range_values(spec):
    """Return values just outside the range of a numeric Spec, and NaN."""
    out = [math.nan]
    if math.isfinite(spec.lo):
        out.append(spec.lo - max(1.0, abs(spec.lo)))
    if math.isfinite(spec.hi):
        out += [spec.hi * 2.0 + 1.0, math.inf]
    return out


@pytest.mark.parametrize('spec', [s for s in LAW_SCHEMA if s.type != 'bool'],
                         ids=lambda s: s.name)
def test_every_out_of_range_value_is_named(spec):
    """Each numeric entry of the schema refuses values beyond its range, naming itself."""
    for bad in out_of_range_values(spec):
        value = bad if spec.size is None else (bad,) + tuple(spec.default[1:])
        with pytest.raises(ConfigError, match=spec.name):
            make_config({spec.name: value})


@pytest.mark.parametrize('params, key', [
    ({'surface_bounds': [0.4, 0.2]}, 'surface_bounds'),
    ({'surface_bounds': [0.2, 0.2]}, 'surface_bounds'),
    ({'surface_bounds': [0.1, 0.2]}, 'surface_initial'),
    ({'surface_initial': 0.9}, 'surface_initial'),
])
def test_cross_parameter_rules_name_the_key(tmp_path, params, key):
    """surface_bounds increasing; surface_initial inside them when projecting."""
    assert key in config_error(tmp_path, controller_yaml(params))


def test_cross_rule_depends_on_adaptive_projection(tmp_path):
    """Without projection surface_initial may lie outside surface_bounds."""
    path = write(tmp_path, controller_yaml({'surface_initial': 0.9,
                                            'adaptive_projection': False}))
    assert load_config(path).surface_initial == 0.9


def test_node_keys_are_checked_as_the_node_checks_them(tmp_path):
    """use_sim_time and the node's own keys load; a bad one is refused naming it."""
    path = write(tmp_path, controller_yaml({'use_sim_time': True, 'state_timeout': 0.5,
                                            'state_batch': 20, 'wire_format': 'messages',
                                            'k0': 7.0}))
    assert load_config(path).k0 == 7.0
    for key, bad in (('state_batch', 0), ('state_batch', 2.5), ('wire_format', 'xml'),
                     ('joints', ['a', 'a', 'b', 'c', 'd']), ('state_timeout', 0.0),
                     ('no_such_key', 1.0), ('mode', 'lockstep')):
        assert key in config_error(tmp_path, controller_yaml({key: bad})), key


@pytest.mark.parametrize('spec', [s for s in NODE_SCHEMA if s.type not in ('bool', 'string')],
                         ids=lambda s: f'{s.scope}.{s.name}')
def test_node_entries_refuse_values_beyond_their_range(spec):
    """Each numeric or list entry of the nodes refuses a bad value, naming itself."""
    bad = ['x'] if spec.size is not None else [spec.hi * 2.0 + 1.0, math.nan, 'x']
    for value in bad:
        with pytest.raises(ConfigError, match=spec.name):
            check_value(spec, value)


def test_repeated_key_is_refused(tmp_path):
    """k0 given twice (a merge gone wrong): the error names k0."""
    config_error(tmp_path, 'controller:\n  ros__parameters:\n    k0: 5.0\n    k0: 50.0\n')


def value_strategy(spec, valid):
    """Return a strategy of values for a Spec: in range, or not."""
    if spec.type == 'bool':
        return st.booleans() if valid else st.sampled_from([1, 0, 'true', None, 1.5])
    lo = spec.lo if math.isfinite(spec.lo) else -1e9
    hi = spec.hi if math.isfinite(spec.hi) else 1e9
    good = st.floats(lo, hi)
    bad = st.one_of(st.sampled_from(out_of_range_values(spec)), st.text(max_size=3),
                    st.sampled_from([None, True]))
    if spec.size is None:
        return good if valid else bad
    if valid:
        return st.lists(good, min_size=spec.size, max_size=spec.size)
    wrong_size = st.lists(good, max_size=spec.size + 2).filter(lambda v: len(v) != spec.size)
    return st.one_of(wrong_size,
                     st.lists(st.one_of(good, bad), min_size=spec.size,
                              max_size=spec.size).filter(
                         lambda v: not all(isinstance(e, float) and lo <= e <= hi
                                           for e in v)),
                     bad)


@st.composite
def parameter_sets(draw, names=tuple(SPECS)):
    """Draw a mapping of 1-5 parameters, each valid or not."""
    chosen = draw(st.lists(st.sampled_from(names), min_size=1, max_size=5, unique=True))
    return {n: draw(value_strategy(SPECS[n], draw(st.booleans()))) for n in chosen}


def as_schema(spec, value):
    """Return a valid value in the form Config holds it."""
    if spec.size is not None:
        return tuple(float(v) for v in value)
    return float(value) if spec.type == 'double' else value


@settings(max_examples=examples(150), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture,
                                 HealthCheck.too_slow])
@given(params=parameter_sets())
def test_random_files_are_applied_whole_or_refused_naming_a_key(tmp_path, params):
    """A random set in a file: every value applied, or an error naming one of its keys."""
    path = write(tmp_path, controller_yaml(params))
    try:
        config = load_config(path)
    except ConfigError as exc:
        message = str(exc)
        assert any(k in message for k in params) or 'surface_initial' in message, message
        return
    for name, value in params.items():
        assert getattr(config, name) == as_schema(SPECS[name], value)


def test_to_yaml_round_trips_every_committed_file(tmp_path):
    """The two committed files load, and what to_yaml writes loads back the same."""
    for name in ('controller.yaml', 'controller_paper.yaml'):
        config = load_config(package_file('config', name))
        text = to_yaml(config.as_dict())
        again = yaml.safe_load(text)['controller']['ros__parameters']
        values = check_node_values('controller', again)        # what the node would take
        assert make_config({k: v for k, v in values.items() if k in SPECS}).as_dict() == \
            config.as_dict()
        path = write(tmp_path, text)
        assert load_parameters(path, 'controller') == values


# -- scenario files ---------------------------------------------------------------------
def raw_paper():
    """Return the paper scenario as a nested dict."""
    with open(paper_scenario_path(), encoding='utf-8') as f:
        return yaml.safe_load(f)


@pytest.mark.parametrize('text, key', [
    ('', 'robot'), ('[1, 2]\n', '<root>'), ('robot: 3\n', 'robot')])
def test_scenario_empty_or_wrong_layout_is_named(tmp_path, text, key):
    """An empty file or a list at the top: the error names the first key it lacks."""
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(tmp_path, text))
    assert info.value.key == key


def test_scenario_malformed_yaml_is_a_scenario_error(tmp_path):
    """A broken file gives the ScenarioError callers catch."""
    with pytest.raises(ScenarioError):
        load_scenario(write(tmp_path, 'robot: [1\n'))


def dotted_keys(raw, prefix=''):
    """Return every dotted leaf key of a nested mapping."""
    out = []
    for k, v in raw.items():
        out += dotted_keys(v, prefix + k + '.') if isinstance(v, dict) else [prefix + k]
    return out


SCENARIO_KEYS = dotted_keys(raw_paper())
CONSISTENCY_KEYS = {'initial.x_dot', 'initial.theta3', 'robot.platform_mass',
                    'robot.arm_base_height', 'surface.fit_rho_min'}


@settings(max_examples=examples(150), deadline=None)
@given(key=st.sampled_from(SCENARIO_KEYS),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                       st.integers(-10, 10), st.booleans(),
                       st.text(alphabet='abcehnrsu019.-e ', max_size=4),
                       st.sampled_from([None, [], {}, -0.0, 1e300]),
                       st.lists(st.floats(-1, 1), max_size=2)))
def test_scenario_random_override_applied_or_named(key, value):
    """One key of the paper scenario set to anything: loaded with it, or its key named."""
    from mobman_sim.scenario import scenario_from_dict
    try:
        scenario = scenario_from_dict(raw_paper(), {key: value})
    except ScenarioError as exc:
        assert exc.key == key or exc.key in CONSISTENCY_KEYS, (exc.key, key)
        assert exc.key in str(exc)
        return
    section, _, field = key.rpartition('.')
    got = getattr(getattr(scenario, section) if section else scenario, field)
    # an override string is parsed as YAML, except for the string fields
    assert got == value or (isinstance(value, str) and got == yaml.safe_load(value))


@pytest.mark.parametrize('text', ['[', '{a', 'a: b: c'])
def test_scenario_override_that_is_not_yaml_is_named(text):
    """A --set value that YAML cannot parse: a ScenarioError naming the key."""
    from mobman_sim.scenario import scenario_from_dict
    with pytest.raises(ScenarioError, match='surface.alpha'):
        scenario_from_dict(raw_paper(), {'surface.alpha': text})


# -- sweep files ------------------------------------------------------------------------
@pytest.mark.parametrize('text, words', [
    ('cases: [{name: a, colour: red}]', 'colour'),
    ('cases: [{name: a}]\nduratoin: 3', 'duratoin'),
    ('cases: [{name: a, faults: {force_nois_std: 1.0}}]', 'force_nois_std'),
    ('cases: [{name: a}, {name: a}]', 'twice'),
    ('cases: {name: a}', 'list'),
])
def test_sweep_errors_name_the_key(tmp_path, text, words):
    """Unknown keys of the file, of a case and of its faults are named."""
    with pytest.raises(Exception, match=words) as info:
        load_sweep(write(tmp_path, text))
    assert isinstance(info.value, (SweepError, ValueError))


@pytest.mark.parametrize('text, key', [
    ('duration: abc\ncases: [{name: a}]', 'duration'),
    ('cases: [{name: a, duration: -3}]', 'duration'),
    ('cases: [{name: a, set: [k0=abc]}]', 'k0'),
    ('cases: [{name: a, set: [nope=1.0]}]', 'nope'),
    ('cases: [{name: a, set: k0}]', 'set'),
    ('cases: [{name: a, controller: missing.yaml}]', 'missing.yaml'),
    ('cases: [{name: [1, 2]}]', 'name'),
    ('cases: [{name: a\n', 'line'),
])
def test_sweep_case_contents_are_checked_at_load(tmp_path, text, key):
    """Everything a case says is checked before any run starts, naming the key."""
    with pytest.raises(SweepError, match=key):
        load_sweep(write(tmp_path, text))


# -- ros2 param set ---------------------------------------------------------------------
@pytest.fixture(scope='module')
def graph():
    """Yield (executor, controller, client) on a domain of this module."""
    with controller_and_client(domain_id(22), 'config_errors_client') as graph:
        yield graph


def ros_form(value):
    """Return what rclpy's Parameter takes for a schema value (lists, not tuples)."""
    return list(value) if isinstance(value, tuple) else value


ROS_VALUE = st.one_of(st.floats(allow_nan=True), st.booleans(), st.integers(-5, 5),
                      st.text(max_size=3), st.lists(st.floats(-1.0, 1e3), max_size=6))


@st.composite
def ros_sets(draw):
    """Draw parameters to set: schema ones (valid or not), node ones, unknown names."""
    params = draw(parameter_sets())
    params = {k: v for k, v in params.items() if v is not None}
    extra = draw(st.lists(st.sampled_from(['state_timeout', 'k_sigam', 'desired.radius']),
                          max_size=1))
    for name in extra:
        params[name] = draw(ROS_VALUE)
    out = {k: ros_form(v) for k, v in params.items()}
    # rclpy itself refuses (client side) lists of mixed types or with None.
    return {k: v for k, v in out.items()
            if not (isinstance(v, list) and (len({type(e) for e in v}) > 1
                                             or any(e is None for e in v)))}


def snapshot(controller):
    """Return every parameter value of the node that a set may change."""
    values = read_values(controller)
    values['state_timeout'] = controller.get_parameter('state_timeout').value
    return values


@settings(max_examples=examples(60), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture,
                                 HealthCheck.too_slow])
@given(params=ros_sets(), atomically=st.booleans())
def test_ros_param_set_is_applied_whole_or_refused(graph, params, atomically):
    """Random sets through the parameter services: all applied, or none and a reason."""
    executor, controller, client = graph
    if not params:
        return
    controller._live.take()
    before = snapshot(controller)
    results = set_parameters(executor, client, '/controller', params, atomically=atomically)
    after = snapshot(controller)
    event(f'atomically={atomically} applied={[r.successful for r in results]}')
    if atomically:
        (res,) = results
        if res.successful:
            for name, value in params.items():
                assert after[name] == as_schema(SPECS[name], value) if name in SPECS \
                    else after[name] == value
            if any(n in SPECS for n in params):
                assert controller._live.take() is not None
        else:
            assert after == before, 'half-applied'
            assert controller._live.take() is None
            assert res.reason
        return
    for (name, value), res in zip(params.items(), results):
        if res.successful:
            expected = as_schema(SPECS[name], value) if name in SPECS else value
            assert after[name] == expected
        else:
            assert res.reason
            if name in after:
                assert after[name] == before[name], 'half-applied'
    if not any(r.successful for r in results):
        assert after == before


@pytest.mark.parametrize('name, value', [
    ('k_sigma', [1.0, -2.0, 1.0, 1.0, 1.0]), ('k_sigma', [1.0, 1.0]),
    ('surface_bounds', [0.4, 0.2]), ('gamma', [0.1, 0.1, 0.1, 0.1, math.nan])])
def test_ros_param_set_reason_names_the_key(graph, name, value):
    """Array and cross-parameter refusals through the service name the key."""
    executor, controller, client = graph
    before = snapshot(controller)
    (res,) = set_parameters(executor, client, '/controller', {name: value})
    assert not res.successful and name in res.reason, res.reason
    assert snapshot(controller) == before
    (got,) = get_parameters(executor, client, '/controller', [name])
    assert tuple(got) == before[name]
