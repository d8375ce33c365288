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
Simulator and law closed in one process, at the scenario's dt.

Each step: the world's sensors are read (mobman_sim.sensors), the law's
measurement is built from them exactly as the controller node builds it from
messages (mobman_control.measurement.from_sensors), the law returns efforts,
the world applies them and steps. One Recorder takes every step.
"""

from dataclasses import dataclass
import sys
import time

from mobman_control.controllers import make_law
from mobman_control.law import ForceMotionLaw
from mobman_control.law_setup import law_setup
from mobman_control.measurement import from_sensors, MeasurementError
from mobman_sim.robot_description import generate_urdf
from mobman_sim.sensor_faults import FaultInjector
from mobman_sim.sensors import read_sensors
from mobman_sim.world import World
import numpy as np

from .metrics import compute_metrics
from .recorder import Recorder


@dataclass
class RunResult:
    """What a run leaves: the recorder, its metrics, the law (final states)."""

    recorder: Recorder
    metrics: dict
    law: ForceMotionLaw
    effort_limits: list


def measurement_of(readings, tool_mass, tilt=False):
    """
    Return from_sensors of SensorReadings (the wheels first, the arm joints last).

    tilt (the law's force_tilt): the force takes in the base's attitude, the
    readings' base_orientation (the IMU's).
    """
    rates = readings.joint_velocities
    return from_sensors(readings.t, readings.base_pose, readings.base_twist,
                        readings.joint_positions[2:], rates[2:],
                        readings.wrench_force, tool_mass, wheel_rates=rates[:2],
                        attitude=readings.base_orientation if tilt else None)


def desired_q(reference, t):
    """Return q_d = [x_d, y_d, theta_d, theta1_d, theta2_d] of the reference at t."""
    return reference.desired_q(t)


class _Progress:
    """A one-line progress bar on a terminal; silent elsewhere."""

    def __init__(self, total, enabled):
        self.total = total
        self.enabled = enabled and sys.stderr.isatty()
        self.last = -1

    def update(self, k):
        if not self.enabled:
            return
        pct = int(100 * k / self.total)
        if pct != self.last:
            self.last = pct
            bar = '#' * (pct // 4)
            sys.stderr.write(f'\r[{bar:<25}] {pct:3d}%')
            sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write('\n')


def build_law(scenario, config, geometry, reference, dt):
    """
    Return the controller config.law names (mobman_control.controllers.make_law).

    A baseline that is given the true plant gets it from the scenario: the
    URDF the world is built from (unless model_urdf names a model of its own,
    to study a wrong one) and the surface's W: alpha, or a plane's two slopes.
    """
    if config.law == 'computed_torque':
        urdf = None if config.model_urdf else generate_urdf(scenario.robot)
        surf = scenario.surface
        return make_law(config, geometry, reference, dt, urdf=urdf,
                        surface=(surf.tilt_x, surf.tilt_y) if surf.shape == 'plane'
                        else surf.alpha)
    return make_law(config, geometry, reference, dt)


def run(scenario, config, duration=None, record_every=10, progress=False, truth=True,
        faults=None):
    """
    Run the closed loop for duration (default the scenario's) and measure it.

    faults: a mobman_sim.sensor_faults.Faults to inject between the sensors and
    the law; a lost state step holds the last efforts, as the simulator node does.
    """
    geometry, reference, dt = law_setup(scenario)
    duration = scenario.duration if duration is None else float(duration)
    steps = int(round(duration / dt))
    law = build_law(scenario, config, geometry, reference, dt)
    rec = Recorder(dt, record_every=record_every,
                   contact_threshold=config.contact_threshold)
    # The surface's true W: the paraboloid's alpha (the paper's), or a plane's mean slope
    # in the alpha_true column and the whole vector in the metrics.
    plane = scenario.surface.shape == 'plane'
    w_true = (scenario.surface.tilt_x, scenario.surface.tilt_y) if plane else None
    alpha_true = 0.5 * (w_true[0] + w_true[1]) if plane else scenario.surface.alpha
    bar = _Progress(steps, progress)
    inject = FaultInjector(faults) if faults is not None and faults.active else None
    use_attitude = config.force_tilt    # the force takes in the base's roll and pitch
    tau = np.zeros(5)
    tool_mass = float(geometry.tool_mass)
    force_d = reference.force
    record, law_step = rec.record, law.step
    wall0 = time.perf_counter()
    with World(scenario) as world:
        set_efforts = world.set_efforts
        contact_truth = world.read_contact_truth
        step = world.step
        for k in range(steps):
            readings = read_sensors(world)
            received = readings
            if inject is not None:
                world.push_tool(inject.tool_push(readings.t))
                received = inject(readings)
            if received is not None:
                meas = measurement_of(received, tool_mass, use_attitude)
                try:
                    tau = law_step(meas)
                except MeasurementError:
                    tau = np.zeros(5)  # refused as implausible: no push, states kept
            # else: a lost state step holds the last efforts
            if received is not readings:   # record the true state, not the faulty one
                meas = measurement_of(readings, tool_mass, use_attitude)
            # set_efforts raises ValueError (changing nothing) on a non-finite
            # effort: then stop pushing, as the world refuses them.
            try:
                set_efforts(tau)
            except ValueError:
                if np.all(np.isfinite(tau)):
                    raise
                tau = np.zeros(5)
                set_efforts(tau)
            gt_dict = None
            if truth:
                normal_force, tilt = contact_truth()
                gt_dict = {'force': normal_force, 'in_contact': normal_force > 0.0,
                           'tilt': tilt, 'alpha': alpha_true}
            t = meas.t
            record(t, meas.q, law.reference.desired_q(t),   # as the law planned it
                   law.telemetry.force, force_d, law.alpha_hat, tau, law.c_hat,
                   law.omega_hat, law.eta, truth=gt_dict)
            step()
            if bar.enabled:
                bar.update(k + 1)
            if rec.diverged:
                break
        limits = [float(v) for v in world.effort_limits]
    bar.close()
    wall = time.perf_counter() - wall0
    metrics = compute_metrics(rec, rec.summary(), alpha_true=alpha_true, effort_limits=limits,
                              sim_seconds=rec.calls * dt, wall_seconds=wall,
                              surface_w=(tuple(law.w_hat.tolist()), w_true) if plane else None)
    metrics['variant'] = config.variant
    t_last = law.state.t_prev
    metrics['governor_lag_s'] = 0.0 if t_last is None else law.reference.lag(t_last)
    return RunResult(rec, metrics, law, limits)
