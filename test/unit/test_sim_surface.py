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

"""Tests of the surface: exact Phi, the sphere fit and the bodies PyBullet gets."""

import math

from mobman_sim.scenario import load_scenario, paper_scenario_path
from mobman_sim.surface import Surface
import numpy as np
import pybullet as pb
import pytest


def paper_surface(**over):
    """Return the Surface of the paper scenario with dotted overrides."""
    return Surface(load_scenario(paper_scenario_path(), over).surface)


def test_phi_height_and_normal_agree():
    s = paper_surface()
    x, y = 1.2, -0.7
    z = s.height(x, y)
    assert s.phi([x, y, z]) == pytest.approx(0.0, abs=1e-15)
    assert s.phi([x, y, z + 0.1]) == pytest.approx(0.1)
    n = s.normal(x, y)
    assert np.linalg.norm(n) == pytest.approx(1.0)
    g = s.gradient(np.array([x, y, z]))
    np.testing.assert_allclose(n, g / np.linalg.norm(g))
    assert n[2] > 0


def test_sphere_matches_the_paraboloid_on_the_band():
    s = paper_surface()
    p = s.params
    for rho in (p.fit_rho_min, p.fit_rho_max):
        assert s.sim_height(rho, 0.0) == pytest.approx(s.height(rho, 0.0), abs=1e-12)
    rho = np.linspace(p.fit_rho_min, p.fit_rho_max, 501)
    dh = s.sim_height(rho, 0 * rho) - s.height(rho, 0 * rho)
    cosang = np.sum(s.sim_normal(rho, 0 * rho) * s.normal(rho, 0 * rho), axis=-1)
    assert np.abs(dh).max() < 2e-4
    assert np.degrees(np.arccos(np.clip(cosang, -1, 1))).max() < 0.1


@pytest.mark.parametrize('kind', ['sphere', 'heightfield'])
def test_simulated_body_has_the_expected_height(kind):
    s = paper_surface(**{'surface.kind': kind, 'surface.grid_spacing': 0.02})
    cid = pb.connect(pb.DIRECT)
    try:
        body = s.create_body(pb, cid)
        for x, y in ((1.5, 0.0), (0.0, 2.0616), (-1.3, -1.3), (1.0, 1.2)):
            hit = pb.rayTest([x, y, 5.0], [x, y, -5.0], physicsClientId=cid)[0]
            assert hit[0] == body
            # A grid is exact at its nodes and linear between them.
            tol = 1e-6 if kind == 'sphere' else s.alpha * 0.02 ** 2
            assert hit[3][2] == pytest.approx(s.sim_height(x, y), abs=tol)
            assert hit[3][2] == pytest.approx(s.height(x, y), abs=2e-4)
        assert not math.isnan(s.sphere_radius)
    finally:
        pb.disconnect(physicsClientId=cid)


@pytest.mark.parametrize('over', [
    {'surface.shape': 'plane', 'surface.tilt_x': 0.1, 'surface.tilt_y': -0.03,
     'surface.center_x': 1.0, 'surface.center_y': -0.5, 'surface.grid_spacing': 0.05},
    {'surface.center_x': 3.0, 'surface.center_y': -2.0, 'surface.grid_spacing': 0.02},
    {'surface.center_x': 3.0, 'surface.center_y': -2.0, 'surface.kind': 'sphere'},
    {'surface.shape': 'plane', 'surface.tilt_x': 0.1, 'surface.tilt_y': -0.03,
     'surface.center_x': 1.0, 'surface.center_y': -0.5, 'surface.kind': 'box'},
], ids=['plane', 'paraboloid_off_centre_grid', 'paraboloid_off_centre_sphere', 'plane_box'])
def test_a_surface_away_from_the_origin_is_where_its_height_says(over):
    """
    Rays hit the body at height(x, y): a tilted plane and an off-centre paraboloid.

    The points are not symmetric in x and y, so a grid laid out with its axes
    swapped (Bullet takes the heights row by row, x along a row) fails here.
    """
    over = {'surface.kind': 'heightfield', 'surface.grid_half_extent': 3.0, **over}
    s = paper_surface(**over)
    cx, cy = s.center
    cid = pb.connect(pb.DIRECT)
    try:
        body = s.create_body(pb, cid)
        for dx, dy in ((0.0, 0.0), (1.5, 0.0), (0.0, 2.0), (-1.5, -1.2), (2.0, 1.0)):
            x, y = cx + dx, cy + dy
            hit = pb.rayTest([x, y, 10.0], [x, y, -10.0], physicsClientId=cid)[0]
            assert hit[0] == body
            # A grid is exact at its nodes and linear between them (a plane: exact); Bullet
            # keeps a primitive's pose in single precision (1e-5 m at 3 m from the origin).
            tol = s.alpha * s.params.grid_spacing ** 2 if s.kind == 'heightfield' else 1e-5
            assert hit[3][2] == pytest.approx(s.sim_height(x, y), abs=max(tol, 2e-6))
            if s.kind == 'heightfield':    # a sphere is exact on its fit band only
                assert hit[3][2] == pytest.approx(s.height(x, y), abs=2e-4)
        g = s.gradient(np.array([cx + 1.0, cy + 2.0, 0.0]))
        if s.shape == 'plane':
            assert tuple(g) == (0.1, -0.03, 1.0) and s.true_w == (0.1, -0.03)
        else:
            np.testing.assert_allclose(g, (2 * s.alpha, 4 * s.alpha, 1.0))
            assert s.true_w == (s.alpha, s.alpha)
    finally:
        pb.disconnect(physicsClientId=cid)


def test_a_plane_cannot_be_a_sphere():
    """kind: sphere fits a paraboloid only: a plane asks for a heightfield, by name."""
    with pytest.raises(ValueError, match='^surface.kind: a plane is simulated as a box'):
        paper_surface(**{'surface.shape': 'plane', 'surface.kind': 'sphere'})
