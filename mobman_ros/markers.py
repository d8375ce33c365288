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
visualization_msgs markers of the robot, its contact and the surface.

Small builders, one per kind of marker (a body shape, a sphere, an arrow, a
line strip, a triangle list, a deletion), the vertices of a surface patch
from any height function, and two assemblies:

* :class:`SimMarkers`: what the simulator publishes on ``~/markers``: the
  robot's visual shapes at their simulated poses (``bodies``), the tip
  (``tip``), the measured contact force as an arrow (``contact_force``),
  the travelled path of the axle centre (``path``, line strips of at most
  :data:`PATH_CHUNK` points) and the band of the surface the tip runs on,
  as the simulator has it (``surface``, a triangle list).
* :func:`desired_path_marker` and :func:`estimated_surface_marker`: what a
  controller can publish beside them (its desired path, its estimate of
  the surface).

Every marker is in one frame (the odometry frame: the simulator's world)
and never expires: a viewer keeps the last one of each namespace and id.
The unchanging and the long ones (the surface, the finished pieces of the
path) are sent again only every ``refresh`` seconds, for a viewer that
starts late; the others with every frame.
"""

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker
from visualization_msgs.msg import MarkerArray

#: Marker type of each mobman_sim.visuals.Shape kind.
SHAPE_TYPES = {'box': Marker.CUBE, 'cylinder': Marker.CYLINDER, 'sphere': Marker.SPHERE}

#: Points of one line strip of the travelled path (a new one starts when it is full):
#: the strip being drawn is sent with every frame, so it is kept short.
PATH_CHUNK = 50
#: Line strips of the path kept (older ones are deleted): 40 x 50 points, 40 m.
PATH_CHUNKS = 40
#: The path gets a new point when the axle centre has moved this far (m).
PATH_SPACING = 0.02
#: Sim seconds between two sends of the surface and the finished strips of the path.
REFRESH = 5.0
#: Length of the force arrow per newton (m/N): the paper's 10 N is 0.2 m.
FORCE_SCALE = 0.02

TIP_RGBA = (0.9, 0.1, 0.1, 1.0)
FORCE_RGBA = (0.9, 0.1, 0.6, 1.0)
PATH_RGBA = (0.1, 0.7, 0.2, 1.0)
DESIRED_RGBA = (0.9, 0.8, 0.1, 1.0)
SURFACE_RGBA = (0.55, 0.6, 0.7, 0.6)
ESTIMATE_RGBA = (0.9, 0.6, 0.2, 0.4)


def colour(rgba):
    """Return a std_msgs/ColorRGBA of (r, g, b, a)."""
    r, g, b, a = (float(v) for v in rgba)
    return ColorRGBA(r=r, g=g, b=b, a=a)


def point(xyz):
    """Return a geometry_msgs/Point of (x, y, z)."""
    x, y, z = xyz
    return Point(x=float(x), y=float(y), z=float(z))


def points(xyz_rows):
    """Return geometry_msgs/Points of rows of (x, y, z) (a list, or an (n, 3) array)."""
    rows = xyz_rows.tolist() if hasattr(xyz_rows, 'tolist') else xyz_rows
    return [Point(x=float(x), y=float(y), z=float(z)) for x, y, z in rows]


def stamp_of(t):
    """Return a builtin_interfaces/Time of sim time ``t`` (s)."""
    sec, nanosec = divmod(int(round(t * 1e9)), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def marker(frame, ns, marker_id, kind, rgba=None, scale=(1.0, 1.0, 1.0)):
    """Return a Marker (ADD, never expiring) of type ``kind`` in ``frame``."""
    m = Marker(ns=ns, id=int(marker_id), type=kind, action=Marker.ADD)
    m.header.frame_id = frame
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = (float(v) for v in scale)
    if rgba is not None:
        m.color = colour(rgba)
    return m


def set_pose(m, position, quat=(0.0, 0.0, 0.0, 1.0)):
    """Set the pose of marker ``m`` to ``position`` (x, y, z) and ``quat`` (x, y, z, w)."""
    p, o = m.pose.position, m.pose.orientation
    p.x, p.y, p.z = position
    o.x, o.y, o.z, o.w = quat


def shape_marker(shape, frame, marker_id, ns='bodies'):
    """Return the Marker of a mobman_sim.visuals.Shape (its pose still to be set)."""
    return marker(frame, ns, marker_id, SHAPE_TYPES[shape.kind], shape.rgba, shape.scale)


def sphere_marker(position, diameter, rgba, frame, ns, marker_id=0):
    """Return a sphere of ``diameter`` at ``position``."""
    m = marker(frame, ns, marker_id, Marker.SPHERE, rgba, (diameter,) * 3)
    set_pose(m, position)
    return m


def arrow_marker(start, vector, frame, ns, marker_id=0, rgba=FORCE_RGBA, shaft=0.02):
    """Return an arrow from ``start`` along ``vector`` (both (x, y, z), m)."""
    m = marker(frame, ns, marker_id, Marker.ARROW, rgba, (shaft, 2.0 * shaft, 2.0 * shaft))
    set_arrow(m, start, vector)
    return m


def set_arrow(m, start, vector):
    """Put arrow marker ``m`` from ``start`` along ``vector``."""
    end = tuple(s + v for s, v in zip(start, vector))
    m.points = [point(start), point(end)]


def line_strip_marker(xyz_rows, frame, ns, marker_id=0, rgba=PATH_RGBA, width=0.02):
    """Return a line strip through the points ``xyz_rows`` (at least two to be drawn)."""
    m = marker(frame, ns, marker_id, Marker.LINE_STRIP, rgba, (width, 0.0, 0.0))
    m.points = points(xyz_rows)
    return m


def triangle_list_marker(vertices, frame, ns, marker_id=0, rgba=SURFACE_RGBA):
    """Return a triangle list: ``vertices`` (3 n rows of x, y, z) are n triangles."""
    if len(vertices) % 3:
        raise ValueError(f'a triangle list needs a multiple of 3 vertices, got {len(vertices)}')
    m = marker(frame, ns, marker_id, Marker.TRIANGLE_LIST, rgba)
    m.points = points(vertices)
    return m


def delete_marker(frame, ns, marker_id):
    """Return the deletion of marker ``ns``/``marker_id``."""
    m = marker(frame, ns, marker_id, Marker.LINE_STRIP)
    m.action = Marker.DELETE
    return m


def delete_all_marker(frame):
    """Return a DELETEALL (a viewer forgets every marker of this publisher)."""
    m = marker(frame, '', 0, Marker.CUBE)
    m.action = Marker.DELETEALL
    return m


def _triangles(height, grid):
    """Return the vertices of two triangles per cell of a grid of (x, y) rows x cols."""
    out = []
    for i in range(len(grid) - 1):
        a_row, b_row = grid[i], grid[i + 1]
        for j in range(len(a_row) - 1):
            a, b, c, d = a_row[j], a_row[j + 1], b_row[j + 1], b_row[j]
            out += (a, b, c, a, c, d)
    return [(x, y, float(height(x, y))) for x, y in out]


def patch_vertices(height, centre, half, cells):
    """
    Return the triangles of a square patch of surface ``height(x, y)``.

    The square has side 2 ``half`` (m) around ``centre`` (x, y), ``cells``
    by ``cells`` cells of two triangles each (6 cells^2 vertices).
    """
    if cells < 1 or not half > 0.0:
        raise ValueError(f'a patch needs cells >= 1 and half > 0, got {cells}, {half}')
    cx, cy = centre
    step = 2.0 * half / cells
    grid = [[(cx - half + i * step, cy - half + j * step) for j in range(cells + 1)]
            for i in range(cells + 1)]
    return _triangles(height, grid)


def ring_vertices(height, inner, outer, sectors=72, rings=3, centre=(0.0, 0.0)):
    """
    Return the triangles of the band inner <= rho <= outer of surface ``height(x, y)``.

    ``sectors`` around, ``rings`` across, two triangles per cell, rho
    measured from ``centre``: the band a tip runs on around a surface's
    axis.
    """
    if sectors < 3 or rings < 1 or not 0.0 <= inner < outer:
        raise ValueError('a ring needs sectors >= 3, rings >= 1 and 0 <= inner < outer, '
                         f'got {sectors}, {rings}, {inner}, {outer}')
    cx, cy = centre
    grid = []
    for k in range(rings + 1):
        rho = inner + (outer - inner) * k / rings
        grid.append([(cx + rho * math.cos(2.0 * math.pi * s / sectors),
                      cy + rho * math.sin(2.0 * math.pi * s / sectors))
                     for s in range(sectors + 1)])
    return _triangles(height, grid)


def desired_path_marker(xy_rows, frame, t=0.0, z=0.0, ns='desired_path', width=0.02):
    """
    Return a controller's desired base path as a line strip on the ground (height ``z``).

    ``xy_rows``: the path sampled as (x, y) rows (e.g. the desired circle at
    a few hundred instants); stamped with ``t`` (s).
    """
    m = line_strip_marker([(x, y, z) for x, y in xy_rows], frame, ns, 0, DESIRED_RGBA, width)
    m.header.stamp = stamp_of(t)
    return m


def estimated_surface_marker(height, frame, inner, outer, t=0.0, ns='estimated_surface',
                             centre=(0.0, 0.0)):
    """
    Return a controller's estimate of the surface as a triangle list over a band.

    ``height(x, y)``: the estimated surface's height (e.g. the paraboloid of
    alpha_hat, c - alpha_hat (x^2 + y^2)); the band inner <= rho <= outer
    around ``centre``; stamped with ``t`` (s).
    """
    m = triangle_list_marker(ring_vertices(height, inner, outer, centre=centre), frame, ns,
                             0, ESTIMATE_RGBA)
    m.header.stamp = stamp_of(t)
    return m


class SimMarkers:
    """
    The simulator's MarkerArray, one frame at a time.

    bodies: the mobman_sim.visuals.Shapes of the robot; surface: the
    vertices of the surface patch (a triangle list, sent at the first frame
    and every ``refresh`` s of sim time); frame: the frame of every marker.
    The markers are built once and their poses changed in place.
    """

    def __init__(self, shapes, frame, surface=(), refresh=REFRESH, tip_diameter=0.05):
        """Build the markers of the shapes, the tip, the force arrow and the surface."""
        self.frame = frame
        self.refresh = float(refresh)
        self.bodies = [shape_marker(s, frame, i) for i, s in enumerate(shapes)]
        self.tip = sphere_marker((0.0, 0.0, 0.0), tip_diameter, TIP_RGBA, frame, 'tip')
        self.force = arrow_marker((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), frame, 'contact_force')
        self.surface = (triangle_list_marker(surface, frame, 'surface')
                        if len(surface) else None)
        self._strips = []                 # finished line strips of the path, oldest first
        self._strip = None                # the strip being drawn
        self._next_id = 0                 # id of the next strip
        self.reset()

    def reset(self):
        """Forget the path (a reset of the world): its strips are deleted with the next frame."""
        old = self._strips + ([self._strip] if self._strip is not None else [])
        self._deleted = [delete_marker(self.frame, 'path', m.id) for m in old]
        self._strips = []
        self._strip = self._new_strip()
        self._points = []                 # its Points
        self._last_xy = None
        self._refreshed_at = None
        self._sent = []                   # markers to send with the next frame only

    def _new_strip(self):
        m = marker(self.frame, 'path', self._next_id, Marker.LINE_STRIP, PATH_RGBA,
                   (0.02, 0.0, 0.0))
        self._next_id += 1
        return m

    def frame_at(self, t, poses, tip, force, axle):
        """
        Return the MarkerArray of sim time ``t``.

        poses: one (position, quaternion) per shape; tip: (x, y, z); force:
        the contact force (N, world frame); axle: (x, y, z) of the axle centre.
        """
        stamp = stamp_of(t)
        out = []
        for m, (position, quat) in zip(self.bodies, poses):
            set_pose(m, position, quat)
            out.append(m)
        set_pose(self.tip, tip)
        set_arrow(self.force, tip, [FORCE_SCALE * f for f in force])
        out += (self.tip, self.force)
        out += self._path(axle)
        if self._refreshed_at is None or t < self._refreshed_at \
                or t - self._refreshed_at >= self.refresh - 1e-9:
            self._refreshed_at = t
            out += [m for m in self._strips if all(m is not o for o in out)]
            if self.surface is not None:
                out.append(self.surface)
        out += self._deleted
        self._deleted = []
        for m in out:
            m.header.stamp = stamp
        return MarkerArray(markers=out)

    def _path(self, axle):
        """Add the axle centre to the path if it moved; return the markers of the path to send."""
        x, y, z = axle
        last = self._last_xy
        if last is None or math.hypot(x - last[0], y - last[1]) >= PATH_SPACING:
            self._last_xy = (x, y)
            self._points.append(Point(x=float(x), y=float(y), z=float(z)))
            if len(self._points) >= PATH_CHUNK:
                self._finish_strip()
        out, self._sent = self._sent, []
        if len(self._points) > 1:
            self._strip.points = self._points
            out.append(self._strip)
        return out

    def _finish_strip(self):
        """Keep the full strip, start the next at its last point; drop the oldest if too many."""
        done = self._strip
        done.points = list(self._points)
        self._strips.append(done)
        self._sent.append(done)
        self._strip = self._new_strip()
        self._points = [self._points[-1]]
        if len(self._strips) > PATH_CHUNKS:
            old = self._strips.pop(0)
            self._deleted.append(delete_marker(self.frame, 'path', old.id))
