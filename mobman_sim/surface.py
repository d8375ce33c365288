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
The work surface, exact and as simulated: the paper's paraboloid anywhere, or a plane.

``shape: paraboloid``: Phi = alpha ((x - x0)^2 + (y - y0)^2) + z - c about
(x0, y0) = (center_x, center_y), the paper's surface (its alpha and c are
the scenario's). ``shape: plane``: Phi = tilt_x (x - x0) + tilt_y (y - y0)
+ z - c, a plane falling by tilt_x per metre along x. Both are
Phi = z + S(x, y) W + C with W = (alpha, alpha) or (tilt_x, tilt_y): the
form the controller estimates (``true_w``).

The exact surface (``height``, ``normal``, ``phi``) is what the controller
assumes. PyBullet realises a paraboloid either as a large sphere primitive
whose height matches it exactly at two radii of the band the tip runs on
(``kind: sphere``), or sampled on a heightfield grid (``kind: heightfield``);
a plane is a box primitive whose top face is the plane (``kind: box``, exact)
or a heightfield (exact too, but its triangle edges jolt a sliding tip).
``sim_height`` / ``sim_normal`` describe the surface PyBullet actually has,
for measuring the mismatch.
"""

import math

import numpy as np


class Surface:
    """The surface of a scenario's ``surface`` section."""

    def __init__(self, params):
        """Keep the parameters and fit the sphere used for ``kind: sphere``."""
        self.params = params
        self.shape = getattr(params, 'shape', 'paraboloid')
        self.center = (float(getattr(params, 'center_x', 0.0)),
                       float(getattr(params, 'center_y', 0.0)))
        self.alpha = params.alpha
        self.tilt = (float(getattr(params, 'tilt_x', 0.0)), float(getattr(params, 'tilt_y', 0.0)))
        self.c = params.c
        self.kind = params.kind
        if self.shape == 'plane':
            return
        a, b = params.fit_rho_min ** 2, params.fit_rho_max ** 2
        delta = self.alpha * (b - a)
        # sqrt(R^2 - a) - sqrt(R^2 - b) = delta and their sum is (b - a)/delta.
        u = 0.5 * (1.0 / self.alpha + delta)
        v = 0.5 * (1.0 / self.alpha - delta)
        if v <= 0.0:
            raise ValueError('surface.alpha too large for a sphere fit on the band')
        self.sphere_radius = math.sqrt(u * u + a)
        self.sphere_centre_z = self.height(self.center[0] + params.fit_rho_min,
                                           self.center[1]) - u

    @property
    def true_w(self):
        """Return W of Phi = z + S W + C: (alpha, alpha) or (tilt_x, tilt_y)."""
        return (self.alpha, self.alpha) if self.shape == 'paraboloid' else self.tilt

    def _offsets(self, x, y):
        return np.asarray(x, float) - self.center[0], np.asarray(y, float) - self.center[1]

    def height(self, x, y):
        """Return the exact surface height z at (x, y)."""
        dx, dy = self._offsets(x, y)
        if self.shape == 'plane':
            return self.c - self.tilt[0] * dx - self.tilt[1] * dy
        return self.c - self.alpha * (np.square(dx) + np.square(dy))

    def phi(self, p):
        """Return Phi(p) (positive above the surface)."""
        p = np.asarray(p, dtype=float)
        return p[..., 2] - self.height(p[..., 0], p[..., 1])

    def gradient(self, p):
        """Return the gradient of Phi: [2 alpha dx, 2 alpha dy, 1] or [tilt_x, tilt_y, 1]."""
        p = np.asarray(p, dtype=float)
        dx, dy = self._offsets(p[..., 0], p[..., 1])
        if self.shape == 'plane':
            gx, gy = np.full_like(dx, self.tilt[0]), np.full_like(dy, self.tilt[1])
        else:
            gx, gy = 2 * self.alpha * dx, 2 * self.alpha * dy
        return np.stack([gx, gy, np.ones_like(dx)], axis=-1)

    def normal(self, x, y):
        """Return the exact unit normal of Phi, pointing up, at (x, y)."""
        g = self.gradient(np.stack([np.asarray(x, float), np.asarray(y, float),
                                    np.zeros_like(np.asarray(x, float))], axis=-1))
        return g / np.linalg.norm(g, axis=-1, keepdims=True)

    def sim_height(self, x, y):
        """Return the height of the surface as simulated (sphere or grid)."""
        if self.kind == 'sphere' and self.shape == 'paraboloid':
            dx, dy = self._offsets(x, y)
            return self.sphere_centre_z + np.sqrt(self.sphere_radius ** 2 - dx * dx - dy * dy)
        return self.height(x, y)

    def sim_normal(self, x, y):
        """Return the unit normal of the simulated surface at (x, y)."""
        if self.kind == 'sphere' and self.shape == 'paraboloid':
            dx, dy = self._offsets(x, y)
            h = np.sqrt(self.sphere_radius ** 2 - dx * dx - dy * dy)
            n = np.stack([dx, dy, h], axis=-1)
            return n / np.linalg.norm(n, axis=-1, keepdims=True)
        return self.normal(x, y)

    def create_body(self, pb, client):
        """Create the static surface body in PyBullet client ``client``."""
        cx, cy = self.center
        if self.kind == 'box':
            return self._create_box(pb, client)
        if self.kind == 'sphere' and self.shape == 'paraboloid':
            shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=self.sphere_radius,
                                            physicsClientId=client)
            pos = [cx, cy, self.sphere_centre_z]
        else:
            spacing = self.params.grid_spacing
            n = 2 * int(round(self.params.grid_half_extent / spacing)) + 1
            g = (np.arange(n) - (n - 1) / 2) * spacing
            xx, yy = np.meshgrid(g, g, indexing='xy')   # Bullet: x runs along a row
            zz = self.height(xx + cx, yy + cy)
            zmin, zmax = float(zz.min()), float(zz.max())
            shape = pb.createCollisionShape(
                pb.GEOM_HEIGHTFIELD, meshScale=[spacing, spacing, 1.0],
                heightfieldData=zz.ravel().tolist(), numHeightfieldRows=n,
                numHeightfieldColumns=n, flags=pb.GEOM_CONCAVE_INTERNAL_EDGE,
                physicsClientId=client)
            # Bullet centres a heightfield between its lowest and highest point.
            pos = [cx, cy, 0.5 * (zmin + zmax)]
        return pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape,
                                  basePosition=pos, physicsClientId=client)

    def _create_box(self, pb, client):
        """Create a plane as a thin box whose top face is the plane (exact, no grid edges)."""
        half, depth = self.params.grid_half_extent, 0.05
        n = self.normal(self.center[0], self.center[1])
        axis = np.cross([0.0, 0.0, 1.0], n)
        angle = math.acos(float(np.clip(n[2], -1.0, 1.0)))
        norm = float(np.linalg.norm(axis))
        if norm > 0.0:
            axis = axis / norm
        quat = [*(math.sin(0.5 * angle) * axis), math.cos(0.5 * angle)] if norm > 0.0 \
            else [0.0, 0.0, 0.0, 1.0]
        top = np.array([self.center[0], self.center[1], self.c])
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[half, half, depth],
                                        physicsClientId=client)
        return pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape,
                                  basePosition=(top - depth * n).tolist(),
                                  baseOrientation=quat, physicsClientId=client)
