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
The ablation of docs/theory.md: the paper's law, the default, each fix off.

python -m mobman_experiment.ablation --out DIR runs every case of
CASES on the paper scenario (in parallel processes), writes each case's
metrics.json under DIR/<case>/ and prints the table as Markdown.
"""

import argparse
from concurrent.futures import ProcessPoolExecutor
import json
import os

from mobman_control.params import load_config
from mobman_sim.scenario import load_scenario

from .cli import default_path, split_overrides
from .metrics import write_json
from .runner import run

# (name, controller file, overrides); every fix of the default on its own switch.
CASES = (
    ('paper', 'controller_paper.yaml', ()),
    ('paper + effort limits', 'controller_paper.yaml', ('saturate_efforts=true',)),
    ('default', 'controller.yaml', ()),
    ('no effort limits', 'controller.yaml', ('saturate_efforts=false',)),
    ('no reference bounds', 'controller.yaml', ('bound_references=false',)),
    ('surface law (41)', 'controller.yaml', ('surface_from_force=false',)),
    ('one alpha (tied W_hat)', 'controller.yaml', ('surface_isotropic=true',)),
    ('no force integral', 'controller.yaml', ('force_integral=false',)),
    ('measured accel in Y1', 'controller.yaml', ('drop_measured_acceleration=false',)),
    ('no projection/floors', 'controller.yaml', ('adaptive_projection=false',)),
    ('with tau_h (40)', 'controller.yaml', ('use_tau_h=true',)),
    ('paper k0, k1', 'controller.yaml', ('k0=30.0', 'k1=200.0')),
    ('K_sigma diag(30, 8, 5, 5, 5)', 'controller.yaml', ('k_sigma=[30.0,8.0,5.0,5.0,5.0]',)),
    ('k0, k1 = 3, 3', 'controller.yaml', ('k0=3.0', 'k1=3.0')),
    ('k0, k1 = 10, 10', 'controller.yaml', ('k0=10.0', 'k1=10.0')),
    ('speed_max 3, a_lat 4', 'controller.yaml', ('speed_max=3.0', 'lateral_accel_max=4.0')),
    ('disturbance x4', 'controller.yaml', ('disturbance.amplitude=2.0',)),
)

COLUMNS = (('diverged', 'diverged'), ('rms_position_error_m', 'pos RMS m'),
           ('rms_heading_error_rad', 'heading RMS rad'), ('rms_arm_error_rad', 'arm RMS rad'),
           ('rms_force_error_n', 'force RMS N'), ('final_alpha_hat', 'alpha_hat'),
           ('contact_lost_s', 'contact lost s'), ('max_tilt_rad', 'max tilt rad'),
           ('all_targets_met', 'all targets'))


def run_case(args):
    """Run one case; return (name, metrics)."""
    name, controller, sets, duration, out = args
    c_over, s_over = split_overrides(sets)
    scenario = load_scenario(default_path('config', 'scenarios', 'paper.yaml'), s_over)
    config = load_config(default_path('config', controller), overrides=c_over)
    m = run(scenario, config, duration=duration).metrics
    m['overrides'] = list(sets)
    folder = os.path.join(out, name.replace(' ', '_').replace('/', '_'))
    os.makedirs(folder, exist_ok=True)
    write_json(m, os.path.join(folder, 'metrics.json'))
    return name, m


def _cell(v):
    if isinstance(v, bool):
        return 'yes' if v else 'no'
    if isinstance(v, float):
        return f'{v:.3g}'
    return '-' if v is None else str(v)


def table(results):
    """Return the Markdown table of (name, metrics) pairs."""
    lines = ['| case | ' + ' | '.join(h for _, h in COLUMNS) + ' |',
             '|---' * (len(COLUMNS) + 1) + '|']
    for name, m in results:
        lines.append(f'| {name} | ' + ' | '.join(_cell(m.get(k)) for k, _ in COLUMNS) + ' |')
    return '\n'.join(lines)


def main(argv=None):
    """Run the ablation and print its table."""
    p = argparse.ArgumentParser(prog='mobman-ablation', description=__doc__.split('\n')[0])
    p.add_argument('--out', default='out/ablation')
    p.add_argument('--duration', type=float, default=20.0)
    p.add_argument('--jobs', type=int, default=2)
    args = p.parse_args(argv)
    work = [(n, c, s, args.duration, args.out) for n, c, s in CASES]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_case, work))
    text = table(results)
    with open(os.path.join(args.out, 'ablation.md'), 'w', encoding='utf-8') as f:
        f.write(text + '\n')
    with open(os.path.join(args.out, 'ablation.json'), 'w', encoding='utf-8') as f:
        json.dump(dict(results), f, indent=1, default=str)
    print(text)
    return 0


if __name__ == '__main__':
    main()
