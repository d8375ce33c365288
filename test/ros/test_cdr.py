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
The CDR codec of the hot path (mobman_ros.cdr) against rclpy's serialisation.

Both directions, with hypothesis: what rclpy serialises, the decoders read
back bit for bit; what the writers make, rclpy deserialises to the same
values. Bytes in another encapsulation, or cut short, are refused.
"""

from array import array
import struct

from conftest import examples
from geometry_msgs.msg import WrenchStamped
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
from mobman_ros import cdr
from nav_msgs.msg import Odometry
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension

pytestmark = pytest.mark.ros


def bits(values):
    """Return the IEEE bits of floats: NaN, -0.0 and all compare exactly."""
    return struct.pack(f'<{len(values)}d', *values)


doubles_st = st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=7)
text_st = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'),
                  max_size=12)
stamp_st = st.tuples(st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 2 ** 32 - 1))


def test_the_codec_agrees_with_rclpy_here():
    """The start-up check passes with this middleware: both nodes use the codec."""
    assert cdr.cdr_supported()


@settings(max_examples=examples(150), deadline=None)
@given(names=st.lists(text_st, max_size=6), frame=text_st, stamp=stamp_st,
       pos=doubles_st, vel=doubles_st, eff=doubles_st)
def test_joint_state_cdr_is_rclpys(names, frame, stamp, pos, vel, eff):
    """Decoding rclpy's bytes gives the message's values; rclpy reads the encoder's bytes."""
    msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    ns, got_names, got_pos, got_vel = cdr.JointStateDecoder()(serialize_message(msg))
    assert ns == stamp[0] * 1_000_000_000 + stamp[1]
    assert got_names == tuple(names) and bits(got_pos) == bits(pos)
    assert bits(got_vel) == bits(vel)
    n = len(names)
    pos, vel, eff = (pos + [0.0] * n)[:n], (vel + [1.0] * n)[:n], (eff + [2.0] * n)[:n]
    back = deserialize_message(cdr.JointStateCdr(names, frame).pack(
        *stamp, pos, vel, eff), JointState)
    assert (back.header.stamp.sec, back.header.stamp.nanosec) == stamp
    assert back.header.frame_id == frame and list(back.name) == names
    assert bits(back.position) == bits(pos) and bits(back.velocity) == bits(vel)
    assert bits(back.effort) == bits(eff)


@settings(max_examples=examples(100), deadline=None)
@given(frames=st.tuples(text_st, text_st), stamp=stamp_st,
       values=st.lists(st.floats(allow_nan=True), min_size=13, max_size=13),
       cov=st.floats(allow_nan=True))
def test_odometry_and_wrench_cdr_are_rclpys(frames, stamp, values, cov):
    """Pose, twist, force and torque read back bit for bit, whatever the frames and stamp."""
    pose, twist = tuple(values[:7]), tuple(values[7:])
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = frames
    odom.header.stamp.sec, odom.header.stamp.nanosec = stamp
    p, o, t = odom.pose.pose.position, odom.pose.pose.orientation, odom.twist.twist
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = pose
    t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = twist
    odom.pose.covariance[:] = cov
    odom.twist.covariance[5] = cov
    ns, got_frames, got_pose, got_twist = cdr.OdometryDecoder()(serialize_message(odom))
    assert ns == stamp[0] * 1_000_000_000 + stamp[1]
    assert got_frames == tuple(frames)
    assert bits(got_pose) == bits(pose) and bits(got_twist) == bits(twist)
    back = deserialize_message(cdr.OdometryCdr(*frames).pack(*stamp, pose, twist),
                               Odometry)
    assert (back.header.frame_id, back.child_frame_id) == frames
    assert back.header.stamp.sec == stamp[0] and back.header.stamp.nanosec == stamp[1]
    p, o, t = back.pose.pose.position, back.pose.pose.orientation, back.twist.twist
    assert bits((p.x, p.y, p.z, o.x, o.y, o.z, o.w)) == bits(pose)
    assert bits((t.linear.x, t.linear.y, t.linear.z,
                 t.angular.x, t.angular.y, t.angular.z)) == bits(twist)

    force, torque = pose[:3], twist[3:]
    w = WrenchStamped()
    w.header.frame_id = frames[0]
    w.header.stamp.sec, w.header.stamp.nanosec = stamp
    (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z, w.wrench.torque.x,
     w.wrench.torque.y, w.wrench.torque.z) = force + torque
    ns, frame, got_f, got_m = cdr.WrenchStampedDecoder()(serialize_message(w))
    assert frame == frames[0] and bits(got_f + got_m) == bits(force + torque)
    back = deserialize_message(cdr.WrenchStampedCdr(frames[0]).pack(
        *stamp, force, torque), WrenchStamped)
    f, m = back.wrench.force, back.wrench.torque
    assert back.header.frame_id == frames[0]
    assert bits((f.x, f.y, f.z, m.x, m.y, m.z)) == bits(force + torque)


@settings(max_examples=examples(100), deadline=None)
@given(dims=st.lists(st.tuples(text_st, st.integers(0, 2 ** 32 - 1),
                               st.integers(0, 2 ** 32 - 1)), max_size=3),
       data=st.lists(st.floats(allow_nan=True), max_size=40), as_array=st.booleans())
def test_float64_array_cdr_is_rclpys(dims, data, as_array):
    """Any layout and length: data read back bit for bit, the layout kept."""
    msg = Float64MultiArray(data=data)
    msg.layout.dim = [MultiArrayDimension(label=a, size=b, stride=c) for a, b, c in dims]
    msg.layout.data_offset = 3
    assert bits(cdr.Float64ArrayDecoder()(serialize_message(msg))) == bits(data)
    values = array('d', data) if as_array else data
    back = deserialize_message(cdr.Float64ArrayCdr(dims).pack(values),
                               Float64MultiArray)
    assert bits(back.data) == bits(data)
    assert [(d.label, d.size, d.stride) for d in back.layout.dim] == dims


def test_the_decoders_refuse_what_is_not_their_cdr():
    """Another encapsulation, or a message cut short: CdrError or struct.error, no values."""
    js = serialize_message(JointState(name=['a', 'b'], position=[1.0, 2.0],
                                      velocity=[3.0, 4.0]))
    odom = serialize_message(Odometry())
    wrench = serialize_message(WrenchStamped())
    cmd = serialize_message(Float64MultiArray(data=[1.0] * 5))
    decoders = ((cdr.JointStateDecoder(), js), (cdr.OdometryDecoder(), odom),
                (cdr.WrenchStampedDecoder(), wrench), (cdr.Float64ArrayDecoder(), cmd))
    for decode, data in decoders:
        with pytest.raises(cdr.CdrError):
            decode(b'\x00\x00' + data[2:])             # big-endian CDR: rclpy reads it
        for cut in (8, len(data) // 2, len(data) - 12):
            with pytest.raises((cdr.CdrError, struct.error)):
                decode(data[:cut])
