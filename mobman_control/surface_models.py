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
What the law assumes of its surface: Phi(chi; W) = z + S(x, y) W + C, linear in W.

The law never needs C (the height): only the normal, grad Phi = [S_x W,
S_y W, 1], and how it moves with W, the matrix S_Phi of (16)-(27) whose
columns are d grad / d W_k. The two models shipped have two unknowns each
and a diagonal S_Phi (column k moves only entry k of the gradient), so a
model gives the diagonal (s_x, s_y) at the tip's (x, y):

* ``Paraboloid(x0, y0)``: Phi = z - c + W1 (x - x0)^2 + W2 (y - y0)^2, the
  paper's surface (W1 = W2 = alpha) about a known centre; s = 2 (x - x0, y - y0).
* ``Plane()``: Phi = z - c + W1 x + W2 y, a plane of unknown tilt and height;
  s = (1, 1): W is the downhill slope along x and y.

The estimate W_hat is projected to ``bounds``: the law's surface_bounds for
the paraboloid's curvatures, the symmetric interval +-surface_bounds[1] for
the plane's slopes (which may have either sign).
"""

MODELS = ('paraboloid', 'plane')


class Paraboloid:
    """Phi = z - c + W1 (x - x0)^2 + W2 (y - y0)^2 about a known centre (x0, y0)."""

    kind = 'paraboloid'

    def __init__(self, center_x=0.0, center_y=0.0):
        """Keep the centre (m, odom frame)."""
        self.center = (float(center_x), float(center_y))

    def basis(self, cx, cy):
        """Return the diagonal of S_Phi at the tip (cx, cy): 2 (x - x0), 2 (y - y0)."""
        return 2.0 * (cx - self.center[0]), 2.0 * (cy - self.center[1])

    def bounds(self, lo, hi):
        """Return the projection interval of each W_hat entry: [lo, hi]."""
        return lo, hi

    def __eq__(self, other):
        """Equal models have the same kind and centre."""
        return type(self) is type(other) and self.center == other.center

    def __hash__(self):
        """Hash the kind and centre."""
        return hash((self.kind, self.center))

    def __repr__(self):
        """Name the model and its centre."""
        return f'Paraboloid(center={self.center})'


class Plane:
    """Phi = z - c + W1 x + W2 y: a plane of unknown tilt (W) and height (c)."""

    kind = 'plane'

    def basis(self, cx, cy):
        """Return the diagonal of S_Phi: (1, 1) everywhere."""
        return 1.0, 1.0

    def bounds(self, lo, hi):
        """Return the projection interval of each slope: [-hi, hi]."""
        return -hi, hi

    def __eq__(self, other):
        """All planes are one model."""
        return type(self) is type(other)

    def __hash__(self):
        """Hash the kind."""
        return hash(self.kind)

    def __repr__(self):
        """Name the model."""
        return 'Plane()'


def surface_model(kind, center_x=0.0, center_y=0.0):
    """Return the model named kind ('paraboloid' about (center_x, center_y), or 'plane')."""
    if kind == 'paraboloid':
        return Paraboloid(center_x, center_y)
    if kind == 'plane':
        return Plane()
    raise ValueError(f'surface.model: must be one of {", ".join(MODELS)}, got {kind!r}')
