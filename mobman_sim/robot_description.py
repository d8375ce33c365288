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
Generate the robot's URDF from a scenario's robot section (no xacro).

Frames (see docs/architecture.md and docs/model.md):

- ``base_link``: origin at the axle centre, at wheel-centre height; x forward,
  y left, z up. Its inertial origin (the chassis COM) is offset forward.
- ``wheel_left_link`` / ``wheel_right_link``: continuous joints about +y, so a
  positive rotation rolls the platform forward. Visual: a cylinder; collision:
  a sphere of the wheel radius (``wheel_collision: sphere``), so the ground
  contact stays under the wheel centre, or the cylinder itself.
- ``caster_*_link``: fixed sphere casters (frictionless in the world).
- ``arm_link_1``: ``arm_joint_1`` about z; its x axis is the arm direction
  ``a``, so the joint value is the paper's theta1 (pi/2 points forward).
- ``arm_link_2``: ``arm_joint_2`` about y; its z axis is the stroke direction
  ``cos(theta2) a - sin(theta2) z``.
- ``arm_link_3``: ``arm_joint_3`` prismatic along z, origin at the sensor.
- ``tip_ft_sensor``: fixed joint ``tip_ft_sensor_joint`` from link 3 to the
  tool, axes aligned with link 3; the tool ends in a sphere whose far point
  is ``tool_length`` beyond the sensor.
"""

import math


def _f(v):
    return repr(float(v))


def _xyz(x, y, z):
    return '%s %s %s' % (_f(x), _f(y), _f(z))


def _inertial(mass, com, ixx, iyy, izz):
    return ('    <inertial>\n'
            '      <origin xyz="%s" rpy="0 0 0"/>\n'
            '      <mass value="%s"/>\n'
            '      <inertia ixx="%s" ixy="0" ixz="0" iyy="%s" iyz="0" izz="%s"/>\n'
            '    </inertial>\n') % (_xyz(*com), _f(mass), _f(ixx), _f(iyy), _f(izz))


def _shape(tag, geometry, xyz=(0, 0, 0), rpy=(0, 0, 0), material=None):
    mat = '      <material name="%s"/>\n' % material if material else ''
    return ('    <%s>\n'
            '      <origin xyz="%s" rpy="%s"/>\n'
            '      <geometry>%s</geometry>\n'
            '%s'
            '    </%s>\n') % (tag, _xyz(*xyz), _xyz(*rpy), geometry, mat, tag)


def _box(sx, sy, sz):
    return '<box size="%s"/>' % _xyz(sx, sy, sz)


def _cyl(radius, length):
    return '<cylinder radius="%s" length="%s"/>' % (_f(radius), _f(length))


def _sphere(radius):
    return '<sphere radius="%s"/>' % _f(radius)


def _link(name, inertial, shapes):
    return '  <link name="%s">\n%s%s  </link>\n' % (name, inertial, ''.join(shapes))


def _joint(name, kind, parent, child, xyz, rpy=(0, 0, 0), axis=None, limit=None):
    out = '  <joint name="%s" type="%s">\n' % (name, kind)
    out += '    <parent link="%s"/>\n    <child link="%s"/>\n' % (parent, child)
    out += '    <origin xyz="%s" rpy="%s"/>\n' % (_xyz(*xyz), _xyz(*rpy))
    if axis is not None:
        out += '    <axis xyz="%s"/>\n' % _xyz(*axis)
    if limit is not None:
        lo, hi, effort, vel = limit
        out += ('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>\n'
                % (_f(lo), _f(hi), _f(effort), _f(vel)))
    return out + '  </joint>\n'


def platform_layout(robot):
    """
    Return the platform's parts as (name, mass, (x, y, z)) in base_link.

    The chassis entry is the chassis COM; wheels and casters at their centres.
    """
    r = robot
    z_front = -(r.wheel_radius - r.caster_radius)
    z_rear = z_front + r.rear_caster_clearance
    chassis_mass = r.platform_mass - 2 * r.wheel_mass - 4 * r.caster_mass
    return [
        ('chassis', chassis_mass, (r.chassis_com_x, 0.0, 0.0)),
        ('wheel_left', r.wheel_mass, (0.0, r.half_axle, 0.0)),
        ('wheel_right', r.wheel_mass, (0.0, -r.half_axle, 0.0)),
        ('caster_front_left', r.caster_mass, (r.front_caster_x, r.front_caster_y, z_front)),
        ('caster_front_right', r.caster_mass, (r.front_caster_x, -r.front_caster_y, z_front)),
        ('caster_rear_left', r.caster_mass, (r.rear_caster_x, r.rear_caster_y, z_rear)),
        ('caster_rear_right', r.caster_mass, (r.rear_caster_x, -r.rear_caster_y, z_rear)),
    ]


def platform_com(robot):
    """Return the platform COM (chassis, wheels, casters) in base_link."""
    parts = platform_layout(robot)
    m = sum(p[1] for p in parts)
    return tuple(sum(p[1] * p[2][i] for p in parts) / m for i in range(3))


def wheel_inertia(robot):
    """Return (i_axial, i_transverse) of one wheel, a uniform disc."""
    m, rad, w = robot.wheel_mass, robot.wheel_radius, robot.wheel_width
    return 0.5 * m * rad ** 2, m * (3 * rad ** 2 + w ** 2) / 12.0


def chassis_inertia(robot):
    """
    Return (ixx, iyy, izz) of the chassis about its COM.

    izz is chosen so that the whole platform (chassis, wheels, casters) has
    yaw inertia ``platform_yaw_inertia`` about the platform COM; ixx and iyy
    keep the proportions of the chassis box and satisfy the triangle
    inequality.
    """
    r = robot
    cx, cy, _ = platform_com(r)
    i_axial, i_trans = wheel_inertia(r)
    rest = 0.0
    for name, m, (x, y, _z) in platform_layout(r):
        if name == 'chassis':
            rest += m * ((x - cx) ** 2 + (y - cy) ** 2)
        elif name.startswith('wheel'):
            rest += i_trans + m * ((x - cx) ** 2 + (y - cy) ** 2)
        else:
            rest += 0.4 * m * r.caster_radius ** 2 + m * ((x - cx) ** 2 + (y - cy) ** 2)
    izz = r.platform_yaw_inertia - rest
    if izz <= 0.0:
        raise ValueError('robot.platform_yaw_inertia %.4f is below what the wheels '
                         'and casters alone give (%.4f)' % (r.platform_yaw_inertia, rest))
    L, W, T = r.chassis_length, r.chassis_width, r.chassis_thickness
    ixx = izz * (W ** 2 + T ** 2) / (L ** 2 + W ** 2)
    iyy = izz * (L ** 2 + T ** 2) / (L ** 2 + W ** 2)
    return ixx, iyy, izz


def link_inertias(robot):
    """Return {link: (mass, com, ixx, iyy, izz)} for the arm and the tool."""
    r = robot
    i2 = r.link2_inertia - r.link2_mass * r.l2 ** 2
    if i2 <= 0.0:
        raise ValueError('robot.link2_inertia must exceed m2 l2^2')
    tip_centre = r.tool_length - r.tip_radius
    return {
        'arm_link_1': (r.link1_mass, (0.0, 0.0, r.l1), 0.6 * r.link1_inertia,
                       0.6 * r.link1_inertia, r.link1_inertia),
        'arm_link_2': (r.link2_mass, (0.0, 0.0, r.l2), i2, i2, 0.02 * r.link2_inertia),
        'arm_link_3': (r.link3_mass, (0.0, 0.0, -0.5 * r.stroke), r.link3_inertia,
                       r.link3_inertia, 0.02 * r.link3_inertia),
        'tool': (r.tool_mass, (0.0, 0.0, tip_centre), 1e-4, 1e-4, 1e-5),
    }


def generate_urdf(robot, name='mobman'):
    """Return the URDF text of the robot described by a ``RobotParams``."""
    r = robot
    out = ['<?xml version="1.0"?>\n',
           '<!-- Generated by mobman_sim.robot_description; do not edit. -->\n',
           '<robot name="%s">\n' % name,
           '  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>\n',
           '  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>\n',
           '  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>\n',
           '  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>\n']
    layout = {p[0]: p for p in platform_layout(r)}
    ch = layout['chassis']
    cixx, ciyy, cizz = chassis_inertia(r)
    box_x = r.chassis_length / 2.0 - r.chassis_rear
    out.append(_link('base_link', _inertial(ch[1], ch[2], cixx, ciyy, cizz), [
        _shape('visual', _box(r.chassis_length, r.chassis_width, r.chassis_thickness),
               (box_x, 0, 0), material='grey'),
        _shape('collision', _box(r.chassis_length, r.chassis_width, r.chassis_thickness),
               (box_x, 0, 0)),
    ]))
    i_axial, i_trans = wheel_inertia(r)
    for side in ('left', 'right'):
        _, m, pos = layout['wheel_' + side]
        cyl = _cyl(r.wheel_radius, r.wheel_width)
        rpy = (math.pi / 2, 0, 0)
        if r.wheel_collision == 'sphere':
            collision = _shape('collision', _sphere(r.wheel_radius))
        else:
            collision = _shape('collision', cyl, rpy=rpy)
        out.append(_link('wheel_%s_link' % side,
                         _inertial(m, (0, 0, 0), i_trans, i_axial, i_trans), [
                             _shape('visual', cyl, rpy=rpy, material='dark'), collision]))
        out.append(_joint('wheel_%s_joint' % side, 'continuous', 'base_link',
                          'wheel_%s_link' % side, pos, axis=(0, 1, 0),
                          limit=(0, 0, 1000.0, 1000.0)))
    ic = 0.4 * r.caster_mass * r.caster_radius ** 2
    for corner in ('front_left', 'front_right', 'rear_left', 'rear_right'):
        _, m, pos = layout['caster_' + corner]
        sph = _sphere(r.caster_radius)
        out.append(_link('caster_%s_link' % corner, _inertial(m, (0, 0, 0), ic, ic, ic), [
            _shape('visual', sph, material='dark'), _shape('collision', sph)]))
        out.append(_joint('caster_%s_joint' % corner, 'fixed', 'base_link',
                          'caster_%s_link' % corner, pos))
    arm = link_inertias(r)
    m, com, ixx, iyy, izz = arm['arm_link_1']
    col1 = _cyl(0.04, 2 * r.l1)
    out.append(_link('arm_link_1', _inertial(m, com, ixx, iyy, izz), [
        _shape('visual', col1, (0, 0, r.l1), material='blue'),
        _shape('collision', col1, (0, 0, r.l1))]))
    out.append(_joint('arm_joint_1', 'continuous', 'base_link', 'arm_link_1',
                      (r.arm_offset, 0.0, r.arm_base_height - r.wheel_radius),
                      rpy=(0, 0, -math.pi / 2), axis=(0, 0, 1),
                      limit=(0, 0, 1000.0, 1000.0)))
    m, com, ixx, iyy, izz = arm['arm_link_2']
    col2 = _cyl(0.03, 2 * r.l2)
    out.append(_link('arm_link_2', _inertial(m, com, ixx, iyy, izz), [
        _shape('visual', col2, (0, 0, r.l2), material='blue'),
        _shape('collision', col2, (0, 0, r.l2))]))
    out.append(_joint('arm_joint_2', 'revolute', 'arm_link_1', 'arm_link_2',
                      (0, 0, 2 * r.l1), rpy=(0, math.pi / 2, 0), axis=(0, 1, 0),
                      limit=(0.0, math.pi, 1000.0, 1000.0)))
    m, com, ixx, iyy, izz = arm['arm_link_3']
    col3 = _cyl(0.02, r.stroke)
    out.append(_link('arm_link_3', _inertial(m, com, ixx, iyy, izz), [
        _shape('visual', col3, (0, 0, -0.5 * r.stroke), material='orange'),
        _shape('collision', col3, (0, 0, -0.5 * r.stroke))]))
    out.append(_joint('arm_joint_3', 'prismatic', 'arm_link_2', 'arm_link_3',
                      (0, 0, 2 * r.l2), axis=(0, 0, 1),
                      limit=(0.0, r.stroke, 1000.0, 1000.0)))
    m, com, ixx, iyy, izz = arm['tool']
    stem = r.tool_length - r.tip_radius
    out.append(_link('tip_ft_sensor', _inertial(m, com, ixx, iyy, izz), [
        _shape('visual', _cyl(0.01, stem), (0, 0, stem / 2), material='dark'),
        _shape('visual', _sphere(r.tip_radius), (0, 0, stem), material='orange'),
        _shape('collision', _sphere(r.tip_radius), (0, 0, stem))]))
    out.append(_joint('tip_ft_sensor_joint', 'fixed', 'arm_link_3', 'tip_ft_sensor',
                      (0, 0, 0)))
    out.append('</robot>\n')
    return ''.join(out)


def main():
    """Write the URDF of the paper scenario to stdout or to argv[1]."""
    import sys
    from mobman_sim.scenario import load_scenario, paper_scenario_path
    path = sys.argv[2] if len(sys.argv) > 2 else paper_scenario_path()
    text = generate_urdf(load_scenario(path).robot)
    if len(sys.argv) > 1:
        with open(sys.argv[1], 'w', encoding='utf-8') as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == '__main__':
    main()
