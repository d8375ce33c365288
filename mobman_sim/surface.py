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
The work surface Phi = alpha (x^2 + y^2) + z - c, exact and as simulated.

The exact paraboloid (``height``, ``normal``, ``phi``) is what the controller
assumes. PyBullet realises it either as a large sphere primitive whose height
matches the paraboloid exactly at two radii of the band the tip runs on
(``kind: sphere``), or as the paraboloid sampled on a heightfield grid
(``kind: heightfield``). ``sim_height`` / ``sim_normal`` describe the surface
PyBullet actually has, for measuring the mismatch.
"""

import math

import numpy as np


class Surface:
    """The paraboloid of a scenario's ``surface`` section."""

    def __init__(self, params):
        """Keep the parameters and fit the sphere used for ``kind: sphere``."""
        self.params = params
        self.alpha = params.alpha
        self.c = params.c
        self.kind = params.kind
        a, b = params.fit_rho_min ** 2, params.fit_rho_max ** 2
        delta = self.alpha * (b - a)
        # sqrt(R^2 - a) - sqrt(R^2 - b) = delta and their sum is (b - a)/delta.
        u = 0.5 * (1.0 / self.alpha + delta)
        v = 0.5 * (1.0 / self.alpha - delta)
        if v <= 0.0:
            raise ValueError('surface.alpha too large for a sphere fit on the band')
        self.sphere_radius = math.sqrt(u * u + a)
        self.sphere_centre_z = self.height(params.fit_rho_min, 0.0) - u

    def height(self, x, y):
        """Return the exact surface height z = c - alpha (x^2 + y^2)."""
        return self.c - self.alpha * (np.square(x) + np.square(y))

    def phi(self, p):
        """Return Phi(p) = alpha (x^2 + y^2) + z - c (positive above)."""
        p = np.asarray(p, dtype=float)
        return self.alpha * (p[..., 0] ** 2 + p[..., 1] ** 2) + p[..., 2] - self.c

    def gradient(self, p):
        """Return the gradient of Phi, [2 alpha x, 2 alpha y, 1]."""
        p = np.asarray(p, dtype=float)
        return np.stack([2 * self.alpha * p[..., 0], 2 * self.alpha * p[..., 1],
                         np.ones_like(p[..., 0])], axis=-1)

    def normal(self, x, y):
        """Return the exact unit normal of Phi, pointing up, at (x, y)."""
        g = self.gradient(np.stack([np.asarray(x, float), np.asarray(y, float),
                                    np.zeros_like(np.asarray(x, float))], axis=-1))
        return g / np.linalg.norm(g, axis=-1, keepdims=True)

    def sim_height(self, x, y):
        """Return the height of the surface as simulated (sphere or grid)."""
        if self.kind == 'sphere':
            rr = np.square(x) + np.square(y)
            return self.sphere_centre_z + np.sqrt(self.sphere_radius ** 2 - rr)
        return self.height(x, y)

    def sim_normal(self, x, y):
        """Return the unit normal of the simulated surface at (x, y)."""
        if self.kind == 'sphere':
            x = np.asarray(x, float)
            y = np.asarray(y, float)
            h = np.sqrt(self.sphere_radius ** 2 - x * x - y * y)
            n = np.stack([x, y, h], axis=-1)
            return n / np.linalg.norm(n, axis=-1, keepdims=True)
        return self.normal(x, y)

    def create_body(self, pb, client):
        """Create the static surface body in PyBullet client ``client``."""
        if self.kind == 'sphere':
            shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=self.sphere_radius,
                                            physicsClientId=client)
            pos = [0.0, 0.0, self.sphere_centre_z]
        else:
            spacing = self.params.grid_spacing
            n = 2 * int(round(self.params.grid_half_extent / spacing)) + 1
            g = (np.arange(n) - (n - 1) / 2) * spacing
            xx, yy = np.meshgrid(g, g, indexing='ij')
            zz = self.height(xx, yy)
            zmin, zmax = float(zz.min()), float(zz.max())
            shape = pb.createCollisionShape(
                pb.GEOM_HEIGHTFIELD, meshScale=[spacing, spacing, 1.0],
                heightfieldData=zz.ravel().tolist(), numHeightfieldRows=n,
                numHeightfieldColumns=n, flags=pb.GEOM_CONCAVE_INTERNAL_EDGE,
                physicsClientId=client)
            # Bullet centres a heightfield between its lowest and highest point.
            pos = [0.0, 0.0, 0.5 * (zmin + zmax)]
        return pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape,
                                  basePosition=pos, physicsClientId=client)
