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

"""Metrics: known RMS values, the settling window, targets both ways, JSON round trip."""

import json
import math

from mobman_experiment import metrics
from mobman_experiment.recorder import COLUMNS, read_csv, Recorder
import numpy as np
import pytest

LIMITS = [10.0, 10.0, 20.0, 20.0, 30.0]
H = 0.01                       # row spacing (s): 100 Hz, as the recorder's default


def _arrays(duration=20.0, h=H):
    """Return rows of a perfect run: every error zero, force on target, alpha_hat = 1."""
    n = int(round(duration / h)) + 1
    a = {name: np.zeros(n) for name in COLUMNS}
    a['t'] = np.arange(n) * h
    a['force'] = np.full(n, 10.0)
    a['force_d'] = np.full(n, 10.0)
    a['alpha_hat'] = np.ones(n)
    for name in ('force_true', 'alpha_true', 'tilt', 'in_contact_true'):
        a[name] = np.full(n, np.nan)
    return a


def _summary(**kw):
    s = {'max_abs_torque': [1.0, 2.0, 3.0, 4.0, 5.0], 'contact_lost_s': 0.0,
         'contact_lost_true_s': None, 'diverged': False, 'final_alpha_hat': 1.0,
         't_last': 20.0}
    s.update(kw)
    return s


def _metrics(a=None, summary=None, alpha_true=1.0, limits=LIMITS):
    return metrics.compute_metrics(_arrays() if a is None else a,
                                   _summary() if summary is None else summary,
                                   alpha_true, limits, 20.0, 4.0)


def test_window_selects_exactly_the_last_seconds():
    t = np.arange(2001) * H               # 0 ... 20 s
    mask = metrics.window_mask(t, 5.0)
    assert np.count_nonzero(mask) == 500  # 15.01 ... 20.00
    assert t[mask][0] == pytest.approx(15.01) and t[mask][-1] == pytest.approx(20.0)
    short = metrics.window_mask(np.arange(50) * H, 5.0)
    assert short.all()                    # shorter than the window: all of it
    assert metrics.window_mask(np.zeros(0), 5.0).size == 0


def test_rms_of_sines_over_whole_periods_is_exact():
    """
    Mean of sin^2 over N uniform samples of whole periods is exactly 1/2.

    sum_k cos(2 w t_k) is the real part of a sum of N-th roots of unity, zero
    when the window holds whole periods and 2 w h is not a multiple of 2 pi.
    """
    a = _arrays()
    t = a['t']
    amp, w = 0.03, 2.0 * math.pi * 1.0    # 1 Hz: the 500-row window holds 5 periods
    a['e_theta'] = amp * np.sin(w * t + 0.4)
    a['e_x'] = amp * np.cos(w * t)        # |e| = amp at every sample
    a['e_y'] = amp * np.sin(w * t)
    a['e_theta1'] = np.full(t.size, 0.003)
    a['e_theta2'] = np.full(t.size, -0.004)
    a['force'] = 10.0 + 0.3 * np.sin(w * t)
    m = _metrics(a)
    assert m['window_rows'] == 500
    assert m['rms_heading_error_rad'] == pytest.approx(amp / math.sqrt(2.0), rel=1e-12)
    assert m['rms_position_error_m'] == pytest.approx(amp, rel=1e-12)
    assert m['rms_arm_error_rad'] == pytest.approx(math.sqrt((0.003**2 + 0.004**2) / 2.0),
                                                   rel=1e-12)
    assert m['rms_force_error_n'] == pytest.approx(0.3 / math.sqrt(2.0), rel=1e-12)


def test_rms_of_sine_over_partial_periods_within_sampling_bound():
    """Without whole periods, |mean sin^2 - 1/2| <= 1 / (2 N |sin(w h)|) (Dirichlet kernel)."""
    a = _arrays()
    amp, w = 0.05, 2.0 * math.pi * 0.37
    a['e_theta'] = amp * np.sin(w * a['t'])
    m = _metrics(a)
    n = m['window_rows']
    bound = amp**2 / (2.0 * n * abs(math.sin(w * H)))
    assert abs(m['rms_heading_error_rad']**2 - amp**2 / 2.0) <= bound
    assert bound < 0.05 * amp**2          # the bound itself is tight enough to mean something


def test_errors_before_the_window_do_not_leak_in():
    a = _arrays()
    early = a['t'] <= 15.0 + 1e-9
    a['e_x'][early] = 100.0
    a['force'][early] = 0.0
    m = _metrics(a)
    assert m['rms_position_error_m'] == 0.0 and m['rms_force_error_n'] == 0.0


def test_values_from_summary_and_arguments():
    a = _arrays()
    a['tau_3'][:] = 1.0                      # rows show 1; the exact accumulator says 29
    s = _summary(max_abs_torque=[1.0, 2.0, 3.0, 4.0, 29.0], contact_lost_s=0.25,
                 contact_lost_true_s=0.125, final_alpha_hat=0.93)
    m = _metrics(a, s, alpha_true=1.0)
    assert m['max_abs_torque'] == [1.0, 2.0, 3.0, 4.0, 29.0]
    assert m['max_torque_ratio'] == pytest.approx(29.0 / 30.0)
    assert m['torques_within_limits'] is True
    assert m['contact_lost_s'] == 0.25 and m['contact_lost_true_s'] == 0.125
    assert m['final_alpha_hat'] == 0.93 and m['alpha_true'] == 1.0
    assert m['alpha_error_pct'] == pytest.approx(7.0)
    assert m['sim_seconds'] == 20.0 and m['wall_seconds'] == 4.0
    assert m['real_time_factor'] == pytest.approx(5.0)
    assert m['rms_force_error_true_n'] is None      # no truth column
    assert m['accumulators'] == 'exact'


def test_required_keys_present():
    m = _metrics()
    for key in ('rms_position_error_m', 'rms_heading_error_rad', 'rms_arm_error_rad',
                'rms_force_error_n', 'rms_force_error_true_n', 'final_alpha_hat', 'alpha_true',
                'alpha_error_pct', 'max_abs_torque', 'torques_within_limits', 'contact_lost_s',
                'contact_lost_true_s', 'diverged', 'sim_seconds', 'wall_seconds',
                'real_time_factor', 'targets', 'all_targets_met'):
        assert key in m, key
    assert set(m['targets']) == {k for k, *_ in metrics.TARGETS}


def test_targets_pass_when_all_met():
    m = _metrics()
    assert m['all_targets_met'] is True
    assert all(v['pass'] for v in m['targets'].values())
    tp = m['targets']['position_rms']
    assert tp['threshold'] == 0.02 and tp['op'] == '<=' and tp['value'] == 0.0


@pytest.mark.parametrize('target, spoil', [
    ('position_rms', lambda a, s: a['e_y'].__setitem__(slice(None), 0.021)),
    ('heading_rms', lambda a, s: a['e_theta'].__setitem__(slice(None), -0.021)),
    ('arm_rms', lambda a, s: a['e_theta2'].__setitem__(slice(None), 0.015)),   # pooled 0.0106
    ('force_rms', lambda a, s: a['force'].__setitem__(slice(None), 10.51)),
    ('alpha_error', lambda a, s: s.__setitem__('final_alpha_hat', 0.89)),
    ('alpha_error', lambda a, s: s.__setitem__('final_alpha_hat', 1.11)),
    ('contact_lost', lambda a, s: s.__setitem__('contact_lost_s', 0.001)),
    ('torques_within_limits',
     lambda a, s: s.__setitem__('max_abs_torque', [10.01, 0.0, 0.0, 0.0, 0.0])),
    ('no_divergence', lambda a, s: s.__setitem__('diverged', True)),
    ('position_rms', lambda a, s: a['e_x'].__setitem__(-1, np.nan)),   # NaN: null, fails
])
def test_each_target_fails_alone(target, spoil):
    a, s = _arrays(), _summary()
    spoil(a, s)
    m = _metrics(a, s)
    assert m['all_targets_met'] is False
    failed = [k for k, v in m['targets'].items() if not v['pass']]
    assert failed == [target]


def test_targets_at_their_boundaries_pass():
    a, s = _arrays(), _summary(max_abs_torque=LIMITS, final_alpha_hat=0.9)
    a['e_theta'][:] = 0.01999       # just inside: sqrt(mean(0.02^2)) rounds above 0.02
    m = _metrics(a, s)
    assert m['targets']['torques_within_limits']['pass']      # exactly at the limits
    assert m['targets']['alpha_error']['value'] == pytest.approx(10.0)
    assert m['targets']['heading_rms']['pass']


def test_missing_limits_or_alpha_fail_their_targets():
    s = _summary(final_alpha_true=None)
    a = _arrays()
    m = metrics.compute_metrics(a, s, None, None, 20.0, 1.0)
    assert m['torques_within_limits'] is None and m['alpha_true'] is None
    assert not m['targets']['torques_within_limits']['pass']
    assert not m['targets']['alpha_error']['pass']
    a['alpha_true'][:] = 2.0                               # falls back to the column
    m = metrics.compute_metrics(a, s, None, LIMITS, 20.0, 1.0)
    assert m['alpha_true'] == 2.0 and m['alpha_error_pct'] == pytest.approx(50.0)


def test_json_round_trip(tmp_path):
    a = _arrays()
    a['force'][-3] = np.nan                                 # -> rms_force_error_n null
    s = _summary(max_abs_torque=list(np.array([1.0, 2.0, 3.0, 4.0, np.inf])),
                 contact_lost_s=np.float64(0.5), diverged=np.bool_(True))
    m = metrics.compute_metrics(a, s, np.float64(1.0), np.array(LIMITS), np.float64(20.0),
                                np.float32(2.5))
    path = tmp_path / 'metrics.json'
    metrics.write_json(m, str(path))
    text = path.read_text()
    assert 'NaN' not in text and 'Infinity' not in text
    back = metrics.read_json(str(path))
    assert back == m
    assert back['rms_force_error_n'] is None
    assert back['max_abs_torque'][4] is None and back['torques_within_limits'] is False
    assert back['diverged'] is True and back['contact_lost_s'] == 0.5
    json.dumps(m, allow_nan=False)            # the dict itself is strict JSON already


def test_recorder_arrays_and_csv_agree(tmp_path):
    """The same run measured from the recorder, its arrays and its CSV gives the same RMS."""
    dt = 1e-3
    rec = Recorder(dt)
    for k in range(8001):
        t = k * dt
        qd = [2.0 * math.cos(t), 2.0 * math.sin(t), t, 0.5 * math.pi, 0.5 * math.pi]
        q = [qd[0] + 0.01 * math.sin(3 * t), qd[1], qd[2], qd[3], qd[4], 0.1]
        tau = [0.0, 0.0, 0.0, 0.0, 40.0 if k == 5555 else 1.0]
        rec.record(t, q, qd, 10.0, 10.0, 0.95, tau, [1.0] * 5, 0.0, 0.0,
                   {'force': 10.0, 'in_contact': True, 'tilt': 0.0, 'alpha': 1.0})
    m1 = metrics.compute_metrics(rec, None, 1.0, LIMITS, 8.0, 1.0)
    m2 = metrics.compute_metrics(rec.as_arrays(), rec.summary(), 1.0, LIMITS, 8.0, 1.0)
    assert m1 == m2
    assert m1['max_abs_torque'][4] == 40.0 and not m1['torques_within_limits']
    assert m1['alpha_error_pct'] == pytest.approx(5.0)
    assert m1['rms_force_error_true_n'] == 0.0
    rec.save_csv(str(tmp_path / 's.csv'))
    m3 = metrics.compute_metrics(read_csv(str(tmp_path / 's.csv')), None, 1.0, LIMITS, 8.0,
                                 1.0)
    assert m3['accumulators'] == 'rows'
    assert m3['rms_position_error_m'] == m1['rms_position_error_m']
    assert m3['max_abs_torque'][4] == 1.0      # the spike fell between rows: only exact sees it


def test_empty_run_does_not_crash():
    a = {name: np.zeros(0) for name in COLUMNS}
    m = metrics.compute_metrics(a, _summary(), 1.0, LIMITS, 0.0, 0.0)
    assert m['rms_position_error_m'] is None and m['window_rows'] == 0
    assert m['all_targets_met'] is False
    assert m['real_time_factor'] is None


def _spilling_recorder(n, t_of=lambda k: k * 1e-3, chunk_rows=16):
    rec = Recorder(1e-3, chunk_rows=chunk_rows)
    for k in range(n):
        t = t_of(k)
        qd = [2.0 * math.cos(t), 2.0 * math.sin(t), t, 0.5 * math.pi, 0.5 * math.pi]
        q = [qd[0] + 0.01 * math.sin(3 * t), qd[1] - 0.001 * t, qd[2] + 0.002, qd[3], qd[4], 0.1]
        truth = {'force': 10.0 + math.cos(t), 'in_contact': True, 'tilt': 0.0,
                 'alpha': 1.0 if k < n - 500 else float('nan')} if k % 7 else None
        rec.record(t, q, qd, 10.0 + 0.1 * math.sin(7 * t), 10.0, 0.95 + 1e-6 * k,
                   [1.0, 0.0, -2.0, 0.0, 3.0], [1.0] * 5, 0.0, 0.0, truth)
    return rec


def _refuse_whole_series(rec, monkeypatch):
    def refuse():
        raise AssertionError('the whole series was loaded')
    monkeypatch.setattr(rec, 'as_arrays', refuse)
    monkeypatch.setattr(rec, 'as_matrix', refuse)


@pytest.mark.parametrize('t_of', [
    lambda k: k * 1e-3,                                       # the runner's clock
    lambda k: k * 1e-3 + 1e-6 * math.sin(k),                  # jitter: many distinct spacings
    lambda k: (k % 4000) * 1e-3,                              # time going back
], ids=['uniform', 'jitter', 'backwards'])
def test_recorder_is_streamed_and_gives_the_arrays_metrics(monkeypatch, t_of):
    """From a recorder the metrics read two passes of one block, with the arrays' values."""
    rec = _spilling_recorder(12000, t_of)
    assert rec.spilled_rows > 1000 and rec.buffered_rows < rec.buffer_capacity
    expected = metrics.compute_metrics(rec.as_arrays(), rec.summary(), None, LIMITS, None, 2.0)
    for cap in (metrics.MAX_DISTINCT_SPACINGS, 2):           # exact counts, then all spacings
        monkeypatch.setattr(metrics, 'MAX_DISTINCT_SPACINGS', cap)
        with monkeypatch.context() as mp:
            _refuse_whole_series(rec, mp)
            got = metrics.compute_metrics(rec, None, None, LIMITS, None, 2.0)
        assert got == expected
        for window in (0.5, 3.3, 50.0):
            assert (metrics.compute_metrics(rec, None, 1.0, LIMITS, 12.0, 2.0, window)
                    == metrics.compute_metrics(rec.as_arrays(), rec.summary(), 1.0, LIMITS,
                                               12.0, 2.0, window))
    assert expected['window_rows'] > 0


def test_streamed_median_is_numpys():
    """The spacing median from counted values equals np.median, odd and even counts."""
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 10, 11, 1000, 1001):
        for values in (rng.normal(size=n), rng.integers(0, 4, size=n).astype(float) * 0.1):
            counts = {}
            for v in values.tolist():
                counts[v] = counts.get(v, 0) + 1
            assert metrics._median_of_counts(counts, n) == np.median(values)


def test_empty_and_single_row_recorders():
    for n in (0, 1):
        rec = Recorder(1e-3)
        for k in range(n):
            rec.record(0.0, [2, 0, 1.5, 1.5, 1.5, 0.1], [2, 0, 1.5, 1.5, 1.5], 10.0, 10.0, 0.9,
                       [0.0] * 5, [1.0] * 5, 0.0, 0.0)
        m = metrics.compute_metrics(rec, None, 1.0, LIMITS, None, 1.0)
        assert m == metrics.compute_metrics(rec.as_arrays(), rec.summary(), 1.0, LIMITS, None,
                                            1.0)
        assert m['window_rows'] == n
