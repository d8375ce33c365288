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
A lockstep closed loop over DDS reproduces the in-process run.

The simulator and the controller run as two processes (as mobman-demo
starts them); this process records the controller's ~/state. The same
scenario and configuration are then run in one process. The law sees
time as the message stamp (integer nanoseconds), so the in-process loop
that rounds t to the nanosecond in the same way matches bit for bit; the
runner, which passes the World's t = k dt unrounded, differs from it only
by that rounding (float noise).
"""

import math

from mobman_control.law import ForceMotionLaw
from mobman_control.law_setup import law_setup
from mobman_control.params import load_config
from mobman_experiment.demo import fill_recorder
from mobman_experiment.demo import governor_lag
from mobman_experiment.metrics import compute_metrics
from mobman_experiment.runner import measurement_of
from mobman_experiment.runner import run
from mobman_ros.interface import STATE_FIELDS
from mobman_sim.scenario import load_scenario
from mobman_sim.sensors import read_sensors
from mobman_sim.share import package_file
from mobman_sim.world import World

import numpy as np
import pytest
from ros_fixtures import domain_id
from ros_fixtures import run_over_ros_logged

pytestmark = pytest.mark.ros

SCENARIO = package_file('config', 'scenarios', 'paper.yaml')
CONTROLLER = package_file('config', 'controller.yaml')
DURATION = 1.0


def in_process(scenario, config, steps, round_to_ns):
    """Return (q, tau) per step of World + read_sensors + from_sensors + law."""
    geometry, reference, dt = law_setup(scenario)
    law = ForceMotionLaw(config, geometry, reference, dt)
    qs, taus = [], []
    with World(scenario) as world:
        for _ in range(steps):
            r = read_sensors(world)
            if round_to_ns:
                r = r.__class__(**{**r.__dict__, 't': round(r.t * 1e9) / 1e9})
            meas = measurement_of(r, geometry.tool_mass, config.force_tilt)
            tau = law.step(meas)
            qs.append(meas.q)
            taus.append(tau)
            world.apply_efforts(tau)
            world.step()
    return np.array(qs), np.array(taus)


@pytest.fixture(scope='module')
def over_ros(tmp_path_factory):
    """Run DURATION s over DDS in two processes; return (rows, info, scenario, config)."""
    scenario = load_scenario(SCENARIO)
    config = load_config(CONTROLLER)
    steps = int(round(DURATION / scenario.dt))
    logs = tmp_path_factory.mktemp('lockstep')
    recorder, info = run_over_ros_logged(SCENARIO, CONTROLLER, steps, domain_id(20), logs)
    return recorder.ordered(steps), info, scenario, config, steps


def columns(rows, first, last):
    """Return the ~/state columns first..last (names) of the rows as an array."""
    i, j = STATE_FIELDS.index(first), STATE_FIELDS.index(last) + 1
    return np.array([row[1][i:j] for row in rows])


def test_every_step_was_recorded_in_order(over_ros):
    """One ~/state message per control step, stamps k dt, none missing."""
    rows, info, scenario, _, steps = over_ros
    assert len(rows) == steps
    stamps = np.array([k for k, _, _ in rows])
    dt_ns = round(scenario.dt * 1e9)
    assert np.array_equal(stamps, np.arange(steps) * dt_ns)
    assert all(gt is not None for _, _, gt in rows)
    print(f'lockstep over DDS: {info["lockstep_rate_hz"]:.0f} steps/s')


def test_the_loops_cpu_per_step_is_read_from_each_node_process(over_ros):
    """Both node processes' CPU time, between the first step seen and the last, per step."""
    per_step = over_ros[1]['loop_cpu_us_per_step']
    assert set(per_step) == {'sim', 'controller'}
    # each process works at every step: its CPU time grows while the loop runs
    assert all(v > 0.0 for v in per_step.values()), per_step


def test_lockstep_matches_the_in_process_loop_bit_for_bit(over_ros):
    """The q and tau over DDS equal the in-process loop's (t rounded to the ns as a stamp)."""
    rows, _, scenario, config, steps = over_ros
    q_ref, tau_ref = in_process(scenario, config, steps, round_to_ns=True)
    q = columns(rows, 'x', 'theta3')
    tau = columns(rows, 'tau_l', 'tau_3')
    assert np.array_equal(q, q_ref), np.abs(q - q_ref).max()
    assert np.array_equal(tau, tau_ref), np.abs(tau - tau_ref).max()


def test_lockstep_matches_the_runner(over_ros):
    """
    The runner (mobman-experiment's loop) and the DDS run record identical rows.

    Both give the law t as a stamp carries it (whole nanoseconds, see
    mobman_sim.sensors), so every recorded column and every metric but the
    wall-clock ones is the same float.
    """
    rows, info, scenario, config, steps = over_ros
    result = run(scenario, config, duration=DURATION, record_every=10)
    _, reference, dt = law_setup(scenario)
    rec = fill_recorder(rows, reference, dt, config.contact_threshold)
    limits = [float(v) for v in scenario.effort_limits.as_list()]
    m = compute_metrics(rec, rec.summary(), alpha_true=scenario.surface.alpha,
                        effort_limits=limits, sim_seconds=rec.calls * dt, wall_seconds=1.0)
    m['governor_lag_s'] = governor_lag(rows[-1][1])           # as mobman-demo takes it
    a, b = rec.as_matrix(), result.recorder.as_matrix()
    assert a.shape == b.shape
    assert np.array_equal(a, b, equal_nan=True), np.nanmax(np.abs(a - b))
    compared = 0
    for key, value in result.metrics.items():
        if key in ('wall_seconds', 'real_time_factor', 'steps_per_second') or \
                not isinstance(value, float):
            continue
        assert m[key] == value or (math.isnan(m[key]) and math.isnan(value)), key
        compared += 1
    assert compared > 10
