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
The controller follows a nav_msgs/Path published on ~/reference, in closed loop.

The simulator (lockstep, the line_stop scenario) and the controller (its
task set to that line by parameters, as a user would) run in one executor;
a third node publishes a path that bends away from the line, then changes
desired.force live. Bad paths are refused with their reason and change
nothing. Every wait is on sim time or on a count, never on a wall-clock
margin.
"""

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from mobman_control.paths import Delayed
from mobman_ros.controller_node import ControllerNode
from mobman_ros.sim_node import SimNode
from mobman_sim.share import package_file
from nav_msgs.msg import Path as PathMsg
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_fixtures import domain_id
from ros_fixtures import executor_with
from ros_fixtures import ros_context
from ros_fixtures import set_parameters
from ros_fixtures import spin_until
from ros_fixtures import WAIT_FOR_EVERY_COMMAND
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.ros

SIM_REMAPS = ['--ros-args', '-r', 'joint_states:=/sim/joint_states', '-r', 'odom:=/sim/odom',
              '-r', 'wrench:=/sim/wrench', '-r', 'imu:=/sim/imu',
              '-r', '~/effort_commands:=/sim/effort_commands']
LINE = {'desired.path': 'line', 'desired.start_x': 0.0, 'desired.start_y': -2.0,
        'desired.heading': 0.0, 'desired.speed': 0.5, 'desired.length': 4.0,
        'desired.accel': 0.5}
END = (0.3, -1.0)       # where the published path ends


def path_message(points, frame='odom', stamp_ns=0):
    """Return a nav_msgs/Path through the (x, y) points."""
    msg = PathMsg()
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    for x, y in points:
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.pose.position.x, pose.pose.position.y = x, y
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


@pytest.fixture(scope='module')
def run():
    """Yield (executor, sim, controller, publisher node, its ~/reference publisher)."""
    scenario = package_file('config', 'scenarios', 'line_stop.yaml')
    with ros_context(domain_id(31)) as context:
        sim = SimNode(context=context, parameter_overrides=[
            WAIT_FOR_EVERY_COMMAND, Parameter('scenario', value=scenario)])
        controller = ControllerNode(context=context, cli_args=SIM_REMAPS, parameter_overrides=[
            Parameter('use_sim_time', value=True),
            *(Parameter(k, value=v) for k, v in LINE.items())])
        user = Node('user', context=context)
        pub = user.create_publisher(PathMsg, '/controller/reference', 1)
        user.markers = []
        user.create_subscription(MarkerArray, '/controller/markers', user.markers.append, 10)
        user.diagnostics = {}
        user.create_subscription(
            DiagnosticArray, '/diagnostics', lambda msg: user.diagnostics.update(
                {st.name: {kv.key: kv.value for kv in st.values} for st in msg.status}), 10)
        with executor_with(context, sim, controller, user) as executor:
            assert spin_until(executor, lambda: sim.world.t >= 0.2 - 1e-9, 60.0)
            yield executor, sim, controller, user, pub


def publish_and_wait(executor, controller, pub, msg):
    """Publish msg; return True once the controller has accepted or refused it."""
    before = (controller.law.reference.path, controller.refused['reference'])
    pub.publish(msg)
    return spin_until(executor, lambda: (controller.law.reference.path,
                                         controller.refused['reference']) != before, 20.0)


@pytest.mark.parametrize('msg, words', [
    (path_message([(0.0, -1.5), END], frame='map'), "frame_id: 'map'"),
    (path_message([(0.0, -1.5), (math.nan, -1.0)]), r'poses\[1\]: not finite'),
    (path_message([(0.0, -1.5), (0.0, -1.5)]), r'poses\[1\]: repeats the point before it'),
    (path_message([]), 'poses: empty'),
])
def test_a_bad_path_is_refused_with_its_reason_and_changes_nothing(run, msg, words):
    executor, _, controller, _, pub = run
    path, refused = controller.law.reference.path, controller.refused['reference']
    assert publish_and_wait(executor, controller, pub, msg)
    assert controller.refused['reference'] == refused + 1
    assert controller.law.reference.path is path
    with pytest.raises(ValueError, match=words):
        controller._reference_of(msg)


def test_the_controller_follows_a_published_path_and_takes_lambda_d_live(run):
    """The base ends within 3 cm of the path's end; lambda_d reaches its new value."""
    executor, sim, controller, user, pub = run
    assert publish_and_wait(executor, controller, pub, path_message([(0.0, -1.5), END]))
    ref = controller.law.reference
    assert isinstance(ref.path, Delayed) and ref.tracker == 'unicycle'
    assert ref.path.t0 == pytest.approx(sim.world.t, abs=0.01)
    (res,) = set_parameters(executor, user, '/controller', {'desired.force': 12.0})
    assert res.successful, res.reason
    end = ref.path.duration + 1.5
    assert spin_until(executor, lambda: sim.world.t >= end, 600.0), sim.world.t
    q = controller._last_reading[0]
    assert math.hypot(q[0] - END[0], q[1] - END[1]) < 0.03
    assert controller.law.reference.force == 12.0
    assert abs(controller.law.telemetry.force - 12.0) < 1.0
    assert controller.refused['law_fault'] == 0 and controller.refused['implausible'] == 0
    # /diagnostics names the path and carries the last ~/state row field by field
    assert spin_until(executor, lambda: any(
        d.get('state.lambda_d') == '12' for d in user.diagnostics.values()), 60.0)
    (diag,) = [d for d in user.diagnostics.values() if 'state.lambda_d' in d]
    assert diag['reference'].startswith('delayed (') and 'unicycle loop' in diag['reference']
    assert float(diag['state.y']) == pytest.approx(END[1], abs=0.05)
    assert controller.law.state.clock is not None            # the path runs on a governed clock
    assert 0.0 <= float(diag['governor_rate']) <= 1.0
    assert diag['start_replans'] == '0' and controller.law.state.replans == 0
    # ~/markers: the path being followed and the surface the law estimates, about the tip
    assert spin_until(executor, lambda: len(user.markers) >= 2, 60.0)
    by_ns = {m.ns: m for m in user.markers[-1].markers}
    assert set(by_ns) == {'desired_path', 'estimated_surface'}
    last = by_ns['desired_path'].points[-1]
    assert math.hypot(last.x - END[0], last.y - END[1]) < 1e-6
    assert len(by_ns['estimated_surface'].points) > 0
    assert len(by_ns['estimated_surface'].points) % 3 == 0          # a triangle list
