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
The nodes' interface constants: joint names, row layouts, batch limits, stamps.

What a user of the topics needs to read them (the field order of
``/controller/state`` and ``/sim/ground_truth``, the joint order of the
effort commands) is defined here once, for the nodes, the demo and the
tests. No ROS import: the layouts are plain data.
"""

from mobman_control.params import JOINTS as _SCHEMA_JOINTS

#: Joint names in effort order [wheel_left, wheel_right, arm_1, arm_2, arm_3]: the
#: default of the nodes' ``joints`` parameter.
JOINTS = _SCHEMA_JOINTS

#: Fields of one row of ~/state (the controller), one double each.
STATE_FIELDS = (
    't',
    'x', 'y', 'theta', 'theta1', 'theta2', 'theta3',
    'e_heading', 'e_zeta2', 'e_zeta3', 'e_theta1', 'e_theta2',
    'lambda_h', 'lambda_d', 'e_lambda',
    'alpha_hat', 'w_hat_1', 'w_hat_2',
    'c_hat_1', 'c_hat_2', 'c_hat_3', 'c_hat_4', 'c_hat_5',
    'omega_hat', 'eta', 'sigma_norm', 'in_contact', 'saturated',
    'tau_l', 'tau_r', 'tau_1', 'tau_2', 'tau_3',
    'x_d', 'y_d', 'theta_d', 'ref_lag',
)

#: The index of each field in a row of ~/state: ``data[STATE_INDEX['lambda_h']]``.
STATE_INDEX = {name: i for i, name in enumerate(STATE_FIELDS)}

#: Fields of one row of ~/ground_truth (the simulator).
TRUTH_FIELDS = ('t', 'normal_force', 'in_contact', 'tilt', 'alpha')

#: Largest state_batch (rows of ~/state per message).
STATE_BATCH_MAX = 1000

#: Largest ground_truth_batch (steps of ~/ground_truth per message).
TRUTH_BATCH_MAX = 1000

#: History (messages) the loop's reliable publishers keep, one a step each: what a
#: reliable reader that falls behind (a bag recorder on a busy machine) can still get.
LOOP_HISTORY = 1000


def batch_layout(fields, rows, row_label):
    """
    Return the layout (label, size, stride) of a Float64MultiArray of ``rows`` rows of fields.

    One row: [fields] (dim[0].label names the fields); more: [rows, fields]
    (dim[0].label is row_label, dim[1].label names the fields), row-major.
    """
    n = len(fields)
    named = (','.join(fields), n, n)
    return (named,) if rows == 1 else ((row_label, rows, rows * n), named)


def state_layout(rows):
    """Return the layout of a ~/state message of ``rows`` cycles."""
    return batch_layout(STATE_FIELDS, rows, 'cycles')


def truth_layout(rows):
    """Return the layout of a ~/ground_truth message of ``rows`` steps."""
    return batch_layout(TRUTH_FIELDS, rows, 'steps')


def stamp_seconds(ns):
    """Return integer nanoseconds as the float seconds the law is given."""
    return ns / 1e9


def split_stamp(t):
    """Return sim time ``t`` (s) as (sec, nanosec), rounded to the nanosecond."""
    return divmod(int(round(t * 1e9)), 1_000_000_000)


def state_key_values(row, prefix='state.'):
    """
    Return one row of ~/state as (key, value text) pairs: ``state.<field>``, 6 digits.

    The form a terminal reads without knowing the layout (``ros2 topic echo
    /diagnostics``, rqt_robot_monitor): the controller's diagnostics can
    carry its last row this way. Raises ValueError for a row of the wrong length.
    """
    if len(row) != len(STATE_FIELDS):
        raise ValueError(f'a row of ~/state has {len(STATE_FIELDS)} values, got {len(row)}')
    return [(prefix + name, f'{float(v):.6g}') for name, v in zip(STATE_FIELDS, row)]
