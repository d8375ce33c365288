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
What a viewer draws of a World: its visual shapes at their simulated poses, the tip.

The shapes are the ``<visual>`` elements of the URDF the world was built
from (``mobman_sim.robot_description``): boxes, cylinders and spheres with
their colours, each in its link's frame. :class:`BodyPoses` reads the link
frames from PyBullet and returns every shape's world pose, the tip and the
sensor's rotation. It only reads PyBullet (forward kinematics of the
current state); the simulation is unchanged. No ROS here: ``mobman_ros.markers``
turns these into messages.
"""

from dataclasses import dataclass
import xml.etree.ElementTree as ET

import pybullet as pb

from .world import TOOL_LINK


@dataclass(frozen=True)
class Shape:
    """
    One visual shape of a link.

    ``kind`` is 'box', 'cylinder' or 'sphere'; ``scale`` its extent along its
    own x, y, z (m: a box's size; a cylinder's diameter, diameter, length
    along z; a sphere's diameter three times), as a viewer's marker scales
    it; ``xyz`` and ``quat`` (x, y, z, w) its pose in the link frame;
    ``rgba`` its colour.
    """

    link: str
    kind: str
    scale: tuple
    xyz: tuple
    quat: tuple
    rgba: tuple


def _floats(text, default):
    return tuple(float(v) for v in text.split()) if text else default


def _geometry(geometry):
    """Return (kind, scale) of a URDF <geometry>, or None for a mesh."""
    for child in geometry:
        if child.tag == 'box':
            return 'box', _floats(child.get('size'), (0.0, 0.0, 0.0))
        if child.tag == 'cylinder':
            d = 2.0 * float(child.get('radius'))
            return 'cylinder', (d, d, float(child.get('length')))
        if child.tag == 'sphere':
            d = 2.0 * float(child.get('radius'))
            return 'sphere', (d, d, d)
    return None


def urdf_shapes(urdf):
    """Return the Shapes of the ``<visual>`` elements of URDF text, in document order."""
    root = ET.fromstring(urdf)
    colours = {}
    for m in root.iter('material'):
        colour = m.find('color')
        if m.get('name') and colour is not None:
            colours[m.get('name')] = _floats(colour.get('rgba'), (0.7, 0.7, 0.7, 1.0))
    shapes = []
    for link in root.findall('link'):
        for visual in link.findall('visual'):
            geometry = _geometry(visual.find('geometry'))
            if geometry is None:
                continue
            origin = visual.find('origin')
            xyz = _floats(origin.get('xyz') if origin is not None else '', (0.0, 0.0, 0.0))
            rpy = _floats(origin.get('rpy') if origin is not None else '', (0.0, 0.0, 0.0))
            material = visual.find('material')
            rgba = (0.7, 0.7, 0.7, 1.0)
            if material is not None:
                colour = material.find('color')
                rgba = (_floats(colour.get('rgba'), rgba) if colour is not None
                        else colours.get(material.get('name'), rgba))
            shapes.append(Shape(link.get('name'), geometry[0], geometry[1], xyz,
                                tuple(pb.getQuaternionFromEuler(rpy)), rgba))
    return tuple(shapes)


def base_inertial_xyz(urdf):
    """Return the base link's inertial origin (its COM in its own frame) from URDF text."""
    root = ET.fromstring(urdf)
    base = root.find('link')
    origin = base.find('inertial/origin') if base is not None else None
    return _floats(origin.get('xyz') if origin is not None else '', (0.0, 0.0, 0.0))


class BodyPoses:
    """The world poses of a World's visual shapes, its tip and its sensor frame."""

    def __init__(self, world, urdf):
        """Take the shapes of ``urdf`` (the text the world was built from)."""
        self.world = world
        self.shapes = urdf_shapes(urdf)
        self._base = next(iter(ET.fromstring(urdf).findall('link'))).get('name')
        self._base_com = base_inertial_xyz(urdf)
        links = sorted({s.link for s in self.shapes if s.link != self._base}
                       | {TOOL_LINK}, key=lambda n: world.link_index[n])
        self._links = links
        self._indices = [world.link_index[n] for n in links]
        self._tool_length = float(world.scenario.robot.tool_length)

    def link_frames(self):
        """Return {link: (position, quaternion)}: each link frame in the world."""
        w = self.world
        cid, rid = w.client_id, w.robot_id
        com, orn = pb.getBasePositionAndOrientation(rid, physicsClientId=cid)
        inv = pb.invertTransform(self._base_com, (0.0, 0.0, 0.0, 1.0))
        frames = {self._base: pb.multiplyTransforms(com, orn, inv[0], inv[1])}
        states = pb.getLinkStates(rid, self._indices, computeForwardKinematics=1,
                                  physicsClientId=cid)
        for name, state in zip(self._links, states):
            frames[name] = (state[4], state[5])
        return frames

    def read(self):
        """
        Return (shape poses, tip, sensor quaternion) of the current state.

        shape poses: one (position, quaternion) per Shape, in order; tip: the
        tip point (the far point of the tool, ``tool_length`` beyond the
        sensor along its z axis); the sensor frame's quaternion (x, y, z, w).
        """
        frames = self.link_frames()
        poses = [pb.multiplyTransforms(*frames[s.link], s.xyz, s.quat) for s in self.shapes]
        sensor_pos, sensor_orn = frames[TOOL_LINK]
        tip = pb.multiplyTransforms(sensor_pos, sensor_orn, (0.0, 0.0, self._tool_length),
                                    (0.0, 0.0, 0.0, 1.0))[0]
        return poses, tip, sensor_orn


def rotate(quat, v):
    """Return vector ``v`` rotated by the unit quaternion ``quat`` (x, y, z, w)."""
    x, y, z, w = quat
    vx, vy, vz = v
    # v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    return (vx + 2.0 * (w * cx + y * cz - z * cy),
            vy + 2.0 * (w * cy + z * cx - x * cz),
            vz + 2.0 * (w * cz + x * cy - y * cx))


def contact_force(sensor_quat, sensor_force, tool_mass, gravity):
    """
    Return the contact force on the tip (world frame) from the sensor's reading.

    The sensor reads what the tool applies to it, in its own frame: the
    contact force and the tool's weight (tool at rest), as in
    mobman_control.measurement.
    """
    fx, fy, fz = rotate(sensor_quat, sensor_force)
    return fx, fy, fz + tool_mass * gravity


def ring_radii(surface_params, margin=0.3):
    """Return (inner, outer) radius of the band the tip runs on, widened by ``margin`` m."""
    return (max(0.0, surface_params.fit_rho_min - margin),
            surface_params.fit_rho_max + margin)
