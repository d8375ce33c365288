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
A validated, immutable scenario loaded once from a YAML file.

Every section is a frozen dataclass; every field carries its allowed range in
its metadata. :func:`load_scenario` rejects unknown keys, missing keys, values
of the wrong type and values out of range with a :class:`ScenarioError` that
names the dotted key (for example ``surface.alpha``).
"""

from collections.abc import Mapping
import copy
import dataclasses
from dataclasses import dataclass, field
import math

import yaml

from .share import package_file


class ScenarioError(ValueError):
    """A scenario file or override that does not validate; names the key."""

    def __init__(self, key, message):
        """Build the error for dotted ``key`` with a human ``message``."""
        super().__init__('%s: %s' % (key, message))
        self.key = key


def _num(lo=None, hi=None, lo_open=False, hi_open=False, doc='', default=dataclasses.MISSING):
    """Declare a float field with an allowed range (and a default, if it may be left out)."""
    return field(default=default, metadata={'lo': lo, 'hi': hi, 'lo_open': lo_open,
                                            'hi_open': hi_open, 'doc': doc})


def _pos(doc=''):
    """Declare a strictly positive float field."""
    return _num(0.0, None, lo_open=True, doc=doc)


def _nonneg(doc=''):
    """Declare a non-negative float field."""
    return _num(0.0, None, doc=doc)


def _choice(*choices, doc='', default=dataclasses.MISSING):
    """Declare a string field with a fixed set of values."""
    return field(default=default, metadata={'choices': choices, 'doc': doc})


def _flag(doc=''):
    """Declare a boolean field."""
    return field(metadata={'doc': doc})


@dataclass(frozen=True)
class RobotParams:
    """Masses, inertias and geometry of the robot (SI units)."""

    wheel_radius: float = _pos('r: wheel radius')
    half_axle: float = _pos('l: half the distance between the wheels')
    arm_offset: float = _num(0.0, None, doc='d: axle centre to theta1 axis, forward')
    l1: float = _pos('half length of link 1 (column height 2 l1)')
    l2: float = _pos('half length of link 2 (length 2 l2)')
    stroke: float = _pos('travel of the prismatic joint theta3, [0, stroke]')
    platform_mass: float = _pos('m_p: chassis + wheels + casters')
    wheel_mass: float = _pos('mass of one wheel (part of m_p)')
    caster_mass: float = _pos('mass of one caster (part of m_p)')
    platform_yaw_inertia: float = _pos('I_p: platform yaw inertia about its COM')
    chassis_com_x: float = _num(doc='chassis COM forward of the axle centre')
    chassis_length: float = _pos('chassis box length (forward)')
    chassis_width: float = _pos('chassis box width')
    chassis_thickness: float = _pos('chassis box thickness, centred on the axle')
    chassis_rear: float = _nonneg('chassis box extends this far behind the axle')
    wheel_width: float = _pos('wheel width')
    wheel_collision: str = _choice('sphere', 'cylinder',
                                   doc='collision shape of the wheels (visual: cylinder)')
    arm_base_height: float = _pos('height of the theta1 joint above the ground')
    link1_mass: float = _pos('m1')
    link2_mass: float = _pos('m2')
    link3_mass: float = _pos('m3')
    link1_inertia: float = _pos('I1: link 1 about the theta1 axis')
    link2_inertia: float = _pos('I2: link 2 about the theta2 axis')
    link3_inertia: float = _pos('I3 at theta3 = 0: link 3 about its COM, transverse')
    tool_mass: float = _pos('tool beyond the force sensor')
    tool_length: float = _pos('sensor origin to the tip point along the stroke')
    tip_radius: float = _pos('radius of the spherical tip')
    caster_radius: float = _pos('radius of the sphere casters')
    front_caster_x: float = _pos('front casters, forward of the axle')
    front_caster_y: float = _pos('front casters, lateral offset (both sides)')
    rear_caster_x: float = _num(None, 0.0, doc='rear outriggers, forward of the axle (<= 0)')
    rear_caster_y: float = _pos('rear outriggers, lateral offset (both sides)')
    rear_caster_clearance: float = _nonneg('rear outriggers: gap to the ground at rest')
    wheel_friction: float = _num(0.0, 10.0, doc='lateral friction of the wheels')
    ground_friction: float = _num(0.0, 10.0, doc='lateral friction of the ground')


@dataclass(frozen=True)
class SurfaceParams:
    """
    The true surface and how it is simulated.

    shape paraboloid: Phi = alpha ((x - x0)^2 + (y - y0)^2) + z - c, the
    paper's, about (center_x, center_y); shape plane: Phi = tilt_x (x - x0)
    + tilt_y (y - y0) + z - c (a plane falling by tilt_x per m along x).
    """

    alpha: float = _pos('paraboloid: true alpha of Phi')
    c: float = _pos('true c of Phi (m): the height at the centre')
    kind: str = _choice('sphere', 'heightfield', 'box',
                        doc='sphere: a primitive fitted to the band (paraboloid only); '
                            'heightfield: the exact surface on a grid; box: a box whose '
                            'top face is the plane (plane only)')
    fit_rho_min: float = _nonneg('sphere: radius where heights match exactly (inner)')
    fit_rho_max: float = _pos('sphere: radius where heights match exactly (outer)')
    grid_spacing: float = _num(0.001, 0.1, doc='heightfield: grid spacing (m)')
    grid_half_extent: float = _pos('heightfield: half side of the square grid (m)')
    contact_stiffness: float = _nonneg('tip contact stiffness N/m; 0 = rigid')
    contact_damping: float = _nonneg('tip contact damping N s/m (with stiffness)')
    shape: str = _choice('paraboloid', 'plane', doc='the true surface', default='paraboloid')
    center_x: float = _num(doc='centre of the surface, x (m)', default=0.0)
    center_y: float = _num(doc='centre of the surface, y (m)', default=0.0)
    tilt_x: float = _num(-1.0, 1.0, doc='plane: fall of the height per m along x',
                         default=0.0)
    tilt_y: float = _num(-1.0, 1.0, doc='plane: fall of the height per m along y',
                         default=0.0)
    model: str = _choice('', 'paraboloid', 'plane', 'polynomial',
                         doc="the model the controller assumes (surface.model); '' is the "
                             'shape itself', default='')
    terms: str = field(default='x2 y2', metadata={
        'doc': 'polynomial: the terms the controller assumes (surface.terms)'})


@dataclass(frozen=True)
class InitialState:
    """Initial q and q_dot; the base velocity must satisfy the constraint."""

    x: float = _num()
    y: float = _num()
    theta: float = _num()
    theta1: float = _num()
    theta2: float = _num()
    theta3: float = _num()
    x_dot: float = _num()
    y_dot: float = _num()
    theta_dot: float = _num()
    theta1_dot: float = _num()
    theta2_dot: float = _num()
    theta3_dot: float = _num()


class DesiredMotion(Mapping):
    """
    The controller's task: its desired.* parameters, as the scenario file gives them.

    The simulator does not use them; the controller's schema
    (mobman_control.params) validates them where a law is built from the
    scenario. Here a key is read as a mapping or as an attribute
    (``scenario.desired.force``), and values must be numbers, strings or
    lists of them.
    """

    def __init__(self, values):
        """Keep a copy of the mapping."""
        object.__setattr__(self, '_values', dict(values))

    def __getitem__(self, key):
        """Return the value of key."""
        return self._values[key]

    def __iter__(self):
        """Iterate over the keys."""
        return iter(self._values)

    def __len__(self):
        """Return the number of keys."""
        return len(self._values)

    def __getattr__(self, name):
        """Return the value of key name."""
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        """Refuse: a scenario is immutable."""
        raise AttributeError('the desired section is immutable')

    def __eq__(self, other):
        """Equal to a mapping with the same items."""
        return isinstance(other, Mapping) and dict(self) == dict(other)

    def __hash__(self):
        """Hash the items (lists as tuples)."""
        return hash(repr(sorted(self._values.items())))

    def __repr__(self):
        """Show the items."""
        return f'DesiredMotion({self._values!r})'


def _check_desired(raw, prefix):
    """Return the desired section as a DesiredMotion; its values are checked for kind only."""
    if not isinstance(raw, dict):
        raise ScenarioError(prefix.rstrip('.'), 'expected a mapping, got %r' % (raw,))
    for key, value in raw.items():
        flat = value if isinstance(value, list) else [value]
        flat = [v for item in flat for v in (item if isinstance(item, list) else [item])]
        for v in flat:
            if isinstance(v, bool) or not isinstance(v, (int, float, str)):
                raise ScenarioError(prefix + str(key), 'expected a number, a string or a '
                                    'list of numbers, got %r' % (value,))
            if isinstance(v, float) and not math.isfinite(v):
                raise ScenarioError(prefix + str(key), 'expected finite numbers, got %r'
                                    % (value,))
    return DesiredMotion(raw)


@dataclass(frozen=True)
class Disturbance:
    """Base disturbance: world-frame force on the chassis at the axle centre."""

    enabled: bool = _flag()
    amplitude: float = _nonneg('N; force = amplitude (sin wt, cos wt, 0)')
    frequency: float = _nonneg('w (rad/s)')


@dataclass(frozen=True)
class EffortLimits:
    """Physical actuator limits of the simulated robot (N m, N)."""

    wheel: float = _pos('each wheel motor (N m)')
    joint1: float = _pos('theta1 (N m)')
    joint2: float = _pos('theta2 (N m)')
    joint3: float = _pos('theta3 (N)')

    def as_list(self):
        """Return the limits in effort order [tau_l, tau_r, tau_1, tau_2, tau_3]."""
        return [self.wheel, self.wheel, self.joint1, self.joint2, self.joint3]


@dataclass(frozen=True)
class Scenario:
    """A whole scenario: robot, surface, initial state, goal and timing."""

    robot: RobotParams
    surface: SurfaceParams
    initial: InitialState
    desired: DesiredMotion
    disturbance: Disturbance
    effort_limits: EffortLimits
    dt: float = _num(1e-5, 0.1, doc='simulation step (s)')
    duration: float = _pos('length of a run (s)')
    gravity: float = _pos('magnitude of gravity (m/s^2), acting along -z')
    solver_iterations: int = field(default=50, metadata={'lo': 1, 'hi': 10000})


def _check_scalar(key, value, ftype, meta):
    if ftype is bool:
        if not isinstance(value, bool):
            raise ScenarioError(key, 'expected true or false, got %r' % (value,))
        return value
    if ftype is str:
        if not isinstance(value, str):
            raise ScenarioError(key, 'expected a string, got %r' % (value,))
        choices = meta.get('choices')
        if choices and value not in choices:
            raise ScenarioError(key, '%r is not one of %s' % (value, ', '.join(choices)))
        return value
    if ftype is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(key, 'expected an integer, got %r' % (value,))
        out = value
    else:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(key, 'expected a number, got %r' % (value,))
        out = float(value)
        if not math.isfinite(out):
            raise ScenarioError(key, 'expected a finite number, got %r' % (value,))
    lo, hi = meta.get('lo'), meta.get('hi')
    if lo is not None and (out < lo or (meta.get('lo_open') and out == lo)):
        raise ScenarioError(key, '%r is out of range (must be %s %r)'
                            % (value, '>' if meta.get('lo_open') else '>=', lo))
    if hi is not None and (out > hi or (meta.get('hi_open') and out == hi)):
        raise ScenarioError(key, '%r is out of range (must be %s %r)'
                            % (value, '<' if meta.get('hi_open') else '<=', hi))
    return out


def _build(cls, raw, prefix):
    if not isinstance(raw, dict):
        raise ScenarioError(prefix.rstrip('.') or '<root>',
                            'expected a mapping, got %r' % (raw,))
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in raw:
        if key not in fields:
            raise ScenarioError(prefix + str(key), 'unknown key')
    values = {}
    for name, f in fields.items():
        key = prefix + name
        if name not in raw:
            if f.default is dataclasses.MISSING:
                raise ScenarioError(key, 'missing key')
            values[name] = f.default
        elif f.type is DesiredMotion:
            values[name] = _check_desired(raw[name], key + '.')
        elif dataclasses.is_dataclass(f.type):
            values[name] = _build(f.type, raw[name], key + '.')
        else:
            values[name] = _check_scalar(key, raw[name], f.type, f.metadata)
    return cls(**values)


def _yaml_value(dotted, value):
    """Return a string value parsed as YAML (others as they are); ScenarioError if not YAML."""
    if not isinstance(value, str):
        return value
    try:
        return yaml.safe_load(value)
    except yaml.YAMLError:
        raise ScenarioError(dotted, f'{value!r} is not a YAML value') from None


def _apply_override(raw, dotted, value):
    parts = dotted.split('.')
    node = raw
    cls = Scenario
    for i, part in enumerate(parts):
        if cls is DesiredMotion and i == len(parts) - 1 and isinstance(node, dict):
            # the controller's keys: checked where the law is built
            node[part] = _yaml_value(dotted, value)
            return
        names = {f.name: f for f in dataclasses.fields(cls)} if cls else {}
        if part not in names or not isinstance(node, dict):
            raise ScenarioError(dotted, 'unknown key')
        if i == len(parts) - 1:
            if dataclasses.is_dataclass(names[part].type):
                raise ScenarioError(dotted, 'is a section, not a value')
            if names[part].type is not str:
                value = _yaml_value(dotted, value)
            node[part] = value
            return
        sub = names[part].type
        if not (dataclasses.is_dataclass(sub) or sub is DesiredMotion):
            raise ScenarioError(dotted, 'unknown key')
        node = node.setdefault(part, {})
        cls = sub


def _check_consistency(s):
    ini = s.initial
    side = ini.x_dot * math.cos(ini.theta) + ini.y_dot * math.sin(ini.theta)
    if abs(side) > 1e-9:
        raise ScenarioError('initial.x_dot', 'initial base velocity violates the '
                            'nonholonomic constraint (x_dot cos(theta) + y_dot '
                            'sin(theta) = %g, must be 0)' % side)
    if not 0.0 <= ini.theta3 <= s.robot.stroke:
        raise ScenarioError('initial.theta3', '%r is out of range (must be in [0, '
                            'robot.stroke = %r])' % (ini.theta3, s.robot.stroke))
    r = s.robot
    if r.wheel_mass * 2 + r.caster_mass * 4 >= r.platform_mass:
        raise ScenarioError('robot.platform_mass', 'must exceed the wheels and casters')
    if r.arm_base_height <= r.wheel_radius + r.chassis_thickness / 2 - 1e-12:
        raise ScenarioError('robot.arm_base_height', 'must be on or above the chassis top')
    if s.surface.fit_rho_min >= s.surface.fit_rho_max:
        raise ScenarioError('surface.fit_rho_min', 'must be below surface.fit_rho_max')
    if s.surface.shape == 'plane' and s.surface.kind == 'sphere':
        raise ScenarioError('surface.kind', 'a plane is simulated as a box or a heightfield: '
                            'set surface.kind: box')
    if s.surface.shape == 'paraboloid' and s.surface.kind == 'box':
        raise ScenarioError('surface.kind', 'a box is a plane: a paraboloid is simulated as '
                            'a sphere or a heightfield')


def scenario_from_dict(raw, overrides=None):
    """Validate a nested mapping (and dotted ``overrides``) into a Scenario."""
    raw = copy.deepcopy(raw) if raw is not None else {}
    if not isinstance(raw, dict):
        raise ScenarioError('<root>', 'expected a mapping at the top level')
    for dotted, value in (overrides or {}).items():
        _apply_override(raw, dotted, value)
    scenario = _build(Scenario, raw, '')
    _check_consistency(scenario)
    return scenario


def load_scenario(path, overrides=None):
    """
    Load and validate a scenario YAML file, with optional dotted overrides.

    ``overrides`` maps dotted keys (``'surface.alpha'``) to values; string
    values are parsed as YAML scalars, so ``'0.06'`` becomes a number.
    """
    with open(path, 'r', encoding='utf-8') as f:
        try:
            raw = yaml.safe_load(f)
        except yaml.YAMLError as exc:
            raise ScenarioError(str(path), f'not valid YAML: {exc}') from None
    return scenario_from_dict(raw, overrides)


def paper_scenario_path():
    """Return the path of the paper's scenario (config/scenarios/paper.yaml of the package)."""
    return package_file('config', 'scenarios', 'paper.yaml')
