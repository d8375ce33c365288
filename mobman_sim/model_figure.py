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
Draw the labelled top and side views of the robot (docs/img/model.png).

Run ``python -m mobman_sim.model_figure docs/img/model.png``.
"""

import sys

from mobman_sim.robot_description import link_inertias, platform_layout
from mobman_sim.scenario import load_scenario, paper_scenario_path
from mobman_sim.surface import Surface


def robot_com(robot, theta3):
    """
    Return the whole robot's (mass, x, z) at the nominal arm pose.

    Nominal pose: theta1 = theta2 = pi/2, so the stroke points straight down
    from the shoulder. ``x`` is ahead of the axle centre, ``z`` above the
    ground (m).
    """
    r = robot
    parts = [(m, x, r.wheel_radius + z) for _, m, (x, _y, z) in platform_layout(r)]
    shoulder = r.arm_base_height + 2 * r.l1
    arm = link_inertias(r)
    # Distance of each arm COM from the shoulder down the stroke.
    down = {'arm_link_2': arm['arm_link_2'][1][2],
            'arm_link_3': 2 * r.l2 + theta3 + arm['arm_link_3'][1][2],
            'tool': 2 * r.l2 + theta3 + arm['tool'][1][2]}
    parts.append((arm['arm_link_1'][0], r.arm_offset,
                  r.arm_base_height + arm['arm_link_1'][1][2]))
    for link, depth in down.items():
        parts.append((arm[link][0], r.arm_offset, shoulder - depth))
    mass = sum(p[0] for p in parts)
    return (mass, sum(p[0] * p[1] for p in parts) / mass,
            sum(p[0] * p[2] for p in parts) / mass)


def draw(scenario, path):
    """Write the top and side views of ``scenario``'s robot to ``path``."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.patches as mp
    import matplotlib.pyplot as plt

    r = scenario.robot
    _, com_x, com_z = robot_com(r, scenario.initial.theta3)
    fig, (top, side) = plt.subplots(1, 2, figsize=(13, 6.2))
    # Top view, base frame: x forward (up the page is +x), y left.
    rect = mp.Rectangle((-r.chassis_width / 2, -r.chassis_rear), r.chassis_width,
                        r.chassis_length, fc='0.85', ec='k')
    top.add_patch(rect)
    for sgn in (1, -1):
        top.add_patch(mp.Rectangle((sgn * r.half_axle - r.wheel_width / 2, -r.wheel_radius),
                                   r.wheel_width, 2 * r.wheel_radius, fc='0.2'))
        top.add_patch(mp.Circle((sgn * r.front_caster_y, r.front_caster_x),
                                r.caster_radius, fc='0.4'))
        top.add_patch(mp.Circle((sgn * r.rear_caster_y, r.rear_caster_x),
                                r.caster_radius, fc='w', ec='0.4', ls='--'))
    poly = [(r.half_axle, 0), (r.front_caster_y, r.front_caster_x),
            (-r.front_caster_y, r.front_caster_x), (-r.half_axle, 0)]
    top.add_patch(mp.Polygon(poly, closed=True, fill=False, ec='tab:green', lw=2,
                             label='support polygon (wheels + front casters)'))
    top.plot([0], [0], 'k+', ms=14)
    top.add_patch(mp.Circle((0, r.arm_offset), 0.05, fc='tab:blue'))
    top.plot([0], [com_x], 'rx', ms=10, mew=2,
             label='robot COM, nominal pose (%.3f m ahead, %.2f m up)' % (com_x, com_z))
    top.plot([0], [r.chassis_com_x], 'm^', ms=8,
             label='chassis COM (counterweighted, x = %.2f m)' % r.chassis_com_x)
    top.annotate('axle centre (x, y)', (0, 0), (0.25, -0.35), arrowprops={'arrowstyle': '->'})
    top.annotate('theta1 axis, d = %.2f m' % r.arm_offset, (0, r.arm_offset), (0.15, 0.7),
                 arrowprops={'arrowstyle': '->'})
    top.annotate('front casters (%.1f, +-%.1f)' % (r.front_caster_x, r.front_caster_y),
                 (r.front_caster_y, r.front_caster_x), (0.05, 1.2),
                 arrowprops={'arrowstyle': '->'})
    top.annotate('rear outriggers (%.1f, +-%.1f),\n%.0f mm clear'
                 % (r.rear_caster_x, r.rear_caster_y, 1e3 * r.rear_caster_clearance),
                 (-r.rear_caster_y, r.rear_caster_x), (0.3, -1.02),
                 arrowprops={'arrowstyle': '->'})
    top.annotate('wheel r = %.1f m at y = +-%.1f m' % (r.wheel_radius, r.half_axle),
                 (-r.half_axle, 0.3), (-0.1, -0.75), arrowprops={'arrowstyle': '->'})
    top.arrow(-0.9, 0.9, 0.0, 0.3, width=0.01, color='k')
    top.text(-0.7, 1.25, 'forward', fontsize=9)
    top.set_xlim(1.1, -1.1)
    top.set_ylim(-1.5, 1.4)
    top.set_aspect('equal')
    top.set_xlabel('y (left) [m]')
    top.set_ylabel('x (forward) [m]')
    top.set_title('Top view (base frame)')
    top.legend(loc='lower left', fontsize=7.5)

    # Side view at the nominal pose; forward to the right; z up from the ground.
    z_ax = r.wheel_radius
    side.add_patch(mp.Circle((0, z_ax), r.wheel_radius, fc='none', ec='0.2', lw=2))
    side.add_patch(mp.Rectangle((-r.chassis_rear, z_ax - r.chassis_thickness / 2),
                                r.chassis_length, r.chassis_thickness, fc='0.85', ec='k'))
    side.add_patch(mp.Circle((r.front_caster_x, r.caster_radius), r.caster_radius, fc='0.4'))
    side.add_patch(mp.Circle((r.rear_caster_x, r.caster_radius + r.rear_caster_clearance),
                             r.caster_radius, fc='w', ec='0.4', ls='--'))
    zb = r.arm_base_height
    zs = zb + 2 * r.l1
    th3 = scenario.initial.theta3
    z_end2 = zs - 2 * r.l2
    z_sensor = z_end2 - th3
    z_tip = z_sensor - r.tool_length
    d = r.arm_offset
    side.plot([d, d], [zb, zs], color='tab:blue', lw=6, label='link 1 (2 l1 = %.1f m)'
              % (2 * r.l1))
    side.plot([d, d], [zs, z_end2], color='tab:cyan', lw=5, label='link 2 (2 l2 = %.1f m)'
              % (2 * r.l2))
    side.plot([d + 0.02, d + 0.02], [z_end2 + r.stroke - 0.0, z_sensor], color='tab:orange',
              lw=3, label='link 3, theta3 = %.1f m (stroke %.1f)' % (th3, r.stroke))
    side.plot([d, d], [z_sensor, z_tip + r.tip_radius], color='k', lw=2)
    side.add_patch(mp.Circle((d, z_tip + r.tip_radius), r.tip_radius, fc='tab:orange'))
    side.plot([d - 0.06, d + 0.06], [z_sensor, z_sensor], 'r', lw=3,
              label='F/T sensor (tool %.2f kg, %.2f m)' % (r.tool_mass, r.tool_length))
    for z, txt in ((zb, 'theta1 joint %.2f m' % zb), (zs, 'theta2 (shoulder) %.2f m' % zs),
                   (z_tip, 'tip %.2f m' % z_tip), (z_ax - 0.08, 'axle %.2f m' % z_ax)):
        side.annotate(txt, (d if z > z_ax else 0, z), (1.25, z), fontsize=9,
                      arrowprops={'arrowstyle': '-', 'color': '0.6'}, va='center')
    surf = Surface(scenario.surface)
    # The surface under the tip at t = 0 (rho = x_axle - d = 1.5): local slice.
    xs = [d - 0.6 + 0.01 * k for k in range(121)]
    rho0 = scenario.initial.x - d
    side.plot(xs, [surf.height(rho0 - (x - d), 0.0) for x in xs], 'tab:green', lw=2,
              label='surface (alpha %.3g, c %.4g), kind %s' % (surf.alpha, surf.c, surf.kind))
    side.plot([-1, 1.8], [0, 0], 'k', lw=1)
    side.plot([com_x], [com_z], 'rx', ms=10, mew=2)
    side.plot([r.chassis_com_x], [z_ax], 'm^', ms=8)
    side.set_xlim(-0.9, 2.9)
    side.set_ylim(-0.1, 2.6)
    side.set_aspect('equal')
    side.set_xlabel('x (forward) [m]')
    side.set_ylabel('z [m]')
    side.set_title('Side view, nominal pose (theta1 = theta2 = pi/2, t = 0)')
    side.legend(loc='upper right', fontsize=7.5)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    """Draw the paper scenario's robot to argv[1] (default docs/img/model.png)."""
    out = sys.argv[1] if len(sys.argv) > 1 else 'docs/img/model.png'
    draw(load_scenario(paper_scenario_path()), out)


if __name__ == '__main__':
    main()
