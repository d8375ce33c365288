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
The markers: their builders, the simulator's frames, ~/markers and /robot_description.

The node test steps a realtime simulator itself (its wall-clock timer
cancelled), so which steps publish markers is sim time, not the host's load.
"""

import math

from mobman_ros import markers as mk
from mobman_ros.sim_node import SimNode
from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import load_scenario
from mobman_sim.scenario import paper_scenario_path
from mobman_sim.visuals import urdf_shapes
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from ros_fixtures import domain_id
from ros_fixtures import executor_with
from ros_fixtures import ros_context
from ros_fixtures import spin_until
from std_msgs.msg import String
from visualization_msgs.msg import Marker
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.ros


def paraboloid(alpha=0.05, c=2.0):
    return lambda x, y: c - alpha * (x * x + y * y)


def xyz(p):
    return (p.x, p.y, p.z)


# -- builders ---------------------------------------------------------------------------
def test_ring_vertices_lie_on_the_surface_within_the_band():
    height = paraboloid()
    v = mk.ring_vertices(height, 1.0, 2.0, sectors=12, rings=2)
    assert len(v) == 6 * 12 * 2
    for x, y, z in v:
        assert 1.0 - 1e-9 <= math.hypot(x, y) <= 2.0 + 1e-9
        assert z == pytest.approx(height(x, y))
    with pytest.raises(ValueError, match='inner < outer'):
        mk.ring_vertices(height, 2.0, 1.0)


def test_patch_vertices_cover_the_square():
    v = mk.patch_vertices(paraboloid(), (1.0, -1.0), 0.5, 4)
    assert len(v) == 6 * 4 * 4
    xs, ys = [p[0] for p in v], [p[1] for p in v]
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((0.5, 1.5, -1.5, -0.5))
    with pytest.raises(ValueError, match='cells >= 1'):
        mk.patch_vertices(paraboloid(), (0.0, 0.0), 0.5, 0)


def test_a_triangle_list_needs_whole_triangles():
    m = mk.triangle_list_marker([(0, 0, 0), (1, 0, 0), (0, 1, 0)], 'odom', 's')
    assert m.type == Marker.TRIANGLE_LIST and len(m.points) == 3
    with pytest.raises(ValueError, match='multiple of 3'):
        mk.triangle_list_marker([(0, 0, 0), (1, 0, 0)], 'odom', 's')


def test_controller_markers_desired_path_and_estimated_surface():
    circle = [(2.0 * math.cos(a), 2.0 * math.sin(a))
              for a in (2 * math.pi * k / 100 for k in range(101))]
    path = mk.desired_path_marker(circle, 'odom', t=1.5)
    assert (path.type, path.ns) == (Marker.LINE_STRIP, 'desired_path')
    assert path.header.frame_id == 'odom'
    assert (path.header.stamp.sec, path.header.stamp.nanosec) == (1, 500_000_000)
    assert [xyz(p) for p in path.points] == [(x, y, 0.0) for x, y in circle]
    assert path.scale.x > 0.0 and path.color.a > 0.0
    height = paraboloid(alpha=0.04)
    surface = mk.estimated_surface_marker(height, 'odom', 1.5, 2.5, t=2.0)
    assert surface.type == Marker.TRIANGLE_LIST and surface.ns == 'estimated_surface'
    assert len(surface.points) % 3 == 0 and surface.points
    assert all(p.z == pytest.approx(height(p.x, p.y)) for p in surface.points)


def test_the_force_arrow_starts_at_the_tip():
    m = mk.arrow_marker((1.0, 2.0, 3.0), (0.0, 0.0, 0.2), 'odom', 'f')
    assert [xyz(p) for p in m.points] == [(1.0, 2.0, 3.0), (1.0, 2.0, 3.2)]


# -- the simulator's frames ---------------------------------------------------------------
@pytest.fixture
def sim_markers():
    shapes = urdf_shapes(generate_urdf(load_scenario(paper_scenario_path()).robot))
    surface = mk.ring_vertices(paraboloid(), 1.0, 2.0, sectors=8, rings=1)
    return mk.SimMarkers(shapes, 'odom', surface, refresh=1.0), len(shapes)


def frame(sm, n, t, axle=(0.0, 0.0, 0.0)):
    poses = [((float(i), 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)) for i in range(n)]
    return sm.frame_at(t, poses, (1.0, 1.0, 1.0), (0.0, 0.0, 10.0), axle).markers


def names(markers):
    return [(m.ns, m.id, m.action) for m in markers]


def test_sim_frame_has_bodies_tip_force_and_the_surface_once_a_refresh(sim_markers):
    sm, n = sim_markers
    first = frame(sm, n, 0.0)
    kinds = {m.ns for m in first}
    assert kinds == {'bodies', 'tip', 'contact_force', 'surface'}   # one path point: no strip
    assert [xyz(m.pose.position) for m in first if m.ns == 'bodies'] == \
        [(float(i), 0.0, 0.0) for i in range(n)]
    force = next(m for m in first if m.ns == 'contact_force')
    assert [xyz(p) for p in force.points] == [(1.0, 1.0, 1.0),
                                              (1.0, 1.0, 1.0 + 10.0 * mk.FORCE_SCALE)]
    assert all(m.header.frame_id == 'odom' for m in first)
    second = frame(sm, n, 0.05, axle=(0.5, 0.0, 0.0))
    assert 'surface' not in {m.ns for m in second} and 'path' in {m.ns for m in second}
    assert all((m.header.stamp.sec, m.header.stamp.nanosec) == (0, 50_000_000)
               for m in second)
    assert 'surface' in {m.ns for m in frame(sm, n, 1.0)}


def test_sim_path_is_cut_into_strips_and_the_oldest_deleted(sim_markers):
    sm, n = sim_markers
    strips = {}
    deleted = []
    total = mk.PATH_CHUNK * (mk.PATH_CHUNKS + 2)
    for k in range(total):
        for m in frame(sm, n, 0.5, axle=(k * 2 * mk.PATH_SPACING, 0.0, 0.0)):
            if m.ns == 'path' and m.action == Marker.ADD:
                strips[m.id] = [p.x for p in m.points]
            elif m.ns == 'path':
                deleted.append(m.id)
    ids = sorted(strips)
    assert ids == list(range(len(ids))) and len(ids) >= mk.PATH_CHUNKS + 2
    for a, b in zip(ids, ids[1:-1]):
        assert len(strips[a]) == mk.PATH_CHUNK
        assert strips[b][0] == strips[a][-1]                    # the strips join
    assert deleted == list(range(len(ids) - 1 - mk.PATH_CHUNKS))
    points = sorted({x for s in strips.values() for x in s})
    assert len(points) == total


def test_sim_path_skips_points_closer_than_its_spacing(sim_markers):
    sm, n = sim_markers
    frame(sm, n, 0.0)
    frame(sm, n, 0.0, axle=(0.5 * mk.PATH_SPACING, 0.0, 0.0))
    path = [m for m in frame(sm, n, 0.0, axle=(1.5 * mk.PATH_SPACING, 0.0, 0.0))
            if m.ns == 'path']
    assert [p.x for p in path[0].points] == [0.0, 1.5 * mk.PATH_SPACING]


def test_sim_markers_reset_deletes_the_path(sim_markers):
    sm, n = sim_markers
    for k in range(3):
        frame(sm, n, 0.1 * k, axle=(k * 1.0, 0.0, 0.0))
    sm.reset()
    out = frame(sm, n, 0.0)
    assert ('path', 0, Marker.DELETE) in names(out)
    assert 'surface' in {m.ns for m in out}


# -- the node ---------------------------------------------------------------------------
@pytest.fixture
def viewer_graph():
    """Yield (executor, sim, viewer): a realtime sim the test steps, and a viewer node."""
    with ros_context(domain_id(29)) as context:
        sim = SimNode(context=context, parameter_overrides=[
            Parameter('mode', value='realtime'), Parameter('marker_rate', value=20.0)])
        sim.step_timer.cancel()
        viewer = Node('viewer', context=context)
        viewer.frames, viewer.descriptions = [], []
        viewer.create_subscription(MarkerArray, '/sim/markers', viewer.frames.append, 100)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        viewer.create_subscription(String, '/robot_description', viewer.descriptions.append,
                                   latched)
        with executor_with(context, sim, viewer) as executor:
            yield executor, sim, viewer


def test_sim_publishes_markers_at_the_marker_rate_of_sim_time(viewer_graph):
    executor, sim, viewer = viewer_graph
    # Published before the viewer joined: transient local hands it over.
    assert spin_until(executor, lambda: viewer.descriptions), 'no /robot_description'
    assert viewer.descriptions[0].data == generate_urdf(sim.scenario.robot)
    assert spin_until(executor, lambda: sim._marker_pub.get_subscription_count() > 0)
    for _ in range(150):              # 0.15 s of sim time: frames at 0.05, 0.10, 0.15
        sim._realtime_tick()
    assert spin_until(executor, lambda: len(viewer.frames) >= 3), len(viewer.frames)
    stamps = [m.markers[0].header.stamp for m in viewer.frames[-3:]]
    assert [(s.sec, s.nanosec) for s in stamps] == [(0, 50_000_000), (0, 100_000_000),
                                                    (0, 150_000_000)]
    last = viewer.frames[-1].markers
    bodies = [m for m in last if m.ns == 'bodies']
    assert len(bodies) == len(sim._bodies.shapes)
    assert all(m.header.frame_id == 'odom' for m in last)
    tip = next(m for m in last if m.ns == 'tip')
    truth = sim.world.ground_truth().tip_position
    assert xyz(tip.pose.position) == pytest.approx(tuple(truth), abs=1e-5)
    assert 'path' in {m.ns for m in last}


def test_marker_rate_zero_publishes_no_markers():
    with ros_context(domain_id(29)) as context:
        sim = SimNode(context=context, parameter_overrides=[
            Parameter('mode', value='realtime'), Parameter('marker_rate', value=0.0)])
        try:
            sim.step_timer.cancel()
            for _ in range(100):
                sim._realtime_tick()
            assert sim.count_publishers('/sim/markers') == 0
            assert sim._markers is None
        finally:
            sim.destroy_node()
