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
The one set of figures of a run, mirroring the paper's Figs 2-4.

``make_figures`` draws from the arrays of a ``Recorder`` (or of a CSV read
back with ``recorder.read_csv``), so a saved run can be re-plotted. It draws
on Agg canvases without pyplot: no window, no global backend switch, no
figure left open.
"""

import os

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
import numpy as np

DPI = 150
FIGURE_NAMES = ('fig2_tracking.png', 'fig3_torques.png', 'fig4_force_alpha.png')

_ERRORS = (('e_x', r'$x - x_d$ (m)'), ('e_y', r'$y - y_d$ (m)'),
           ('e_theta', r'$\theta - \theta_d$ (rad)'),
           ('e_theta1', r'$\theta_1 - \theta_{1d}$ (rad)'),
           ('e_theta2', r'$\theta_2 - \theta_{2d}$ (rad)'))
_EFFORT_PANELS = (
    ('wheel torques (N m)', (('tau_l', r'$\tau_l$', 0), ('tau_r', r'$\tau_r$', 1))),
    ('joint torques (N m)', (('tau_1', r'$\tau_1$', 2), ('tau_2', r'$\tau_2$', 3))),
    ('prismatic force (N)', (('tau_3', r'$\tau_3$', 4),)),
)
THETA3_RANGE = (0.0, 0.3)


def _col(arrays, name, n):
    """Return the column as float64 with non-finite values as NaN (all NaN if absent)."""
    if name not in arrays:
        return np.full(n, np.nan)
    v = np.array(arrays[name], dtype=np.float64, copy=True)
    v[~np.isfinite(v)] = np.nan
    return v


def _has(v):
    return v.size > 0 and bool(np.any(np.isfinite(v)))


def _plot(ax, t, v, label, **kw):
    """Plot v(t) if it has any finite value; return whether it did."""
    if not _has(v):
        return False
    if t.size == 1:
        kw.setdefault('marker', 'o')
    ax.plot(t, v, label=label, **kw)
    return True


def _finish(ax, ylabel, legend=True):
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.4)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(loc='best', fontsize='small', ncol=2)
    if not ax.lines:
        ax.text(0.5, 0.5, 'no data', transform=ax.transAxes, ha='center', va='center',
                color='grey')


def _figure(rows, figsize, **kw):
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, 1, sharex=True, **kw)


def _title(fig, text, suffix):
    fig.suptitle(text + (' ' + suffix if suffix else ''))


def _save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)
    return path


def fig_tracking(arrays, out_dir, title_suffix=''):
    """Write fig2_tracking.png: q - q_d (linear and |.| on a log scale) and theta3."""
    t = _col(arrays, 't', 0)
    n = t.size
    fig, (ax1, ax2, ax3) = _figure(3, (9, 9), gridspec_kw={'height_ratios': [3, 2, 1.4]})
    for name, label in _ERRORS:
        v = _col(arrays, name, n)
        if _plot(ax1, t, v, label):
            mag = np.abs(v)
            mag[mag <= 0.0] = np.nan
            _plot(ax2, t, mag, label, color=ax1.lines[-1].get_color())
    _finish(ax1, r'$q - q_d$ (m or rad)')
    ax1.axhline(0.0, color='k', linewidth=0.6)
    if ax2.lines:
        ax2.set_yscale('log')
    _finish(ax2, r'$|q - q_d|$ (m or rad)', legend=False)
    theta3 = _col(arrays, 'theta3', n)
    _plot(ax3, t, theta3, r'$\theta_3$', color='tab:purple')
    for lim in THETA3_RANGE:
        ax3.axhline(lim, color='grey', linestyle='--', linewidth=0.8)
    _finish(ax3, r'$\theta_3$ (m)', legend=False)
    ax3.set_xlabel('time (s)')
    _title(fig, 'Tracking errors (cf. paper Fig. 2)', title_suffix)
    fig.tight_layout()
    return _save(fig, out_dir, FIGURE_NAMES[0])


def fig_torques(arrays, out_dir, effort_limits=None, title_suffix=''):
    """Write fig3_torques.png: the five efforts, their limits dashed in the same colour."""
    t = _col(arrays, 't', 0)
    n = t.size
    fig, axes = _figure(3, (9, 8))
    for ax, (ylabel, entries) in zip(axes, _EFFORT_PANELS):
        for name, label, i in entries:
            v = _col(arrays, name, n)
            drawn = _plot(ax, t, v, label)
            color = ax.lines[-1].get_color() if drawn else None
            if effort_limits is not None:
                lim = float(effort_limits[i])
                ax.axhline(lim, color=color or 'k', linestyle='--', linewidth=1.0,
                           label=r'$\pm$limit ' + label)
                ax.axhline(-lim, color=color or 'k', linestyle='--', linewidth=1.0)
        _finish(ax, ylabel)
    axes[-1].set_xlabel('time (s)')
    _title(fig, 'Applied efforts (cf. paper Fig. 3)', title_suffix)
    fig.tight_layout()
    return _save(fig, out_dir, FIGURE_NAMES[1])


def fig_force_alpha(arrays, out_dir, alpha_true=None, title_suffix=''):
    """Write fig4_force_alpha.png: lambda_h against lambda_d (and truth), alpha_hat and alpha."""
    t = _col(arrays, 't', 0)
    n = t.size
    fig, (ax1, ax2) = _figure(2, (9, 7))
    _plot(ax1, t, _col(arrays, 'force', n), r'measured $\lambda_h$', color='tab:blue')
    _plot(ax1, t, _col(arrays, 'force_true', n), 'true contact force', color='tab:green',
          alpha=0.7, linewidth=0.9)
    _plot(ax1, t, _col(arrays, 'force_d', n), r'desired $\lambda_d$', color='k',
          linestyle='--')
    _finish(ax1, 'contact force (N)')
    _plot(ax2, t, _col(arrays, 'alpha_hat', n), r'estimate $\hat\alpha$', color='tab:red')
    truth = _col(arrays, 'alpha_true', n)
    if not _has(truth) and alpha_true is not None and n:
        truth = np.full(n, float(alpha_true))
    _plot(ax2, t, truth, r'true $\alpha$', color='k', linestyle='--')
    _finish(ax2, r'surface parameter $\alpha$ (1/m)')
    ax2.set_xlabel('time (s)')
    _title(fig, 'Contact force and surface estimate (cf. paper Fig. 4)', title_suffix)
    fig.tight_layout()
    return _save(fig, out_dir, FIGURE_NAMES[2])


def make_figures(arrays, out_dir, effort_limits=None, title_suffix='', alpha_true=None):
    """
    Write the three figures into out_dir (created if needed); return their paths.

    arrays: dict column -> array (``Recorder.as_arrays()`` or
    ``recorder.read_csv``), or a ``Recorder`` (read a column at a time, so
    only the columns of the figure being drawn are in memory);
    effort_limits: the five effort limits drawn as dashed lines; alpha_true:
    drawn when the arrays carry no alpha_true column.
    """
    if hasattr(arrays, 'series'):
        arrays = arrays.series()
    elif hasattr(arrays, 'as_arrays'):
        arrays = arrays.as_arrays()
    os.makedirs(out_dir, exist_ok=True)
    return [fig_tracking(arrays, out_dir, title_suffix),
            fig_torques(arrays, out_dir, effort_limits, title_suffix),
            fig_force_alpha(arrays, out_dir, alpha_true, title_suffix)]
