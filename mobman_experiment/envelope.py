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
The operating envelope: ``mobman-experiment --envelope FILE --samples N --seed S``.

An envelope file (YAML, ``config/envelopes/standard.yaml``) names the
dimensions along which the paper's scenario may change; each has a range
``[lo, hi]`` or a list of ``choices``, a ``nominal`` value (the paper's),
what it ``maps_to`` and how (``mode``)::

    duration: 20.0              # s of each run (default 20)
    touch_at_start: true        # surface.c and the sphere's fit band follow the tip
    initial_stroke_band: 0.05   # theta3(0) moved, where it must be (fit_initial_stroke)
    dimensions:
      surface_alpha: {range: [0.025, 0.075], nominal: 0.05, maps_to: surface.alpha}
      arm_mass: {range: [0.5, 2.0], nominal: 1.0, mode: scale,
                 maps_to: [robot.link1_mass, robot.link2_mass, robot.link3_mass]}
      direction: {choices: [1, -1], nominal: 1, mode: scale, maps_to: desired.rate}

A target is a scenario value by its dotted key, a controller parameter by its
name, ``faults.KEY`` (mobman_sim.sensor_faults.Faults) or one of the
``pose.*`` quantities of the initial state (POSE_TARGETS). Modes, applied in
this order: ``value`` (the target is the sample), then ``pose``, ``scale``
(the target's value so far times the sample), ``ratio`` (the sample times the
case's value of the key ``of``), ``steps`` (the sample in seconds as whole
steps of the scenario's dt). A dimension with ``enabled: false`` is kept in
the file and neither sampled nor applied.

The cases: N samples of a Latin hypercube over the enabled dimensions
(:func:`latin_hypercube`, seeded by numpy.random.default_rng(S)), and the
one-at-a-time corners (:func:`corner_cases`: the nominal, then each dimension
at its lower and upper bound, or at each other choice, with every other at
its nominal). Each case is one closed-loop run (mobman_experiment.runner.run)
in a local process, or on a worker of a Dask cluster (``--scheduler``,
mobman_experiment.engine); :func:`classify` judges its metrics.
"""

import copy
import csv
import dataclasses
import json
import math
import os
import sys
import tempfile

from mobman_control.feasibility import Plant
from mobman_control.kinematics import tip_position
from mobman_control.law_setup import law_setup
from mobman_control.params import ConfigError
from mobman_control.params import load_config
from mobman_control.params import make_config
from mobman_control.params import SPECS
from mobman_sim.scenario import scenario_from_dict
from mobman_sim.scenario import ScenarioError
from mobman_sim.sensor_faults import Faults
from mobman_sim.share import package_file
from mobman_sim.surface import Surface
import numpy as np
import yaml

from .engine import JobError
from .engine import open_engine
from .envelope_plots import pass_fail_map
from .envelope_plots import worst_series
from .inputs import check_duration
from .inputs import InputError
from .inputs import read_faults
from .inputs import split_overrides
from .metrics import to_jsonable
from .metrics import write_json
from .plots import make_figures
from .runner import run
from .sweep import SAFE_TILT_RAD
from .task_check import scenario_reasons
from .task_check import stroke_of

TOP_KEYS = frozenset({'duration', 'touch_at_start', 'initial_stroke_band', 'dimensions'})
DIMENSION_KEYS = frozenset({'range', 'choices', 'nominal', 'maps_to', 'mode', 'of',
                            'enabled'})
MODES = ('value', 'scale', 'ratio', 'steps')
#: The initial state relative to the start of the desired circle (R, 0) at heading 0:
#: the base offset (m) and its direction (rad), the heading (rad) and the forward speed
#: (m/s); x_dot = -v sin(theta), y_dot = v cos(theta) keep the nonholonomic constraint.
POSE_TARGETS = ('pose.offset', 'pose.offset_direction', 'pose.heading', 'pose.speed')
#: What the feasibility check keeps from each end of the stroke (m).
FEASIBILITY_MARGIN = Plant.margin
#: What fit_initial_stroke moves beyond the least shift (m): the check compares exactly.
SHIFT_TOLERANCE = 1e-9
CLASSES = ('passed', 'failed', 'diverged', 'tipped', 'infeasible', 'error')

#: The pass criteria over the last 5 s: (name, metric, comparison, threshold).
CRITERIA = (
    ('position', 'rms_position_error_m', '<=', 0.02),
    ('heading', 'rms_heading_error_rad', '<=', 0.02),
    ('arm', 'rms_arm_error_rad', '<=', 0.01),
    ('force', 'rms_force_error_true_n', '<=', 0.5),
    ('alpha', 'alpha_error_pct', '<=', 10.0),
    ('contact', 'contact_lost_true_s', '==', 0.0),
    ('tilt', 'max_tilt_rad', '<', SAFE_TILT_RAD),
    ('efforts', 'torques_within_limits', '==', True),
    ('diverged', 'diverged', '==', False),
)


class EnvelopeError(InputError):
    """The envelope file or its options are invalid (says where)."""


@dataclasses.dataclass(frozen=True)
class Dimension:
    """One dimension of an envelope, as checked."""

    name: str
    targets: tuple
    nominal: float
    lo: float = None
    hi: float = None
    choices: tuple = None
    mode: str = 'value'
    of: str = None
    enabled: bool = True

    def at(self, u):
        """Return the value at the unit coordinate u in [0, 1)."""
        if self.choices is not None:
            return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]
        return self.lo + u * (self.hi - self.lo)

    def extremes(self):
        """Return the values of this dimension's corners (lo and hi, or every choice)."""
        return list(self.choices) if self.choices is not None else [self.lo, self.hi]


@dataclasses.dataclass
class Envelope:
    """A checked envelope file: its dimensions and what the runs start from."""

    path: str
    text: str
    doc: dict
    duration: float
    touch_at_start: bool
    dimensions: tuple
    scenario_raw: dict
    controller_path: str
    controller_defaults: object
    base: dict = dataclasses.field(default_factory=dict)   # --set: {'scenario', 'controller'}
    stroke_band: float = None        # initial_stroke_band (None: theta3(0) as the scenario's)

    @property
    def enabled(self):
        """Return the dimensions that are sampled."""
        return tuple(d for d in self.dimensions if d.enabled)


def feasible(scenario):
    """
    Return (True, '') if the case's task can be done at all, else (False, the reasons).

    The check is mobman_control.feasibility on the case's scenario (its
    robot, path, force and true surface; mobman_experiment.task_check): the
    steady stroke within its travel, the force within the prismatic joint's
    limit, the path's accelerations within the wheels' traction and below
    tipping. A case it refuses is ``infeasible`` and left out of the pass
    rate; it is still run, so that what the law does with it is on record.
    """
    why = scenario_reasons(scenario)
    return not why, '; '.join(why)


# ---------------------------------------------------------------- the file


def _number(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            value):
        raise EnvelopeError(f'{where}: expected a finite number, got {value!r}')
    return float(value)


def _duration(value, where):
    return check_duration(value, where, EnvelopeError)


def _dotted(raw, key):
    """Return the scalar at a dotted key of a nested mapping, or raise KeyError."""
    node = raw
    for part in key.split('.'):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(key)
        node = node[part]
    if isinstance(node, dict):
        raise KeyError(key)
    return node


def target_kind(target, scenario_raw):
    """Return 'pose', 'faults', 'controller' or 'scenario' for a target; None if unknown."""
    if not isinstance(target, str):
        return None
    if target in POSE_TARGETS:
        return 'pose'
    if target.startswith('faults.'):
        names = {f.name for f in dataclasses.fields(Faults)}
        return 'faults' if target[len('faults.'):] in names else None
    if target.startswith('controller.'):
        return 'controller' if target[len('controller.'):] in SPECS else None
    if target in SPECS:
        return 'controller'
    try:
        _dotted(scenario_raw, target)
    except KeyError:
        return None
    return 'scenario'


def _range(entry, where):
    if 'range' in entry and 'choices' in entry:
        raise EnvelopeError(f'{where}: give a range or choices, not both')
    if 'range' in entry:
        r = entry['range']
        if not isinstance(r, (list, tuple)) or len(r) != 2:
            raise EnvelopeError(f'{where}.range: expected [lo, hi], got {r!r}')
        lo, hi = (_number(v, f'{where}.range') for v in r)
        if lo > hi:
            raise EnvelopeError(f'{where}.range: lo {lo!r} is above hi {hi!r}')
        return lo, hi, None
    if 'choices' in entry:
        c = entry['choices']
        if not isinstance(c, (list, tuple)) or not c:
            raise EnvelopeError(f'{where}.choices: expected a non-empty list, got {c!r}')
        return None, None, tuple(_number(v, f'{where}.choices') for v in c)
    raise EnvelopeError(f'{where}: needs a range [lo, hi] or a list of choices')


def _targets(entry, where, scenario_raw):
    targets = entry.get('maps_to')
    if isinstance(targets, str):
        targets = [targets]
    if not isinstance(targets, (list, tuple)) or not targets:
        raise EnvelopeError(f'{where}.maps_to: expected a key or a list of keys, '
                            f'got {targets!r}')
    for t in targets:
        if target_kind(t, scenario_raw) is None:
            raise EnvelopeError(f'{where}.maps_to: unknown target {t!r} (a scenario key, '
                                'a controller parameter, faults.KEY or pose.*)')
    return tuple(targets)


def _dimension(name, entry, where, scenario_raw):
    """Check one dimension's entry; return its Dimension."""
    if not isinstance(entry, dict):
        raise EnvelopeError(f'{where}: expected a mapping, got {entry!r}')
    unknown = sorted(str(k) for k in set(entry) - DIMENSION_KEYS)
    if unknown:
        raise EnvelopeError(f'{where}: unknown key(s): {", ".join(unknown)}')
    lo, hi, choices = _range(entry, where)
    targets = _targets(entry, where, scenario_raw)
    mode = entry.get('mode', 'value')
    if mode not in MODES:
        raise EnvelopeError(f'{where}.mode: {mode!r} is not one of {", ".join(MODES)}')
    pose = [t for t in targets if t in POSE_TARGETS]
    if pose and (mode != 'value' or len(targets) != 1):
        raise EnvelopeError(f'{where}.maps_to: a pose.* target stands alone, mode value')
    of = entry.get('of')
    if (mode == 'ratio') != (of is not None):
        raise EnvelopeError(f'{where}.of: needed with mode ratio, and only with it')
    if of is not None and target_kind(of, scenario_raw) not in ('scenario', 'controller'):
        raise EnvelopeError(f'{where}.of: unknown key {of!r}')
    if 'nominal' not in entry:
        raise EnvelopeError(f'{where}.nominal: missing (the value of the nominal case)')
    nominal = _number(entry['nominal'], f'{where}.nominal')
    if choices is not None and nominal not in choices:
        raise EnvelopeError(f'{where}.nominal: {nominal!r} is not one of the choices')
    if choices is None and not lo <= nominal <= hi:
        raise EnvelopeError(f'{where}.nominal: {nominal!r} is outside [{lo!r}, {hi!r}]')
    if targets == ('pose.offset',) and (lo if choices is None else min(choices)) < 0.0:
        raise EnvelopeError(f'{where}.range: pose.offset is a distance, must be >= 0')
    enabled = entry.get('enabled', True)
    if not isinstance(enabled, bool):
        raise EnvelopeError(f'{where}.enabled: expected true or false, got {enabled!r}')
    return Dimension(name, targets, nominal, lo, hi, choices, mode, of, enabled)


def _check_targets_once(dims, path):
    seen = {}
    for d in dims:
        if not d.enabled or d.mode != 'value':
            continue
        for t in d.targets:
            if t in seen:
                raise EnvelopeError(f'{path}: dimensions.{d.name}.maps_to: {t} is already '
                                    f'set by dimensions.{seen[t]}')
            seen[t] = d.name


def _read_yaml(path):
    try:
        with open(path, encoding='utf-8') as f:
            text = f.read()
    except OSError as exc:
        raise EnvelopeError(f'{path}: {exc.strerror or exc}') from None
    try:
        return text, yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise EnvelopeError(f'{path}: not valid YAML: {exc}') from None


def load_envelope(path, scenario_path=None, controller_path=None, sets=()):
    """
    Read and check an envelope file; return its Envelope.

    sets: KEY=VALUE strings (``--set``) applied to every case before its
    dimensions (a dimension's value wins; a scale or ratio starts from the
    set value). Every dimension is checked, and the nominal case and every
    corner are built (scenario, controller and faults, as a run would), so a
    bad key or value is refused, naming it, before any run starts.
    """
    scenario_path = scenario_path or package_file('config', 'scenarios', 'paper.yaml')
    controller_path = controller_path or package_file('config', 'controller.yaml')
    text, doc = _read_yaml(path)
    if not isinstance(doc, dict) or not isinstance(doc.get('dimensions'), dict) or not doc[
            'dimensions']:
        raise EnvelopeError(f'{path}: expected a mapping with a mapping "dimensions"')
    unknown = sorted(str(k) for k in set(doc) - TOP_KEYS)
    if unknown:
        raise EnvelopeError(f'{path}: unknown key(s): {", ".join(unknown)}')
    duration = _duration(doc.get('duration', 20.0), f'{path}: duration')
    touch = doc.get('touch_at_start', True)
    if not isinstance(touch, bool):
        raise EnvelopeError(f'{path}: touch_at_start: expected true or false, got {touch!r}')
    _, scenario_raw = _read_yaml(scenario_path)
    band = doc.get('initial_stroke_band')
    if band is not None:
        band = _number(band, f'{path}: initial_stroke_band')
        stroke = float(_dotted(scenario_raw, 'robot.stroke'))
        if not 0.0 <= band < 0.5 * stroke or not touch:
            raise EnvelopeError(f'{path}: initial_stroke_band: {band:g} m, expected from 0 '
                                f'to under half the stroke ({0.5 * stroke:g} m), with '
                                'touch_at_start: true')
    c_set, s_set = split_overrides(sets)
    try:
        defaults = load_config(controller_path, overrides=dict(c_set))
    except ConfigError as exc:
        raise EnvelopeError(f'--set: {exc}') from None
    dims = tuple(_dimension(str(name), entry, f'{path}: dimensions.{name}', scenario_raw)
                 for name, entry in doc['dimensions'].items())
    _check_targets_once(dims, path)
    env = Envelope(os.path.abspath(path), text, doc, duration, touch, dims, scenario_raw,
                   controller_path, defaults, {'scenario': s_set, 'controller': c_set},
                   band)
    for case in corner_cases(env, dedupe=False):
        try:
            case_inputs(env, case)
        except (EnvelopeError, InputError) as exc:
            raise EnvelopeError(f'{path}: {case["label"]}: {exc}') from None
    return env


# ------------------------------------------------------------- the design


def latin_hypercube(n, k, rng):
    """
    Return an (n, k) Latin hypercube in [0, 1): each of the n bins of a column holds one.

    Column by column: a random permutation of the bins, and a uniform point in
    each bin, both from ``rng`` (numpy.random.Generator), so the same seed
    gives the same design bit for bit.
    """
    u = np.empty((n, k))
    for j in range(k):
        u[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return u


def nominal_values(env):
    """Return {dimension: nominal} of the enabled dimensions."""
    return {d.name: d.nominal for d in env.enabled}


def lhs_cases(env, samples, seed):
    """Return the ``samples`` Latin-hypercube cases of the enabled dimensions for ``seed``."""
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise EnvelopeError(f'samples: expected a whole number >= 1, got {samples!r}')
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise EnvelopeError(f'seed: expected a whole number >= 0, got {seed!r}')
    rng = np.random.default_rng(seed)
    dims = env.enabled
    u = latin_hypercube(samples, len(dims), rng)
    seeds = rng.integers(0, 2 ** 31 - 1, size=samples)
    width = len(str(samples - 1))
    return [{'id': f'lhs-{i:0{width}d}', 'kind': 'lhs', 'label': f'sample {i}',
             'values': {d.name: float(d.at(u[i, j])) for j, d in enumerate(dims)},
             'seed': int(seeds[i])} for i in range(samples)]


def corner_cases(env, dedupe=True):
    """
    Return the nominal case and the one-at-a-time corners of the enabled dimensions.

    Each corner moves one dimension to its lower or upper bound (or to one of
    its other choices) from the nominal. With ``dedupe``, a corner whose
    overrides are those of the nominal or of an earlier corner is left out.
    """
    base = nominal_values(env)
    out = [{'id': 'nominal', 'kind': 'nominal', 'label': 'nominal', 'values': dict(base),
            'seed': 0}]
    for d in env.enabled:
        for i, v in enumerate(d.extremes()):
            if d.choices is None:
                label = f'{d.name} at its {"lower" if i == 0 else "upper"} bound {v!r}'
            else:
                label = f'{d.name} = {v!r}'
            out.append({'id': '', 'kind': 'corner', 'label': label, 'moved': d.name,
                        'values': dict(base, **{d.name: float(v)}), 'seed': 0})
    if dedupe:
        seen, kept = set(), []
        for case in out:
            key = json.dumps(case_overrides(env, case), sort_keys=True)
            if key not in seen:
                seen.add(key)
                kept.append(case)
        out = kept
    width = len(str(max(len(out) - 2, 0)))
    for i, case in enumerate(out[1:]):
        case['id'] = f'corner-{i:0{width}d}'
        case['seed'] = i + 1
    return out


# ------------------------------------------------------ a case's overrides


def _current(env, key, s_over, c_over):
    """Return the case's value of a scenario key or controller parameter so far."""
    if target_kind(key, env.scenario_raw) == 'controller':
        name = key[len('controller.'):] if key.startswith('controller.') else key
        return c_over.get(name, getattr(env.controller_defaults, name))
    return s_over.get(key, _dotted(env.scenario_raw, key))


def _put(env, target, value, over):
    kind = target_kind(target, env.scenario_raw)
    if kind == 'controller' and target.startswith('controller.'):
        target = target[len('controller.'):]
    elif kind == 'faults':
        target = target[len('faults.'):]
    over[kind][target] = value


def _apply_pose(env, pose, s_over):
    """Set initial.* from the pose values, relative to the start of the case's circle."""
    raw = env.scenario_raw
    ini = raw['initial']
    r0 = float(raw['desired']['radius'])
    dx, dy = float(ini['x']) - r0, float(ini['y'])
    th0 = float(ini['theta'])
    start = {'pose.offset': math.hypot(dx, dy), 'pose.offset_direction': math.atan2(dy, dx),
             'pose.heading': th0,
             'pose.speed': -float(ini['x_dot']) * math.sin(th0)
             + float(ini['y_dot']) * math.cos(th0)}
    start.update(pose)
    radius = float(s_over.get('desired.radius', r0))
    off, direction = start['pose.offset'], start['pose.offset_direction']
    th, v = start['pose.heading'], start['pose.speed']
    # + 0.0: no -0.0, so that equal states give equal overrides (corner_cases)
    s_over['initial.x'] = radius + off * math.cos(direction) + 0.0
    s_over['initial.y'] = off * math.sin(direction) + 0.0
    s_over['initial.theta'] = th + 0.0
    s_over['initial.x_dot'] = -v * math.sin(th) + 0.0
    s_over['initial.y_dot'] = v * math.cos(th) + 0.0


def touching_surface(scenario):
    """
    Return (c, fit_rho_min, fit_rho_max) that put the tip on the surface at t = 0.

    c = z_tip + alpha (x_tip^2 + y_tip^2) of the tip at the initial q
    (mobman_control.kinematics.tip_position); the simulated sphere is fitted
    on the band from the tip's radius at t = 0 to its radius on the desired
    circle at t = 0 (widened to 0.1 m when they nearly coincide), exact at both.
    """
    geometry, reference, _ = law_setup(scenario)
    ini, alpha = scenario.initial, scenario.surface.alpha
    q0 = [ini.x, ini.y, ini.theta, ini.theta1, ini.theta2, ini.theta3]
    tip = tip_position(q0, geometry)
    rho0 = math.hypot(tip[0], tip[1])
    on_path = tip_position([*reference.desired_q(0.0), ini.theta3], geometry)
    rho1 = math.hypot(on_path[0], on_path[1])
    if abs(rho1 - rho0) < 0.05:
        rho1 = rho0 + 0.1 if rho0 < 0.1 or rho1 >= rho0 else rho0 - 0.1
    c = float(tip[2] + alpha * (tip[0] ** 2 + tip[1] ** 2))
    return c, min(rho0, rho1), max(rho0, rho1)


def _steady_stroke(scenario):
    """
    Return (min, max) of the path's theta3 on the surface that touches the tip at t = 0.

    As the feasibility check predicts it (task_check.stroke_of: the base
    pitched back where lambda_d lifts its front), so that a fitted case is
    one the check accepts.
    """
    c, lo, hi = touching_surface(scenario)
    surface = dataclasses.replace(scenario.surface, c=c, fit_rho_min=lo, fit_rho_max=hi)
    return stroke_of(scenario, Surface(surface).height)


def fit_initial_stroke(scenario, band):
    """
    Return the theta3(0) of a case: the scenario's, or moved so that the task fits the stroke.

    With the surface put through the tip at t = 0 (touching_surface), the
    stroke the path needs, [lo, hi], moves with theta3(0) one for one with the
    stroke vertical (theta2 = pi/2, the paper's: a lower tip at t = 0 lowers
    the surface everywhere; nearly so otherwise, and the case's feasibility
    check has the last word). theta3(0) stays as it
    is when it and [lo, hi] are within the feasibility check's travel (0.01
    m from each end): every case that fits runs as it would without this.
    Otherwise it moves by the least amount that puts both at least ``band``
    from the ends or, where no amount does, at least 0.01 m; where nothing
    does, it stays (the case is infeasible by its stroke either way). A tip
    that starts off the path meets a surface at another height: this is the
    arm's extension an operator would start such a task with.
    """
    theta3 = float(scenario.initial.theta3)
    stroke = float(scenario.robot.stroke)
    lo, hi = _steady_stroke(scenario)

    def shifts(keep):                       # the least and the most shift allowed
        return (max(keep - lo, keep - theta3) + SHIFT_TOLERANCE,
                min(stroke - keep - hi, stroke - keep - theta3) - SHIFT_TOLERANCE)

    up, down = shifts(FEASIBILITY_MARGIN)
    if up <= 0.0 <= down:
        return theta3
    for keep in (band, FEASIBILITY_MARGIN):
        up, down = shifts(keep)
        if up <= down:
            return theta3 + (up if up > 0.0 else down)
    return theta3


def case_overrides(env, case):
    """
    Return {'scenario': ..., 'controller': ..., 'faults': ...} of one case.

    The case's values are applied dimension by dimension in the order of the
    modes (value, pose, scale, ratio, steps); then, with touch_at_start,
    surface.c and the sphere's fit band follow the tip at t = 0.
    """
    over = {'scenario': dict(env.base.get('scenario', {})),
            'controller': dict(env.base.get('controller', {})), 'faults': {}}
    dims = [d for d in env.enabled if d.name in case['values']]
    for d in dims:
        if d.mode == 'value' and d.targets[0] not in POSE_TARGETS:
            for t in d.targets:
                _put(env, t, case['values'][d.name], over)
    pose = {d.targets[0]: case['values'][d.name] for d in dims if d.targets[0] in POSE_TARGETS}
    if pose:
        _apply_pose(env, pose, over['scenario'])
    s, c = over['scenario'], over['controller']
    for mode in ('scale', 'ratio', 'steps'):
        for d in (d for d in dims if d.mode == mode):
            v = case['values'][d.name]
            for t in d.targets:
                if mode == 'scale':
                    value = _current(env, t, s, c) * v
                elif mode == 'ratio':
                    value = v * _current(env, d.of, s, c)
                else:
                    dt = float(s.get('dt', env.scenario_raw['dt']))
                    value = int(round(v / dt))
                _put(env, t, value, over)
    if over['faults']:
        over['faults']['seed'] = int(case['seed'])
    if env.touch_at_start:
        try:
            scenario = scenario_from_dict(env.scenario_raw, s)
            if env.stroke_band is not None:
                theta3 = fit_initial_stroke(scenario, env.stroke_band)
                if theta3 != scenario.initial.theta3:
                    s['initial.theta3'] = theta3
                    scenario = scenario_from_dict(env.scenario_raw, s)
            s['surface.c'], s['surface.fit_rho_min'], s['surface.fit_rho_max'] = \
                touching_surface(scenario)
        except (ScenarioError, ValueError) as exc:
            raise EnvelopeError(str(exc)) from None
    return over


def case_inputs(env, case, overrides=None):
    """Return (scenario, config, faults or None) of one case; EnvelopeError naming the key."""
    over = overrides if overrides is not None else case_overrides(env, case)
    try:
        scenario = scenario_from_dict(env.scenario_raw, over['scenario'])
        config = load_config(env.controller_path, overrides=dict(over['controller']))
        law_setup(scenario)
    except (ConfigError, ScenarioError, ValueError) as exc:
        raise EnvelopeError(str(exc)) from None
    return scenario, config, read_faults(over['faults'] or None)


# ---------------------------------------------------------- judging a run


def _fails(metric, op, threshold, value):
    if value is None:
        return True
    if op == '<=':
        return not value <= threshold
    if op == '<':
        return not value < threshold
    return value != threshold


def classify(metrics, feasibility=(True, '')):
    """
    Return (class, failed criteria) of one case's metrics.

    The class is ``infeasible`` (the feasibility check refused it), ``error``
    (the run raised: metrics has ``error``), ``tipped`` (max tilt >= 0.3 rad),
    ``diverged``, ``passed`` (every criterion of CRITERIA) or ``failed``.
    The force criterion takes the true force error, the measured one when
    no truth was recorded.
    """
    ok, _ = feasibility
    if not ok:
        return 'infeasible', []
    if metrics.get('error'):
        return 'error', ['error']
    failed = []
    for name, metric, op, threshold in CRITERIA:
        value = metrics.get(metric)
        if metric == 'rms_force_error_true_n' and value is None:
            value = metrics.get('rms_force_error_n')
        if _fails(metric, op, threshold, value):
            failed.append(name)
    tilt = metrics.get('max_tilt_rad')
    if tilt is not None and tilt >= SAFE_TILT_RAD:
        return 'tipped', failed
    if metrics.get('diverged'):
        return 'diverged', failed
    return ('failed', failed) if failed else ('passed', [])


def badness(metrics):
    """Return how far a case is from passing: its largest metric / threshold ratio."""
    worst = 0.0
    for _, metric, op, threshold in CRITERIA:
        value = metrics.get(metric)
        if op == '<=' and isinstance(value, (int, float)) and threshold > 0.0:
            worst = max(worst, float(value) / threshold)
    lost = metrics.get('contact_lost_true_s')
    if isinstance(lost, (int, float)):
        worst = max(worst, 1.0 + lost) if lost > 0.0 else worst
    return worst


RANK = {'error': 5, 'tipped': 4, 'diverged': 3, 'failed': 2, 'passed': 1, 'infeasible': 0}


def worst_cases(results, k):
    """Return the ids of the k worst runs (by class, then badness); errors and infeasible out."""
    ran = [r for r in results if r['class'] not in ('error', 'infeasible')]
    ran.sort(key=lambda r: (-RANK[r['class']], -badness(r['metrics']), r['id']))
    return [r['id'] for r in ran[:max(0, k)]]


# ------------------------------------------------------------------ runs


def case_job(env, case, overrides, series=False):
    """
    Return the job of one case: plain data, all a worker needs.

    (case, overrides, scenario mapping, controller values or the reason they
    are refused, duration, series). The scenario goes as the file's mapping
    and the case's overrides, the controller as its checked values (built
    here from the controller file; rebuilt by make_config on the worker), the
    faults as their mapping: no path and no object of the package travels,
    so a worker on another machine needs the same package, not this
    machine's files.
    """
    try:
        config = load_config(env.controller_path, overrides=dict(overrides['controller']))
        values = config.as_dict()
    except Exception as exc:   # noqa: B902 -- an error case, as the run would have said
        values = f'{type(exc).__name__}: {exc}'
    return case, overrides, env.scenario_raw, values, env.duration, series


def run_one(job):
    """
    Run one case in this process (a local one or a cluster's worker); return its result.

    job: see :func:`case_job`. The result is a JSON-ready dict; with
    ``series``, the run's timeseries.csv, metrics.json and figures are
    written to a temporary folder and come back as ``files`` (name -> bytes)
    for the caller to write where it wants them.
    """
    case, over, scenario_raw, values, duration, series = job
    result = dict(case, overrides=over)
    try:
        ok, why = feasible(scenario_from_dict(scenario_raw, over['scenario']))
    except Exception:   # noqa: B902 -- the run below reports what is wrong with the case
        ok, why = True, ''
    result['feasible_reason'] = why
    try:
        if isinstance(values, str):
            m = {'error': values}
        else:
            m = _run_case(case, over, scenario_raw, values, duration, series, result)
    except Exception as exc:   # noqa: B902 -- one bad case must not end the envelope
        m = {'error': f'{type(exc).__name__}: {exc}'}
    result['class'], result['reasons'] = classify(m, (ok, why))
    result['metrics'] = m
    return result


def _run_case(case, over, scenario_raw, values, duration, series, result):
    scenario = scenario_from_dict(scenario_raw, over['scenario'])
    res = run(scenario, make_config(values), duration=duration,
              faults=read_faults(over['faults'] or None))
    m = res.metrics
    if series:
        with tempfile.TemporaryDirectory(prefix='mobman-case-') as folder:
            write_json(m, os.path.join(folder, 'metrics.json'))
            res.recorder.save_csv(os.path.join(folder, 'timeseries.csv'))
            make_figures(res.recorder, folder, effort_limits=res.effort_limits,
                         title_suffix=f' ({case["id"]})', alpha_true=scenario.surface.alpha)
            result['files'] = {}
            for name in sorted(os.listdir(folder)):
                with open(os.path.join(folder, name), 'rb') as f:
                    result['files'][name] = f.read()
    res.recorder.close()
    return m


def _failed_job(job, reason):
    """Return the result of a case whose job raised outside the run (or whose worker died)."""
    case, over = job[0], job[1]
    m = {'error': reason}
    cls, reasons = classify(m)
    return dict(case, overrides=over, feasible_reason='', reasons=reasons, metrics=m,
                **{'class': cls})


class _Progress:
    """A one-line progress bar of cases on a terminal; silent elsewhere."""

    def __init__(self, total, enabled):
        self.total, self.done, self.bad = total, 0, 0
        self.enabled = enabled and sys.stderr.isatty()

    def update(self, result):
        self.done += 1
        self.bad += result['class'] != 'passed'
        if self.enabled:
            n = int(30 * self.done / max(self.total, 1))
            sys.stderr.write(f'\r[{"#" * n:<30}] {self.done}/{self.total} cases, '
                             f'{self.bad} not passed')
            sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write('\n')


def run_cases(env, cases, jobs=2, progress=True, folders=None, engine=None):
    """
    Run the cases; return their results in the cases' order.

    engine: a mobman_experiment.engine engine (local processes or a Dask
    cluster); None: ``jobs`` local processes. With ``folders``, each case's
    time series, metrics and figures are written to its folder.
    """
    if engine is None:
        with open_engine('', workers=jobs) as local:
            return run_cases(env, cases, progress=progress, folders=folders, engine=local)
    folders = folders or [None] * len(cases)
    work = [case_job(env, case, case_overrides(env, case), series=folder is not None)
            for case, folder in zip(cases, folders)]
    bar = _Progress(len(work), progress)
    results = [None] * len(work)

    def done(i, out):
        if isinstance(out, JobError):
            out = _failed_job(work[i], out.reason)
        files = out.pop('files', None)
        if folders[i] and files:
            os.makedirs(folders[i], exist_ok=True)
            for name, data in files.items():
                with open(os.path.join(folders[i], name), 'wb') as f:
                    f.write(data)
        results[i] = out
        bar.update(out)

    engine.run_all(run_one, work, progress=done)
    bar.close()
    return results


def summary(results):
    """Return the counts of each class, feasible and pass_rate (passed / feasible)."""
    out = {'cases': len(results)}
    for cls in CLASSES:
        out[cls if cls != 'error' else 'errors'] = sum(r['class'] == cls for r in results)
    out['feasible'] = out['cases'] - out['infeasible']
    out['pass_rate'] = out['passed'] / out['feasible'] if out['feasible'] else None
    return out


# --------------------------------------------------------------- outputs


def _flat(prefix, value, row):
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(f'{prefix}.{k}', v, row)
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _flat(f'{prefix}_{i}', v, row)
    else:
        row[prefix] = value


def csv_rows(results, dims):
    """
    Return (columns, rows) of cases.csv: one row a case.

    id, kind, label, class, reasons, the value of every dimension (``dim.NAME``),
    every override applied (``scenario.KEY``, ``controller.KEY``, ``faults.KEY``)
    and every metric (lists as NAME_0, NAME_1, ...; the ``targets`` verdicts of
    docs/outputs.md are left out: the class and reasons replace them).
    """
    rows = []
    for r in results:
        row = {'id': r['id'], 'kind': r['kind'], 'label': r['label'], 'class': r['class'],
               'reasons': ' '.join(r['reasons']), 'feasible_reason': r['feasible_reason'],
               'seed': r['seed']}
        for d in dims:
            row[f'dim.{d.name}'] = r['values'].get(d.name)
        for kind in ('scenario', 'controller', 'faults'):
            for k, v in r['overrides'][kind].items():
                row[f'{kind}.{k}'] = v
        for k, v in r['metrics'].items():
            if k != 'targets':
                _flat(k, v, row)
        rows.append(row)
    columns = []
    for row in rows:
        columns.extend(k for k in row if k not in columns)
    return columns, rows


def write_csv(path, results, dims):
    """Write cases.csv (see csv_rows)."""
    columns, rows = csv_rows(results, dims)
    with open(path, 'w', encoding='utf-8', newline='') as f:
        w = csv.DictWriter(f, fieldnames=columns, restval='')
        w.writeheader()
        for row in rows:
            w.writerow({k: ('' if v is None else v) for k, v in row.items()})


TABLE = (('rms_position_error_m', 'pos m'), ('rms_heading_error_rad', 'heading rad'),
         ('rms_arm_error_rad', 'arm rad'), ('rms_force_error_true_n', 'force N'),
         ('alpha_error_pct', 'alpha err %'), ('contact_lost_true_s', 'contact lost s'),
         ('max_tilt_rad', 'tilt rad'), ('max_torque_ratio', 'effort/limit'))


def _cell(v):
    if isinstance(v, float):
        return f'{v:.3g}'
    return '-' if v is None else str(v)


def table(results):
    """Return the Markdown table of the results: class, reasons and the judged metrics."""
    lines = ['| case | class | failed | ' + ' | '.join(h for _, h in TABLE) + ' |',
             '|---' * (len(TABLE) + 3) + '|']
    for r in results:
        m = r['metrics']
        cells = ' | '.join(_cell(m.get(k)) for k, _ in TABLE)
        lines.append(f'| {r["id"]} ({r["label"]}) | {r["class"]} | '
                     f'{", ".join(r["reasons"]) or "-"} | {cells} |')
    return '\n'.join(lines)


def _summary_line(name, s):
    rate = '-' if s['pass_rate'] is None else f'{100.0 * s["pass_rate"]:.1f} %'
    return (f'{name}: {s["cases"]} cases, {s["passed"]} passed, {s["failed"]} failed, '
            f'{s["diverged"]} diverged, {s["tipped"]} tipped, {s["infeasible"]} infeasible, '
            f'{s["errors"]} errors; pass rate {rate}')


def _rerun_worst(env, results, out, k, engine):
    """Run the k worst cases again, recording their time series; return [(id, identical)]."""
    ids = worst_cases(results, k)
    by_id = {r['id']: r for r in results}
    cases = [{key: by_id[i][key] for key in ('id', 'kind', 'label', 'moved', 'values', 'seed')
              if key in by_id[i]} for i in ids]
    folders = [os.path.join(out, 'worst', i) for i in ids]
    again = run_cases(env, cases, progress=False, folders=folders, engine=engine)
    checked = []
    for i, r in zip(ids, again):
        a = {key: v for key, v in by_id[i]['metrics'].items() if key not in _WALL}
        b = {key: v for key, v in r['metrics'].items() if key not in _WALL}
        checked.append({'id': i, 'folder': os.path.join('worst', i), 'identical': a == b})
    return checked


_WALL = ('wall_seconds', 'real_time_factor')


def run_envelope(path, out, samples, seed=0, jobs=2, scenario_path=None,
                 controller_path=None, corners=True, worst=3, duration=None, figures=True,
                 progress=True, scheduler=None, sets=()):
    """
    Run an envelope; write envelope.json, envelope.md, cases.csv and the figures to out.

    samples: the number of Latin-hypercube cases; corners: also run the
    nominal and the one-at-a-time corners (counted apart); worst: how many
    of the worst runs to run again with their time series (out/worst/ID/);
    duration: overrides the file's; scheduler: the address of a Dask
    scheduler to run the cases on (None: $MOBMAN_SCHEDULER, else ``jobs``
    local processes; see mobman_experiment.engine); sets: ``--set`` KEY=VALUE
    strings applied to every case (load_envelope). Returns the text printed
    by the command.
    """
    env = load_envelope(path, scenario_path, controller_path, sets)
    if duration is not None:
        env.duration = _duration(duration, '--duration')
    if isinstance(worst, bool) or not isinstance(worst, int) or worst < 0:
        raise EnvelopeError(f'worst: expected a whole number >= 0, got {worst!r}')
    lhs = lhs_cases(env, samples, seed)
    extra = corner_cases(env) if corners else []
    with open_engine(scheduler, workers=max(1, jobs)) as engine:
        os.makedirs(out, exist_ok=True)
        results = run_cases(env, lhs + extra, progress=progress, engine=engine)
        worst_runs = _rerun_worst(env, results, out, worst, engine) if worst else []
        where = engine.describe()
    lhs_res, corner_res = results[:len(lhs)], results[len(lhs):]
    doc = dict(summary(lhs_res))
    doc.update({'samples': samples, 'seed': seed, 'duration': env.duration,
                'corners': dict(summary(corner_res), design='one-at-a-time' if corners
                                else 'none'),
                'envelope_file': env.path, 'envelope': env.doc, 'envelope_text': env.text,
                'scenario': os.path.abspath(scenario_path or package_file(
                    'config', 'scenarios', 'paper.yaml')),
                'controller': os.path.abspath(env.controller_path),
                'set': list(sets),
                'criteria': [{'name': n, 'metric': m, 'op': op, 'threshold': t}
                             for n, m, op, t in CRITERIA],
                'feasibility_check': 'mobman_control.feasibility: stroke, force, traction, '
                                     'wheel, tipping (docs/reliability.md)'})
    doc['engine'] = where
    doc['worst'] = worst_runs
    doc['results'] = results
    with open(os.path.join(out, 'envelope.json'), 'w', encoding='utf-8') as f:
        json.dump(to_jsonable(copy.deepcopy(doc)), f, indent=1)
    write_csv(os.path.join(out, 'cases.csv'), results, env.enabled)
    text = '\n'.join([_summary_line('Latin hypercube', doc),
                      _summary_line('corners', doc['corners']), '', table(results)])
    with open(os.path.join(out, 'envelope.md'), 'w', encoding='utf-8') as f:
        f.write(text + '\n')
    if figures:
        pass_fail_map(results, env.enabled, os.path.join(out, 'envelope_map.png'))
        if doc['worst']:
            worst_series([os.path.join(out, w['folder']) for w in doc['worst']],
                         [w['id'] for w in doc['worst']], os.path.join(out, 'worst_cases.png'))
    return text
