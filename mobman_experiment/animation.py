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
An animation of a run, seen from above, drawn from its recorded time series.

:func:`animate` draws each frame with matplotlib (Agg, no display) from the
rows a :class:`~mobman_experiment.recorder.Recorder` holds: the surface's
height as filled contours, the desired path (dashed) and the path travelled
so far, the platform (chassis box and its two wheels, turned by the
heading), the arm from its column to the tip, the tip, and the contact
force as an arrow at the tip (along the surface normal seen from above,
:data:`ARROW_PER_N` m per newton of the measured force). The frames go to an MP4 (H.264,
through the ffmpeg binary of the ``imageio-ffmpeg`` wheel) or, where that
cannot run, to a GIF (Pillow).

Frames are taken from the rows at ``fps`` frames per second of video and
``speed`` simulated seconds per video second (20 fps and real time by
default: a 20 s run gives 400 frames), at most ``max_frames`` (the speed
goes up for a longer run).
"""

import math
import os
import sys
from types import SimpleNamespace

import numpy as np

#: Frames per second of video.
FPS = 20
#: Most frames one animation has (a longer run is played faster).
MAX_FRAMES = 1200
#: Pixels of a frame (multiples of 16, as H.264 wants).
SIZE = (768, 576)
#: Length of the force arrow per newton (m).
ARROW_PER_N = 0.04


def frame_rows(t, fps=FPS, speed=1.0, max_frames=MAX_FRAMES):
    """
    Return the indices of the rows shown, one per frame, and the speed used.

    t: the rows' times (s, increasing). One frame every speed / fps simulated
    seconds, the first row and the last included; speed is raised so that
    there are at most max_frames.
    """
    t = np.asarray(t, dtype=float)
    if len(t) == 0:
        raise ValueError('no rows to animate')
    span = float(t[-1] - t[0])
    speed = max(float(speed), span * fps / max(1, max_frames - 1))
    if span <= 0.0:
        return np.array([0]), speed
    n = int(math.floor(span * fps / speed + 1e-9)) + 1
    wanted = t[0] + np.arange(n) * speed / fps
    idx = np.searchsorted(t, wanted - 1e-12)
    idx = np.unique(np.clip(np.append(idx, len(t) - 1), 0, len(t) - 1))
    return idx, speed


def robot_outline(x, y, theta, robot):
    """Return (chassis corners 4x2, [left wheel 4x2, right wheel 4x2]) seen from above."""
    f = np.array([-math.sin(theta), math.cos(theta)])     # the platform's forward axis
    s = np.array([f[1], -f[0]])                           # to its right
    c = np.array([x, y])

    def box(front, back, right, left):
        return np.array([c + front * f + right * s, c + front * f + left * s,
                         c + back * f + left * s, c + back * f + right * s])

    front = robot.chassis_length - robot.chassis_rear
    half = robot.chassis_width / 2.0
    chassis = box(front, -robot.chassis_rear, half, -half)
    r, w, a = robot.wheel_radius, robot.wheel_width / 2.0, robot.half_axle
    wheels = [box(r, -r, -a + w, -a - w), box(r, -r, a + w, a - w)]
    return chassis, wheels


def force_direction(normal, tip, column):
    """
    Return the unit direction, seen from above, of the force arrow at the tip.

    The horizontal part of the surface normal (the way the contact force
    pushes, seen from above); where the surface is level there, the arm's
    direction (column to tip).
    """
    n = np.asarray(normal, dtype=float).reshape(-1)[:2]
    if np.hypot(*n) < 1e-9:
        n = np.array([tip[0] - column[0], tip[1] - column[1]])
    norm = np.hypot(*n)
    return n / norm if norm > 0.0 else np.array([0.0, 1.0])


def _geometry(robot):
    """Return the arm's geometry for mobman_control.kinematics.tip_position."""
    return SimpleNamespace(d=robot.arm_offset, l1=robot.l1, l2=robot.l2,
                           arm_base_height=robot.arm_base_height,
                           tip_length=robot.tool_length)


def _view(arrays, margin=0.8):
    xs = np.concatenate([arrays['x'], arrays['x_d']])
    ys = np.concatenate([arrays['y'], arrays['y_d']])
    xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
    cx, cy = (xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2
    half = max(xs.max() - xs.min(), ys.max() - ys.min(), 1.0) / 2 + margin
    aspect = SIZE[0] / SIZE[1]
    return (cx - half * aspect, cx + half * aspect), (cy - half, cy + half)


class _Scene:
    """The figure and the artists each frame moves."""

    def __init__(self, arrays, scenario, title):
        import matplotlib
        matplotlib.use('Agg')
        from matplotlib.figure import Figure
        from matplotlib.patches import Polygon
        from mobman_sim.surface import Surface
        self.arrays = arrays
        self.robot = scenario.robot
        self.surface = Surface(scenario.surface)
        self.fig = Figure(figsize=(SIZE[0] / 100, SIZE[1] / 100), dpi=100)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        FigureCanvasAgg(self.fig)
        ax = self.ax = self.fig.add_axes([0.08, 0.08, 0.8, 0.84])
        (x0, x1), (y0, y1) = _view(arrays)
        gx, gy = np.meshgrid(np.linspace(x0, x1, 120), np.linspace(y0, y1, 90))
        filled = ax.contourf(gx, gy, self.surface.height(gx, gy), levels=14,
                             cmap='Greys', alpha=0.55)
        bar = self.fig.colorbar(filled, cax=self.fig.add_axes([0.9, 0.08, 0.02, 0.84]))
        bar.set_label('surface height (m)')
        ax.plot(arrays['x_d'], arrays['y_d'], '--', color='tab:blue', lw=1.2,
                label='desired path')
        self.travelled, = ax.plot([], [], '-', color='tab:orange', lw=1.5,
                                  label='travelled path')
        self.chassis = ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc='tab:green',
                                            ec='k', alpha=0.8, label='platform'))
        self.wheels = [ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc='k'))
                       for _ in range(2)]
        self.arm, = ax.plot([], [], '-', color='tab:red', lw=3, solid_capstyle='round',
                            label='arm')
        self.tip, = ax.plot([], [], 'o', color='tab:red', mec='k', ms=7, label='tip')
        self.force = None
        self.text = ax.text(0.02, 0.97, '', transform=ax.transAxes, va='top', family='monospace',
                            bbox={'fc': 'white', 'alpha': 0.8, 'ec': 'none'})
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect('equal')
        ax.set_xlabel('x (m)')
        ax.set_ylabel('y (m)')
        ax.set_title(title)
        ax.legend(loc='lower right', fontsize=8)

    def draw(self, i):
        """Draw the scene at row i; return the frame as an (h, w, 3) uint8 array."""
        from mobman_control.kinematics import tip_position
        a = self.arrays
        q = [a[k][i] for k in ('x', 'y', 'theta', 'theta1', 'theta2', 'theta3')]
        self.travelled.set_data(a['x'][:i + 1], a['y'][:i + 1])
        chassis, wheels = robot_outline(q[0], q[1], q[2], self.robot)
        self.chassis.set_xy(chassis)
        for patch, corners in zip(self.wheels, wheels):
            patch.set_xy(corners)
        d = self.robot.arm_offset
        column = (q[0] - d * math.sin(q[2]), q[1] + d * math.cos(q[2]))
        tip = tip_position(q, _geometry(self.robot))
        self.arm.set_data([column[0], tip[0]], [column[1], tip[1]])
        self.tip.set_data([tip[0]], [tip[1]])
        force = float(a['force'][i]) if np.isfinite(a['force'][i]) else 0.0
        if self.force is not None:
            self.force.remove()
            self.force = None
        if force > 0.0:
            u = force_direction(self.surface.normal(tip[0], tip[1]), tip, column)
            end = (tip[0] + ARROW_PER_N * force * u[0], tip[1] + ARROW_PER_N * force * u[1])
            self.force = self.ax.annotate(
                '', xy=end, xytext=(tip[0], tip[1]),
                arrowprops={'arrowstyle': '->', 'color': 'tab:purple', 'lw': 2})
        self.text.set_text(f't = {a["t"][i]:6.2f} s\nforce {force:6.2f} N '
                           f'(set {a["force_d"][i]:.1f})')
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()


def _writer(path):
    """Return (writer, path): an MP4 writer through ffmpeg, or a GIF one if that fails."""
    import imageio.v2 as imageio
    root, _ = os.path.splitext(path)
    try:
        import imageio_ffmpeg
        imageio_ffmpeg.get_ffmpeg_exe()
        mp4 = root + '.mp4'
        return imageio.get_writer(mp4, fps=FPS, codec='libx264', quality=7,
                                  pixelformat='yuv420p', macro_block_size=16), mp4
    except (ImportError, RuntimeError, OSError):
        gif = root + '.gif'
        return imageio.get_writer(gif, mode='I', duration=1000.0 / FPS, loop=0), gif


def animate(recorder, scenario, path, speed=1.0, max_frames=MAX_FRAMES, progress=False,
            title='mobman'):
    """
    Write the animation of a recorded run to path (.mp4, or .gif without ffmpeg).

    recorder: the run's Recorder (its rows, still open); scenario: the run's
    scenario (robot geometry, surface). Returns {'path', 'frames', 'speed',
    'fps'}: the file written (its extension says which), how many frames.
    """
    arrays = recorder.as_arrays()
    rows, speed = frame_rows(arrays['t'], FPS, speed, max_frames)
    scene = _Scene(arrays, scenario, title)
    writer, written = _writer(path)
    last = -1
    try:
        for k, i in enumerate(rows):
            writer.append_data(scene.draw(i))
            pct = int(100 * (k + 1) / len(rows))
            if progress and pct != last:
                last = pct
                sys.stderr.write(f'\ranimation [{"#" * (pct // 4):<25}] {pct:3d}%')
                sys.stderr.flush()
    finally:
        writer.close()
        if progress:
            sys.stderr.write('\n')
    return {'path': written, 'frames': len(rows), 'speed': speed, 'fps': FPS}
