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

"""The controller's robot and task: parameters of its own, the scenario's numbers."""

from mobman_control.law_setup import controller_values
from mobman_control.law_setup import law_from_values
from mobman_control.law_setup import law_setup
from mobman_control.law_setup import ramp
from mobman_control.params import node_schema
from mobman_experiment.task_check import controller_task
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
import pytest

TASK = tuple(s for s in node_schema('controller')
             if (s.name.startswith(('robot.', 'desired.', 'surface.', 'plant.'))
                 or s.name == 'control_period')
             and s.name not in ('desired.force_ramp', 'plant.check'))


def test_every_task_value_is_a_controller_parameter():
    """robot.*, desired.*, surface.*, plant.* and control_period: from a scenario's keys."""
    paper = controller_task(load_scenario(paper_scenario_path()))
    # plant.incline needs the true surface: the harness adds it (task_check), the law cannot
    assert set(paper) - set(controller_values(load_scenario(paper_scenario_path()))) == {
        'plant.incline'}
    assert {s.name for s in TASK} == set(paper)
    assert all(s.scope == 'controller' for s in TASK)
    assert [s.name for s in TASK if s.live] == ['desired.force']     # the rest: read-only


def test_the_defaults_are_the_paper_scenario():
    """A controller started without a task file drives the paper's robot and circle."""
    paper = controller_task(load_scenario(paper_scenario_path()))
    assert {s.name: s.default for s in TASK} == paper


def test_one_description_for_both_sides():
    """An override of the scenario reaches the law through the same values."""
    s = load_scenario(paper_scenario_path(), {'robot.wheel_radius': 0.45,
                                              'desired.force': 12.0})
    geometry, reference, dt = law_setup(s)
    assert geometry.r == 0.45 and reference.force == 12.0 and dt == s.dt
    assert law_from_values(controller_values(s)) == (geometry, reference, dt)


@pytest.mark.parametrize('changes, words', [
    ({'desired.rate': 0.0}, '^desired.rate: must not be 0'),
    ({'desired.radius': -1.0}, '^desired.radius: must be > 0'),
    ({'desired.path': 'lemniscate', 'desired.tracker': 'chained'},
     '^desired.tracker: the chained-form loop needs a path that keeps turning'),
    ({'desired.path': 'line', 'desired.tracker': 'chained'}, '^desired.tracker: '),
    ({'desired.path': 'waypoints', 'desired.points': (0.0, 0.0, 1.0)},
     '^desired.points: expected x, y pairs'),
    ({'desired.path': 'waypoints', 'desired.points': (0.0, 0.0, 0.0, 0.0)},
     r'^desired.points\[1\]: repeats the point before it'),
])
def test_a_task_the_law_cannot_track_is_refused_naming_the_key(changes, words):
    """A path its kind refuses, or the chained loop on a path that stops turning: ValueError."""
    values = controller_values(load_scenario(paper_scenario_path()))
    values.update(changes)
    with pytest.raises(ValueError, match=words):
        law_from_values(values)


@pytest.mark.parametrize('kind, tracker', [('circle', 'chained'), ('ellipse', 'chained'),
                                           ('lemniscate', 'unicycle'), ('line', 'unicycle'),
                                           ('waypoints', 'unicycle')])
def test_every_path_kind_is_built_from_its_keys_and_auto_picks_the_loop(kind, tracker):
    """desired.path names the kind; auto: chained while |u_d1| >= 0.2 rad/s, else unicycle."""
    values = controller_values(load_scenario(paper_scenario_path()))
    values.update({'desired.path': kind, 'desired.a': 2.0, 'desired.b': 1.5})
    _, reference, _ = law_from_values(values)
    assert type(reference.path).__name__.lower() == kind
    assert reference.tracker == tracker


def test_a_circle_off_the_origin_is_the_papers_reference_about_its_centre():
    """The chained form is taken about the path's centre: zeta_d = (w t, R, 0), u_d = (w, 0)."""
    values = controller_values(load_scenario(paper_scenario_path()))
    values.update({'desired.center_x': 3.0, 'desired.center_y': -4.0})
    _, reference, _ = law_from_values(values)
    assert reference.path.origin == (3.0, -4.0)
    assert reference.zeta(1.3) == ((1.3, 2.0, 0.0), (1.0, 0.0))
    assert reference.desired_q(0.0)[:3] == (5.0, -4.0, 0.0)


def test_ramp_moves_at_its_rate_and_stops_at_the_target():
    """lambda_d's ramp: rate h per cycle, never past the target; rate 0 jumps."""
    assert ramp(10.0, 14.0, 1000.0, 0.001) == 11.0
    assert ramp(10.0, 14.0, 1000.0, 0.01) == 14.0
    assert ramp(14.0, 10.0, 5.0, 0.1) == 13.5
    assert ramp(10.0, 14.0, 0.0, 0.001) == 14.0


def test_the_reference_carries_the_grip_of_the_plant_values():
    """(plant.mass, plant.friction, plant.grip_share); None when a caller has no plant.*."""
    values = controller_values(load_scenario(paper_scenario_path()))
    values.update({'plant.mass': 9.0, 'plant.friction': 0.4, 'plant.grip_share': 0.5})
    assert law_from_values(values)[1].grip == (9.0, 0.4, 0.5)
    bare = {k: v for k, v in values.items() if not k.startswith('plant.')}
    assert law_from_values(bare)[1].grip is None
