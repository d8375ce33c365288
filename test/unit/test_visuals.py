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

"""mobman_sim.visuals: the shapes of the URDF at the world's poses, read without effect."""

import math

from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
from mobman_sim.visuals import BodyPoses
from mobman_sim.visuals import contact_force
from mobman_sim.visuals import ring_radii
from mobman_sim.visuals import rotate
from mobman_sim.visuals import urdf_shapes
from mobman_sim.world import World
import numpy as np
import pytest


@pytest.fixture(scope='module')
def scenario():
    return load_scenario(paper_scenario_path())


def run(scenario, steps, read=None):
    """Step the paper's world with constant efforts; return the sensor values of each step."""
    out = []
    with World(scenario) as world:
        bodies = BodyPoses(world, generate_urdf(scenario.robot))
        world.set_efforts([1.0, 2.0, 0.5, 1.0, 5.0])
        for _ in range(steps):
            world.step()
            if read:
                bodies.read()
            out.append(world.sensor_values())
    return out


def test_the_urdf_shapes_are_the_visuals_with_their_colours(scenario):
    r = scenario.robot
    shapes = urdf_shapes(generate_urdf(r))
    kinds = [(s.link, s.kind) for s in shapes]
    assert kinds[:3] == [('base_link', 'box'), ('wheel_left_link', 'cylinder'),
                         ('wheel_right_link', 'cylinder')]
    assert len(shapes) == 12                  # chassis, 2 wheels, 4 casters, 3 links, tool x2
    wheel = shapes[1]
    assert wheel.scale == (2 * r.wheel_radius, 2 * r.wheel_radius, r.wheel_width)
    assert wheel.rgba == (0.2, 0.2, 0.2, 1.0)                     # 'dark'
    assert shapes[0].scale == (r.chassis_length, r.chassis_width, r.chassis_thickness)


def test_reading_the_poses_leaves_the_simulation_unchanged(scenario):
    assert run(scenario, 200, read=True) == run(scenario, 200)


def test_poses_tip_and_force_are_the_worlds(scenario):
    r = scenario.robot
    with World(scenario) as world:
        world.set_efforts([0.0, 0.0, 0.0, 0.0, 20.0])
        for _ in range(300):
            world.step()
        bodies = BodyPoses(world, generate_urdf(r))
        poses, tip, sensor_quat = bodies.read()
        truth = world.ground_truth()
        assert np.allclose(tip, truth.tip_position, atol=1e-6)
        _, row, _ = world.sensor_values()
        force = contact_force(sensor_quat, row[16:19], world.tool_mass, scenario.gravity)
        # The sensor's own rotation (the base may tilt), as the law's formula takes it.
        expected = truth.sensor_rotation @ np.array(row[16:19]) + [0, 0, world.tool_mass * 9.81]
        assert np.allclose(force, expected, atol=1e-4)
        assert force[2] > 1.0                          # pressing on the surface
        # The wheels sit half an axle either side of the axle centre, at wheel height.
        x, y, theta = row[0], row[1], row[2]
        left = np.array(poses[1][0])
        # forward is (-sin theta, cos theta), so left is (-cos theta, -sin theta)
        left_of = np.array([-math.cos(theta), -math.sin(theta)])
        assert np.allclose(left[:2], np.array([x, y]) + r.half_axle * left_of, atol=1e-3)
        assert left[2] == pytest.approx(r.wheel_radius, abs=1e-2)     # the base tilts a little


def test_rotate_is_the_rotation_of_the_quaternion():
    half = math.sqrt(0.5)
    assert np.allclose(rotate((0.0, 0.0, half, half), (1.0, 0.0, 0.0)), (0.0, 1.0, 0.0))
    assert np.allclose(rotate((half, 0.0, 0.0, half), (0.0, 1.0, 0.0)), (0.0, 0.0, 1.0))


def test_ring_radii_widen_the_band_of_the_tip(scenario):
    s = scenario.surface
    inner, outer = ring_radii(s, margin=0.3)
    assert (inner, outer) == (s.fit_rho_min - 0.3, s.fit_rho_max + 0.3)
    assert ring_radii(s, margin=10.0)[0] == 0.0
