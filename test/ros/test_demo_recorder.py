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

"""mobman-demo's StreamingRecorder: rows go on in order, with their truth, none held long."""

from types import SimpleNamespace

from mobman_experiment.demo import StreamingRecorder, TopicRecorder
from mobman_ros.observer import rows_of
import pytest


def _msg(rows):
    """Return a Float64MultiArray stand-in: a batch [steps, fields] of rows (row[0] = t)."""
    n = len(rows[0])
    dims = [SimpleNamespace(size=len(rows)), SimpleNamespace(size=n)]
    return SimpleNamespace(data=[v for r in rows for v in r],
                           layout=SimpleNamespace(dim=dims))


def _rows(ks, tag):
    return [[k * 1e-3, tag, float(k)] for k in ks]


def test_rows_go_on_in_order_with_their_truth_and_memory_stays_bounded():
    """Batches of 50; truth sometimes first, sometimes after: every row once, paired, in order."""
    out = []
    rec = StreamingRecorder(lambda ns, s, gt: out.append((ns, s[2], gt)))
    for b in range(200):                       # 10 000 steps in batches of 50
        ks = range(50 * b, 50 * b + 50)
        if b % 2:
            rec.on_truth(rows_of(_msg(_rows(ks, 1.0))))
            rec.on_state(rows_of(_msg(_rows(ks, 0.0))))
        else:
            rec.on_state(rows_of(_msg(_rows(ks, 0.0))))
            rec.on_truth(rows_of(_msg(_rows(ks, 1.0))))
        assert len(rec.state) <= 50 and len(rec.truth) <= 50
    rec.finish()
    assert [k for k, _, _ in out] == [round(k * 1e-3 * 1e9) for k in range(10000)]
    assert all(gt is not None and gt[2] == s for _, s, gt in out)
    assert rec.steps_recorded() == 10000 and not rec.state and not rec.truth


def test_a_lost_state_leaves_no_truth_behind_and_a_missing_truth_goes_on_as_none():
    """Steps 3 and 7 have no state (lost), step 5 no truth: 5 goes on with None."""
    out = []
    rec = StreamingRecorder(lambda ns, s, gt: out.append((round(s[2]), gt)))
    states = [k for k in range(10) if k not in (3, 7)]
    truths = [k for k in range(10) if k != 5]
    rec.on_state(rows_of(_msg(_rows(states[:4], 0.0))))
    rec.on_truth(rows_of(_msg(_rows(truths[:6], 1.0))))
    rec.on_state(rows_of(_msg(_rows(states[4:], 0.0))))
    rec.on_truth(rows_of(_msg(_rows(truths[6:], 1.0))))
    rec.finish()
    assert [k for k, _ in out] == states
    assert [k for k, gt in out if gt is None] == [5]
    assert not rec.truth


def test_the_default_recorder_keeps_rows_and_the_streaming_one_does_not():
    """TopicRecorder.ordered() gives the rows back; StreamingRecorder refuses to."""
    keep = TopicRecorder()
    keep.on_state(rows_of(_msg(_rows(range(3), 0.0))))
    keep.on_truth(rows_of(_msg(_rows(range(3), 1.0))))
    assert [k for k, _, _ in keep.ordered()] == [0, 1_000_000, 2_000_000]
    assert not keep.waiting_for_truth(3_000_000)
    with pytest.raises(TypeError):
        StreamingRecorder(lambda *a: None).ordered()
