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

"""Plots: three readable PNGs from full, NaN-laden, short and reloaded runs."""

import math
import os

import matplotlib.image as mpimg
from mobman_experiment import plots
from mobman_experiment.recorder import read_csv, Recorder
import numpy as np
import pytest

LIMITS = [10.0, 10.0, 20.0, 20.0, 30.0]
SIZES = {'fig2_tracking.png': (9, 9), 'fig3_torques.png': (9, 8),
         'fig4_force_alpha.png': (9, 7)}


def _run(n, truth=True, dt=1e-3, chunk_rows=1024):
    rec = Recorder(dt, chunk_rows=chunk_rows)
    for k in range(n):
        t = k * dt
        d = math.exp(-t)
        qd = [2.0 * math.cos(t), 2.0 * math.sin(t), t, 0.5 * math.pi, 0.5 * math.pi]
        q = [qd[0] + 0.1 * d, qd[1] - 0.05 * d, qd[2] + 0.2 * d, qd[3] + 0.01 * d, qd[4],
             0.1 + 0.01 * math.sin(t)]
        tau = [8.0 * d, -8.0 * d, 3.0 * math.cos(t), 5.0, 20.0 * d]
        f = 10.0 * (1.0 - math.exp(-5.0 * t))
        tr = {'force': f, 'in_contact': f > 1.0, 'tilt': 0.01, 'alpha': 1.0} if truth else None
        rec.record(t, q, qd, f, 10.0, 1.0 - 0.9 * math.exp(-t), tau, [1.0] * 5, 0.1 * t, 0.0,
                   tr)
    return rec


def _check(paths, out_dir):
    assert [os.path.basename(p) for p in paths] == list(plots.FIGURE_NAMES)
    for p in paths:
        assert os.path.dirname(p) == str(out_dir)
        assert os.path.getsize(p) > 10000, p
        img = mpimg.imread(p)
        w, h = SIZES[os.path.basename(p)]
        assert img.shape[:2] == (h * plots.DPI, w * plots.DPI), p
        assert float(np.std(img[..., :3])) > 0.01, p    # not a blank canvas


def test_full_run_figures(tmp_path):
    rec = _run(3000)
    paths = plots.make_figures(rec.as_arrays(), str(tmp_path), LIMITS, title_suffix='(test)')
    _check(paths, tmp_path)


def test_figures_without_truth_and_limits(tmp_path):
    rec = _run(500, truth=False)
    a = rec.as_arrays()
    assert np.isnan(a['force_true']).all() and np.isnan(a['alpha_true']).all()
    _check(plots.make_figures(a, str(tmp_path), None, alpha_true=1.0), tmp_path)


@pytest.mark.parametrize('n', [0, 1, 2])
def test_very_short_runs(tmp_path, n):
    rec = _run(n)
    assert rec.rows == min(n, 1)
    paths = plots.make_figures(rec, str(tmp_path / 'sub'), LIMITS)   # a Recorder; new dir
    for p in paths:
        assert os.path.getsize(p) > 10000 and mpimg.imread(p).ndim == 3


def test_nan_and_inf_in_columns(tmp_path):
    a = _run(2000).as_arrays()
    a['e_x'][50:80] = np.nan
    a['tau_2'][10] = np.inf
    a['alpha_hat'][:] = np.nan                     # a wholly missing signal
    del a['theta3']                                # and a missing column
    _check(plots.make_figures(a, str(tmp_path), LIMITS), tmp_path)


def test_figures_from_saved_csv(tmp_path):
    rec = _run(1500)
    rec.save_csv(str(tmp_path / 'series.csv'))
    a = read_csv(str(tmp_path / 'series.csv'))
    _check(plots.make_figures(a, str(tmp_path), LIMITS), tmp_path)


def test_a_spilled_recorder_draws_the_same_figures_column_by_column(tmp_path, monkeypatch):
    """A Recorder is read a column at a time from its file; the PNGs are those of its arrays."""
    rec, src = _run(3000, chunk_rows=64), _run(3000)     # the same rows: spilled, in memory
    assert rec.spilled_rows == 256 and rec.rows == src.rows == 300 and src.spilled_rows == 0
    ref = plots.make_figures(src.as_arrays(), str(tmp_path / 'a'), LIMITS, alpha_true=1.0)

    def refuse():
        raise AssertionError('the whole series was loaded')
    monkeypatch.setattr(rec, 'as_arrays', refuse)
    got = plots.make_figures(rec, str(tmp_path / 'b'), LIMITS, alpha_true=1.0)
    for p, q in zip(ref, got):
        with open(p, 'rb') as f1, open(q, 'rb') as f2:
            assert f1.read() == f2.read(), os.path.basename(p)
