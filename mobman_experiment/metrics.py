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
The one metrics function of a run, and the paper's targets it is judged by.

``compute_metrics`` turns a recorder (or the arrays of a saved run) and the
recorder's exact accumulators into a JSON-ready dict; docs/outputs.md gives
the exact definition of every key. A recorder is read in two passes of one
block each, so the memory needed does not grow with the length of the run.
"""

import json
import math

import numpy as np

from .recorder import COLUMN_INDEX, COLUMNS

#: The paper's claims (issue 3), as (key, metric, comparison, threshold).
TARGETS = (
    ('position_rms', 'rms_position_error_m', '<=', 0.02),
    ('heading_rms', 'rms_heading_error_rad', '<=', 0.02),
    ('arm_rms', 'rms_arm_error_rad', '<=', 0.01),
    ('force_rms', 'rms_force_error_n', '<=', 0.5),
    ('alpha_error', 'alpha_error_pct', '<=', 10.0),
    ('contact_lost', 'contact_lost_s', '==', 0.0),
    ('torques_within_limits', 'max_torque_ratio', '<=', 1.0),
    ('no_divergence', 'diverged', '==', False),
)

#: Relative slack on the effort limits: clipped efforts may sit one rounding off the limit.
LIMIT_RTOL = 1e-9


#: Distinct row spacings counted exactly before the median falls back to all of them.
MAX_DISTINCT_SPACINGS = 4096


def _arrays_of(rec_or_arrays):
    if hasattr(rec_or_arrays, 'as_arrays'):
        return rec_or_arrays.as_arrays()
    return {k: np.asarray(v, dtype=np.float64) for k, v in rec_or_arrays.items()}


def _median_of_counts(counts, total):
    """Return np.median of ``total`` values given as {value: count} (no NaN among them)."""
    lo_i, hi_i = (total - 1) // 2, total // 2
    lo = hi = None
    seen = 0
    for v in sorted(counts):
        seen += counts[v]
        if lo is None and seen > lo_i:
            lo = v
        if seen > hi_i:
            hi = v
            break
    if lo_i == hi_i:
        return lo
    return float(np.mean(np.array([lo, hi])))     # as np.median averages the middle two


def _spacing(blocks):
    """
    Scan the rows once: return (rows, median of np.diff(t), last row or None).

    The median is exact: the spacings are counted by value (a uniform series
    has a handful of distinct ones); only past MAX_DISTINCT_SPACINGS distinct
    values are they kept whole, as np.median would need them.
    """
    counts, whole, nan = {}, None, False
    n, prev, last = 0, None, None
    for block in blocks:
        t = block[:, 0]
        d = np.diff(t) if prev is None else np.diff(t, prepend=prev)
        prev, last, n = t[-1], block[-1].copy(), n + len(block)
        if whole is not None:
            whole.append(d)
            continue
        if np.isnan(d).any():
            nan = True
            d = d[~np.isnan(d)]
        values, k = np.unique(d, return_counts=True)
        for v, c in zip(values.tolist(), k.tolist()):
            counts[v] = counts.get(v, 0) + c
        if len(counts) > MAX_DISTINCT_SPACINGS:
            whole = [np.repeat(np.array(list(counts), dtype=np.float64),
                               list(counts.values()))]
    if n < 2:
        return n, 0.0, last
    if whole is not None:
        if nan:
            whole.append(np.array([np.nan]))
        return n, float(np.median(np.concatenate(whole))), last
    if nan:
        return n, float('nan'), last
    return n, float(_median_of_counts(counts, n - 1)), last


def _recorder_view(rec, window):
    """
    Return (rows, window arrays, last row, last finite alpha_true) of a Recorder.

    Exactly what window_mask and the row fallbacks of compute_metrics select
    from ``rec.as_arrays()``, found in two passes of one block each.
    """
    n, h, last = _spacing(rec.iter_blocks())
    picked, alpha_true = [], None
    j_alpha = COLUMN_INDEX['alpha_true']
    if n:
        threshold = last[0] - window + 0.5 * h
        for block in rec.iter_blocks():
            picked.append(block[block[:, 0] > threshold])
            at = block[:, j_alpha]
            at = at[np.isfinite(at)]
            if at.size:
                alpha_true = at[-1]
    rows = np.concatenate(picked) if picked else np.empty((0, len(COLUMNS)))
    w = {name: np.ascontiguousarray(rows[:, j]) for j, name in enumerate(COLUMNS)}
    return n, w, last, alpha_true


def _num(x):
    """Return a float, or None when x is None or not finite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def window_mask(t, window):
    """
    Select the rows of the last ``window`` seconds of a sampled time vector.

    With sample spacing h (the median spacing) and last time t_end, the rows
    are those with t > t_end - window + h/2: exactly round(window / h) rows of
    a uniform series, free of rounding at the boundary. A series shorter than
    the window is used whole.
    """
    t = np.asarray(t, dtype=np.float64)
    if t.size == 0:
        return np.zeros(0, dtype=bool)
    h = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    return t > t[-1] - window + 0.5 * h


def _rms(*signals):
    """RMS of the signals pooled together (mean over rows and signals); None if NaN."""
    if not signals or signals[0].size == 0:
        return None
    sq = sum(np.square(s) for s in signals) / len(signals)
    return _num(math.sqrt(float(np.mean(sq))))


def _rows_summary(a, dt_row, contact_threshold=1.0, first_second=1.0):
    """Approximate the accumulators from the decimated rows (no exact summary given)."""
    taus = [a[k] for k in ('tau_l', 'tau_r', 'tau_1', 'tau_2', 'tau_3')]
    t = a['t']
    after = t >= first_second - 0.5 * dt_row
    lost = float(np.count_nonzero(after & ~(a['force'] >= contact_threshold))) * dt_row
    lost_true = None
    ic = a.get('in_contact_true')
    if ic is not None and np.any(np.isfinite(ic)):
        lost_true = float(np.count_nonzero(after & (ic == 0.0))) * dt_row
    finite = all(np.all(np.isfinite(a[k])) for k in a
                 if k not in ('force_true', 'alpha_true', 'tilt', 'in_contact_true'))
    return {
        'max_abs_torque': [float(np.max(np.abs(x))) if x.size else 0.0 for x in taus],
        'contact_lost_s': lost,
        'contact_lost_true_s': lost_true,
        'diverged': not finite,
        'final_alpha_hat': float(a['alpha_hat'][-1]) if t.size else None,
    }


def compute_metrics(rec_or_arrays, summary=None, alpha_true=None, effort_limits=None,
                    sim_seconds=None, wall_seconds=None, window=5.0, surface_w=None):
    """
    Compute the metrics of one run as a JSON-serialisable dict.

    rec_or_arrays: a ``Recorder`` or a dict column -> array (e.g. from
    ``recorder.read_csv``); summary: ``Recorder.summary()`` (taken from the
    recorder when None; approximated from the rows when only arrays are
    given, and flagged by ``accumulators == 'rows'``); alpha_true: the true
    surface parameter (falls back to the summary, then the alpha_true
    column); effort_limits: the five effort limits; window: the settling
    window (s) over which the RMS errors are taken; surface_w: (W_hat, W)
    at the end of a run on a surface other than the paper's paraboloid,
    whose alpha_error_pct is then the error of the whole parameter vector,
    100 |W_hat - W| / |W|.
    """
    source = 'exact'
    if summary is None and hasattr(rec_or_arrays, 'summary'):
        summary = rec_or_arrays.summary()
    if hasattr(rec_or_arrays, 'iter_blocks') and summary is not None:
        # A Recorder: stream it (two passes of one block) rather than load the run.
        n, w, last, last_alpha_true = _recorder_view(rec_or_arrays, window)
        last_t = last[0] if n else None
        last_alpha_hat = last[COLUMN_INDEX['alpha_hat']] if n else None
        has_alpha_true = True
    else:
        a = _arrays_of(rec_or_arrays)
        t = a['t']
        n = t.size
        dt_row = float(np.median(np.diff(t))) if n > 1 else 0.0
        if summary is None:
            summary = _rows_summary(a, dt_row)
            source = 'rows'
        mask = window_mask(t, window)
        w = {k: v[mask] for k, v in a.items()}
        last_t = t[-1] if n else None
        last_alpha_hat = a['alpha_hat'][-1] if n else None
        has_alpha_true = 'alpha_true' in a
        last_alpha_true = None
        if has_alpha_true:
            finite = a['alpha_true'][np.isfinite(a['alpha_true'])]
            last_alpha_true = finite[-1] if finite.size else None

    m = {}
    m['window_s'] = float(window)
    m['window_rows'] = int(w['t'].size)
    m['window_start_t'] = _num(w['t'][0]) if m['window_rows'] else None
    m['window_end_t'] = _num(w['t'][-1]) if m['window_rows'] else None
    m['rms_position_error_m'] = _rms_sum(w['e_x'], w['e_y'])
    m['rms_heading_error_rad'] = _rms(w['e_theta'])
    m['rms_arm_error_rad'] = _rms(w['e_theta1'], w['e_theta2'])
    m['rms_force_error_n'] = _rms(w['force'] - w['force_d'])
    ft = w.get('force_true')
    if ft is not None and ft.size and np.any(np.isfinite(ft)):
        m['rms_force_error_true_n'] = _rms(ft - w['force_d'])
    else:
        m['rms_force_error_true_n'] = None

    final_alpha_hat = summary.get('final_alpha_hat')
    if final_alpha_hat is None and n:
        final_alpha_hat = last_alpha_hat
    if alpha_true is None:
        alpha_true = summary.get('final_alpha_true')
    if alpha_true is None and has_alpha_true:
        alpha_true = last_alpha_true
    m['final_alpha_hat'] = _num(final_alpha_hat)
    m['alpha_true'] = _num(alpha_true)
    if m['final_alpha_hat'] is not None and m['alpha_true']:
        m['alpha_error_pct'] = _num(100.0 * abs(m['final_alpha_hat'] - m['alpha_true'])
                                    / abs(m['alpha_true']))
    else:
        m['alpha_error_pct'] = None
    if surface_w is not None:
        w_hat, w_true = (np.asarray(v, dtype=float) for v in surface_w)
        m['final_w_hat'], m['w_true'] = w_hat.tolist(), w_true.tolist()
        size = float(np.linalg.norm(w_true))
        m['alpha_error_pct'] = _num(100.0 * float(np.linalg.norm(w_hat - w_true)) / size) \
            if size > 0.0 else None

    max_tau = [_num(x) for x in summary['max_abs_torque']]
    m['max_abs_torque'] = max_tau
    if effort_limits is not None:
        limits = [float(x) for x in effort_limits]
        if len(limits) != 5:
            raise ValueError('effort_limits needs 5 entries')
        m['effort_limits'] = limits
        if all(x is not None for x in max_tau):
            ratio = max(x / lim for x, lim in zip(max_tau, limits))
            m['max_torque_ratio'] = _num(ratio)
            m['torques_within_limits'] = bool(ratio <= 1.0 + LIMIT_RTOL)
        else:
            m['max_torque_ratio'] = None
            m['torques_within_limits'] = False
    else:
        m['effort_limits'] = None
        m['max_torque_ratio'] = None
        m['torques_within_limits'] = None

    m['contact_lost_s'] = _num(summary['contact_lost_s'])
    m['contact_lost_true_s'] = _num(summary.get('contact_lost_true_s'))
    m['diverged'] = bool(summary['diverged'])
    for key in ('diverged_t', 'diverged_reason', 'longest_contact_gap_s',
                'first_contact_t', 'max_position_error_m', 'max_tilt_rad', 'calls', 'rows'):
        if key in summary:
            v = summary[key]
            m[key] = v if isinstance(v, (str, bool, int)) or v is None else _num(v)
    m['accumulators'] = source

    if sim_seconds is None:
        sim_seconds = summary.get('t_last', last_t)
    m['sim_seconds'] = _num(sim_seconds)
    m['wall_seconds'] = _num(wall_seconds)
    if m['sim_seconds'] is not None and m['wall_seconds']:
        m['real_time_factor'] = _num(m['sim_seconds'] / m['wall_seconds'])
    else:
        m['real_time_factor'] = None

    m['targets'] = evaluate_targets(m)
    m['all_targets_met'] = all(v['pass'] for v in m['targets'].values())
    return to_jsonable(m)


def _rms_sum(ex, ey):
    """RMS of the planar error norm: sqrt(mean(e_x^2 + e_y^2)); None if NaN or empty."""
    if ex.size == 0:
        return None
    return _num(math.sqrt(float(np.mean(np.square(ex) + np.square(ey)))))


def evaluate_targets(m):
    """
    Judge the metrics against ``TARGETS``: key -> {metric, value, op, threshold, pass}.

    A missing (None) value never passes.
    """
    out = {}
    for key, metric, op, threshold in TARGETS:
        value = m.get(metric)
        if value is None:
            ok = False
        elif op == '<=':
            ok = value <= threshold * (1.0 + LIMIT_RTOL) if key == 'torques_within_limits' \
                else value <= threshold
        else:
            ok = value == threshold
        out[key] = {'metric': metric, 'value': value, 'op': op, 'threshold': threshold,
                    'pass': bool(ok)}
    return out


def to_jsonable(x):
    """Convert numpy types and containers to plain Python; non-finite floats become None."""
    if isinstance(x, dict):
        return {str(k): to_jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [to_jsonable(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return _num(x)
    return x


def write_json(metrics, path):
    """Write the metrics as indented, strict JSON (NaN written as null)."""
    with open(path, 'w') as f:
        json.dump(to_jsonable(metrics), f, indent=2, allow_nan=False)
        f.write('\n')


def read_json(path):
    """Read a metrics.json file back."""
    with open(path) as f:
        return json.load(f)
