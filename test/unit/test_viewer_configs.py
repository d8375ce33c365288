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

"""The shipped RViz config and Foxglove layout, and the readable form of ~/state."""

import json
import os
import re

from mobman_control.params import node_schema
from mobman_ros.interface import STATE_FIELDS
from mobman_ros.interface import STATE_INDEX
from mobman_ros.interface import state_key_values
import pytest
from repo_paths import ROOT
import yaml


def displays():
    with open(os.path.join(ROOT, 'config', 'rviz', 'mobman.rviz'), encoding='utf-8') as f:
        rviz = yaml.safe_load(f)
    manager = rviz['Visualization Manager']
    return manager, manager['Displays']


def test_rviz_fixed_frame_is_the_simulators_odometry_frame():
    manager, _ = displays()
    odom = next(s.default for s in node_schema('sim') if s.name == 'odom_frame')
    assert manager['Global Options']['Fixed Frame'] == odom


def test_rviz_shows_the_markers_and_reads_the_robot_description_latched():
    _, shown = displays()
    markers = [d['Topic']['Value'] for d in shown if d['Class'].endswith('/MarkerArray')]
    assert markers == ['/sim/markers', '/controller/markers']
    model = next(d for d in shown if d['Class'].endswith('/RobotModel'))
    description = model['Description Topic']
    assert description['Value'] == '/robot_description'
    assert description['Durability Policy'] == 'Transient Local'


def test_foxglove_plots_name_the_state_fields_they_index():
    with open(os.path.join(ROOT, 'config', 'foxglove', 'mobman.json'), encoding='utf-8') as f:
        layout = json.load(f)
    panels = layout['configById']
    assert panels['3D!mobman']['topics']['/sim/markers']['visible']
    plotted = 0
    for panel in panels.values():
        for path in panel.get('paths', ()):
            m = re.fullmatch(r'/controller/state\.data\[(\d+)\]', path['value'])
            if m:
                assert path['label'].split()[0] == STATE_FIELDS[int(m.group(1))]
                plotted += 1
    assert plotted >= 8
    text = json.dumps(layout['layout'])
    assert all(name in text for name in panels)         # every panel is in the layout


def test_state_key_values_name_every_field_of_a_row():
    row = [float(i) + 0.5 for i in range(len(STATE_FIELDS))]
    pairs = state_key_values(row)
    assert [k for k, _ in pairs] == ['state.' + f for f in STATE_FIELDS]
    assert dict(pairs)['state.lambda_h'] == f'{row[STATE_INDEX["lambda_h"]]:.6g}' == '12.5'
    assert max(len(k) + len(v) for k, v in pairs) < 128     # nothing for echo to cut
    with pytest.raises(ValueError, match='37 values, got 2'):
        state_key_values([1.0, 2.0])
