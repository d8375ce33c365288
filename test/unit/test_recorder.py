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

"""Recorder: decimation, accumulators, divergence, CSV round trip, bounded memory, cost."""

import gc
import math
import os

from mobman_experiment.recorder import COLUMNS, read_csv, Recorder, wrap_angle
import numpy as np
import pytest

DT = 1e-3
ONES = np.ones(5)


def _qd(t):
    return np.array([2.0 * math.cos(t), 2.0 * math.sin(t), t, 0.5 * math.pi, 0.5 * math.pi])


def _q(t):
    d = _qd(t)
    return np.array([d[0] + 0.01, d[1] - 0.02, d[2] + 0.03, d[3], d[4], 0.1])


def _feed(rec, n, force=lambda k: 10.0, tau=lambda k: np.zeros(5), truth=lambda k: None):
    for k in range(n):
        t = k * DT
        rec.record(t, _q(t), _qd(t), force(k), 10.0, 0.1, tau(k), ONES, 0.0, 0.0, truth(k))


def test_columns_cover_the_contract():
    required = ('t x y theta theta1 theta2 theta3 x_d y_d theta_d theta1_d theta2_d e_x e_y '
                'e_theta e_theta1 e_theta2 force force_d force_true alpha_hat alpha_true tau_l '
                'tau_r tau_1 tau_2 tau_3 c_hat_1 c_hat_2 c_hat_3 c_hat_4 c_hat_5 omega_hat '
                'eta tilt in_contact_true').split()
    rec = Recorder(DT)
    assert set(required) <= set(rec.columns)
    assert rec.columns == COLUMNS
    assert len(set(COLUMNS)) == len(COLUMNS)


def test_decimation_keeps_every_nth_call():
    rec = Recorder(DT, record_every=10, chunk_rows=7)   # small chunks: cross many boundaries
    _feed(rec, 1005)
    a = rec.as_arrays()
    assert rec.calls == 1005 and rec.rows == len(rec) == 101   # calls 0, 10, ..., 1000
    np.testing.assert_allclose(a['t'], np.arange(101) * 10 * DT, rtol=0, atol=1e-12)
    # Each row holds the values of its own call, not a neighbour's.
    np.testing.assert_allclose(a['x_d'], 2.0 * np.cos(a['t']), atol=1e-12)
    np.testing.assert_allclose(a['e_x'], 0.01, atol=1e-12)
    np.testing.assert_allclose(a['e_y'], -0.02, atol=1e-12)
    np.testing.assert_allclose(a['e_theta'], 0.03, atol=1e-12)
    assert all(v.shape == (101,) and v.dtype == np.float64 for v in a.values())

    every = Recorder(DT, record_every=1)
    _feed(every, 37)
    assert every.rows == 37


def test_no_truth_gives_nan_truth_columns():
    rec = Recorder(DT)
    _feed(rec, 50)
    a = rec.as_arrays()
    for name in ('force_true', 'alpha_true', 'tilt', 'in_contact_true'):
        assert np.all(np.isnan(a[name])), name
    s = rec.summary()
    assert s['contact_lost_true_s'] is None and s['truth_calls'] == 0
    assert s['max_tilt_rad'] is None


def test_exact_accumulators_between_rows():
    """Maxima and contact gaps on calls that are never stored are still counted exactly."""
    n = 3000                         # t = 0 ... 2.999 s
    spikes = {1234: (4, -77.0), 2567: (0, 12.5), 3: (2, -3.25), 999: (1, 8.0), 1801: (3, 6.0)}

    def tau(k):
        v = np.array([0.5, -0.5, 1.0, 1.0, 2.0]) * math.sin(k * DT)
        if k in spikes:
            i, value = spikes[k]
            v[i] = value
        return v

    # Measured: out of contact before 0.2 s (not counted: before first_second) and for
    # exactly 250 calls, t in [1.5, 1.75). Truth: out for 100 calls, t in [2.0, 2.1).
    def force(k):
        return 0.0 if k < 200 or 1500 <= k < 1750 else 10.0

    def truth(k):
        return {'force': 9.9, 'in_contact': not (2000 <= k < 2100), 'tilt': 0.01 * k * DT,
                'alpha': 1.0}

    rec = Recorder(DT, record_every=10)
    _feed(rec, n, force=force, tau=tau, truth=truth)
    s = rec.summary()
    # Every spike sits on a call that is not a multiple of 10, so no row shows it.
    assert all(k % 10 for k in spikes)
    a = rec.as_arrays()
    assert np.max(np.abs(a['tau_3'])) < 3.0
    expected = [12.5, 8.0, 3.25, 6.0, 77.0]
    assert s['max_abs_torque'] == expected
    assert s['calls'] == n and s['rows'] == 300
    assert s['contact_lost_s'] == pytest.approx(0.25, abs=1e-12)
    assert s['longest_contact_gap_s'] == pytest.approx(0.25, abs=1e-12)
    assert s['contact_lost_true_s'] == pytest.approx(0.1, abs=1e-12)
    assert s['longest_contact_gap_true_s'] == pytest.approx(0.1, abs=1e-12)
    assert s['first_contact_t'] == pytest.approx(0.2, abs=1e-12)
    assert s['max_tilt_rad'] == pytest.approx(0.01 * (n - 1) * DT, abs=1e-12)
    assert s['max_position_error_m'] == pytest.approx(math.hypot(0.01, 0.02), abs=1e-12)
    assert s['final_alpha_true'] == 1.0 and s['final_alpha_hat'] == 0.1
    assert s['t_first'] == 0.0 and s['t_last'] == pytest.approx((n - 1) * DT)
    assert not s['diverged'] and s['diverged_reason'] is None
    np.testing.assert_array_equal(a['in_contact'], (a['force'] >= 1.0).astype(float))
    assert np.all(a['force_true'] == 9.9) and np.all(a['alpha_true'] == 1.0)


def test_contact_threshold_and_first_second_are_respected():
    rec = Recorder(DT, contact_threshold=2.0, first_second=0.5)
    # force 1.5 N is below the 2 N threshold: out of contact on calls 500 .. 999.
    _feed(rec, 1000, force=lambda k: 1.5)
    assert rec.summary()['contact_lost_s'] == pytest.approx(0.5, abs=1e-12)
    assert rec.summary()['first_contact_t'] is None


@pytest.mark.parametrize('case, reason', [
    ('nan_c_hat', 'non-finite'),
    ('inf_tau', 'non-finite'),
    ('position', 'position'),
    ('tilt', 'tilt'),
    ('nan_truth_force', 'non-finite'),
])
def test_divergence_flag(case, reason):
    rec = Recorder(DT)
    bad = 457                       # not a stored call
    for k in range(1000):
        t = k * DT
        q, c, tau, truth = _q(t), ONES.copy(), np.zeros(5), {'tilt': 0.59, 'force': 1.0}
        if k == bad:
            if case == 'nan_c_hat':
                c[2] = np.nan
            elif case == 'inf_tau':
                tau[1] = -np.inf
            elif case == 'position':
                q[1] += 5.1
            elif case == 'tilt':
                truth['tilt'] = -0.61
            else:
                truth['force'] = np.nan
        rec.record(t, q, _qd(t), 10.0, 10.0, 0.1, tau, c, 0.0, 0.0, truth)
    s = rec.summary()
    assert s['diverged']
    assert reason in s['diverged_reason']
    assert s['diverged_t'] == pytest.approx(bad * DT)
    assert np.all(np.isfinite(s['max_abs_torque'])) or case == 'inf_tau'


def test_near_limits_is_not_divergence():
    rec = Recorder(DT)
    for k in range(100):
        t = k * DT
        q = _q(t)
        q[0] += 4.9
        rec.record(t, q, _qd(t), 10.0, 10.0, 0.1, np.zeros(5), ONES, 0.0, 0.0, {'tilt': 0.59})
    assert not rec.summary()['diverged']


def test_heading_error_is_wrapped():
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)       # (-pi, pi]
    assert wrap_angle(2.0 * math.pi + 0.1) == pytest.approx(0.1)
    assert wrap_angle(-3.0 * math.pi + 0.2) == pytest.approx(-math.pi + 0.2)
    rec = Recorder(DT, record_every=1)
    qd = _qd(0.0)
    q = np.array([qd[0], qd[1], qd[2] + 4.0 * math.pi - 0.05, qd[3] + 0.2, qd[4], 0.1])
    rec.record(0.0, q, qd, 10.0, 10.0, 0.1, np.zeros(5), ONES, 0.0, 0.0)
    a = rec.as_arrays()
    assert a['e_theta'][0] == pytest.approx(-0.05)
    assert a['e_theta1'][0] == pytest.approx(0.2)


def test_accepts_lists_and_numpy_scalars():
    rec = Recorder(DT, record_every=1)
    rec.record(np.float64(0.0), [2, 0, 1.5, 1.5, 1.5, 0.1], (2.0, 0.0, 1.5, 1.5, 1.5),
               np.float64(10.0), 10, np.float64(0.1), [1, -2, 3, -4, 5], [1] * 5,
               np.float64(0.2), 0.3, {'in_contact': np.bool_(True)})
    s = rec.summary()
    assert s['max_abs_torque'] == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert all(type(x) is float for x in s['max_abs_torque'])
    assert type(s['t_last']) is float and type(s['final_alpha_hat']) is float
    assert rec.as_arrays()['in_contact_true'][0] == 1.0


def test_wrong_sizes_are_rejected():
    rec = Recorder(DT)
    with pytest.raises(ValueError):
        rec.record(0.0, np.zeros(5), np.zeros(5), 0.0, 10.0, 0.1, np.zeros(5), ONES, 0.0, 0.0)
    with pytest.raises(ValueError):
        Recorder(0.0)


def test_csv_round_trip_is_exact(tmp_path):
    rec = Recorder(DT, record_every=3)
    _feed(rec, 200, force=lambda k: 10.0 + math.sin(k) / 3.0,
          truth=lambda k: {'force': math.pi * k, 'in_contact': k % 2 == 0} if k % 4 else None)
    path = tmp_path / 'series.csv'
    rec.save_csv(str(path))
    with open(path) as f:
        assert f.readline().strip() == ','.join(COLUMNS)
    back = read_csv(str(path))
    a = rec.as_arrays()
    assert list(back) == list(COLUMNS)
    for name in COLUMNS:
        np.testing.assert_array_equal(back[name], a[name], err_msg=name)   # NaN == NaN here
    assert np.isnan(back['tilt']).all() and np.isnan(back['force_true']).any()


def test_csv_of_empty_and_single_row(tmp_path):
    empty = Recorder(DT)
    empty.save_csv(str(tmp_path / 'e.csv'))
    back = read_csv(str(tmp_path / 'e.csv'))
    assert list(back) == list(COLUMNS) and back['t'].shape == (0,)
    one = Recorder(DT)
    _feed(one, 1)
    one.save_csv(str(tmp_path / 'o.csv'))
    back = read_csv(str(tmp_path / 'o.csv'))
    assert back['t'].shape == (1,) and back['theta3'][0] == 0.1


def _truthful(k):
    return {'force': 0.5 * k, 'in_contact': k % 3 != 0, 'tilt': 1e-4 * k, 'alpha': 1.0}


def _same(a, b):
    """Bit-for-bit equality (NaN included)."""
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def test_memory_stays_bounded_and_rows_come_back(tmp_path):
    """However many rows, at most chunk_rows are in memory; the rest come back from the file."""
    n = 20000
    small = Recorder(DT, record_every=1, chunk_rows=64, spill_dir=str(tmp_path))
    whole = Recorder(DT, record_every=1, chunk_rows=n + 1)    # never spills: the reference
    buf = small._buf
    for k in range(n):
        t = k * DT
        args = (t, _q(t), _qd(t), 10.0 + math.sin(k), 10.0, 0.1 * k, np.full(5, k * 0.25),
                ONES, 0.0, -1.0 * k, _truthful(k) if k % 5 else None)
        small.record(*args)
        whole.record(*args)
        assert small.buffered_rows <= small.buffer_capacity == 64
    assert small._buf is buf and buf.shape == (64, len(COLUMNS))    # the buffer never grew
    assert whole.spilled_rows == 0 and whole._file is None
    assert small.rows == len(small) == n
    assert small.spilled_rows == 64 * (n // 64) and small.buffered_rows == n % 64
    assert small.spilled_rows + small.buffered_rows == small.rows
    assert os.listdir(tmp_path) == []          # the file has no name: nothing is left behind
    ref = whole.as_matrix()
    assert _same(small.as_matrix(), ref)
    assert _same(np.concatenate(list(small.iter_blocks(block_rows=1000))), ref)
    assert all(len(b) <= 1000 for b in small.iter_blocks(block_rows=1000))
    a, b = small.as_arrays(), whole.as_arrays()
    assert list(a) == list(COLUMNS)
    for j, name in enumerate(COLUMNS):
        assert _same(a[name], b[name]) and _same(small.column(name), ref[:, j]), name
        assert a[name].flags.c_contiguous
    series = small.series()
    assert list(series) == list(COLUMNS) and 'tau_3' in series and 'nope' not in series
    assert _same(series['eta'], -1.0 * np.arange(n))
    np.testing.assert_array_equal(a['t'], np.arange(n) * DT)
    small.save_csv(str(tmp_path / 'small.csv'))
    whole.save_csv(str(tmp_path / 'whole.csv'))
    with open(tmp_path / 'small.csv', 'rb') as f1, open(tmp_path / 'whole.csv', 'rb') as f2:
        assert f1.read() == f2.read()
    assert small.summary() == whole.summary()


def test_csv_bytes_are_those_of_one_savetxt(tmp_path):
    """Writing block by block gives exactly the bytes of np.savetxt of the whole matrix."""
    for n, chunk in ((0, 4), (1, 4), (4, 4), (1001, 4), (1001, 1024)):
        rec = Recorder(DT, record_every=1, chunk_rows=chunk)
        _feed(rec, n, truth=lambda k: _truthful(k) if k % 2 else None)
        rec.save_csv(str(tmp_path / 'streamed.csv'))
        np.savetxt(str(tmp_path / 'whole.csv'), rec.as_matrix(), fmt='%.17g', delimiter=',',
                   header=','.join(COLUMNS), comments='')
        assert (tmp_path / 'streamed.csv').read_bytes() == (tmp_path / 'whole.csv').read_bytes()


def test_short_runs_never_touch_the_disk():
    rec = Recorder(DT, chunk_rows=1024)
    _feed(rec, 10 * 1023)
    assert rec.rows == 1023 and rec._file is None and rec.spilled_rows == 0
    _feed(rec, 10)
    assert rec.spilled_rows == 1024 and rec.buffered_rows == 0 and rec._file is not None


def test_close_removes_the_file_and_keeps_the_summary():
    rec = Recorder(DT, record_every=1, chunk_rows=8)
    _feed(rec, 100)
    fd = rec._file.fileno()
    os.fstat(fd)                                # open
    summary = rec.summary()
    rec.close()
    assert rec.closed and rec._file is None and rec._buf is None
    with pytest.raises(OSError):
        os.fstat(fd)                            # the descriptor (and with it the file) is gone
    assert rec.summary() == summary and rec.rows == 100
    for read in (rec.as_matrix, rec.as_arrays, lambda: rec.column('t'),
                 lambda: rec.series()['t'], lambda: rec.save_csv(os.devnull)):
        with pytest.raises(ValueError):
            read()
    with pytest.raises(ValueError):
        rec.record(1.0, _q(1.0), _qd(1.0), 10.0, 10.0, 0.1, np.zeros(5), ONES, 0.0, 0.0)
    rec.close()                                 # twice is harmless


def test_with_block_and_garbage_collection_remove_the_file():
    with Recorder(DT, record_every=1, chunk_rows=8) as rec:
        _feed(rec, 20)
        fd = rec._file.fileno()
    assert rec.closed
    with pytest.raises(OSError):
        os.fstat(fd)

    def spilled():
        r = Recorder(DT, record_every=1, chunk_rows=8)
        _feed(r, 20)
        return r._file.fileno()
    fd = spilled()
    gc.collect()
    with pytest.raises(OSError):
        os.fstat(fd)


def test_chunk_rows_must_be_positive():
    with pytest.raises(ValueError):
        Recorder(DT, chunk_rows=0)
