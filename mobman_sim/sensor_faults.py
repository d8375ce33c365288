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
Faults between the world's sensors and the controller, beside the sensor model.

Scenario-level faults (masses, the disturbance, the surface's stiffness or
alpha) are scenario overrides; the ones here act on what the controller
receives or on the tool: sensor noise and bias, a dropped or frozen force
sensor, lost and delayed state, and a bump that lifts the tip. The
in-process runner and the simulator node apply them with the same
:class:`FaultInjector` to the same SensorReadings.
"""

from collections import deque
from dataclasses import dataclass, fields, replace
import math
import random

import yaml


class FaultError(ValueError):
    """A fault specification is invalid (names the key)."""


@dataclass(frozen=True)
class Faults:
    """What goes wrong, and when (times in s of simulated time)."""

    force_noise_std: float = 0.0      # N, Gaussian on each sensor force component
    force_bias: tuple = (0.0, 0.0, 0.0)  # N, added in the sensor frame
    force_drop: tuple = ()            # (t0, t1): the sensor reads zero
    force_freeze: tuple = ()          # (t0, t1): the sensor repeats its last value
    state_loss: float = 0.0           # probability that a step's state never arrives
    state_delay: int = 0              # steps by which every state arrives late
    bump: tuple = ()                  # (t0, t1, force N): the tool pushed upwards
    seed: int = 0

    @property
    def active(self):
        """Whether any fault is set."""
        return self != Faults(seed=self.seed)


def _real(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _whole(v):
    return isinstance(v, int) and not isinstance(v, bool)


def _numbers(key, value, n=None):
    """Return value as a tuple of finite numbers (n of them, if given), or raise FaultError."""
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, '__len__'):
        raise FaultError(f'faults.{key}: expected a list of numbers, got {value!r}')
    if not all(_real(v) for v in value):
        raise FaultError(f'faults.{key}: expected finite numbers, got {list(value)!r}')
    if n is not None and len(value) != n:
        raise FaultError(f'faults.{key}: expected {n} numbers, got {len(value)}')
    return tuple(value)


def faults_from_dict(raw):
    """Build Faults from a mapping, refusing unknown keys and bad values (naming the key)."""
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise FaultError(f'faults: expected a mapping of fault keys, got {raw!r}')
    names = {f.name for f in fields(Faults)}
    unknown = sorted(str(k) for k in set(raw) - names)
    if unknown:
        raise FaultError(f'faults: unknown key(s): {", ".join(unknown)}')
    values = dict(raw)
    for key in ('force_noise_std', 'state_loss'):
        if key in values and not _real(values[key]):
            raise FaultError(f'faults.{key}: expected a finite number, got {values[key]!r}')
    for key in ('state_delay', 'seed'):
        if key in values and not _whole(values[key]):
            raise FaultError(f'faults.{key}: expected a whole number, got {values[key]!r}')
    if 'force_bias' in values:
        values['force_bias'] = _numbers('force_bias', values['force_bias'], 3)
    for key, n in (('force_drop', 2), ('force_freeze', 2), ('bump', 3)):
        if key not in values:
            continue
        v = values[key] = _numbers(key, values[key])
        if v and (len(v) != n or not v[0] <= v[1]):
            raise FaultError(f'faults.{key}: expected [t0, t1{", force" if n == 3 else ""}] '
                             'with t0 <= t1')
    f = replace(Faults(), **values)
    if not f.force_noise_std >= 0.0:
        raise FaultError('faults.force_noise_std: must be a finite number >= 0')
    if not 0.0 <= f.state_loss < 1.0:
        raise FaultError('faults.state_loss: must be in [0, 1)')
    if f.state_delay < 0:
        raise FaultError('faults.state_delay: must be a whole number of steps >= 0')
    return f


def parse_faults(text):
    """
    Return the Faults of a YAML mapping given as text, or None for none ('', '{}').

    What ``--faults`` and the simulator node's ``faults`` parameter take.
    Raises FaultError naming the key of a bad entry.
    """
    if text is None or not str(text).strip():
        return None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise FaultError(f'faults: not valid YAML: {exc}') from None
    faults = faults_from_dict(raw)
    return faults if faults.active else None


def _inside(t, window):
    return bool(window) and window[0] <= t < window[1]


class FaultInjector:
    """Turns the true SensorReadings of each step into what the controller gets."""

    def __init__(self, faults):
        self.faults = faults
        self.rng = random.Random(faults.seed)
        self.queue = deque()
        self.last_force = (0.0, 0.0, 0.0)
        self.lost = 0

    def tool_push(self, t):
        """Return the bump's world-frame force on the tool at t, or None."""
        b = self.faults.bump
        if b and b[0] <= t < b[1]:
            return (0.0, 0.0, float(b[2]))
        return None

    def __call__(self, readings):
        """Return the readings the controller receives this step, or None if lost."""
        f = self.faults
        t = readings.t
        force = readings.wrench_force
        if _inside(t, f.force_drop):
            force = (0.0, 0.0, 0.0)
        elif _inside(t, f.force_freeze):
            force = self.last_force
        else:
            if f.force_noise_std > 0.0:
                force = tuple(v + self.rng.gauss(0.0, f.force_noise_std) for v in force)
            force = tuple(v + b for v, b in zip(force, f.force_bias))
        self.last_force = force
        readings = replace(readings, wrench_force=force)
        if f.state_delay:
            self.queue.append(readings)
            if len(self.queue) <= f.state_delay:
                return None
            readings = self.queue.popleft()
        if f.state_loss and self.rng.random() < f.state_loss:
            self.lost += 1
            return None
        return readings
