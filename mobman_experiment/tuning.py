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
The sensitivity of the default law to its gains, over an envelope (docs/tuning.md).

``python -m mobman_experiment.tuning [--study FILE] [--out DIR] [--jobs J]``
reads a study (default ``config/sweeps/tuning.yaml``): an envelope file, a
number of samples and a seed, and groups of variants, each a list of
``--set`` values. Every variant runs the same seeded Latin-hypercube cases of
the envelope (mobman_experiment.envelope.run_envelope, no corners), the
default once for all groups. It writes ``DIR/tuning.json`` (every variant's
counts and medians), ``DIR/tuning.md`` (one table), one figure per group,
``DIR/tuning_<group>.png`` (the pass rate, the cases that diverged or
tipped, the median position and force errors of the feasible cases and
their mean time out of contact, variant by variant), and each variant's envelope outputs in
``DIR/runs/<group>/<variant>/``. A benchmark-sized command (a few hundred
closed-loop runs), not a test.
"""

import argparse
import json
import os
import re
import statistics
import sys

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mobman_sim.share import package_file
import yaml

from .envelope import run_envelope
from .inputs import InputError
from .inputs import usage_error

#: What a variant reports over its feasible cases: (statistic, label, key in a result's
#: metrics, unit).
MEDIANS = (('median', 'position RMS', 'rms_position_error_m', 'm'),
           ('median', 'true force RMS', 'rms_force_error_true_n', 'N'),
           ('mean', 'time out of contact', 'contact_lost_true_s', 's'))


class StudyError(InputError):
    """A study file that cannot be run; the message names the key."""


def load_study(path):
    """Return the checked study: envelope path, samples, seed, groups {name: [variant]}."""
    try:
        with open(path, encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise StudyError(f'{path}: {exc}') from None
    if not isinstance(doc, dict) or not isinstance(doc.get('groups'), dict):
        raise StudyError(f'{path}: expected a mapping with a mapping "groups"')
    envelope = doc.get('envelope', 'standard.yaml')
    if not os.path.isabs(envelope):
        envelope = package_file('config', 'envelopes', envelope)
    for key in ('samples', 'seed'):
        if not isinstance(doc.get(key), int) or isinstance(doc.get(key), bool) or \
                doc[key] < (1 if key == 'samples' else 0):
            raise StudyError(f'{path}: {key}: expected a whole number, got {doc.get(key)!r}')
    groups = {}
    for name, variants in doc['groups'].items():
        if not isinstance(variants, list) or not variants:
            raise StudyError(f'{path}: groups.{name}: expected a list of variants')
        checked = []
        for i, v in enumerate(variants):
            if not isinstance(v, dict) or not isinstance(v.get('name'), str) or \
                    not isinstance(v.get('set', []), list):
                raise StudyError(f'{path}: groups.{name}[{i}]: expected {{name, set: [...]}}')
            checked.append({'name': v['name'], 'set': [str(s) for s in v.get('set', [])]})
        groups[str(name)] = checked
    return {'envelope': envelope, 'samples': doc['samples'], 'seed': doc['seed'],
            'duration': doc.get('duration'), 'groups': groups}


def slug(name):
    """Return a file-name form of a name."""
    return re.sub(r'[^a-z0-9]+', '_', name.lower()).strip('_')


def variant_summary(doc):
    """Return the counts and the medians over the feasible cases of one envelope.json."""
    feasible = [r for r in doc['results'] if r['class'] != 'infeasible']
    out = {k: doc[k] for k in ('cases', 'passed', 'failed', 'diverged', 'tipped',
                               'infeasible', 'pass_rate')}
    for stat, _, key, _ in MEDIANS:
        values = [r['metrics'][key] for r in feasible if r['metrics'].get(key) is not None]
        of = statistics.median if stat == 'median' else statistics.fmean
        out[key] = of(values) if values else None
    return out


def run_study(study, out, jobs=2, progress=True):
    """Run every variant of the study; write tuning.json, tuning.md and the figures."""
    os.makedirs(out, exist_ok=True)
    done = {}

    def run(group, variant):
        key = tuple(variant['set'])
        if key not in done:
            folder = os.path.join(out, 'runs', slug(group), slug(variant['name']) or 'default')
            if progress:
                print(f'tuning: {variant["name"]} ({study["samples"]} cases)', file=sys.stderr)
            run_envelope(study['envelope'], folder, study['samples'], seed=study['seed'],
                         jobs=jobs, corners=False, worst=0, duration=study['duration'],
                         figures=False, progress=False, sets=variant['set'])
            with open(os.path.join(folder, 'envelope.json'), encoding='utf-8') as f:
                done[key] = variant_summary(json.load(f))
        return done[key]

    table = {g: [dict(v, **run(g, v)) for v in variants]
             for g, variants in study['groups'].items()}
    doc = {'envelope': study['envelope'], 'samples': study['samples'], 'seed': study['seed'],
           'groups': table}
    with open(os.path.join(out, 'tuning.json'), 'w', encoding='utf-8') as f:
        json.dump(doc, f, indent=1)
    with open(os.path.join(out, 'tuning.md'), 'w', encoding='utf-8') as f:
        f.write(markdown(table) + '\n')
    for group, rows in table.items():
        figure(group, rows, os.path.join(out, f'tuning_{slug(group)}.png'))
    return doc


def _cell(v):
    return '-' if v is None else f'{v:.3g}'


def markdown(table):
    """Return one table of every group's variants."""
    lines = ['| group | variant | pass rate | passed | failed | diverged | tipped | '
             + ' | '.join(f'{stat} {label} ({unit})' for stat, label, _, unit in MEDIANS)
             + ' |',
             '|---|---|---|---|---|---|---|' + '---|' * len(MEDIANS)]
    for group, rows in table.items():
        for r in rows:
            rate = '-' if r['pass_rate'] is None else f'{100 * r["pass_rate"]:.0f} %'
            lines.append(f'| {group} | {r["name"]} | {rate} | {r["passed"]} | {r["failed"]} | '
                         f'{r["diverged"]} | {r["tipped"]} | '
                         + ' | '.join(_cell(r[k]) for _, _, k, _ in MEDIANS) + ' |')
    return '\n'.join(lines)


def figure(group, rows, path):
    """Draw one group: pass rate and divergences, then each median, per variant."""
    names = [r['name'] for r in rows]
    fig = Figure(figsize=(3.0 * (1 + len(MEDIANS)), 3.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1 + len(MEDIANS), 1)
    ax.bar(names, [100 * (r['pass_rate'] or 0.0) for r in rows], color='tab:green')
    ax.bar(names, [100 * (r['diverged'] + r['tipped']) / max(r['cases'] - r['infeasible'], 1)
                   for r in rows], color='black', width=0.4, label='diverged or tipped')
    ax.set_ylim(0, 100)
    ax.set_ylabel('% of feasible cases')
    ax.set_title('passed (green)', fontsize=9)
    ax.legend(fontsize=7)
    for i, (stat, label, key, unit) in enumerate(MEDIANS, start=2):
        ax = fig.add_subplot(1, 1 + len(MEDIANS), i)
        ax.bar(names, [r[key] or 0.0 for r in rows], color='tab:blue')
        if stat == 'median':
            ax.set_yscale('log')
        ax.set_title(f'{stat} {label} ({unit})', fontsize=9)
    for ax in fig.axes:
        ax.tick_params(axis='x', labelrotation=30, labelsize=7)
        for t in ax.get_xticklabels():
            t.set_horizontalalignment('right')
    fig.suptitle(f'{group}: {rows[0]["cases"]} envelope cases per variant', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    return path


def main(argv=None):
    """Run a tuning study; exit 2 on a bad input, naming it."""
    p = argparse.ArgumentParser(prog='mobman-tuning', description=__doc__.split('\n\n')[0])
    p.add_argument('--study', default=package_file('config', 'sweeps', 'tuning.yaml'))
    p.add_argument('--out', default='out/tuning')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--no-progress', action='store_true')
    args = p.parse_args(argv)
    try:
        doc = run_study(load_study(args.study), args.out, jobs=max(1, args.jobs),
                        progress=not args.no_progress)
    except (InputError, OSError) as exc:
        return usage_error('mobman-tuning', exc)
    print(markdown(doc['groups']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
