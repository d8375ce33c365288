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

"""The feasibility check, each reason against numbers worked out by hand."""

import math

from mobman_control.feasibility import GRIP_SHARE
from mobman_control.feasibility import inner_wheel
from mobman_control.feasibility import pitched
from mobman_control.feasibility import Plant
from mobman_control.feasibility import reasons
from mobman_control.feasibility import rest_pitch
from mobman_control.feasibility import steepest_incline
from mobman_control.feasibility import stroke_needed
from mobman_control.kinematics import Geometry
from mobman_control.paths import Circle
from mobman_control.paths import Line
import pytest

G = Geometry(d=0.5, l=0.5, r=0.5, l1=0.5, l2=0.15, arm_base_height=0.55, tip_length=0.1,
             tool_mass=0.05)
PLANT = Plant(stroke=0.3, mass=7.0, friction=1.0, joint3_limit=50.0, stroke_mass=0.55,
              com_height=0.7)
HALF_PI = 0.5 * math.pi
Z0 = 0.55 + 1.0 - 0.3 - 0.1      # the tip's height at theta3 = 0 with the stroke vertical


def level(z):
    """Return the height function of a level surface at z."""
    return lambda x, y: z


def test_the_stroke_a_level_surface_needs_is_its_depth_below_the_tip():
    """theta2 = pi/2: the stroke is vertical, theta3 = z_tip(0) - z_surface."""
    lo, hi = stroke_needed(Circle(0, 0, 2.0, 1.0), G, HALF_PI, HALF_PI, level(Z0 - 0.12))
    assert lo == pytest.approx(0.12) and hi == pytest.approx(0.12)


def test_a_dome_the_tip_climbs_needs_the_stroke_of_its_highest_and_lowest_points():
    """A line past a paraboloid: theta3 follows z_tip(0) - (c - alpha rho^2) of the tip."""
    alpha, c = 0.03, Z0 - 0.02
    path = Line((1.0, -2.0), 0.0, 0.5, 4.0, 0.5)      # x = 1 (tip too), y from -1.5 to 2.5
    lo, hi = stroke_needed(path, G, HALF_PI, HALF_PI,
                           lambda x, y: c - alpha * (x * x + y * y))
    assert lo == pytest.approx(0.02 + alpha * 1.0, abs=1e-3)           # over y = 0
    assert hi == pytest.approx(0.02 + alpha * (1.0 + 2.5 ** 2), abs=1e-3)


@pytest.mark.parametrize('depth, ok', [(0.005, False), (0.15, True), (0.295, False)])
def test_the_stroke_keeps_its_margin_from_both_ends(depth, ok):
    why = reasons(Circle(0, 0, 2.0, 1.0), G, HALF_PI, HALF_PI, 10.0, level(Z0 - depth), PLANT)
    assert (why == []) == ok
    if not ok:
        assert why[0].startswith('stroke: ')


def test_a_force_beyond_the_prismatic_joint_is_refused():
    """lambda_d + 0.55 kg g > 50 N."""
    why = reasons(Circle(0, 0, 2.0, 0.2), G, HALF_PI, HALF_PI, 45.0, level(Z0 - 0.15), PLANT)
    assert len(why) == 1 and why[0].startswith('force: lambda_d = 45 N')


def test_traction_counts_the_unloading_by_lambda_d():
    """R w^2 = 2 m/s^2 on 7 kg: 14 N against mu (7 g - lambda_d), all of the grip usable."""
    circle = Circle(0, 0, 2.0, 1.0)
    slippery = Plant(**{**PLANT.__dict__, 'friction': 0.25, 'grip_share': 1.0})
    assert reasons(circle, G, HALF_PI, HALF_PI, 10.0, level(Z0 - 0.15), slippery) == []
    why = reasons(circle, G, HALF_PI, HALF_PI, 20.0, level(Z0 - 0.15), slippery)
    assert why[0].startswith('traction: the path needs 14 N')   # 0.25 * 48.7
    # with no yaw moment (com_x 0, no push) the wheel check is the same grip at share 1
    assert len(why) == 2 and why[1].startswith('wheel: in the turn the wheel inside it needs')


def test_a_path_may_use_only_its_share_of_the_grip():
    """14 N against 0.65 of 0.25 (7 g - 10 N) = 9.5 N: refused; at 0.7 rad/s (6.9 N) not."""
    slippery = Plant(**{**PLANT.__dict__, 'friction': 0.25})
    assert slippery.grip_share == GRIP_SHARE == 0.65
    why = reasons(Circle(0, 0, 2.0, 1.0), G, HALF_PI, HALF_PI, 10.0, level(Z0 - 0.15),
                  slippery)
    assert len(why) == 1 and why[0].startswith('traction: the path needs 14 N')
    assert why[0].endswith('of which a path may use 65%')
    assert reasons(Circle(0, 0, 2.0, 0.7), G, HALF_PI, HALF_PI, 10.0, level(Z0 - 0.15),
                   slippery) == []


def test_a_path_that_would_tip_the_base_is_refused():
    """R w^2 = 8 m/s^2 > g l / h = 7 m/s^2 (friction high enough not to slip first)."""
    grippy = Plant(**{**PLANT.__dict__, 'friction': 10.0})
    why = reasons(Circle(0, 0, 2.0, 2.0), G, HALF_PI, HALF_PI, 10.0, level(Z0 - 0.15), grippy)
    assert len(why) == 2 and why[1].startswith('tipping: ')
    # the roll moment 7 kg 8 m/s^2 0.7 m = 39.2 N m unloads the inner wheel past zero
    assert why[0].startswith('wheel: in the turn the wheel inside it lifts')


# The wheel check: the steady turn's demand on the wheel inside it.
BASE = Plant(**{**PLANT.__dict__, 'friction': 0.3, 'com_x': 0.1, 'front_support_x': 1.0,
                'rear_support_x': -0.5})


def test_the_inner_wheel_by_hand():
    """7 kg, a = 1 m/s^2, push 2 N, lambda_d 12 N, the tip 0.5 m ahead and 1 m up."""
    w = inner_wheel(BASE, 0.5, (0.5, 1.0), 1.0, 2.0, 12.0)
    total = 7.0 * 9.81 - 12.0                       # 56.67 N on the ground
    pitch = 7.0 * 9.81 * 0.1 - 12.0 * 0.5           # 0.867 N m, nose down: the casters
    wheels = total - pitch / 1.0
    roll = 7.0 * 1.0 * 0.7 + 2.0 * 1.0               # m a h + p z_t
    inner = 0.5 * wheels - wheels / total * roll / 1.0
    yaw = 7.0 * 1.0 * 0.1 + 2.0 * 0.5                # m a x_c + p x_t
    assert w.wheels == pytest.approx(wheels) and w.inner == pytest.approx(inner)
    assert w.lateral == pytest.approx(9.0) and w.yaw == pytest.approx(yaw)
    assert w.use == pytest.approx(math.hypot(9.0 / (0.3 * wheels), yaw / (0.3 * inner)))


def test_a_tip_that_lifts_the_nose_puts_the_base_on_its_outriggers():
    """lambda_d 0.5 m ahead beyond the weight's moment: the rear supports take -M/x_r."""
    w = inner_wheel(BASE, 0.5, (0.5, 1.0), 0.0, 0.0, 20.0)
    pitch = 7.0 * 9.81 * 0.1 - 20.0 * 0.5            # -3.13 N m
    assert w.wheels == pytest.approx(7.0 * 9.81 - 20.0 - pitch / -0.5)
    bare = inner_wheel(Plant(**{**BASE.__dict__, 'rear_support_x': 0.0}), 0.5, (0.5, 1.0),
                       0.0, 0.0, 20.0)
    assert bare.wheels == pytest.approx(7.0 * 9.81 - 20.0)   # no outriggers: all on the wheels


def test_the_push_on_a_dome_can_make_a_turn_the_grip_holds_infeasible():
    """The same circle and force: level (no push) passes, a steep dome's push slides the wheel."""
    circle = Circle(0, 0, 2.0, 0.8)
    assert reasons(circle, G, HALF_PI, HALF_PI, 15.0, level(Z0 - 0.15), BASE) == []
    alpha = 0.1
    dome = (lambda x, y: Z0 - 0.15 + alpha * (4.0 + 0.25) - alpha * (x * x + y * y))
    why = reasons(circle, G, HALF_PI, HALF_PI, 15.0, dome, BASE)
    assert [w.split(':')[0] for w in why] == ['wheel']


def test_the_steepest_incline_of_a_dome_is_at_the_tips_radius():
    """The tip 0.5 m ahead of a base on R = 2: rho = sqrt(4.25); sin(atan(2 alpha rho))."""
    alpha = 0.05
    s = steepest_incline(Circle(0, 0, 2.0, 1.0), G, HALF_PI, HALF_PI, 0.15,
                         lambda x, y: 1.0 - alpha * (x * x + y * y))
    slope = 2.0 * alpha * math.sqrt(4.25)
    assert s == pytest.approx(slope / math.sqrt(1.0 + slope * slope), rel=1e-6)


def test_without_a_height_the_check_takes_plant_incline():
    """The node knows no surface: plant.incline stands in for it (0 leaves the push out)."""
    circle = Circle(0, 0, 2.0, 0.8)
    assert reasons(circle, G, HALF_PI, HALF_PI, 15.0, None, BASE) == []
    steep = Plant(**{**BASE.__dict__, 'incline': 0.5})
    why = reasons(circle, G, HALF_PI, HALF_PI, 15.0, None, steep)
    assert [w.split(':')[0] for w in why] == ['wheel']


def test_the_paper_robots_centre_of_mass_is_ahead_of_the_axle_by_hand():
    """(3.8 kg x -0.12 + 0.1 kg x (1.0 - 0.5) + 2.05 kg x 0.5) / 7.05 kg; the supports."""
    from mobman_control.law_setup import plant_values
    from mobman_sim.scenario import load_scenario
    from mobman_sim.scenario import paper_scenario_path
    values = plant_values(load_scenario(paper_scenario_path()).robot)
    assert values['plant.com_x'] == pytest.approx((3.8 * -0.12 + 0.05 + 2.05 * 0.5) / 7.05)
    assert (values['plant.front_support_x'], values['plant.rear_support_x']) == (1.0, -0.5)


def test_a_horizontal_stroke_takes_the_wheel_check_at_mid_stroke():
    """theta2 = 0: the stroke never reaches down, and the wheel check still answers."""
    slippery = Plant(**{**BASE.__dict__, 'friction': 0.1})
    why = reasons(Circle(0, 0, 2.0, 1.0), G, HALF_PI, 0.0, 10.0, level(Z0 - 0.15), slippery)
    assert [w.split(':')[0] for w in why] == ['stroke', 'traction', 'wheel']


def test_the_base_rests_back_on_its_outriggers_only_where_lambda_d_lifts_its_front():
    """Against m g com_x = 6.87 N m, lambda_d 0.5 m ahead: 13 N holds the front, 14 N lifts it."""
    plant = Plant(**{**BASE.__dict__, 'rear_support_clearance': 0.01})
    assert rest_pitch(plant, 13.0, 0.5) == 0.0
    assert rest_pitch(plant, 14.0, 0.5) == pytest.approx(math.atan2(0.01, 0.5))
    assert rest_pitch(Plant(**{**plant.__dict__, 'rear_support_x': 0.0}), 14.0, 0.5) == 0.0
    assert rest_pitch(BASE, 14.0, 0.5) == 0.0          # no clearance given: level


def test_a_base_pitched_nose_up_lifts_a_tip_ahead_of_its_axle():
    """About the axle at 0.5 m: a tip 0.5 m ahead and 0.5 m above it rises by about 0.5 phi."""
    phi = 0.02
    x, y, z = pitched((0.0, 0.5, 1.0), 0.0, 0.0, 0.0, phi, 0.5)   # heading 0: +y ahead
    assert x == 0.0
    assert y == pytest.approx(0.5 * math.cos(phi) - 0.5 * math.sin(phi))
    assert z == pytest.approx(0.5 + 0.5 * math.cos(phi) + 0.5 * math.sin(phi))
    assert pitched((0.0, 0.5, 1.0), 0.0, 0.0, 0.0, 0.0, 0.5) == (0.0, 0.5, 1.0)


def test_the_stroke_check_predicts_the_stroke_of_a_base_on_its_outriggers():
    """A level surface 0.285 m below the tip: level it fits (0.015 m left); pitched it does not."""
    plant = Plant(**{**BASE.__dict__, 'rear_support_clearance': 0.01})
    depth = 0.285
    assert reasons(Circle(0, 0, 2.0, 0.2), G, HALF_PI, HALF_PI, 13.0, level(Z0 - depth),
                   plant) == []
    (why,) = reasons(Circle(0, 0, 2.0, 0.2), G, HALF_PI, HALF_PI, 14.0, level(Z0 - depth),
                     plant)
    assert why.startswith('stroke: ') and 'resting back on its outriggers (0.020 rad' in why
    lo, hi = stroke_needed(Circle(0, 0, 2.0, 0.2), G, HALF_PI, HALF_PI, level(Z0 - depth),
                           pitch=math.atan2(0.01, 0.5))
    assert lo == pytest.approx(hi) and hi - depth == pytest.approx(0.0104, abs=5e-4)
