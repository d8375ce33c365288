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
The geometry and the timing of a path through waypoints (no ROS, numpy only).

``Spline``: the natural cubic spline p(u) through the points, u the chord
length at the knots (C2: position, tangent and curvature are continuous),
with its arc length s(u) by composite Gauss-Legendre quadrature and the
inverse u(s) by Newton's method, so that the path is evaluated by arc length.

``TimeLaw``: s(t) from rest to rest, a quintic Hermite in t on a grid of s
(C2: s, s_dot, s_ddot continuous), planned with the classic two passes on
v(s) under v <= v_max, v^2 |kappa| <= a_lat and |dv/dt| <= a.
"""

import bisect
import math

import numpy as np

GAUSS_NODES, GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)
SUBINTERVALS = 16       # quadrature cells per spline segment, before refinement
QUAD_TOL = 1e-14        # arc-length error per cell, relative to the whole chord length
GRID_PER_SEGMENT = 64   # speed-profile cells per spline segment, before refinement
MAX_TURN = 0.02         # rad: the most the tangent turns over one speed-profile cell
REFINEMENTS = 20        # halvings of the cells at most


def cross(a, b):
    """Return the z component of a x b for planar vectors."""
    return a[0] * b[1] - a[1] * b[0]


def natural_cubic(u, y):
    """
    Return the coefficients (n-1, 4) of the natural cubic spline y(u).

    Segment k: y = c0 + c1 d + c2 d^2 + c3 d^3 with d = u - u_k; the second
    derivatives M solve the tridiagonal system of C2 continuity, M_0 = M_n = 0.
    """
    n = len(u)
    h = np.diff(u)
    m = np.zeros(n)
    if n > 2:
        a = np.zeros((n - 2, n - 2))
        rhs = 6.0 * (np.diff(y[1:]) / h[1:] - np.diff(y[:-1]) / h[:-1])
        for i in range(n - 2):
            a[i, i] = 2.0 * (h[i] + h[i + 1])
            if i > 0:
                a[i, i - 1] = h[i]
            if i < n - 3:
                a[i, i + 1] = h[i + 1]
        m[1:-1] = np.linalg.solve(a, rhs)
    c1 = np.diff(y) / h - h * (2.0 * m[:-1] + m[1:]) / 6.0
    return np.stack([y[:-1], c1, 0.5 * m[:-1], np.diff(m) / (6.0 * h)], axis=1)


class Spline:
    """The natural cubic spline through planar points, evaluated by arc length."""

    def __init__(self, points):
        """Fit the spline through ``points`` (an (n, 2) array, n >= 2, no repeats)."""
        p = np.asarray(points, dtype=float)
        self.knots = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
        self.coef = [natural_cubic(self.knots, p[:, 0]), natural_cubic(self.knots, p[:, 1])]
        self.cell_u, self.cell_seg, lengths = self._cells()
        self.cell_s = np.concatenate([[0.0], np.cumsum(lengths)])
        self.cell_g = [self.speed_u(u) for u in self.cell_u]
        self.length = float(self.cell_s[-1])

    def _cells(self):
        """
        Return the quadrature cells: start u, segment, length; the last u closes the list.

        Each segment starts with SUBINTERVALS cells; a cell whose Gauss rule
        differs from the sum over its halves by more than QUAD_TOL (relative to
        the chord) is halved, so the arc length is right where |p_u| varies fast.
        """
        starts, segs, lengths = [], [], []
        scale = QUAD_TOL * max(self.knots[-1], 1e-300)
        for k in range(len(self.knots) - 1):
            edges = np.linspace(self.knots[k], self.knots[k + 1], SUBINTERVALS + 1)
            todo = list(zip(edges[1:][::-1], edges[:-1][::-1]))
            while todo:
                b, a = todo.pop()
                m = 0.5 * (a + b)
                whole, left, right = (self._gauss(k, a, b), self._gauss(k, a, m),
                                      self._gauss(k, m, b))
                if abs(whole - left - right) > scale and b - a > 1e-9 * self.knots[-1]:
                    todo += [(b, m), (m, a)]
                    continue
                starts.append(a)
                segs.append(k)
                lengths.append(left + right)
        return np.array(starts + [self.knots[-1]]), segs + [len(self.knots) - 2], lengths

    def segment(self, u):
        """Return the index of the segment holding u."""
        return min(max(bisect.bisect_right(self.knots, u) - 1, 0), len(self.knots) - 2)

    def derivatives(self, u):
        """Return p, p_u, p_uu, p_uuu at u as four (x, y) tuples."""
        k = self.segment(u)
        d = float(u - self.knots[k])
        out = []
        for c0, c1, c2, c3 in (self.coef[0][k].tolist(), self.coef[1][k].tolist()):
            out.append((c0 + d * (c1 + d * (c2 + d * c3)),
                        c1 + d * (2.0 * c2 + 3.0 * d * c3),
                        2.0 * c2 + 6.0 * d * c3,
                        6.0 * c3))
        return tuple(zip(*out))

    def speed_u(self, u):
        """Return |p_u|, ds/du."""
        return math.hypot(*self.derivatives(u)[1])

    def _gauss(self, k, a, b):
        """Return the arc length from u = a to u = b within segment k: Gauss-Legendre."""
        half = 0.5 * (b - a)
        d = (a + half) + half * GAUSS_NODES - self.knots[k]
        c = (self.coef[0][k], self.coef[1][k])
        dxy = [ck[1] + d * (2.0 * ck[2] + 3.0 * d * ck[3]) for ck in c]
        return float(half * (np.hypot(*dxy) @ GAUSS_WEIGHTS))

    def _quad(self, j, u):
        """Return the arc length from the start of cell j to u (in the cell)."""
        return self._gauss(self.cell_seg[j], self.cell_u[j], u)

    def arc(self, u):
        """Return s(u), the arc length from the first point."""
        j = min(max(bisect.bisect_right(self.cell_u, u) - 1, 0), len(self.cell_u) - 2)
        return float(self.cell_s[j]) + self._quad(j, u)

    def param(self, s):
        """
        Return u(s): Newton's method on s(u) = s.

        The first guess is the cubic Hermite of u(s) on the cell, du/ds = 1/|p_u|
        at both ends.
        """
        s = min(max(s, 0.0), self.length)
        j = min(max(bisect.bisect_right(self.cell_s, s) - 1, 0), len(self.cell_s) - 2)
        lo, hi = float(self.cell_u[j]), float(self.cell_u[j + 1])
        s0, h = float(self.cell_s[j]), float(self.cell_s[j + 1] - self.cell_s[j])
        x = (s - s0) / h
        m0, m1 = h / self.cell_g[j], h / self.cell_g[j + 1]
        u = lo + (hi - lo) * x * x * (3.0 - 2.0 * x) + m0 * x * (1.0 - x) ** 2 \
            + m1 * x * x * (x - 1.0)
        for _ in range(6):
            step = (s0 + self._quad(j, u) - s) / self.speed_u(u)
            u = min(max(u - step, lo), hi)
            if abs(step) < 1e-14 * (1.0 + abs(u)):
                break
        return u

    def geometry(self, s):
        """
        Return p, the unit tangent T, the curvature kappa and dkappa/ds at arc length s.

        kappa = (p_u x p_uu) / |p_u|^3; its derivative by u is divided by |p_u|.
        """
        p, d1, d2, d3 = self.derivatives(self.param(s))
        n = math.hypot(*d1)
        k = cross(d1, d2) / n ** 3
        dk = (cross(d1, d3) / n ** 3 - 3.0 * cross(d1, d2) * (d1[0] * d2[0] + d1[1] * d2[1])
              / n ** 5) / n
        return p, (d1[0] / n, d1[1] / n), k, dk


def heading_of(tangent):
    """Return theta with forward axis (-sin theta, cos theta) along ``tangent``."""
    return math.atan2(-tangent[0], tangent[1])


def planning_grid(spline, max_turn=MAX_TURN):
    """
    Return the u grid of the speed profile: GRID_PER_SEGMENT cells per segment, refined.

    A cell whose tangent turns by more than ``max_turn`` is halved until none
    does, so a sharp bend (a narrow peak of |kappa|) is resolved. The spline's
    knots stay grid points.
    """
    k = spline.knots
    cells = np.linspace(0.0, 1.0, GRID_PER_SEGMENT + 1)[:-1]
    u = np.concatenate([k[i] + cells * (k[i + 1] - k[i]) for i in range(len(k) - 1)] + [k[-1:]])
    for _ in range(REFINEMENTS):
        angle = np.unwrap([math.atan2(*tangent_u(spline, x)[::-1]) for x in u])
        wide = np.abs(np.diff(angle)) > max_turn
        if not wide.any():
            break
        u = np.sort(np.concatenate([u, 0.5 * (u[:-1] + u[1:])[wide]]))
    return u


def tangent_u(spline, u):
    """Return p_u at u."""
    return spline.derivatives(u)[1]


def curvature_u(spline, u):
    """Return kappa = (p_u x p_uu) / |p_u|^3 at u."""
    _, d1, d2, _ = spline.derivatives(u)
    return cross(d1, d2) / math.hypot(*d1) ** 3


def speed_limits(spline, u, speed, lateral_accel, yaw_rate):
    """
    Return s_i and v_max(s_i) on the grid u: speed, sqrt(a_lat / |kappa|), omega_max / |kappa|.

    |kappa| is the largest of the cell's two ends and its middle on either side.
    """
    s = np.array([spline.arc(x) for x in u])
    ends = np.abs([curvature_u(spline, x) for x in u])
    mids = np.abs([curvature_u(spline, x) for x in 0.5 * (u[:-1] + u[1:])])
    kappa = ends.copy()
    kappa[:-1] = np.maximum(kappa[:-1], mids)
    kappa[1:] = np.maximum(kappa[1:], mids)
    with np.errstate(divide='ignore'):
        v = np.minimum(speed, np.minimum(np.sqrt(lateral_accel / kappa), yaw_rate / kappa))
    return s, v


def two_passes(s, v_max, accel):
    """Return v(s_i) from rest to rest: v_{i+1}^2 <= v_i^2 + 2 a ds, forward and backward."""
    v = np.array(v_max, dtype=float)
    v[0] = v[-1] = 0.0
    ds = np.diff(s)
    for i in range(len(v) - 1):
        v[i + 1] = min(v[i + 1], math.sqrt(v[i] ** 2 + 2.0 * accel * ds[i]))
    for i in range(len(v) - 1, 0, -1):
        v[i - 1] = min(v[i - 1], math.sqrt(v[i] ** 2 + 2.0 * accel * ds[i - 1]))
    return v


def quintic(t_span, s0, v0, a0, s1, v1, a1):
    """Return c0..c5 of s(d) = sum c_k d^k matching s, v, a at d = 0 and d = t_span."""
    h = t_span
    m = np.array([[h ** 3, h ** 4, h ** 5],
                  [3 * h ** 2, 4 * h ** 3, 5 * h ** 4],
                  [6 * h, 12 * h ** 2, 20 * h ** 3]])
    rhs = [s1 - s0 - v0 * h - 0.5 * a0 * h * h, v1 - v0 - a0 * h, a1 - a0]
    return (float(s0), float(v0), 0.5 * float(a0), *np.linalg.solve(m, rhs).tolist())


class TimeLaw:
    """s(t) through the knots (s_i, v_i): quintic Hermite, C2, from rest to rest."""

    def __init__(self, s, v):
        """Time the knots (v linear in t per cell) and fit the quintics."""
        dt = 2.0 * np.diff(s) / (v[:-1] + v[1:])
        self.t = np.concatenate([[0.0], np.cumsum(dt)]).tolist()
        a = np.zeros(len(v))
        t = np.asarray(self.t)
        a[1:-1] = (v[2:] - v[:-2]) / (t[2:] - t[:-2])             # central estimate
        self.coef = [quintic(dt[i], s[i], v[i], a[i], s[i + 1], v[i + 1], a[i + 1])
                     for i in range(len(dt))]
        self.duration = float(self.t[-1])
        self.end = float(s[-1])

    def __call__(self, t):
        """Return s, s_dot, s_ddot at t; at rest at s = 0 before 0 and at the end after."""
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t >= self.duration:
            return self.end, 0.0, 0.0
        i = min(bisect.bisect_right(self.t, t) - 1, len(self.coef) - 1)
        c0, c1, c2, c3, c4, c5 = self.coef[i]
        d = t - self.t[i]
        s = c0 + d * (c1 + d * (c2 + d * (c3 + d * (c4 + d * c5))))
        v = c1 + d * (2 * c2 + d * (3 * c3 + d * (4 * c4 + d * 5 * c5)))
        a = 2 * c2 + d * (6 * c3 + d * (12 * c4 + d * 20 * c5))
        return s, v, a
