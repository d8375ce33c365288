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

* ``Polynomial(terms, x0, y0)``: any sum of the terms x2, y2, xy, x, y in
  (x - x0, y - y0), each with its unknown: a full S_Phi with m columns.

The estimate W_hat is projected to ``bounds``: the law's surface_bounds for
the paraboloid's curvatures, the symmetric interval +-surface_bounds[1] for
the plane's slopes and a polynomial's coefficients (which may have either
sign).
"""

import math

import numpy as np

MODELS = ('paraboloid', 'plane', 'polynomial')

#: The terms a polynomial surface may have, in (dx, dy) = (x - x0, y - y0): term ->
#: (its value, d/dx, d/dy), each a function of (dx, dy).
TERMS = {
    'x2': (lambda dx, dy: dx * dx, lambda dx, dy: 2.0 * dx, lambda dx, dy: 0.0),
    'y2': (lambda dx, dy: dy * dy, lambda dx, dy: 0.0, lambda dx, dy: 2.0 * dy),
    'xy': (lambda dx, dy: dx * dy, lambda dx, dy: dy, lambda dx, dy: dx),
    'x': (lambda dx, dy: dx, lambda dx, dy: 1.0, lambda dx, dy: 0.0),
    'y': (lambda dx, dy: dy, lambda dx, dy: 0.0, lambda dx, dy: 1.0),
}


class Paraboloid:
    """Phi = z - c + W1 (x - x0)^2 + W2 (y - y0)^2 about a known centre (x0, y0)."""

    kind = 'paraboloid'
    diagonal = True
    m = 2
    terms = ('x2', 'y2')        # the same surface as a polynomial (estimated_height)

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
    diagonal = True
    m = 2
    terms = ('x', 'y')
    center = (0.0, 0.0)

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


class Polynomial:
    """
    Phi = z - c + sum_k W_k T_k(x - x0, y - y0), the terms T_k chosen from TERMS.

    Any surface that is linear in its unknowns, as far as a polynomial of
    degree two about a known centre goes: 'x2 y2' is the paraboloid with two
    curvatures, 'x2 y2 xy' lets its axes turn, 'x y' is the plane, 'x2 y2 x y'
    a paraboloid whose centre is known only roughly. S_Phi is full (2 x m), so
    the law estimates W with the general m x m solve (law_terms, *_general).
    """

    kind = 'polynomial'
    diagonal = False

    def __init__(self, terms, center_x=0.0, center_y=0.0):
        """Check the terms (names of TERMS, each once, at least one) and keep the centre."""
        names = terms.split() if isinstance(terms, str) else list(terms)
        bad = [t for t in names if t not in TERMS]
        if not names or bad or len(set(names)) != len(names):
            raise ValueError(f'surface.terms: a list of distinct terms out of '
                             f'{", ".join(TERMS)}, got {terms!r}')
        self.terms = tuple(names)
        self.m = len(names)
        self.center = (float(center_x), float(center_y))
        self._rows = tuple(TERMS[t][1:] for t in names)

    def rows(self, cx, cy):
        """Return the two rows of S_Phi at the tip: (d grad_x / d W, d grad_y / d W)."""
        dx, dy = cx - self.center[0], cy - self.center[1]
        return (tuple(fx(dx, dy) for fx, _ in self._rows),
                tuple(fy(dx, dy) for _, fy in self._rows))

    def bounds(self, lo, hi):
        """Return the projection interval of each W entry: [-hi, hi] (signs unknown)."""
        return -hi, hi

    def __eq__(self, other):
        """Equal models have the same terms and centre."""
        return type(self) is type(other) and (self.terms, self.center) == \
            (other.terms, other.center)

    def __hash__(self):
        """Hash the terms and centre."""
        return hash((self.kind, self.terms, self.center))

    def __repr__(self):
        """Name the model, its terms and centre."""
        return f'Polynomial({" ".join(self.terms)!r}, center={self.center})'


def estimated_height(model, w, through):
    """
    Return z(x, y) of the estimated surface through the point ``through`` (x, y, z).

    The law never estimates the height C; a drawing of its estimate takes the
    surface through a point it touched (the tip's last contact).
    """
    values = [TERMS[t][0] for t in model.terms]
    x0, y0 = model.center
    tx, ty, tz = through

    def phi_part(x, y):
        return sum(wk * value(x - x0, y - y0) for wk, value in zip(w, values))

    base = tz + phi_part(tx, ty)
    return lambda x, y: base - phi_part(x, y)


def incline(height, x, y, step=1e-4):
    """Return sin(phi) at (x, y) of a height function: phi the normal's angle from the vertical."""
    gx = (float(height(x + step, y)) - float(height(x - step, y))) / (2.0 * step)
    gy = (float(height(x, y + step)) - float(height(x, y - step))) / (2.0 * step)
    slope = math.hypot(gx, gy)
    return slope / math.sqrt(1.0 + slope * slope)


def spectral_norm(rows):
    """Return the largest singular value of the 2 x m matrix with the two rows."""
    a, b = rows
    aa = sum(v * v for v in a)
    bb = sum(v * v for v in b)
    ab = sum(u * v for u, v in zip(a, b))
    half = 0.5 * (aa + bb)
    return math.sqrt(half + math.sqrt(max(half * half - (aa * bb - ab * ab), 0.0)))


def rate_from_force_general(rows, grad_norm, n, lam, e_f, gain):
    """
    Return the damped Gauss-Newton rate of W_hat (m entries) on 0.5 |n(W) lambda - F|^2.

    As law_terms.surface_rate_from_force with a full S_Phi: J = lambda (I -
    n n^T) [S_Phi; 0] / |grad| (3 x m), rate = -gain (J^T J + eps I)^-1 J^T e_f,
    eps 1 % of the mean eigenvalue of J^T J.
    """
    n = np.asarray(n)
    s_phi = np.vstack([rows[0], rows[1], np.zeros(len(rows[0]))])
    jac = lam * (np.eye(3) - np.outer(n, n)) @ s_phi / grad_norm
    jtj = jac.T @ jac
    m = jtj.shape[0]
    jtj += (0.01 * np.trace(jtj) / m + 1e-12) * np.eye(m)
    return tuple((-gain * np.linalg.solve(jtj, jac.T @ np.asarray(e_f))).tolist())


def surface_model(kind, center_x=0.0, center_y=0.0, terms='x2 y2'):
    """Return the model named kind: paraboloid or polynomial (terms) about the centre, or plane."""
    if kind == 'paraboloid':
        return Paraboloid(center_x, center_y)
    if kind == 'plane':
        return Plane()
    if kind == 'polynomial':
        return Polynomial(terms, center_x, center_y)
    raise ValueError(f'surface.model: must be one of {", ".join(MODELS)}, got {kind!r}')
