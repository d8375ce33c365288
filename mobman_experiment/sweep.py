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
A set of runs, one table: ``mobman-experiment --sweep FILE [--scheduler ADDRESS]``.

The file (YAML) lists cases; each may name a controller file, controller or
scenario overrides (``set``, the same KEY=VALUE forms as --set) and faults
(mobman_experiment.faults.Faults keys)::

    duration: 20.0
    cases:
      - name: nominal
      - name: sensor noise
        faults: {force_noise_std: 0.5}
      - name: heavier arm
        set: [robot.link3_mass=0.75]

Every case's metrics.json goes to OUT/<case>/; the table to OUT/sweep.md and
OUT/sweep.json. The cases run in ``--jobs`` local processes, or on the workers
of a Dask cluster with ``--scheduler`` (mobman_experiment.engine).
"""

import json
import math
import os

from mobman_control.params import make_config
from mobman_sim.scenario import scenario_from_dict
from mobman_sim.share import package_file
import yaml

from .engine import JobError
from .engine import open_engine
from .inputs import check_duration
from .inputs import InputError
from .inputs import load_inputs
from .inputs import read_faults
from .inputs import split_overrides
from .metrics import write_json
from .runner import run

CASE_KEYS = frozenset({'name', 'controller', 'scenario', 'set', 'faults', 'duration'})
SAFE_TILT_RAD = 0.3


class SweepError(InputError):
    """The sweep file is invalid (says where)."""


def load_sweep(path, scenario_path=None, controller_path=None):
    """
    Read and check a sweep file; return (duration, cases).

    Every case is checked before any run starts: its name, duration, faults,
    controller file and each ``set`` entry (the controller and the scenario
    are built with the overrides, so a bad key or value names itself).
    """
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except yaml.YAMLError as exc:
        raise SweepError(f'{path}: not valid YAML: {exc}') from None
    if not isinstance(doc, dict) or not isinstance(doc.get('cases'), list):
        raise SweepError(f'{path}: expected a mapping with a list "cases"')
    unknown = sorted(set(doc) - {'duration', 'cases'})
    if unknown:
        raise SweepError(f'{path}: unknown key(s): {", ".join(unknown)}')
    duration = _duration(doc.get('duration', 20.0), f'{path}: duration')
    scenario_path = scenario_path or package_file('config', 'scenarios', 'paper.yaml')
    controller_path = controller_path or package_file('config', 'controller.yaml')
    names = set()
    for i, case in enumerate(doc['cases']):
        if not isinstance(case, dict) or 'name' not in case:
            raise SweepError(f'{path}: cases[{i}] needs a name')
        name = case['name']
        if not isinstance(name, str) or not name:
            raise SweepError(f'{path}: cases[{i}]: name must be a non-empty string')
        where = f'{path}: cases[{i}] ({name})'
        bad = sorted(set(case) - CASE_KEYS)
        if bad:
            raise SweepError(f'{where}: unknown key(s): {", ".join(bad)}')
        if name in names:
            raise SweepError(f'{path}: case name {name!r} is used twice')
        names.add(name)
        if 'duration' in case:
            _duration(case['duration'], f'{where}: duration')
        _case_inputs(case, where, scenario_path, controller_path)   # refused before any run
    return duration, doc['cases']


def _duration(value, where):
    return check_duration(value, where, SweepError)


def _sets(case, where):
    sets = case.get('set') or []
    if isinstance(sets, dict):
        sets = [f'{k}={v}' for k, v in sets.items()]
    if not isinstance(sets, list) or not all(isinstance(v, str) for v in sets):
        raise SweepError(f'{where}: set must be a list of KEY=VALUE strings, got {sets!r}')
    return sets


def _case_inputs(case, where, scenario_path, controller_path):
    """Return the RunInputs of one case; SweepError naming the case and the key if bad."""
    ctrl = case.get('controller')
    path = package_file('config', ctrl) if ctrl else controller_path
    if ctrl and not os.path.exists(path):
        raise SweepError(f'{where}: controller file {ctrl} not found')
    scen = case.get('scenario')
    if scen is not None:
        scenario_path = package_file('config', 'scenarios', str(scen))
        if not os.path.exists(scenario_path):
            raise SweepError(f'{where}: scenario file {scen} not found in config/scenarios')
    try:
        return load_inputs(scenario_path, path, _sets(case, where), case.get('faults'))
    except SweepError:
        raise
    except InputError as exc:
        raise SweepError(f'{where}: {exc}') from None


def case_folder(out, name):
    """Return the folder of one case's outputs."""
    safe = ''.join(c if c.isalnum() or c in '-_.' else '_' for c in name)
    return os.path.join(out, safe)


def case_job(case, duration, scenario_raw, scenario_path, controller_path):
    """
    Return the job of one case: plain data, all a worker needs.

    (name, scenario mapping, scenario overrides, controller values, faults
    mapping, duration, extras): checked here (the case's inputs are built),
    so no path and no object of the package travels; the worker rebuilds the
    scenario (scenario_from_dict) and the controller (make_config).
    """
    name = case['name']
    inputs = _case_inputs(case, name, scenario_path, controller_path)
    if case.get('scenario') is not None:          # the case's own scenario file
        with open(package_file('config', 'scenarios', str(case['scenario'])),
                  encoding='utf-8') as f:
            scenario_raw = yaml.safe_load(f)
    _, s_over = split_overrides(_sets(case, name))
    extras = {'set': list(_sets(case, name)), 'faults': case.get('faults') or {}}
    return (name, scenario_raw, s_over, inputs.config.as_dict(), case.get('faults'),
            case.get('duration', duration), extras)


def run_case(job):
    """Run one case in this process (a local one or a cluster's worker); return (name, metrics)."""
    name, scenario_raw, s_over, values, faults, duration, extras = job
    scenario = scenario_from_dict(scenario_raw, s_over)
    m = run(scenario, make_config(values), duration=duration, faults=read_faults(faults)).metrics
    m.update(extras)
    m['safe'] = is_safe(m)
    m['converged'] = has_converged(m)
    return name, m


def _failed_case(job, reason):
    """Return (name, metrics) of a case that raised: its error, neither safe nor converged."""
    name, extras = job[0], job[-1]
    return name, dict(extras, error=reason, safe=False, converged=False)


def is_safe(m):
    """Stayed safe: no divergence, upright, efforts within the physical limits."""
    tilt = m.get('max_tilt_rad')
    return (not m.get('diverged') and tilt is not None and tilt < SAFE_TILT_RAD
            and bool(m.get('torques_within_limits')))


def has_converged(m):
    """Met the motion and (true) force targets over the last window."""
    t = m.get('targets', {})
    force = m.get('rms_force_error_true_n')
    if force is None:
        force = m.get('rms_force_error_n')
    return (all(t.get(k, {}).get('pass') for k in ('position_rms', 'heading_rms', 'arm_rms'))
            and force is not None and force <= 0.5)


COLUMNS = (('safe', 'safe'), ('converged', 'converged'),
           ('all_targets_met', 'all targets'),
           ('rms_position_error_m', 'pos RMS m'), ('rms_heading_error_rad', 'heading rad'),
           ('rms_arm_error_rad', 'arm rad'), ('rms_force_error_true_n', 'force RMS N (true)'),
           ('final_alpha_hat', 'alpha_hat'), ('contact_lost_true_s', 'contact lost s'),
           ('max_tilt_rad', 'max tilt rad'), ('max_torque_ratio', 'max effort / limit'))


def _cell(v):
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    if isinstance(v, float):
        return '-' if math.isnan(v) else f'{v:.3g}'
    return '-' if v is None else str(v)


def table(results):
    """Return the Markdown table of (name, metrics) pairs."""
    lines = ['| case | ' + ' | '.join(h for _, h in COLUMNS) + ' |',
             '|---' * (len(COLUMNS) + 1) + '|']
    for name, m in results:
        label = f'{name} (error: {m["error"]})' if m.get('error') else name
        lines.append(f'| {label} | ' + ' | '.join(_cell(m.get(k)) for k, _ in COLUMNS) + ' |')
    return '\n'.join(lines)


def run_sweep(path, out, scenario_path, controller_path, jobs=2, scheduler=None):
    """
    Run every case of a sweep file; write and return the table.

    scheduler: the address of a Dask scheduler to run the cases on (None:
    $MOBMAN_SCHEDULER, else ``jobs`` local processes; see
    mobman_experiment.engine). A case that raises is kept with its
    ``error``; every case's metrics.json is written here, not on a worker.
    """
    duration, cases = load_sweep(path, scenario_path, controller_path)
    scenario_path = scenario_path or package_file('config', 'scenarios', 'paper.yaml')
    controller_path = controller_path or package_file('config', 'controller.yaml')
    with open(scenario_path, encoding='utf-8') as f:
        scenario_raw = yaml.safe_load(f)
    work = [case_job(c, duration, scenario_raw, scenario_path, controller_path) for c in cases]
    with open_engine(scheduler, workers=max(1, jobs)) as engine:
        results = engine.run_all(run_case, work)
    results = [_failed_case(w, r.reason) if isinstance(r, JobError) else r
               for w, r in zip(work, results)]
    os.makedirs(out, exist_ok=True)
    for name, m in results:
        folder = case_folder(out, name)
        os.makedirs(folder, exist_ok=True)
        write_json(m, os.path.join(folder, 'metrics.json'))
    text = table(results)
    with open(os.path.join(out, 'sweep.md'), 'w', encoding='utf-8') as f:
        f.write(text + '\n')
    with open(os.path.join(out, 'sweep.json'), 'w', encoding='utf-8') as f:
        json.dump(dict(results), f, indent=1, default=str)
    return text
