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
mobman-experiment: the paper's scenario, simulator and law in one process.

Writes metrics.json, timeseries.csv and the figures fig2_tracking.png,
fig3_torques.png, fig4_force_alpha.png to --out. --set KEY=VALUE
overrides one value for this run: a controller parameter by its name
(k0=5.0, or controller.k0=5.0) or a scenario value by its dotted key
(surface.alpha=0.06, or scenario.surface.alpha=0.06).
"""

import argparse
import os
import sys

from mobman_control.params import ConfigError, load_config, SPECS
from mobman_sim.scenario import load_scenario, ScenarioError
import yaml

from .faults import FaultError, faults_from_dict
from .metrics import write_json
from .plots import make_figures
from .runner import run
from .sweep import run_sweep, SweepError

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def default_path(*parts):
    """Return a file of the package: the source tree, else the installed share."""
    path = os.path.join(HERE, *parts)
    if os.path.exists(path):
        return path
    try:
        from ament_index_python.packages import get_package_share_directory
        return os.path.join(get_package_share_directory('mobman'), *parts)
    except (ImportError, LookupError, OSError):   # no ROS install: the source tree
        return path


def split_overrides(pairs):
    """Split KEY=VALUE strings into (controller overrides, scenario overrides)."""
    controller, scenario = {}, {}
    for pair in pairs:
        key, sep, text = pair.partition('=')
        if not sep or not key:
            raise ValueError(f'--set expects KEY=VALUE, got {pair!r}')
        value = yaml.safe_load(text)
        if key.startswith('controller.'):
            controller[key[len('controller.'):]] = value
        elif key.startswith('scenario.'):
            scenario[key[len('scenario.'):]] = value
        elif key in SPECS:
            controller[key] = value
        else:
            scenario[key] = value
    return controller, scenario


def build_parser():
    """Return the argument parser of mobman-experiment."""
    p = argparse.ArgumentParser(prog='mobman-experiment', description=__doc__.split('\n')[0])
    p.add_argument('--scenario', default=default_path('config', 'scenarios', 'paper.yaml'))
    p.add_argument('--controller', default=default_path('config', 'controller.yaml'),
                   help='controller YAML (config/controller_paper.yaml: the printed law)')
    p.add_argument('--duration', type=float, default=None,
                   help='simulated seconds (default: from the scenario)')
    p.add_argument('--out', default='out/experiment', help='output folder')
    p.add_argument('--set', dest='overrides', action='append', default=[],
                   metavar='KEY=VALUE', help='override one value (repeatable)')
    p.add_argument('--record-every', type=int, default=10,
                   help='store every Nth control step in the time series')
    p.add_argument('--no-figures', action='store_true', help='skip the figures')
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.add_argument('--sweep', metavar='FILE',
                   help='run the cases of a sweep file (config/sweeps/) and write one table')
    p.add_argument('--jobs', type=int, default=2, help='parallel processes of a sweep')
    p.add_argument('--faults', metavar='YAML',
                   help='faults to inject, e.g. "{force_noise_std: 0.5}" (see faults.py)')
    return p


def main(argv=None):
    """Run one experiment; exit 2 on a configuration error."""
    args = build_parser().parse_args(argv)
    if args.sweep:
        try:
            text = run_sweep(args.sweep, args.out, args.scenario, args.controller,
                             jobs=max(1, args.jobs))
        except (SweepError, FaultError, ConfigError, ScenarioError, OSError) as exc:
            print(f'mobman-experiment: {exc}', file=sys.stderr)
            return 2
        print(text)
        return 0
    try:
        faults = faults_from_dict(yaml.safe_load(args.faults)) if args.faults else None
        c_over, s_over = split_overrides(args.overrides)
        scenario = load_scenario(args.scenario, s_over)
        config = load_config(args.controller, overrides=c_over)
    except (ConfigError, ScenarioError, ValueError, OSError, yaml.YAMLError) as exc:
        print(f'mobman-experiment: {exc}', file=sys.stderr)
        return 2
    result = run(scenario, config, duration=args.duration, record_every=args.record_every,
                 progress=not args.no_progress, faults=faults)
    os.makedirs(args.out, exist_ok=True)
    m = result.metrics
    m['scenario'] = os.path.abspath(args.scenario)
    m['controller'] = os.path.abspath(args.controller)
    m['overrides'] = list(args.overrides)
    write_json(m, os.path.join(args.out, 'metrics.json'))
    result.recorder.save_csv(os.path.join(args.out, 'timeseries.csv'))
    if not args.no_figures:
        make_figures(result.recorder, args.out, effort_limits=result.effort_limits,
                     title_suffix=f' ({config.variant})', alpha_true=scenario.surface.alpha)
    result.recorder.close()           # its temporary file of rows goes now
    keys = ('rms_position_error_m', 'rms_heading_error_rad', 'rms_arm_error_rad',
            'rms_force_error_n', 'final_alpha_hat', 'contact_lost_s', 'diverged',
            'all_targets_met', 'real_time_factor')
    for k in keys:
        print(f'{k}: {m.get(k)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
