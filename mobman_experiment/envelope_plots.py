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
The envelope's figures, on Agg canvases without pyplot (as mobman_experiment.plots).

``envelope_map.png``: a grid of scatter plots, one for each pair of enabled
dimensions (the lower triangle; the diagonal names the dimension and counts
the cases that passed in each third of its range). Passed green, failed red,
diverged a black cross, tipped an orange triangle, a run that raised a
purple square, infeasible grey; the nominal and the corners have a black edge.
A panel shows the Latin-hypercube cases, the nominal and the corners that
move one of its two dimensions (the others would all sit on the nominal).
``worst_cases.png``: the position and true force errors of the worst cases'
recorded time series over time.
"""

import os

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import numpy as np

from .recorder import read_csv

DPI = 100
STYLE = {
    'passed': {'c': 'tab:green', 'marker': 'o'},
    'failed': {'c': 'tab:red', 'marker': 'o'},
    'diverged': {'c': 'black', 'marker': 'x'},
    'tipped': {'c': 'tab:orange', 'marker': '^'},
    'error': {'c': 'tab:purple', 'marker': 's'},
    'infeasible': {'c': 'grey', 'marker': '.'},
}


def _values(results, dim):
    return np.array([np.nan if r['values'].get(dim.name) is None else r['values'][dim.name]
                     for r in results], dtype=float)


def _limits(dim):
    if dim.choices is None:
        lo, hi = dim.lo, dim.hi
    else:
        lo, hi = min(dim.choices), max(dim.choices)
    pad = 0.05 * (hi - lo) if hi > lo else 0.5
    return lo - pad, hi + pad


def _shown(results, *dims):
    """Return the LHS cases, the nominal and the corners that move one of dims."""
    names = {d.name for d in dims}
    return [r for r in results if r['kind'] != 'corner' or r.get('moved') in names]


def _scatter(ax, results, dx, dy):
    results = _shown(results, dx, dy)
    x, y = _values(results, dx), _values(results, dy)
    for cls, style in STYLE.items():
        for edge, kinds in (('none', ('lhs',)), ('black', ('nominal', 'corner'))):
            pick = [i for i, r in enumerate(results) if r['class'] == cls and r['kind'] in kinds]
            if not pick:
                continue
            kw = dict(style, s=14, linewidths=0.8)
            if style['marker'] not in ('x', '.'):
                kw['edgecolors'] = edge
            ax.scatter(x[pick], y[pick], **kw)
    ax.set_xlim(*_limits(dx))
    ax.set_ylim(*_limits(dy))


def _diagonal(ax, results, dim):
    results = _shown(results, dim)
    x = _values(results, dim)
    lo, hi = _limits(dim)
    edges = np.linspace(lo, hi, 4)
    counts = []
    for a, b in zip(edges[:-1], edges[1:]):
        inside = [r for r, v in zip(results, x) if a <= v <= b]
        counts.append(f'{sum(r["class"] == "passed" for r in inside)}/{len(inside)}')
    ax.text(0.5, 0.6, dim.name, transform=ax.transAxes, ha='center', va='center',
            fontsize=8, weight='bold')
    ax.text(0.5, 0.3, '  '.join(counts), transform=ax.transAxes, ha='center',
            va='center', fontsize=6)
    ax.set_xticks([])
    ax.set_yticks([])


def pass_fail_map(results, dims, path):
    """Write the pass/fail map of the results over every pair of dimensions; return path."""
    dims = [d for d in dims if d.lo != d.hi or d.choices]
    n = max(len(dims), 1)
    cell = 1.3 if n > 6 else 2.2
    fig = Figure(figsize=(cell * n + 0.5, cell * n + 0.5))
    FigureCanvasAgg(fig)
    for i, dy in enumerate(dims):
        for j, dx in enumerate(dims[:i + 1]):
            ax = fig.add_subplot(n, n, i * n + j + 1)
            ax.tick_params(labelsize=5)
            if i == j:
                _diagonal(ax, results, dx)
                continue
            _scatter(ax, results, dx, dy)
            if i == n - 1:
                ax.set_xlabel(dx.name, fontsize=6)
            if j == 0:
                ax.set_ylabel(dy.name, fontsize=6)
    legend = ', '.join(f'{k}: {v["c"]} {v["marker"]}' for k, v in STYLE.items())
    fig.suptitle(f'Operating envelope: {len(results)} cases (corners edged black)\n{legend}',
                 fontsize=8)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.05, top=0.95, wspace=0.35,
                        hspace=0.35)
    fig.savefig(path, dpi=DPI)
    return path


def worst_series(folders, labels, path):
    """Write the position and true force errors of the recorded worst cases; return path."""
    fig = Figure(figsize=(8, 6))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for folder, label in zip(folders, labels):
        csv_path = os.path.join(folder, 'timeseries.csv')
        if not os.path.exists(csv_path):
            continue
        a = read_csv(csv_path)
        t = np.asarray(a['t'], dtype=float)
        ax1.semilogy(t, np.maximum(np.hypot(a['e_x'], a['e_y']), 1e-5), label=label, lw=0.8)
        ft = np.asarray(a['force_true'], dtype=float)
        ax2.plot(t, ft - np.asarray(a['force_d'], dtype=float), label=label, lw=0.8)
    ax1.axhline(0.02, color='grey', ls='--', lw=0.8)
    ax1.set_ylabel('position error (m)')
    ax2.set_ylabel('true force - desired (N)')
    ax2.set_xlabel('time (s)')
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.4)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize='small')
    fig.suptitle('The worst cases of the envelope')
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    return path
