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
The default law and the two baselines on one scenario, side by side.

``python -m mobman_experiment.baselines --out DIR [--duration 20]`` runs
config/controller.yaml, config/controller_pd.yaml and
config/controller_computed_torque.yaml on the paper scenario (or
``--scenario``), writes ``baselines.json`` (every metric of each run's
metrics.json, with the effort energies) and the overlaid figures
``baseline_tracking.png``, ``baseline_force.png`` and ``baseline_effort.png``
(docs/baselines.md shows them).
"""

import argparse
import json
import os
import sys

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mobman_sim.share import package_file
import numpy as np

from .inputs import InputError, load_inputs, usage_error
from .runner import run

#: (label, controller file under config/, line style) of the three controllers.
CONTROLLERS = (('adaptive (default)', 'controller.yaml', '-'),
               ('PD', 'controller_pd.yaml', '--'),
               ('computed torque', 'controller_computed_torque.yaml', ':'))
EFFORTS = ('tau_l', 'tau_r', 'tau_1', 'tau_2', 'tau_3')


def effort_energy(arrays):
    """Return the integral of each effort squared over the run (N^2 m^2 s or N^2 s), 5."""
    t = arrays['t']
    dt = np.diff(t, append=t[-1] + (t[-1] - t[-2] if len(t) > 1 else 0.0))
    return [float(np.sum(arrays[k] ** 2 * dt)) for k in EFFORTS]


def compare(scenario_path, duration, sets=()):
    """Run the three controllers; return {label: (metrics, arrays)}."""
    out = {}
    for label, name, _ in CONTROLLERS:
        inputs = load_inputs(scenario_path, package_file('config', name), sets)
        res = run(inputs.scenario, inputs.config, duration=duration, record_every=1)
        arrays = res.recorder.as_arrays()
        res.recorder.close()
        m = dict(res.metrics, controller=name, effort_energy=effort_energy(arrays))
        out[label] = (m, arrays)
    return out


def _figure(runs, panels, path):
    """Draw one figure of stacked panels, each overlaying the three controllers."""
    fig = Figure(figsize=(8.0, 2.2 * len(panels)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (ylabel, value) in zip(axes, panels):
        for label, _, style in CONTROLLERS:
            arrays = runs[label][1]
            ax.plot(arrays['t'], value(arrays), style, label=label, linewidth=1.0)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc='upper right', fontsize=8)
    axes[-1].set_xlabel('t (s)')
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def write_figures(runs, folder):
    """Write the three overlaid figures into folder; return their paths."""
    paths = [os.path.join(folder, f'baseline_{n}.png') for n in ('tracking', 'force', 'effort')]
    _figure(runs, (('position error (m)', lambda a: np.hypot(a['e_x'], a['e_y'])),
                   ('heading error (rad)', lambda a: a['e_theta']),
                   ('arm error (rad)', lambda a: np.hypot(a['e_theta1'], a['e_theta2']))),
            paths[0])
    _figure(runs, (('true contact force (N)', lambda a: a['force_true']),
                   (r'$\hat\alpha$', lambda a: a['alpha_hat'])), paths[1])
    _figure(runs, (('wheel torque (N m)', lambda a: a['tau_l']),
                   (r'$\tau_2$ (N m)', lambda a: a['tau_2']),
                   (r'$\tau_3$ (N)', lambda a: a['tau_3'])), paths[2])
    return paths


def main(argv=None):
    """Run the comparison and write its files; exit 2 on a bad input, naming it."""
    p = argparse.ArgumentParser(prog='mobman_experiment.baselines',
                                description=__doc__.split('\n')[1])
    p.add_argument('--scenario', default=package_file('config', 'scenarios', 'paper.yaml'))
    p.add_argument('--duration', type=float, default=20.0)
    p.add_argument('--set', dest='sets', action='append', default=[], metavar='KEY=VALUE')
    p.add_argument('--out', default='out/baselines')
    args = p.parse_args(argv)
    try:
        runs = compare(args.scenario, args.duration, args.sets)
    except InputError as exc:
        return usage_error('mobman_experiment.baselines', exc)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, 'baselines.json'), 'w', encoding='utf-8') as f:
        json.dump({label: m for label, (m, _) in runs.items()}, f, indent=1, default=str)
    for path in write_figures(runs, args.out):
        print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
