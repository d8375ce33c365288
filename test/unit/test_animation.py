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

"""The animation of a run: which rows make the frames, the drawing, the file written."""

import math

from mobman_experiment.animation import animate
from mobman_experiment.animation import force_direction
from mobman_experiment.animation import frame_rows
from mobman_experiment.animation import robot_outline
from mobman_experiment.animation import SIZE
from mobman_experiment.inputs import load_inputs
from mobman_experiment.runner import run
from mobman_sim.share import package_file
import numpy as np
import pytest


def test_one_frame_every_twentieth_of_a_second_first_and_last_rows_included():
    """Rows every 10 ms over 1 s at 20 fps, real time: 21 frames, rows 0, 5, ..., 100."""
    t = np.arange(101) * 0.01
    rows, speed = frame_rows(t, fps=20)
    assert speed == 1.0
    assert list(rows) == list(range(0, 101, 5))


def test_a_long_run_is_played_faster_to_stay_within_max_frames():
    """200 s at 20 fps would be 4001 frames: at most 1200, the speed raised to match."""
    t = np.arange(20001) * 0.01
    rows, speed = frame_rows(t, fps=20, max_frames=1200)
    assert len(rows) <= 1200 and rows[0] == 0 and rows[-1] == 20000
    assert speed == pytest.approx(200.0 * 20 / 1199)


def test_no_rows_is_refused():
    """An empty run has nothing to show."""
    with pytest.raises(ValueError, match='no rows'):
        frame_rows([])


def test_the_platform_faces_its_heading_with_a_wheel_on_each_side():
    """At theta = 0 forward is +y (the paper's heading), the wheels at x = -/+ half_axle."""
    scenario = load_inputs(package_file('config', 'scenarios', 'paper.yaml'),
                           package_file('config', 'controller.yaml')).scenario
    r = scenario.robot
    chassis, (left, right) = robot_outline(0.0, 0.0, 0.0, r)
    assert chassis[:, 1].max() == pytest.approx(r.chassis_length - r.chassis_rear)
    assert chassis[:, 1].min() == pytest.approx(-r.chassis_rear)
    assert chassis[:, 0].max() == pytest.approx(r.chassis_width / 2)
    assert left[:, 0].mean() == pytest.approx(-r.half_axle)
    assert right[:, 0].mean() == pytest.approx(r.half_axle)
    turned, _ = robot_outline(0.0, 0.0, math.pi / 2, r)      # forward is now -x
    assert turned[:, 0].min() == pytest.approx(-(r.chassis_length - r.chassis_rear))


def test_the_force_arrow_follows_the_normal_or_the_arm_where_level():
    """Seen from above: the normal's horizontal part; on level ground, column to tip."""
    assert np.allclose(force_direction([0.3, 0.4, 0.8], (1, 1), (0, 0)), [0.6, 0.8])
    assert np.allclose(force_direction([0.0, 0.0, 1.0], (1, 0), (0, 0)), [1.0, 0.0])


def test_a_short_animation_is_written_with_one_frame_per_row_shown(tmp_path):
    """0.4 s of the paper run: 9 frames of 768 x 576 in the file, read back."""
    import imageio.v2 as imageio
    inputs = load_inputs(package_file('config', 'scenarios', 'paper.yaml'),
                         package_file('config', 'controller.yaml'))
    result = run(inputs.scenario, inputs.config, duration=0.4, record_every=10,
                 progress=False)
    try:
        shown = animate(result.recorder, inputs.scenario, str(tmp_path / 'animation.mp4'))
    finally:
        result.recorder.close()
    assert shown['frames'] == 9 and shown['fps'] == 20
    assert shown['path'].endswith(('.mp4', '.gif'))
    frames = []
    for frame in imageio.get_reader(shown['path']):      # list() asks len(): ffmpeg's is inf
        frames.append(frame)
    assert len(frames) == shown['frames']
    assert frames[0].shape[:2] == (SIZE[1], SIZE[0])
    assert not np.array_equal(frames[0], frames[-1])      # the robot moved
