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

"""The operating envelope: design, mapping, classification, refusals, a tiny run."""

import csv
import json
import math
import os

from mobman_experiment import cli
from mobman_experiment.envelope import case_inputs, case_overrides, classify, corner_cases
from mobman_experiment.envelope import EnvelopeError, feasible, latin_hypercube
from mobman_experiment.envelope import lhs_cases, load_envelope, run_envelope
from mobman_experiment.inputs import InputError
from mobman_sim.scenario import load_scenario
from mobman_sim.share import package_file
from mobman_sim.world import World
import numpy as np
import pytest
from repo_paths import ROOT
import yaml

STANDARD = os.path.join(ROOT, 'config', 'envelopes', 'standard.yaml')


@pytest.fixture(scope='module')
def standard():
    return load_envelope(STANDARD)


def test_latin_hypercube_is_stratified_and_reproducible():
    n, k = 17, 5
    u = latin_hypercube(n, k, np.random.default_rng(3))
    assert u.shape == (n, k) and np.all((u >= 0.0) & (u < 1.0))
    for j in range(k):
        assert sorted(np.floor(u[:, j] * n).astype(int)) == list(range(n))
    np.testing.assert_array_equal(u, latin_hypercube(n, k, np.random.default_rng(3)))
    assert not np.array_equal(u, latin_hypercube(n, k, np.random.default_rng(4)))


def test_lhs_cases_cover_every_dimension_and_repeat_by_seed(standard):
    n = 8
    cases = lhs_cases(standard, n, seed=11)
    assert cases == lhs_cases(standard, n, seed=11)          # bit for bit, seeds included
    assert cases != lhs_cases(standard, n, seed=12)
    for d in standard.enabled:
        v = np.array([c['values'][d.name] for c in cases])
        if d.choices is None:
            assert np.all((v >= d.lo) & (v <= d.hi))
            u = (v - d.lo) / (d.hi - d.lo)
            assert sorted(np.floor(u * n).astype(int)) == list(range(n)), d.name
        else:                                                # the choices share the bins
            assert sorted(v.tolist()) == sorted(list(d.choices) * (n // len(d.choices)))


def test_corners_are_one_at_a_time_from_the_nominal(standard):
    corners = corner_cases(standard)
    nominal = corners[0]
    assert nominal['id'] == 'nominal'
    for case in corners[1:]:
        moved = [k for k, v in case['values'].items() if v != nominal['values'][k]]
        assert len(moved) == 1, case['label']
    # 16 ranges x 2 bounds + the other direction, less the 9 that equal the nominal
    # (friction and rate at their upper bounds; alpha_hat_ratio, noise, latency, offset
    # and speed at their lower bounds; both offset directions with no offset): 24.
    assert len(corners) == 1 + 24
    over = case_overrides(standard, nominal)['scenario']
    assert over['surface.c'] == pytest.approx(1.1625, abs=1e-12)   # the paper's surface
    assert over['initial.x'] == 2.0 and over['initial.x_dot'] == pytest.approx(0.5)


def test_a_case_maps_to_its_overrides_and_the_tip_touches_at_t0(standard):
    case = dict(lhs_cases(standard, 1, seed=0)[0])
    case['values'] = dict(case['values'], surface_alpha=0.07, alpha_hat_ratio=1.5,
                          arm_mass=2.0, platform_mass=0.8, friction=0.6, rate=0.7,
                          direction=-1.0, state_latency=0.0034, initial_offset=0.4,
                          initial_offset_direction=2.0, initial_heading=-2.5,
                          initial_speed=0.3, radius=2.2)
    over = case_overrides(standard, case)
    s, c, f = over['scenario'], over['controller'], over['faults']
    assert s['surface.alpha'] == 0.07 and c['surface_initial'] == pytest.approx(0.105)
    assert s['robot.link1_mass'] == 2.0 and s['robot.link3_mass'] == 1.0
    assert s['robot.platform_mass'] == pytest.approx(4.0)
    assert s['robot.ground_friction'] == s['robot.wheel_friction'] == 0.6
    assert s['desired.rate'] == -0.7 and f['state_delay'] == 3
    assert f['force_noise_std'] == case['values']['force_noise'] and f['seed'] == case['seed']
    assert s['initial.x'] == pytest.approx(2.2 + 0.4 * math.cos(2.0))
    assert s['initial.y'] == pytest.approx(0.4 * math.sin(2.0))
    assert s['initial.x_dot'] == pytest.approx(-0.3 * math.sin(-2.5))
    assert s['initial.y_dot'] == pytest.approx(0.3 * math.cos(-2.5))
    scenario, config, faults = case_inputs(standard, case, over)
    assert config.surface_initial == c['surface_initial'] and faults.state_delay == 3
    with World(scenario) as w:
        tip = w.ground_truth().tip_position
        assert abs(w.surface.phi(tip)) < 1e-6                      # on the true surface
        assert abs(w.surface.sim_height(tip[0], tip[1]) - tip[2]) < 1e-6   # and the sphere


def _metrics(**kw):
    m = {'rms_position_error_m': 0.004, 'rms_heading_error_rad': 0.002,
         'rms_arm_error_rad': 1e-5, 'rms_force_error_true_n': 0.02, 'alpha_error_pct': 1.6,
         'contact_lost_true_s': 0.0, 'max_tilt_rad': 0.03, 'torques_within_limits': True,
         'diverged': False, 'rms_force_error_n': 0.03}
    m.update(kw)
    return m


@pytest.mark.parametrize('change, cls, reasons', [
    ({}, 'passed', []),
    ({'rms_position_error_m': 0.03}, 'failed', ['position']),
    ({'rms_heading_error_rad': 0.021}, 'failed', ['heading']),
    ({'rms_arm_error_rad': 0.02}, 'failed', ['arm']),
    ({'rms_force_error_true_n': 0.6}, 'failed', ['force']),
    ({'rms_force_error_true_n': None, 'rms_force_error_n': 0.7}, 'failed', ['force']),
    ({'rms_force_error_true_n': None}, 'passed', []),
    ({'alpha_error_pct': 10.5}, 'failed', ['alpha']),
    ({'contact_lost_true_s': 0.001}, 'failed', ['contact']),
    ({'torques_within_limits': False}, 'failed', ['efforts']),
    ({'rms_position_error_m': None}, 'failed', ['position']),
    ({'max_tilt_rad': 0.3}, 'tipped', ['tilt']),
    ({'diverged': True, 'rms_position_error_m': 6.0}, 'diverged', ['position', 'diverged']),
    ({'diverged': True, 'max_tilt_rad': 0.7}, 'tipped', ['tilt', 'diverged']),
    ({'error': 'RuntimeError: boom'}, 'error', ['error']),
])
def test_classify_hand_made_metrics(change, cls, reasons):
    assert classify(_metrics(**change)) == (cls, reasons)


@pytest.mark.parametrize('name', ['paper', 'circle_offset', 'tilted_plane', 'figure_eight',
                                  'line_stop', 'waypoints'])
def test_every_shipped_scenario_is_feasible(name):
    """The six tasks that meet their targets pass the check: it refuses nothing they do."""
    assert feasible(load_scenario(package_file('config', 'scenarios', name + '.yaml'))) == \
        (True, '')


def test_a_circle_the_stroke_cannot_follow_is_infeasible_and_classified_so():
    """R = 2.5 m on the paper's surface: the tip would need theta3 = 0.31 m of a 0.3 m stroke."""
    ok, why = feasible(load_scenario(package_file('config', 'scenarios', 'paper.yaml'),
                                     {'desired.radius': 2.5}))
    assert not ok and why.startswith('stroke: the tip meets the surface with theta3 from 0.312')
    assert classify(_metrics(), (ok, why)) == ('infeasible', [])


def _pose_case(env, **values):
    """Return the envelope case of the nominal values with some of them changed."""
    case = dict(corner_cases(env)[0])
    case['values'] = dict(case['values'], **values)
    return case


def _scenario_of(env, case):
    return load_scenario(package_file('config', 'scenarios', 'paper.yaml'),
                         case_overrides(env, case)['scenario'])


def test_the_initial_stroke_stays_where_the_task_fits_it(standard):
    """The paper's start and a small offset keep theta3(0) = 0.1 m: nothing moves."""
    for values in ({}, {'initial_offset': 0.1, 'initial_offset_direction': 1.0}):
        over = case_overrides(standard, _pose_case(standard, **values))['scenario']
        assert 'initial.theta3' not in over


def _moved(standard, **values):
    """Return (the case's scenario without initial_stroke_band, with it)."""
    case = _pose_case(standard, **values)
    unmoved = load_envelope(STANDARD)
    unmoved.stroke_band = None
    return _scenario_of(unmoved, case), _scenario_of(standard, case)


def test_an_initial_stroke_the_path_could_not_follow_is_moved_into_the_band(standard):
    """
    A tip 0.5 m outside the start of a circle on a steep surface: theta3(0) moves out.

    At theta3(0) = 0.1 m the path would need theta3 < 0; theta3(0) moves by the least that
    puts the path's stroke initial_stroke_band (0.05 m) from the retracted end.
    """
    before, after = _moved(standard, surface_alpha=0.075, radius=2.0, initial_offset=0.5,
                           initial_offset_direction=0.0, initial_heading=0.0)
    assert before.initial.theta3 == 0.1 and feasible(before)[1].startswith('stroke:')
    lo, hi = stroke_needed_of(after)
    assert standard.stroke_band == 0.05 and 0.1 < after.initial.theta3 <= 0.25
    assert feasible(after) == (True, '')
    assert lo == pytest.approx(0.05, abs=1e-6) and hi <= 0.25


def test_where_the_band_cannot_be_kept_the_check_margin_is(standard):
    """On the circle of 2.5 m the same start needs more: the path's stroke ends 0.01 m in."""
    before, after = _moved(standard, surface_alpha=0.075, radius=2.5, initial_offset=0.5,
                           initial_offset_direction=0.0, initial_heading=0.0)
    assert not feasible(before)[0] and feasible(after) == (True, '')
    lo, _ = stroke_needed_of(after)
    assert lo == pytest.approx(0.01, abs=1e-6) and after.initial.theta3 <= 0.29


def test_a_task_no_initial_stroke_can_fit_keeps_the_papers_and_is_infeasible(standard):
    """At theta3(0) = 0.1 m the path needs -0.26 m: 0.27 m of shift, 0.19 m left above 0.1."""
    before, after = _moved(standard, surface_alpha=0.075, radius=2.0, initial_offset=0.5,
                           initial_offset_direction=0.0, initial_heading=-math.pi / 2)
    assert after.initial.theta3 == 0.1 and after.surface.c == before.surface.c
    ok, why = feasible(after)
    assert not ok and why.startswith('stroke:')


def stroke_needed_of(scenario):
    """Return the stroke the scenario's path needs on its surface (the check's numbers)."""
    from mobman_control.feasibility import stroke_needed
    from mobman_control.law_setup import law_setup
    from mobman_sim.surface import Surface
    geometry, reference, _ = law_setup(scenario)
    return stroke_needed(reference.path, geometry, reference.theta1, reference.theta2,
                         Surface(scenario.surface).height)


def _write(tmp_path, doc):
    path = tmp_path / 'env.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def _dims(**entries):
    base = {'alpha': {'range': [0.03, 0.07], 'nominal': 0.05, 'maps_to': 'surface.alpha'}}
    base.update(entries)
    return base


@pytest.mark.parametrize('doc, key', [
    ({'dimensions': _dims(), 'repeat': 2}, 'repeat'),
    ({'dimensions': _dims(), 'duration': 0}, 'duration'),
    ({'dimensions': _dims(), 'duration': 'long'}, 'duration'),
    ({'dimensions': {}}, 'dimensions'),
    ({'dimensions': _dims(alpha={'range': [0.07, 0.03], 'nominal': 0.05,
                                 'maps_to': 'surface.alpha'})}, 'dimensions.alpha.range'),
    ({'dimensions': _dims(alpha={'range': [0.03, 'x'], 'nominal': 0.05,
                                 'maps_to': 'surface.alpha'})}, 'dimensions.alpha.range'),
    ({'dimensions': _dims(alpha={'range': [0.03, 0.07], 'nominal': 0.05, 'step': 1,
                                 'maps_to': 'surface.alpha'})}, 'step'),
    ({'dimensions': _dims(alpha={'range': [0.03, 0.07], 'nominal': 0.09,
                                 'maps_to': 'surface.alpha'})}, 'dimensions.alpha.nominal'),
    ({'dimensions': _dims(gust={'range': [0, 1], 'nominal': 0,
                                'maps_to': 'weather.gust'})}, 'weather.gust'),
    ({'dimensions': _dims(k={'range': [1, 2], 'nominal': 1, 'maps_to': 'k0',
                             'mode': 'square'})}, 'dimensions.k.mode'),
    ({'dimensions': _dims(d={'choices': ['a', 'b'], 'nominal': 'a',
                             'maps_to': 'desired.rate'})}, 'dimensions.d.choices'),
    ({'dimensions': _dims(mu={'range': [0.5, 20.0], 'nominal': 1.0,
                              'maps_to': 'robot.ground_friction'})}, 'robot.ground_friction'),
    ({'dimensions': _dims(g={'range': [0.1, 2e4], 'nominal': 1.0,
                             'maps_to': 'k0'})}, 'k0'),
    ({'dimensions': _dims(again={'range': [0.03, 0.07], 'nominal': 0.05,
                                 'maps_to': 'surface.alpha'})}, 'surface.alpha'),
    ({'dimensions': _dims(), 'initial_stroke_band': 0.2}, 'initial_stroke_band'),
    ({'dimensions': _dims(), 'initial_stroke_band': 'wide'}, 'initial_stroke_band'),
    ({'dimensions': _dims(), 'initial_stroke_band': 0.05, 'touch_at_start': False},
     'initial_stroke_band'),
])
def test_bad_envelope_files_name_the_key(tmp_path, doc, key):
    path = _write(tmp_path, doc)
    with pytest.raises(EnvelopeError, match=key.replace('.', r'\.')):
        load_envelope(path)
    assert issubclass(EnvelopeError, InputError)


def test_cli_refuses_a_bad_file_and_bad_samples_with_exit_2(tmp_path, capsys):
    bad = _write(tmp_path, {'dimensions': _dims(), 'durration': 5})
    assert cli.main(['--envelope', bad, '--out', str(tmp_path / 'o')]) == 2
    assert 'mobman-experiment: ' in capsys.readouterr().err
    good = _write(tmp_path, {'dimensions': _dims()})
    assert cli.main(['--envelope', good, '--samples', '0', '--out', str(tmp_path / 'o')]) == 2
    assert 'samples' in capsys.readouterr().err
    with pytest.raises(EnvelopeError, match='samples'):
        run_envelope(good, str(tmp_path / 'o'), samples=-1)


def test_a_small_envelope_writes_its_outputs(tmp_path, capsys):
    out = tmp_path / 'env'
    rc = cli.main(['--envelope', STANDARD, '--samples', '2', '--duration', '1.0',
                   '--jobs', '1', '--corners', 'none', '--worst', '1', '--no-progress',
                   '--out', str(out)])
    assert rc == 0
    assert 'Latin hypercube: 2 cases' in capsys.readouterr().out
    doc = json.loads((out / 'envelope.json').read_text())
    assert doc['cases'] == doc['samples'] == 2 and doc['seed'] == 0
    assert sum(doc[k] for k in ('passed', 'failed', 'diverged', 'tipped', 'infeasible',
                                'errors')) == 2
    assert doc['infeasible'] == 0 and doc['pass_rate'] == doc['passed'] / 2
    assert doc['envelope']['dimensions']['surface_alpha']['range'] == [0.025, 0.075]
    assert [r['id'] for r in doc['results']] == ['lhs-0', 'lhs-1']
    assert doc['corners']['cases'] == 0
    assert len(doc['worst']) == 1 and doc['worst'][0]['identical']   # deterministic re-run
    assert (out / doc['worst'][0]['folder'] / 'timeseries.csv').exists()
    with open(out / 'cases.csv', newline='') as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2
    assert 'dim.initial_heading' in rows[0] and 'rms_position_error_m' in rows[0]
    assert 'scenario.surface.c' in rows[0] and rows[0]['class'] == doc['results'][0]['class']
    for name in ('envelope_map.png', 'worst_cases.png', 'envelope.md'):
        assert (out / name).stat().st_size > 0


def test_a_disabled_dimension_is_neither_sampled_nor_applied(tmp_path):
    path = _write(tmp_path, {'dimensions': _dims(radius={
        'range': [1.5, 2.5], 'nominal': 2.0, 'maps_to': 'desired.radius', 'enabled': False})})
    env = load_envelope(path)
    assert [d.name for d in env.enabled] == ['alpha']
    case = lhs_cases(env, 3, seed=1)[1]
    assert set(case['values']) == {'alpha'}
    assert 'desired.radius' not in case_overrides(env, case)['scenario']
    assert len(corner_cases(env)) == 3                       # the nominal and alpha's bounds


def test_the_stress_envelope_is_the_standard_at_twice_its_disturbance_and_latency(standard):
    """config/envelopes/stress.yaml loads and differs from standard.yaml in two ranges only."""
    stress = load_envelope(os.path.join(ROOT, 'config', 'envelopes', 'stress.yaml'))
    ours = {d.name: d for d in standard.dimensions}
    for d in stress.dimensions:
        base = ours[d.name]
        if d.name in ('disturbance_amplitude', 'state_latency'):
            assert (d.lo, d.hi) == (base.lo, 2.0 * base.hi)
        else:
            assert d == base


def test_set_values_reach_every_case_before_its_dimensions():
    """--set applies a controller value and a scenario value to every case; dimensions win."""
    env = load_envelope(STANDARD, sets=['k_x=3.0', 'desired.tracker=chained',
                                        'desired.force=12.0'])
    case = lhs_cases(env, 1, 0)[0]
    over = case_overrides(env, case)
    assert over['controller']['k_x'] == 3.0
    assert over['scenario']['desired.tracker'] == 'chained'
    assert over['scenario']['desired.force'] == case['values']['force']   # the dimension's
    scenario, config, _ = case_inputs(env, case)
    assert config.k_x == 3.0 and scenario.desired['tracker'] == 'chained'
    with pytest.raises(EnvelopeError, match='k_nope'):
        load_envelope(STANDARD, sets=['k_nope=1.0'])
