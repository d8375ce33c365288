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
Wheel slip from wheel speed against odometry, and a traction limit on the wheel torques.

A wheel that grips rolls at the speed of the ground under it: r phi_dot_l =
v - l omega and r phi_dot_r = v + l omega (v forward, omega the yaw rate,
l the half axle, r the wheel radius). The slip of a wheel is the difference,
in m/s. A wheel driven past what friction holds spins up, its slip grows
and the force it gives falls; a law that answers the lost motion with more
torque spins it faster (docs/theory.md, change 19).

:func:`traction_scale` keeps a factor s in [floor, 1] on both wheel torques
(together, so the ratio of forward force to yaw moment stays the law's):
while either wheel slips by more than ``threshold`` it falls at ``decay``
(1/s, a rate of the factor itself), else it rises back towards 1 at
``recovery`` (1/s). The law treats a factor below 1 as a saturation (its
adaptive terms stop growing).
"""


def wheel_slip(wheel_rates, v, w, r, half_axle):
    """Return the slip (m/s) of the left and right wheel: r phi_dot - (v -/+ l omega)."""
    lw = half_axle * w
    return r * wheel_rates[0] - (v - lw), r * wheel_rates[1] - (v + lw)


def traction_scale(scale, slip, h, threshold, decay, recovery, floor):
    """Return the wheel torques' factor after a step of h (s) with this slip (m/s)."""
    if abs(slip[0]) > threshold or abs(slip[1]) > threshold:
        return max(floor, scale * (1.0 - min(decay * h, 1.0)))
    return min(1.0, scale + recovery * h)
