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
What recording a bag costs the lockstep loop (``mobman-bench --recording N``).

Runs ``mobman-demo`` (the paper scenario over ROS 2, the simulator and the
controller in their own processes) without a bag, with ``--bag`` as it is
(recorded in the simulator's process), with ``--bag --bag-reliability
best_effort`` (the same, best effort) and with ``--bag --bag-in observer``
(recorded in mobman-demo's own process, a recorder apart from the loop at
a lower CPU priority), in N rounds whose order rotates,
and reads each run's own pace
(``lockstep_rate_hz`` in its metrics.json: steps of the controller's
``~/state`` per wall second), the CPU its processes took, and the CPU per
step of the loop's own two processes (``loop_cpu_us_per_step``: what the
bag's subscriptions add to their work, which the machine's load does not
blur as it blurs the rate). The figure of
merit is the median over the rounds of the with/without ratio of one round,
so that a change of the machine's load between rounds cancels out as far as
it can; the bag's count of lost messages (BagRecorder.lost) is summed too.
Nothing here is asserted: it prints what it measured.
"""

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile

KINDS = ('without', 'bag', 'bag_best_effort', 'bag_observer')
FLAGS = {'without': [], 'bag': ['--bag'],
         'bag_best_effort': ['--bag', '--bag-reliability', 'best_effort'],
         'bag_observer': ['--bag', '--bag-in', 'observer']}


def _children_cpu():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def one_run(kind, scenario, controller, duration, domain_id, folder):
    """Run mobman-demo once; return {'rate_hz', 'cpu_s', 'load'} (or raise RuntimeError)."""
    out = os.path.join(folder, kind)
    cmd = [sys.executable, '-m', 'mobman_experiment.demo', '--scenario', scenario,
           '--controller', controller, '--duration', f'{duration:g}', '--out', out,
           '--no-figures', '--no-progress', '--domain-id', str(domain_id)]
    cmd += FLAGS[kind]
    load = os.getloadavg()[0]
    before = _children_cpu()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60 + 20 * duration)
    cpu = _children_cpu() - before
    if done.returncode != 0:
        raise RuntimeError(f'mobman-demo ({kind}) exited with {done.returncode}: '
                           f'{done.stderr.strip()[-400:]}')
    with open(os.path.join(out, 'metrics.json'), encoding='utf-8') as f:
        m = json.load(f)
    lost = sum((m.get('bag') or {}).get('lost', {}).values())
    per_step = m.get('loop_cpu_us_per_step')
    loop = sum(per_step.values()) if per_step else None
    return {'rate_hz': float(m['lockstep_rate_hz']), 'cpu_s': cpu, 'load': load,
            'bag_lost': lost, 'loop_cpu_us': loop}


def recording_cost(rounds, scenario, controller, duration=10.0, domain_id=77, log=None):
    """
    Return the rounds' runs and their summary.

    Round i runs the kinds in KINDS order rotated by i, reversed when i is odd.
    """
    runs = {k: [] for k in KINDS}
    ratios = {k: [] for k in KINDS[1:]}
    cpu_ratios = {k: [] for k in KINDS[1:]}
    with tempfile.TemporaryDirectory(prefix='mobman_bench_rec_') as folder:
        for i in range(rounds):
            k = i % len(KINDS)
            order = KINDS[k:] + KINDS[:k]
            order = order if i % 2 == 0 else tuple(reversed(order))
            got = {}
            for kind in order:
                got[kind] = one_run(kind, scenario, controller, duration, domain_id, folder)
                runs[kind].append(got[kind])
            for kind in KINDS[1:]:
                ratios[kind].append(got[kind]['rate_hz'] / got['without']['rate_hz'])
                if got[kind]['loop_cpu_us'] and got['without']['loop_cpu_us']:
                    cpu_ratios[kind].append(got[kind]['loop_cpu_us']
                                            / got['without']['loop_cpu_us'])
            if log is not None:
                log(f'round {i + 1}/{rounds} (load {got["without"]["load"]:.2f}): '
                    + ', '.join(f'{kind} {got[kind]["rate_hz"]:.0f} Hz' for kind in KINDS))
    summary = {'rounds': rounds, 'duration_s': duration,
               'load_median': statistics.median(r['load'] for k in KINDS for r in runs[k])}
    for kind in KINDS:
        summary[kind] = {
            'rate_hz_median': statistics.median(r['rate_hz'] for r in runs[kind]),
            'cpu_s_median': statistics.median(r['cpu_s'] for r in runs[kind]),
            'bag_lost': sum(r['bag_lost'] for r in runs[kind])}
        loops = [r['loop_cpu_us'] for r in runs[kind] if r['loop_cpu_us']]
        summary[kind]['loop_cpu_us_median'] = statistics.median(loops) if loops else None
        if kind in ratios:
            summary[kind].update(_spread('ratio', ratios[kind]))
            summary[kind].update(_spread('cpu_ratio', cpu_ratios[kind]))
    return {'summary': summary, 'ratios': ratios, 'cpu_ratios': cpu_ratios, 'runs': runs}


def _spread(name, values):
    """Return {name_median, name_min, name_max} of values (each None when there are none)."""
    if not values:
        return dict.fromkeys((f'{name}_median', f'{name}_min', f'{name}_max'))
    return {f'{name}_median': statistics.median(values), f'{name}_min': min(values),
            f'{name}_max': max(values)}


def _ratio_columns(summary, name, kind):
    """Return the (median, range) columns of one run's name ratio: 1 for the run without."""
    if summary.get(f'{name}_median'):
        return (f'{summary[name + "_median"]:6.3f}',
                f'{summary[name + "_min"]:.3f}-{summary[name + "_max"]:.3f}')
    return (f'{1:6d}', '') if kind == 'without' else (f'{"n/a":>6}', '')


def report(result, goal=0.95):
    """Return the printed table of recording_cost's result."""
    s = result['summary']
    lines = [f'recording cost: {s["rounds"]} rounds of {s["duration_s"]:g} s, '
             f'load average {s["load_median"]:.2f} (median)',
             f'  {"run":<36} {"rate (Hz)":>9} {"ratio":>6} {"range":>13} {"CPU (s)":>8} '
             f'{"lost":>5} {"loop us/step":>12} {"ratio":>6} {"range":>13}']
    names = {'without': 'without a bag', 'bag': '--bag (in the simulator)',
             'bag_best_effort': '--bag --bag-reliability best_effort',
             'bag_observer': '--bag --bag-in observer (niced)'}
    for kind in KINDS:
        k = s[kind]
        ratio, span = _ratio_columns(k, 'ratio', kind)
        loop = k['loop_cpu_us_median']
        loop = f'{loop:12.1f}' if loop else f'{"n/a":>12}'
        cpu_ratio, cpu_span = _ratio_columns(k, 'cpu_ratio', kind)
        lines.append(f'  {names[kind]:<36} {k["rate_hz_median"]:9.0f} {ratio} {span:>13} '
                     f'{k["cpu_s_median"]:8.2f} {k["bag_lost"]:5d} {loop} {cpu_ratio} '
                     f'{cpu_span:>13}')
    for kind in ('bag', 'bag_best_effort'):
        flag = ' '.join(FLAGS[kind])
        met = s[kind]['ratio_median'] >= goal
        lines.append(f"  goal: {flag} keeps >= {goal:g} of the rate (median of the rounds' "
                     f'ratios): {"met" if met else "NOT met"}')
        cpu = s[kind].get('cpu_ratio_median')
        if cpu:
            lines.append(f"  the loop's own CPU per step with {flag}: {cpu:.3f} of it "
                         f'without (goal <= {1 / goal:.3f}: '
                         f'{"met" if cpu <= 1 / goal else "NOT met"}; the simulator and the '
                         'controller, from the first step seen to the last)')
    return '\n'.join(lines)
