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


"""mobman-bench --recording's report, on synthetic rounds (nothing is run or timed here)."""

from mobman_experiment import bench_recording
from mobman_experiment.bench_recording import KINDS
from mobman_experiment.bench_recording import report


def _result(rates, loops):
    """Return recording_cost's result of one round per rate list entry: kind -> value."""
    runs = {k: [{'rate_hz': r[k], 'cpu_s': 1.0, 'load': 0.5, 'bag_lost': 0,
                 'loop_cpu_us': l[k]} for r, l in zip(rates, loops)] for k in KINDS}
    summary = {'rounds': len(rates), 'duration_s': 10.0, 'load_median': 0.5}
    for kind in KINDS:
        summary[kind] = {'rate_hz_median': runs[kind][0]['rate_hz'], 'cpu_s_median': 1.0,
                         'bag_lost': 0, 'loop_cpu_us_median': runs[kind][0]['loop_cpu_us']}
        if kind != 'without':
            ratios = [r[kind] / r['without'] for r in rates]
            cpu = [lp[kind] / lp['without'] for lp in loops]
            summary[kind].update(bench_recording._spread('ratio', ratios))
            summary[kind].update(bench_recording._spread('cpu_ratio', cpu))
    return {'summary': summary, 'runs': runs}


def test_the_goal_is_judged_for_the_reliable_and_the_best_effort_bag():
    """--bag at 0.90 of the rate misses 0.95; best effort at 0.97 meets it; each line says so."""
    rates = [{'without': 1000.0, 'bag': 900.0, 'bag_observer': 880.0,
              'bag_best_effort': 970.0}]
    loops = [{'without': 800.0, 'bag': 880.0, 'bag_observer': 890.0,
              'bag_best_effort': 810.0}]
    text = report(_result(rates, loops))
    assert "goal: --bag keeps >= 0.95 of the rate (median of the rounds' ratios): NOT met" in text
    assert ('goal: --bag --bag-reliability best_effort keeps >= 0.95 of the rate '
            "(median of the rounds' ratios): met") in text
    assert 'CPU per step with --bag: 1.100 of it without (goal <= 1.053: NOT met' in text
    assert 'CPU per step with --bag --bag-reliability best_effort: 1.012' in text
    assert text.count('\n  --bag --bag-reliability best_effort ') == 1
