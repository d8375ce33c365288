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
The controller's gains and options: one schema, declared once.

Each entry of ``SCHEMA`` gives a name, a type, a default (the default
variant's value), a range, a description and whether it may change while
the controller runs. The same entries validate the YAML file, build the ROS
ParameterDescriptors of the controller node, check ``ros2 param set`` and
make the parameter table of the docs. No ROS import here.
"""

from dataclasses import dataclass
import math

import yaml


class ConfigError(ValueError):
    """A controller configuration value or file is invalid; names the key."""


@dataclass(frozen=True)
class Spec:
    """One parameter: type is 'double', 'double[N]', 'bool' or 'int'."""

    name: str
    type: str  # noqa: A003 - the schema's field name, as in ROS parameter descriptors
    default: object
    lo: float = -math.inf
    hi: float = math.inf
    description: str = ''
    live: bool = True
    paper: object = None   # the value of the printed paper (variant 'paper')

    @property
    def size(self):
        """Array length for 'double[N]', else None."""
        if self.type.startswith('double['):
            return int(self.type[7:-1])
        return None


SCHEMA = (
    # Kinematic loop of the chained form, (28) and the eta filter.
    Spec('k0', 'double', 5.0, 1e-6, 1e4, 'eta filter rate k0 (1/s) of (28)', paper=30.0),
    Spec('k1', 'double', 6.0, 1e-6, 1e4, 'heading error gain k1 of (28)', paper=200.0),
    Spec('k2', 'double', 1.0, 1e-6, 1e3, 'chained-form gain k2 of s3 = e3 + k2 e2 u_d1',
         paper=1.0),
    Spec('k3', 'double', 1.0, 1e-6, 1e3, 'chained-form gain k3 on s3 in u2', paper=1.0),
    Spec('k_a', 'double[2]', (1.0, 1.0), 0.0, 1e3,
         'K_a: arm position gains on theta1, theta2 (1/s) of (28)', paper=(1.0, 1.0)),
    Spec('k_u1', 'double[2]', (1.0, 1.0), 0.0, 1e3,
         'K_u1: integral gains on the arm velocity error of (30) (not given in the paper)',
         paper=(1.0, 1.0)),
    # Dynamic loop (38).
    Spec('k_sigma', 'double[5]', (1.0, 1.0, 1.0, 1.0, 1.0), 0.0, 1e4,
         'K_sigma: feedback on sigma per coordinate u1, u2, theta1, theta2, theta3',
         paper=(1.0, 1.0, 1.0, 1.0, 1.0)),
    Spec('gamma', 'double[5]', (0.1,) * 5, 0.0, 1e3,
         'gamma_i: adaptation rates of c_hat_i in (43)', paper=(0.1,) * 5),
    Spec('beta', 'double[5]', (1.0,) * 5, 1e-6, 1e3,
         'beta_i: weights of the robust terms of (38)', paper=(1.0,) * 5),
    Spec('c_hat_initial', 'double[5]', (1.0,) * 5, 0.0, 1e4,
         'initial c_hat_i', live=False, paper=(1.0,) * 5),
    Spec('b_delta', 'double[2]', (1.0, 1.0), 0.0, 1e3,
         'b_delta1, b_delta2: bounds of the surface-error rate of Assumption 2.4',
         paper=(1.0, 1.0)),
    Spec('decay_floor', 'double', 0.05, 0.0, 10.0,
         'floor added to rho_i = q_i = 1/(1+t)^2 (boundary layer of the robust term)',
         paper=0.0),
    Spec('leak_floor', 'double', 0.01, 0.0, 10.0,
         'floor added to the leakage h_i = 1/(1+t)^2 of (43)', paper=0.0),
    # Force loop.
    Spec('k_lambda', 'double', 0.5, 0.0, 1e3, 'K_lambda: force error feedback of (38)',
         paper=0.5),
    Spec('k_vartheta', 'double', 0.01, 0.0, 1e3,
         'K_vartheta: rate of the force filter (29) on the arm coordinates', paper=0.01),
    Spec('k_force_integral', 'double', 2.0, 0.0, 1e3,
         'integral gain on the force error along the estimated normal (1/s)', paper=0.0),
    Spec('force_filter_cutoff', 'double', 0.0, 0.0, 1e4,
         'cutoff (Hz) of a first-order low-pass on the measured contact force; 0 = off',
         paper=0.0),
    Spec('contact_threshold', 'double', 1.0, 0.0, 1e3,
         'force (N) above which the tip counts as in contact', paper=1.0),
    Spec('contact_loss_delay', 'double', 0.02, 0.0, 10.0,
         'time (s) below contact_threshold before the contact-loss mode starts', paper=None),
    Spec('approach_speed', 'double', 0.05, 0.0, 1.0,
         'speed (m/s) of the tip towards the surface in the contact-loss mode', paper=None),
    Spec('approach_gain', 'double', 50.0, 0.0, 1e4,
         'gain (N s/m) on the normal speed error in the contact-loss mode', paper=None),
    # Surface estimate.
    Spec('surface_initial', 'double', 0.005, 1e-6, 10.0,
         'initial estimate of the surface parameter alpha (W_hat = [a, a])', live=False,
         paper=0.005),
    Spec('surface_gain', 'double', 10.0, 0.0, 1e4,
         'rate (1/s) of the normalised force-direction surface estimator', paper=10.0),
    Spec('surface_bounds', 'double[2]', (0.001, 0.5), 0.0, 100.0,
         'projection interval of W_hat', paper=(0.001, 0.5)),
    Spec('omega_hat_max', 'double', 1.0, 0.0, 1e6, 'projection bound of omega_hat of (42)',
         paper=None),
    Spec('c_hat_max', 'double', 100.0, 0.0, 1e9, 'projection bound of each c_hat_i',
         paper=None),
    Spec('c_hat_min', 'double', 0.4, 0.0, 1e9,
         'lower projection bound of each c_hat_i (keeps the robust term alive in long runs)',
         paper=0.0),
    Spec('sat_width', 'double', 0.05, 1e-9, 1e3,
         'boundary layer of the saturation that replaces sgn(sigma) in (40), Remark 4.2',
         paper=0.05),
    # Limits and references.
    Spec('effort_limits', 'double[5]', (10.0, 10.0, 20.0, 20.0, 30.0), 1e-6, 1e4,
         'limits of tau_l, tau_r (N m), tau_1, tau_2 (N m), tau_3 (N)',
         paper=(10.0, 10.0, 20.0, 20.0, 30.0)),
    Spec('eta_max', 'double', 2.0, 1e-6, 1e3, 'bound of eta (rad/s)'),
    Spec('speed_max', 'double', 2.5, 1e-6, 1e3, 'bound of the forward speed reference (m/s)',
         paper=None),
    Spec('lateral_accel_max', 'double', 3.0, 1e-6, 1e3,
         'bound of the reference lateral acceleration |v u1| (m/s^2)'),
    # The fixes over the printed law, each on its own switch.
    Spec('saturate_efforts', 'bool', True, description='clip efforts to effort_limits '
         '(wheels together, keeping their ratio) with anti-windup on every integrator',
         paper=False),
    Spec('bound_references', 'bool', True,
         description='bound eta, the forward speed and the lateral acceleration of the '
         'reference', paper=False),
    Spec('surface_isotropic', 'bool', False,
         description='estimate one alpha for the rotationally symmetric surface '
         '(W_hat = [a, a]) instead of the two entries of W_hat separately', paper=False),
    Spec('surface_from_force', 'bool', True,
         description='estimate the surface from the measured force direction instead of '
         '(41)', paper=False),
    Spec('force_integral', 'bool', True,
         description='integral action on the force error along the estimated normal',
         paper=False),
    Spec('drop_measured_acceleration', 'bool', True,
         description='leave the measured-acceleration term out of Y1 (it closes an '
         'algebraic loop)', paper=False),
    Spec('use_tau_h', 'bool', False,
         description='add the surface-error compensation tau_h of (40)', paper=True),
    Spec('contact_loss_mode', 'bool', True,
         description='out of contact for contact_loss_delay, push with lambda_d alone and '
         'brake the approach along the estimated normal to approach_speed',
         paper=False),
    Spec('adaptive_projection', 'bool', True,
         description='project W_hat, omega_hat and c_hat to their bounds, floor the '
         'leakage and boundary layer', paper=False),
)

SPECS = {s.name: s for s in SCHEMA}


def _check(spec, value):
    """Return value converted to the spec's type, or raise ConfigError."""
    name = spec.name
    if spec.type == 'bool':
        if not isinstance(value, bool):
            raise ConfigError(f'{name}: expected true or false, got {value!r}')
        return value
    if spec.type == 'int':
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f'{name}: expected an integer, got {value!r}')
        items = (value,)
    elif spec.size is None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f'{name}: expected a number, got {value!r}')
        items = (float(value),)
    else:
        if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
            raise ConfigError(f'{name}: expected a list of {spec.size} numbers, got {value!r}')
        if len(value) != spec.size:
            raise ConfigError(f'{name}: expected {spec.size} values, got {len(value)}')
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
            raise ConfigError(f'{name}: expected numbers, got {list(value)!r}')
        items = tuple(float(v) for v in value)
    for v in items:
        if math.isnan(v) or not (spec.lo <= v <= spec.hi):
            raise ConfigError(
                f'{name}: {v!r} is outside [{spec.lo}, {spec.hi}]')
    if spec.type == 'int':
        return value
    return items[0] if spec.size is None else items


def cross_check(values):
    """Rules that span several parameters; raise ConfigError on a violation."""
    if not values['c_hat_min'] <= values['c_hat_max']:
        raise ConfigError(f'c_hat_min: {values["c_hat_min"]} must not exceed c_hat_max '
                          f'{values["c_hat_max"]}')
    lo, hi = values['surface_bounds']
    if not lo < hi:
        raise ConfigError(f'surface_bounds: lower {lo} must be below upper {hi}')
    if values['adaptive_projection'] and not lo <= values['surface_initial'] <= hi:
        raise ConfigError(
            f'surface_initial: {values["surface_initial"]} is outside surface_bounds '
            f'[{lo}, {hi}]')


class Config:
    """A validated, immutable set of controller parameters (attribute access)."""

    __slots__ = ('_values',)

    def __init__(self, values):
        object.__setattr__(self, '_values', dict(values))

    def __getattr__(self, name):
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError('Config is immutable; use replace()')

    def as_dict(self):
        """Return a plain dict of every parameter."""
        return dict(self._values)

    def replace(self, **changes):
        """Return a new Config with some values changed, validated as a whole."""
        return make_config({**self._values, **changes})

    @property
    def variant(self):
        """Return 'paper' if every fix is off and gains are as printed, else 'default'/'custom'."""
        if all(self._values[s.name] == _as_type(s, s.paper) for s in SCHEMA
               if s.paper is not None):
            return 'paper'
        if all(self._values[s.name] == _as_type(s, s.default) for s in SCHEMA):
            return 'default'
        return 'custom'


def _as_type(spec, value):
    if spec.size is not None:
        return tuple(float(v) for v in value)
    if spec.type == 'double':
        return float(value)
    return value


def make_config(values=None):
    """Validate a mapping of parameter values over the defaults into a Config."""
    values = dict(values or {})
    unknown = sorted(set(values) - set(SPECS))
    if unknown:
        raise ConfigError(f'unknown parameter(s): {", ".join(unknown)}')
    out = {}
    for spec in SCHEMA:
        out[spec.name] = _check(spec, values.get(spec.name, spec.default))
    cross_check(out)
    return Config(out)


def paper_values():
    """Return the parameter values of the printed law (variant 'paper')."""
    return {s.name: s.paper if s.paper is not None else s.default for s in SCHEMA}


class _UniqueKeyLoader(yaml.SafeLoader):
    """A SafeLoader that refuses a key given twice in one mapping."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f'{key}: given twice', key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def load_config(path, node_name='controller', overrides=None):
    """
    Load a controller YAML in the ros__parameters layout, validated once.

    The file holds ``<node_name>: {ros__parameters: {...}}``; a missing
    parameter takes its default. ``overrides`` maps names to values.
    """
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.load(f, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: not valid YAML: {exc}') from None
    if not isinstance(doc, dict) or node_name not in doc:
        raise ConfigError(f'{path}: expected a top-level key {node_name!r}')
    section = doc[node_name]
    if not isinstance(section, dict) or 'ros__parameters' not in section:
        raise ConfigError(f'{path}: {node_name}.ros__parameters is missing')
    params = section['ros__parameters']
    if not isinstance(params, dict):
        raise ConfigError(f'{path}: {node_name}.ros__parameters must be a mapping')
    params = {k: v for k, v in params.items() if k not in NODE_ONLY}
    params.update(overrides or {})
    try:
        return make_config(params)
    except ConfigError as exc:
        raise ConfigError(f'{path}: {exc}') from None


# Parameters of the controller node that are not law gains (declared by the node).
NODE_ONLY = frozenset({'use_sim_time', 'scenario', 'joints', 'state_timeout',
                       'sensor_frame', 'publish_state'})


def to_yaml(values, node_name='controller', header=''):
    """Render parameter values as a ros__parameters YAML file, one commented line each."""
    lines = [header.rstrip()] if header else []
    lines += [f'{node_name}:', '  ros__parameters:']
    for spec in SCHEMA:
        v = _as_type(spec, values[spec.name])
        if isinstance(v, tuple):
            text = '[' + ', '.join(repr(x) for x in v) + ']'
        elif isinstance(v, bool):
            text = 'true' if v else 'false'
        elif isinstance(v, float) and math.isinf(v):
            text = '.inf'
        else:
            text = repr(v)
        lines.append(f'    # {spec.description}')
        lines.append(f'    {spec.name}: {text}')
    return '\n'.join(lines) + '\n'
