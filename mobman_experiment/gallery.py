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
The shipped scenarios, each run once in process with the default controller.

``python -m mobman_experiment.gallery [--out docs/img] [--doc docs/tasks.md]``
runs every file of config/scenarios/, draws one figure a scenario (the
base's path from above against the desired one, the tracking errors, the
contact force against lambda_d) as ``OUT/scenario_<name>.png``, and
writes the table of their targets into the doc between
``<!-- gallery -->`` and ``<!-- end gallery -->``. Nothing is tuned per
scenario: one controller file for all.
"""

import argparse
import os
import sys

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mobman_control.params import load_config
from mobman_sim.scenario import load_scenario
from mobman_sim.share import package_file
import numpy as np

from .metrics import TARGETS
from .runner import run

SCENARIOS = ('paper', 'circle_offset', 'tilted_plane', 'figure_eight', 'line_stop',
             'waypoints')
COLUMNS = ('position_rms', 'heading_rms', 'arm_rms', 'force_rms', 'alpha_error',
           'contact_lost')
HEADS = ('position RMS (m)', 'heading RMS (rad)', 'arm RMS (rad)', 'force RMS (N)',
         'surface error (%)', 'contact lost (s)')
START, END = '<!-- gallery -->', '<!-- end gallery -->'


def figure(arrays, title, path):
    """Write the figure of one run: the path from above, the errors, the force."""
    t = arrays['t']
    fig = Figure(figsize=(11.0, 4.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 3, 1)
    ax.plot(arrays['x_d'], arrays['y_d'], 'k--', lw=1.0, label='desired')
    ax.plot(arrays['x'], arrays['y'], 'C0', lw=1.2, label='base')
    ax.plot(arrays['x'][:1], arrays['y'][:1], 'C0o', ms=4)
    ax.set_aspect('equal', adjustable='datalim')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.legend(loc='best', fontsize=8)
    ax = fig.add_subplot(1, 3, 2)
    ax.semilogy(t, np.hypot(arrays['e_x'], arrays['e_y']) + 1e-6, label='position (m)')
    ax.semilogy(t, np.abs(arrays['e_theta']) + 1e-6, label='heading (rad)')
    ax.axhline(0.02, color='k', lw=0.6, ls=':')
    ax.set_xlabel('t (s)')
    ax.set_ylabel('tracking error')
    ax.legend(loc='best', fontsize=8)
    ax = fig.add_subplot(1, 3, 3)
    ax.plot(t, arrays['force'], 'C0', lw=0.8, label=r'$\lambda_h$ measured')
    ax.plot(t, arrays['force_d'], 'k--', lw=1.0, label=r'$\lambda_d$')
    ax.set_ylim(0.0, 2.0 * max(float(np.nanmax(arrays['force_d'])), 1.0))
    ax.set_xlabel('t (s)')
    ax.set_ylabel('contact force (N)')
    ax.legend(loc='best', fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def _cell(target):
    value = target['value']
    text = 'n/a' if value is None else f'{value:.3g}'
    return text if target['pass'] else f'**{text}** (miss)'


def table(results):
    """Return the markdown table of every scenario's targets over its last 5 s."""
    limits = {k: (op, v) for k, _, op, v in TARGETS}
    head = '| scenario | ' + ' | '.join(f'{h} {limits[k][0]} {limits[k][1]:g}'
                                        for k, h in zip(COLUMNS, HEADS)) + ' | all met |'
    lines = [head, '|' + ' --- |' * (len(COLUMNS) + 2)]
    for name, m in results:
        cells = [_cell(m['targets'][k]) for k in COLUMNS]
        lines.append(f'| [{name}](../config/scenarios/{name}.yaml) | ' + ' | '.join(cells)
                     + f" | {'yes' if m['all_targets_met'] else 'no'} |")
    return '\n'.join(lines)


def write_table(doc, text):
    """Put text between the gallery markers of doc."""
    with open(doc) as f:
        body = f.read()
    i, j = body.index(START) + len(START), body.index(END)
    with open(doc, 'w') as f:
        f.write(body[:i] + '\n' + text + '\n' + body[j:])


def main(argv=None):
    """Run the gallery; return 0 when every scenario met every target, else 1."""
    parser = argparse.ArgumentParser(prog='python -m mobman_experiment.gallery')
    parser.add_argument('--out', default='docs/img')
    parser.add_argument('--doc', default='docs/tasks.md')
    parser.add_argument('--controller', default=package_file('config', 'controller.yaml'))
    args = parser.parse_args(argv)
    config = load_config(args.controller)
    os.makedirs(args.out, exist_ok=True)
    results = []
    for name in SCENARIOS:
        scenario = load_scenario(package_file('config', 'scenarios', name + '.yaml'))
        result = run(scenario, config)
        m = result.metrics
        results.append((name, m))
        figure(result.recorder.as_arrays(), f'{name}: all targets met' if m['all_targets_met']
               else f'{name}: targets missed', os.path.join(args.out, f'scenario_{name}.png'))
        print(f'{name}: all targets met {m["all_targets_met"]}', flush=True)
    text = table(results)
    print(text)
    if args.doc:
        write_table(args.doc, text)
    return 0 if all(m['all_targets_met'] for _, m in results) else 1


if __name__ == '__main__':
    sys.exit(main())
