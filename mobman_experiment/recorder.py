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
The one recorder that both the in-process runner and the ROS demo feed.

``Recorder.record`` is called on every control step. It keeps exact running
accumulators over every call (largest effort magnitudes, time out of contact,
divergence) and stores every ``record_every``-th call as one row of a
decimated time series. Memory does not grow with the run: rows collect in
one fixed buffer of ``chunk_rows`` float64 rows, and each full buffer is
appended to an anonymous temporary file (created on the first spill, gone
when the recorder is closed or collected, or the process ends); whatever
needs the whole series reads it back from that file, block by block.
docs/outputs.md defines every column and accumulator.
"""

from collections.abc import Mapping
import math
import os
import tempfile
import warnings

import numpy as np

#: Names of the time-series columns, in storage (and CSV) order.
COLUMNS = (
    't',
    'x', 'y', 'theta', 'theta1', 'theta2', 'theta3',
    'x_d', 'y_d', 'theta_d', 'theta1_d', 'theta2_d',
    'e_x', 'e_y', 'e_theta', 'e_theta1', 'e_theta2',
    'force', 'force_d', 'e_force', 'force_true',
    'in_contact', 'in_contact_true',
    'alpha_hat', 'alpha_true',
    'tau_l', 'tau_r', 'tau_1', 'tau_2', 'tau_3',
    'c_hat_1', 'c_hat_2', 'c_hat_3', 'c_hat_4', 'c_hat_5',
    'omega_hat', 'eta', 'tilt',
)

#: Divergence thresholds: planar position error (m) and base tilt (rad).
DIVERGENCE_POSITION_M = 5.0
DIVERGENCE_TILT_RAD = 0.6

#: Column name -> index in a row.
COLUMN_INDEX = {name: j for j, name in enumerate(COLUMNS)}

_TWO_PI = 2.0 * math.pi
_NAN = float('nan')
_NDARRAY = np.ndarray


def wrap_angle(a):
    """Wrap an angle (float or array, rad) to the interval (-pi, pi]."""
    return math.pi - (math.pi - a) % _TWO_PI


class Recorder:
    """
    Decimated time series plus exact per-call accumulators of one run.

    ``dt`` is the control period (s): every call stands for ``dt`` seconds in
    the contact-loss times. Rows are the calls with index 0, ``record_every``,
    ``2 record_every``, ... (counting from 0).

    At most ``chunk_rows`` rows are held in memory; every full buffer is
    appended to an anonymous temporary file in ``spill_dir`` (default: the
    system temporary directory), created on the first spill. ``close()`` (or
    a ``with`` block, or garbage collection) removes it; the accumulators
    (``summary()``) stay available after it, the rows do not.
    """

    def __init__(self, dt, record_every=10, settle_window=5.0, contact_threshold=1.0,
                 first_second=1.0, chunk_rows=1024, spill_dir=None):
        """Set the period, decimation and the thresholds of the accumulators."""
        if not dt > 0.0:
            raise ValueError('dt must be positive')
        if int(record_every) < 1:
            raise ValueError('record_every must be >= 1')
        if int(chunk_rows) < 1:
            raise ValueError('chunk_rows must be >= 1')
        self.dt = float(dt)
        self.record_every = int(record_every)
        self.settle_window = float(settle_window)
        self.contact_threshold = float(contact_threshold)
        self.first_second = float(first_second)
        self.columns = COLUMNS
        self._ncols = len(COLUMNS)
        self._chunk_rows = int(chunk_rows)
        self._row_bytes = self._ncols * 8
        # The one in-memory buffer (pages are touched only as rows are written).
        self._buf = np.empty((self._chunk_rows, self._ncols))
        self._row = 0                   # rows in the buffer; full -> appended to the file
        self._rows = 0
        self._spilled = 0               # rows in the file
        self._file = None
        self._spill_dir = spill_dir
        self._closed = False
        self._tilt_now = _NAN
        # Calls from this time on count towards the contact-loss times (half-step
        # tolerance so that t = k dt with rounding error still counts).
        self._t_contact = self.first_second - 0.5 * self.dt
        self._reset_accumulators()

    def _reset_accumulators(self):
        self._calls = 0
        self._countdown = 0
        self._t_first = None
        self._t_last = None
        self._max_tau = [0.0] * 5
        self._max_pos_err2 = 0.0
        self._max_tilt = None
        self._lost_calls = 0
        self._gap_calls = 0
        self._longest_gap_calls = 0
        self._first_contact_t = None
        self._truth_calls = 0
        self._lost_true_calls = 0
        self._gap_true_calls = 0
        self._longest_gap_true_calls = 0
        self._diverged = False
        self._diverged_t = None
        self._diverged_reason = None
        self._last_alpha_hat = _NAN
        self._last_alpha_true = None

    # ------------------------------------------------------------------ hot path

    def record(self, t, q, q_d, force, force_d, alpha_hat, tau, c_hat, omega_hat, eta,
               truth=None):
        """
        Account for one control step; store it as a row on every record_every-th call.

        q: [x, y, theta, theta1, theta2, theta3]; q_d: [x_d, y_d, theta_d,
        theta1_d, theta2_d]; force: measured lambda_h (N); force_d: lambda_d
        (N); tau: the five applied efforts; c_hat: the five robust gains;
        truth: optional dict with 'force' (N), 'in_contact' (bool), 'tilt'
        (rad) and 'alpha' (any key may be missing).
        """
        vq = q.tolist() if type(q) is _NDARRAY else [float(e) for e in q]
        vd = q_d.tolist() if type(q_d) is _NDARRAY else [float(e) for e in q_d]
        vt = tau.tolist() if type(tau) is _NDARRAY else [float(e) for e in tau]
        vc = c_hat.tolist() if type(c_hat) is _NDARRAY else [float(e) for e in c_hat]
        if self._t_first is None:
            self._check_sizes(vq, vd, vt, vc)
            self._t_first = t
        self._t_last = t
        self._calls += 1
        self._last_alpha_hat = alpha_hat

        # Largest effort magnitudes (NaN never compares greater: it is caught below).
        m = self._max_tau
        a0, a1, a2, a3, a4 = abs(vt[0]), abs(vt[1]), abs(vt[2]), abs(vt[3]), abs(vt[4])
        if a0 > m[0]:
            m[0] = a0
        if a1 > m[1]:
            m[1] = a1
        if a2 > m[2]:
            m[2] = a2
        if a3 > m[3]:
            m[3] = a3
        if a4 > m[4]:
            m[4] = a4

        ex = vq[0] - vd[0]
        ey = vq[1] - vd[1]
        e2 = ex * ex + ey * ey
        if e2 > self._max_pos_err2:
            self._max_pos_err2 = e2

        # Measured contact.
        in_contact = force >= self.contact_threshold
        if in_contact and self._first_contact_t is None:
            self._first_contact_t = t
        counting = t >= self._t_contact
        if counting:
            if in_contact:
                self._gap_calls = 0
            else:
                self._lost_calls += 1
                self._gap_calls += 1
                if self._gap_calls > self._longest_gap_calls:
                    self._longest_gap_calls = self._gap_calls

        # A sum is finite iff every term is (or it overflowed: divergence too).
        total = (sum(vq) + sum(vd) + a0 + a1 + a2 + a3 + a4 + sum(vc) + t + force
                 + force_d + alpha_hat + omega_hat + eta)
        tilt = _NAN
        if truth is not None:
            total += self._truth(truth, counting)
            tilt = self._tilt_now

        if not self._diverged:
            if not math.isfinite(total):
                self._diverge(t, 'non-finite value')
            elif e2 > DIVERGENCE_POSITION_M * DIVERGENCE_POSITION_M:
                self._diverge(t, 'position error > %g m' % DIVERGENCE_POSITION_M)
            elif abs(tilt) > DIVERGENCE_TILT_RAD:
                self._diverge(t, 'tilt > %g rad' % DIVERGENCE_TILT_RAD)

        if self._countdown:
            self._countdown -= 1
            return
        self._countdown = self.record_every - 1
        self._store(t, vq, vd, vt, vc, force, force_d, alpha_hat, omega_hat, eta,
                    in_contact, truth)

    def _truth(self, truth, counting):
        """Account for the ground truth of one call; return the sum of its values."""
        self._truth_calls += 1
        total = 0.0
        ic = truth.get('in_contact')
        if ic is not None and counting:
            if ic:
                self._gap_true_calls = 0
            else:
                self._lost_true_calls += 1
                self._gap_true_calls += 1
                if self._gap_true_calls > self._longest_gap_true_calls:
                    self._longest_gap_true_calls = self._gap_true_calls
        ft = truth.get('force')
        if ft is not None:
            total += ft
        tl = truth.get('tilt')
        if tl is not None:
            total += tl
            tl = abs(tl)
            if self._max_tilt is None or tl > self._max_tilt:
                self._max_tilt = tl
            self._tilt_now = tl
        else:
            self._tilt_now = _NAN
        al = truth.get('alpha')
        if al is not None:
            total += al
            self._last_alpha_true = al
        return total

    @staticmethod
    def _check_sizes(vq, vd, vt, vc):
        for name, v, n in (('q', vq, 6), ('q_d', vd, 5), ('tau', vt, 5), ('c_hat', vc, 5)):
            if len(v) != n:
                raise ValueError('%s has %d entries, expected %d' % (name, len(v), n))

    def _diverge(self, t, reason):
        self._diverged = True
        self._diverged_t = t
        self._diverged_reason = reason

    def _store(self, t, vq, vd, vt, vc, force, force_d, alpha_hat, omega_hat, eta,
               in_contact, truth):
        if self._closed:
            raise ValueError('record() on a closed Recorder')
        force_true = alpha_true = tilt = in_true = _NAN
        if truth is not None:
            g = truth.get
            force_true = _NAN if g('force') is None else g('force')
            alpha_true = _NAN if g('alpha') is None else g('alpha')
            tilt = _NAN if g('tilt') is None else g('tilt')
            in_true = _NAN if g('in_contact') is None else (1.0 if g('in_contact') else 0.0)
        row = [t]
        row += vq
        row += vd
        row += (vq[0] - vd[0], vq[1] - vd[1], wrap_angle(vq[2] - vd[2]), vq[3] - vd[3],
                vq[4] - vd[4], force, force_d, force - force_d, force_true,
                1.0 if in_contact else 0.0, in_true, alpha_hat, alpha_true)
        row += vt
        row += vc
        row += (omega_hat, eta, tilt)
        self._buf[self._row] = row
        self._row += 1
        self._rows += 1
        if self._row == self._chunk_rows:
            self._spill()

    def _spill(self):
        """Append the buffered rows to the file (created on the first spill); empty the buffer."""
        if self._file is None:
            self._file = tempfile.TemporaryFile(dir=self._spill_dir, prefix='mobman-rows-',
                                                suffix='.f64', buffering=0)
        fd = self._file.fileno()
        view = memoryview(self._buf).cast('B')[:self._row * self._row_bytes]
        offset = self._spilled * self._row_bytes
        while view:
            n = os.pwrite(fd, view, offset)
            view = view[n:]
            offset += n
        self._spilled += self._row
        self._row = 0

    def _read(self, out, start):
        """Fill out (k, columns) with the k spilled rows from row start on."""
        view = memoryview(out).cast('B')
        offset = start * self._row_bytes
        while view:
            n = os.preadv(self._file.fileno(), [view], offset)
            if n <= 0:
                raise OSError('the recorder file is shorter than its rows')
            view = view[n:]
            offset += n

    # ------------------------------------------------------------------ results

    @property
    def rows(self):
        """Return the number of stored rows."""
        return self._rows

    @property
    def diverged(self):
        """Whether any call so far met a divergence condition."""
        return self._diverged

    @property
    def calls(self):
        """Return the number of record() calls."""
        return self._calls

    def __len__(self):
        """Return the number of stored rows."""
        return self._rows

    @property
    def buffered_rows(self):
        """Return the number of rows held in memory (at most ``buffer_capacity``)."""
        return self._row

    @property
    def buffer_capacity(self):
        """Return the size of the in-memory buffer in rows (``chunk_rows``)."""
        return self._chunk_rows

    @property
    def spilled_rows(self):
        """Return the number of rows appended to the temporary file so far."""
        return self._spilled

    @property
    def closed(self):
        """Whether close() was called: the rows are gone, the accumulators are not."""
        return self._closed

    def close(self):
        """Remove the temporary file and the buffer; summary() still works."""
        self._closed = True
        self._buf = None
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self):
        """Return the recorder; ``with`` closes it at the end."""
        return self

    def __exit__(self, *exc):
        """Close the recorder."""
        self.close()

    def _check_open(self):
        if self._closed:
            raise ValueError('the Recorder is closed: its rows are gone')

    def iter_blocks(self, block_rows=None):
        """
        Yield the stored rows in order as (k, columns) float64 arrays of new memory.

        Each block has at most ``block_rows`` rows (default ``chunk_rows``), so
        a pass over a run of any length needs one block of memory.
        """
        self._check_open()
        step = self._chunk_rows if block_rows is None else max(1, int(block_rows))
        spilled, buffered = self._spilled, self._row
        for start in range(0, spilled, step):
            block = np.empty((min(step, spilled - start), self._ncols))
            self._read(block, start)
            yield block
        for start in range(0, buffered, step):
            yield self._buf[start:min(start + step, buffered)].copy()

    def column(self, name):
        """Return one column as a 1-D float64 array (read block by block)."""
        j = COLUMN_INDEX[name]
        out = np.empty(self._rows)
        i = 0
        for block in self.iter_blocks():
            out[i:i + len(block)] = block[:, j]
            i += len(block)
        return out

    def series(self):
        """Return a lazy mapping column name -> array that reads a column when asked."""
        return Series(self)

    def as_matrix(self):
        """Return the stored rows as one (rows, columns) float64 array (a copy)."""
        self._check_open()
        out = np.empty((self._rows, self._ncols))
        if self._spilled:
            self._read(out[:self._spilled], 0)
        out[self._spilled:] = self._buf[:self._row]
        return out

    def as_arrays(self):
        """Return the time series as a dict column name -> 1-D float64 array."""
        cols = [np.empty(self._rows) for _ in COLUMNS]
        i = 0
        for block in self.iter_blocks():
            k = len(block)
            for j, col in enumerate(cols):
                col[i:i + k] = block[:, j]
            i += k
        return dict(zip(COLUMNS, cols))

    def save_csv(self, path, fmt='%.17g'):
        """
        Write the time series as CSV: one header line of column names, then rows.

        The default format round-trips every float64 exactly; NaN is written
        as ``nan``. The rows are written block by block (the bytes are those of
        one ``np.savetxt`` of the whole series).
        """
        self._check_open()
        with open(path, 'w', encoding='latin1') as f:
            f.write(','.join(COLUMNS) + '\n')
            for block in self.iter_blocks():
                np.savetxt(f, block, fmt=fmt, delimiter=',')

    def summary(self):
        """Return the exact accumulators over every call as a JSON-ready dict."""
        dt = self.dt
        truth = self._truth_calls > 0
        return {
            'dt': dt,
            'record_every': self.record_every,
            'calls': self._calls,
            'rows': self._rows,
            't_first': _opt_float(self._t_first),
            't_last': _opt_float(self._t_last),
            'contact_threshold': self.contact_threshold,
            'first_second': self.first_second,
            'settle_window': self.settle_window,
            'max_abs_torque': [float(a) for a in self._max_tau],
            'max_position_error_m': math.sqrt(self._max_pos_err2),
            'max_tilt_rad': _opt_float(self._max_tilt),
            'first_contact_t': _opt_float(self._first_contact_t),
            'contact_lost_s': self._lost_calls * dt,
            'longest_contact_gap_s': self._longest_gap_calls * dt,
            'truth_calls': self._truth_calls,
            'contact_lost_true_s': self._lost_true_calls * dt if truth else None,
            'longest_contact_gap_true_s': self._longest_gap_true_calls * dt if truth else None,
            'diverged': self._diverged,
            'diverged_t': _opt_float(self._diverged_t),
            'diverged_reason': self._diverged_reason,
            'final_alpha_hat': _opt_float(self._last_alpha_hat) if self._calls else None,
            'final_alpha_true': _opt_float(self._last_alpha_true),
        }


class Series(Mapping):
    """
    Read-only mapping column name -> 1-D array of a Recorder's rows.

    A column is read from the recorder (file and buffer) each time it is
    asked for, so only the columns in use are ever in memory.
    """

    def __init__(self, recorder):
        """Wrap the recorder."""
        self._rec = recorder

    def __getitem__(self, name):
        """Read the column."""
        return self._rec.column(name)

    def __contains__(self, name):
        """Whether name is a column (nothing is read)."""
        return name in COLUMN_INDEX

    def __iter__(self):
        """Iterate over the column names in storage order."""
        return iter(COLUMNS)

    def __len__(self):
        """Return the number of columns."""
        return len(COLUMNS)


def _opt_float(x):
    return None if x is None else float(x)


def read_csv(path):
    """Read a CSV written by ``Recorder.save_csv`` into a dict name -> array."""
    with open(path) as f:
        header = f.readline().strip()
    names = [h.strip() for h in header.split(',')]
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)    # header only: no rows
        data = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2, dtype=np.float64)
    if data.size == 0:
        data = np.empty((0, len(names)))
    if data.shape[1] != len(names):
        raise ValueError('%s: %d columns in the header, %d in the rows'
                         % (path, len(names), data.shape[1]))
    return {name: np.ascontiguousarray(data[:, j]) for j, name in enumerate(names)}
