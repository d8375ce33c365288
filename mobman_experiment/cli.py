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

from mobman_sim.share import package_file

from .envelope import run_envelope
from .inputs import InputError
from .inputs import load_inputs
from .inputs import usage_error
from .metrics import write_json
from .plots import make_figures
from .runner import run
from .sweep import run_sweep
from .task_check import scenario_reasons


def build_parser():
    """Return the argument parser of mobman-experiment."""
    p = argparse.ArgumentParser(prog='mobman-experiment', description=__doc__.split('\n')[0])
    p.add_argument('--scenario', default=package_file('config', 'scenarios', 'paper.yaml'))
    p.add_argument('--controller', default=package_file('config', 'controller.yaml'),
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
    p.add_argument('--animate', action='store_true',
                   help='also write OUT/animation.mp4 of the run, seen from above '
                   '(a GIF without ffmpeg; docs/outputs.md)')
    p.add_argument('--sweep', metavar='FILE',
                   help='run the cases of a sweep file (config/sweeps/) and write one table')
    p.add_argument('--jobs', type=int, default=2,
                   help='parallel processes of a sweep or an envelope')
    p.add_argument('--scheduler', metavar='ADDRESS', default=None,
                   help='run the cases of a sweep or an envelope on the Dask cluster of this '
                        'scheduler (tcp://HOST:8786; default $MOBMAN_SCHEDULER, else --jobs '
                        'local processes)')
    p.add_argument('--envelope', metavar='FILE',
                   help='run the seeded cases of an envelope file (config/envelopes/)')
    p.add_argument('--samples', type=int, default=32,
                   help='Latin-hypercube cases of an envelope (the corners come apart)')
    p.add_argument('--seed', type=int, default=0, help="seed of the envelope's design")
    p.add_argument('--corners', choices=('one-at-a-time', 'none'), default='one-at-a-time',
                   help='also run the nominal and every dimension at each bound')
    p.add_argument('--worst', type=int, default=3,
                   help='run the K worst envelope cases again, with their time series')
    p.add_argument('--faults', metavar='YAML',
                   help='faults to inject, e.g. "{force_noise_std: 0.5}" (see faults.py)')
    return p


def main(argv=None):
    """Run one experiment (or a sweep, or an envelope); exit 2 on a bad input, naming it."""
    args = build_parser().parse_args(argv)
    if args.envelope:
        try:
            text = run_envelope(args.envelope, args.out, args.samples, seed=args.seed,
                                jobs=max(1, args.jobs), scenario_path=args.scenario,
                                controller_path=args.controller,
                                corners=args.corners != 'none', worst=args.worst,
                                duration=args.duration, figures=not args.no_figures,
                                progress=not args.no_progress, scheduler=args.scheduler,
                                sets=args.overrides)
        except (InputError, OSError) as exc:
            return usage_error('mobman-experiment', exc)
        print(text)
        return 0
    if args.sweep:
        try:
            text = run_sweep(args.sweep, args.out, args.scenario, args.controller,
                             jobs=max(1, args.jobs), scheduler=args.scheduler)
        except (InputError, OSError) as exc:
            return usage_error('mobman-experiment', exc)
        print(text)
        return 0
    try:
        inputs = load_inputs(args.scenario, args.controller, args.overrides, args.faults)
    except InputError as exc:
        return usage_error('mobman-experiment', exc)
    scenario, config = inputs.scenario, inputs.config
    infeasible = scenario_reasons(scenario)
    for why in infeasible:                   # run it anyway: what the law does is worth seeing
        print(f'mobman-experiment: warning: the task looks infeasible: {why}', file=sys.stderr)
    result = run(scenario, config, duration=args.duration, record_every=args.record_every,
                 progress=not args.no_progress, faults=inputs.faults)
    os.makedirs(args.out, exist_ok=True)
    m = result.metrics
    m['scenario'] = os.path.abspath(args.scenario)
    m['controller'] = os.path.abspath(args.controller)
    m['overrides'] = list(args.overrides)
    m['infeasible'] = infeasible
    write_json(m, os.path.join(args.out, 'metrics.json'))
    result.recorder.save_csv(os.path.join(args.out, 'timeseries.csv'))
    if not args.no_figures:
        make_figures(result.recorder, args.out, effort_limits=result.effort_limits,
                     title_suffix=f' ({config.variant})', alpha_true=scenario.surface.alpha)
    if args.animate:
        from .animation import animate
        shown = animate(result.recorder, scenario, os.path.join(args.out, 'animation.mp4'),
                        progress=not args.no_progress and sys.stderr.isatty(),
                        title=f'mobman ({config.variant})')
        print(f'animation: {shown["path"]} ({shown["frames"]} frames, {shown["fps"]} fps)')
    result.recorder.close()           # its temporary file of rows goes now
    keys = ('rms_position_error_m', 'rms_heading_error_rad', 'rms_arm_error_rad',
            'rms_force_error_n', 'final_alpha_hat', 'contact_lost_s', 'diverged',
            'all_targets_met', 'real_time_factor')
    for k in keys:
        print(f'{k}: {m.get(k)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
