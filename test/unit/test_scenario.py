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

"""Tests of scenario loading, validation and the paper scenario's numbers."""

import dataclasses
import math
import os

from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import (load_scenario, paper_scenario_path, scenario_from_dict,
                                 ScenarioError)
from mobman_sim.surface import Surface
import numpy as np
import pytest
from repo_paths import ROOT
import yaml


def raw_paper():
    """Return the paper scenario as a plain nested dict."""
    with open(paper_scenario_path(), encoding='utf-8') as f:
        return yaml.safe_load(f)


def error_key(raw=None, overrides=None):
    """Return the key named by the ScenarioError the input raises."""
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(raw if raw is not None else raw_paper(), overrides)
    assert info.value.key in str(info.value)
    return info.value.key


def test_paper_scenario_loads_with_the_papers_numbers():
    s = load_scenario(paper_scenario_path())
    r = s.robot
    assert (r.wheel_radius, r.half_axle, r.arm_offset) == (0.5, 0.5, 0.5)
    assert (2 * r.l1, 2 * r.l2, r.stroke) == (1.0, 0.3, 0.3)
    assert (r.platform_mass, r.link1_mass, r.link2_mass, r.link3_mass) == (5, 1, .5, .5)
    assert (r.platform_yaw_inertia, r.link1_inertia, r.link2_inertia) == (2.5, 1.0, 0.5)
    i = s.initial
    assert (i.x, i.y, i.theta, i.theta3, i.x_dot) == (2.0, 0.0, math.pi / 2, 0.1, 0.5)
    assert s.desired.force == 10.0 and s.desired.radius == 2.0 and s.desired.rate == 1.0
    assert s.disturbance.enabled and s.disturbance.amplitude == 0.5
    assert s.dt == 0.001
    assert s.effort_limits.as_list() == [20.0, 20.0, 30.0, 30.0, 50.0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.surface.alpha = 1.0


def test_surface_scaling_meets_the_issue():
    s = load_scenario(paper_scenario_path())
    r, surf = s.robot, Surface(s.surface)
    shoulder_z = r.arm_base_height + 2 * r.l1
    # t = 0: the tip hangs under the shoulder at (1.5, 0), theta3 = 0.1: on Phi.
    tip0 = np.array([1.5, 0.0, shoulder_z - (2 * r.l2 + s.initial.theta3 + r.tool_length)])
    assert surf.phi(tip0) == pytest.approx(0.0, abs=1e-12)
    # On the circle (rho = sqrt(R^2 + d^2)) the steady stroke is inside [0, 0.3].
    rho = math.hypot(s.desired.radius, r.arm_offset)
    th3 = shoulder_z - 2 * r.l2 - r.tool_length - surf.height(rho, 0.0)
    assert 0.05 < th3 < r.stroke - 0.05
    slope = math.degrees(math.atan(2 * s.surface.alpha * rho))
    assert slope <= 25.0
    assert s.surface.fit_rho_max == pytest.approx(rho)


def test_unknown_key_is_named():
    raw = raw_paper()
    raw['surface']['alpah'] = 0.1
    assert error_key(raw) == 'surface.alpah'
    raw = raw_paper()
    raw['extra'] = 1
    assert error_key(raw) == 'extra'


def test_missing_key_is_named():
    raw = raw_paper()
    del raw['robot']['wheel_radius']
    assert error_key(raw) == 'robot.wheel_radius'
    raw = raw_paper()
    del raw['disturbance']
    assert error_key(raw) == 'disturbance'


def test_wrong_type_is_named():
    raw = raw_paper()
    raw['surface']['alpha'] = 'big'
    assert error_key(raw) == 'surface.alpha'
    raw = raw_paper()
    raw['disturbance']['enabled'] = 1
    assert error_key(raw) == 'disturbance.enabled'
    raw = raw_paper()
    raw['solver_iterations'] = 50.5
    assert error_key(raw) == 'solver_iterations'
    raw = raw_paper()
    raw['desired']['force'] = True
    assert error_key(raw) == 'desired.force'
    raw = raw_paper()
    raw['initial'] = [1, 2]
    assert error_key(raw) == 'initial'


def test_out_of_range_is_named():
    assert error_key(overrides={'surface.alpha': -0.05}) == 'surface.alpha'
    assert error_key(overrides={'dt': 0.5}) == 'dt'
    assert error_key(overrides={'surface.kind': 'mesh'}) == 'surface.kind'
    assert error_key(overrides={'effort_limits.wheel': 0.0}) == 'effort_limits.wheel'
    assert error_key(overrides={'initial.theta3': 0.4}) == 'initial.theta3'
    assert error_key(overrides={'robot.wheel_mass': 3.0}) == 'robot.platform_mass'
    assert error_key(overrides={'surface.c': float('nan')}) == 'surface.c'


def test_initial_velocity_must_satisfy_the_constraint():
    # theta = pi/2: forward is (-1, 0), a y velocity is sideways.
    assert error_key(overrides={'initial.y_dot': 0.1}) == 'initial.x_dot'


def test_overrides_are_dotted_and_validated():
    s = load_scenario(paper_scenario_path(), {'surface.alpha': '0.06', 'dt': 0.002,
                                              'disturbance.enabled': 'false'})
    assert s.surface.alpha == 0.06 and s.dt == 0.002 and not s.disturbance.enabled
    assert error_key(overrides={'surface.nope': 1}) == 'surface.nope'
    assert error_key(overrides={'robot': 1}) == 'robot'
    assert error_key(overrides={'dt.x': 1}) == 'dt.x'
    assert error_key(overrides={'surface.alpha': 'abc'}) == 'surface.alpha'


def test_committed_urdf_is_the_generators_output():
    s = load_scenario(paper_scenario_path())
    with open(os.path.join(ROOT, 'urdf', 'mobman.urdf'), encoding='utf-8') as f:
        committed = f.read()
    assert committed == generate_urdf(s.robot), \
        'regenerate: python -m mobman_sim.robot_description urdf/mobman.urdf'
