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
What both nodes share: their main() and the wire format of their hot path.

``run_node`` gives a node an executor, a spin that stops on Ctrl-C and
cleanup. The rest writes and reads the messages of the lockstep loop
(sensor_msgs/JointState, nav_msgs/Odometry, geometry_msgs/WrenchStamped,
std_msgs/Float64MultiArray) as serialised CDR, the bytes a DDS middleware
carries, with ``struct``: the nodes publish bytes and subscribe raw, so no
Python message objects are built on the way. The topics and their types are
the standard ones; any subscriber or publisher sees ordinary messages.

Only plain little-endian CDR (encapsulation 0x0001, the layout Fast DDS and
Cyclone DDS use for ROS 2 messages) is decoded here; :func:`cdr_supported`
checks both directions against rclpy's own serialisation at start-up, and a
node falls back to message objects if it fails. A raw message in any other
encapsulation is handed to rclpy's deserialiser.
"""

from array import array
import gc
import struct
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.task import Future


def make_executor():
    """Return the EventsExecutor of rclpy (lower latency), or a SingleThreadedExecutor."""
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return rclpy.executors.SingleThreadedExecutor()
    return EventsExecutor()


def spin(executor):
    """
    Spin until shutdown, back in Python every 0.1 s (EventsExecutor.spin ignores SIGINT).

    Each call runs every callback that comes within its 0.1 s (a future that
    never completes): about 7 us less per callback than one spin_once each.
    """
    never = Future()
    while rclpy.ok():
        executor.spin_until_future_complete(never, timeout_sec=0.1)


def run_node(node_class, args=None):
    """
    Init rclpy, run one node of node_class until shutdown, clean up.

    Once the node is built, everything made so far (modules, the node, its
    world) is moved out of the garbage collector's way (``gc.freeze``): a full
    collection then no longer walks tens of thousands of objects in the middle
    of a control step.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        executor = make_executor()
        executor.add_node(node)
        gc.collect()
        gc.freeze()
        spin(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


# -- CDR of the lockstep messages -----------------------------------------------------

#: Encapsulation header of plain little-endian CDR (XCDR1), then two option bytes.
CDR_LE = b'\x00\x01\x00\x00'

_u32 = struct.Struct('<I').unpack_from
_stamp = struct.Struct('<iI').unpack_from
_pack_stamp = struct.Struct('<iI').pack_into
_d6 = struct.Struct('<6d').unpack_from
_d7 = struct.Struct('<7d').unpack_from
_u32_bytes = struct.Struct('<I').pack
_POSE_TO_TWIST = (7 + 36) * 8      # Odometry: the pose and its covariance, then the twist
_ODOM_END = _POSE_TO_TWIST + (6 + 36) * 8
_doubles_of = {}                  # n -> struct of n little-endian doubles


class CdrError(ValueError):
    """Bytes that are not the plain little-endian CDR of the expected message."""


def _doubles_struct(n):
    s = _doubles_of.get(n)
    if s is None:
        s = struct.Struct(f'<{n}d')
        if len(_doubles_of) < 256:      # the few sizes of a run; a stream of odd ones
            _doubles_of[n] = s          # is not kept
    return s


def _align8(p):
    """Return offset ``p`` rounded up to 8 bytes of the payload (which starts at 4)."""
    return p + ((4 - p) & 7)


def _string(b, p):
    """Return (text, offset after it) of the CDR string at 4-aligned offset ``p``."""
    n = _u32(b, p)[0]
    end = p + 4 + n
    if n == 0 or end > len(b):
        raise CdrError('string beyond the message')
    return b[p + 4:end - 1].decode('utf-8', 'replace'), (end + 3) & ~3


def _skip_string(b, p):
    n = _u32(b, p)[0]
    end = p + 4 + n
    if n == 0 or end > len(b):
        raise CdrError('string beyond the message')
    return (end + 3) & ~3


def _double_seq(b, p):
    """Return (tuple of floats, offset after) of the sequence<double> at offset ``p``."""
    n = _u32(b, p)[0]
    p += 4
    if n == 0:
        return (), p
    p = _align8(p)
    end = p + 8 * n
    if end > len(b):
        raise CdrError('sequence beyond the message')
    return _doubles_struct(n).unpack_from(b, p), end


def _header(b):
    """Return (stamp in ns, offset after frame_id) of a message that starts with a Header."""
    if b[:2] != CDR_LE[:2]:
        raise CdrError('not plain little-endian CDR')
    sec, nanosec = _stamp(b, 4)
    return sec * 1_000_000_000 + nanosec, 12


def stamp_of_cdr(b):
    """Return the stamp (ns) of a serialised message that starts with a std_msgs/Header."""
    return _header(b)[0]


# The frame_id and names of the last JointState decoded, as bytes, and where they end:
# a publisher sends the same ones every time, so they are decoded once.
_names_seen = (b'', 0, ())


def decode_joint_state(b):
    """Return (stamp ns, names, positions, velocities) of a serialised JointState."""
    global _names_seen
    ns, p = _header(b)
    key, end, names = _names_seen
    if b[p:end] == key and end > p:
        p = end
    else:
        p = _skip_string(b, p)
        count = _u32(b, p)[0]
        p += 4
        if 8 * count > len(b) - p:
            raise CdrError('too many names for the message')
        names = []
        for _ in range(count):
            name, p = _string(b, p)
            names.append(name)
        names = tuple(names)
        _names_seen = (b[12:p], p, names)
    positions, p = _double_seq(b, p)
    velocities, p = _double_seq(b, p)
    return ns, names, positions, velocities


def decode_odometry(b):
    """
    Return (stamp ns, frames, pose, twist) of a serialised Odometry.

    frames = (frame_id, child_frame_id); pose = (x, y, z, qx, qy, qz, qw);
    twist = (vx, vy, vz, wx, wy, wz).
    """
    ns, p = _header(b)
    frame, p = _string(b, p)
    child, p = _string(b, p)
    p = _align8(p)
    if p + _ODOM_END > len(b):
        raise CdrError('odometry beyond the message')
    return ns, (frame, child), _d7(b, p), _d6(b, p + _POSE_TO_TWIST)


def decode_wrench_stamped(b):
    """Return (stamp ns, frame_id, force (3), torque (3)) of a serialised WrenchStamped."""
    ns, p = _header(b)
    frame, p = _string(b, p)
    p = _align8(p)
    if p + 48 > len(b):
        raise CdrError('wrench beyond the message')
    w = _d6(b, p)
    return ns, frame, w[:3], w[3:]


def decode_float64_array(b):
    """Return the data (tuple of floats) of a serialised Float64MultiArray."""
    if b[:2] != CDR_LE[:2]:
        raise CdrError('not plain little-endian CDR')
    p = 8
    for _ in range(_u32(b, 4)[0]):
        p = _skip_string(b, p) + 8          # label, size, stride
    return _double_seq(b, p + 4)[0]         # after data_offset


class _Writer:
    """Builds plain little-endian CDR; offsets count from the start of the bytes."""

    def __init__(self):
        self.buf = bytearray(CDR_LE)

    def pad(self, n):
        self.buf += bytes((4 - len(self.buf)) % n)

    def u32(self, v):
        self.pad(4)
        self.buf += _u32_bytes(v)

    def string(self, text):
        data = text.encode('utf-8') + b'\x00'
        self.u32(len(data))
        self.buf += data

    def doubles(self, n, seq=True):
        """Reserve room for n zero doubles, a sequence if ``seq``; return their offset."""
        if seq:
            self.u32(n)
        if n:
            self.pad(8)
        at = len(self.buf)
        self.buf += bytes(8 * n)
        return at

    def header(self, frame_id):
        self.buf += bytes(8)                # stamp: rewritten per message
        self.string(frame_id)


class JointStateCdr:
    """A JointState of fixed names and frame, serialised; stamp and values set per message."""

    def __init__(self, names, frame_id=''):
        """Lay out the message for ``names`` (positions, velocities, efforts: one each)."""
        w = _Writer()
        w.header(frame_id)
        w.u32(len(names))
        for name in names:
            w.string(name)
        n = len(names)
        self._at = [w.doubles(n) for _ in range(3)]
        self._buf = w.buf
        self._pack = _doubles_struct(n).pack_into

    def pack(self, sec, nanosec, positions, velocities, efforts):
        """Return the serialised message with this stamp and these values."""
        buf, (p, v, e), pack = self._buf, self._at, self._pack
        _pack_stamp(buf, 4, sec, nanosec)
        pack(buf, p, *positions)
        pack(buf, v, *velocities)
        pack(buf, e, *efforts)
        return bytes(buf)


class OdometryCdr:
    """An Odometry of fixed frames and zero covariances, serialised; pose and twist per message."""

    def __init__(self, frame_id, child_frame_id):
        """Lay out the message."""
        w = _Writer()
        w.header(frame_id)
        w.string(child_frame_id)
        self._pose = w.doubles(7 + 36, seq=False)
        self._twist = w.doubles(6 + 36, seq=False)
        self._buf = w.buf
        self._pack7 = struct.Struct('<7d').pack_into
        self._pack6 = struct.Struct('<6d').pack_into

    def pack(self, sec, nanosec, pose, twist):
        """Return the serialised message: pose (x, y, z, qx, qy, qz, qw), twist (6)."""
        buf = self._buf
        _pack_stamp(buf, 4, sec, nanosec)
        self._pack7(buf, self._pose, *pose)
        self._pack6(buf, self._twist, *twist)
        return bytes(buf)


class WrenchStampedCdr:
    """A WrenchStamped of a fixed frame, serialised; stamp, force and torque per message."""

    def __init__(self, frame_id):
        """Lay out the message."""
        w = _Writer()
        w.header(frame_id)
        self._at = w.doubles(6, seq=False)
        self._buf = w.buf
        self._pack3 = struct.Struct('<3d').pack_into

    def pack(self, sec, nanosec, force, torque):
        """Return the serialised message."""
        buf, at = self._buf, self._at
        _pack_stamp(buf, 4, sec, nanosec)
        self._pack3(buf, at, *force)
        self._pack3(buf, at + 24, *torque)
        return bytes(buf)


class Float64ArrayCdr:
    """A Float64MultiArray of a fixed layout, serialised; any number of values per message."""

    def __init__(self, dims=()):
        """Lay out the message; ``dims`` are (label, size, stride) of its layout."""
        w = _Writer()
        w.u32(len(dims))
        for label, size, stride in dims:
            w.string(label)
            w.u32(size)
            w.u32(stride)
        w.u32(0)                            # data_offset
        self._prefix = bytes(w.buf)
        # the data's count ends 4-aligned; the doubles then start 8-aligned
        self._pad = bytes((4 - len(w.buf) - 4) % 8)

    def pack(self, values):
        """Return the serialised message with ``values`` (floats, or an array of doubles)."""
        n = len(values)
        if not n:
            return self._prefix + _u32_bytes(0)
        data = values.tobytes() if _NATIVE_ARRAY and hasattr(values, 'typecode') \
            else _doubles_struct(n).pack(*values)
        return b''.join((self._prefix, _u32_bytes(n), self._pad, data))


_NATIVE_ARRAY = sys.byteorder == 'little'


def cdr_supported():
    """
    Return True if the codec above agrees with rclpy's serialisation, both ways.

    Each message type is encoded here and read back by rclpy, and serialised by
    rclpy and decoded here, with values that are not all equal.
    """
    try:
        return _check_cdr()
    except Exception:       # noqa: B902 - any failure means: do not use the codec
        return False


def _check_cdr():
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from std_msgs.msg import MultiArrayDimension

    names = ('wheel_left_joint', 'a', 'arm_joint_3')
    pos, vel, eff = (0.5, -1.25, 3.0), (1e-300, 2.0, -0.0), (7.0, 8.5, -9.0)
    js = deserialize_message(JointStateCdr(names, 'f').pack(12, 345, pos, vel, eff), JointState)
    ok = (js.header.stamp.sec, js.header.stamp.nanosec, js.header.frame_id) == (12, 345, 'f')
    ok &= (tuple(js.name), tuple(js.position), tuple(js.velocity), tuple(js.effort)) == (
        names, pos, vel, eff)
    js = JointState(name=list(names), position=list(pos), velocity=list(vel))
    js.header.stamp.sec, js.header.stamp.nanosec, js.header.frame_id = 3, 4, 'ab'
    ok &= decode_joint_state(serialize_message(js)) == (3_000_000_004, names, pos, vel)

    pose, twist = (1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 0.9), (4.0, 5.0, 6.0, 7.0, 8.0, 9.0)
    odom = deserialize_message(OdometryCdr('odom', 'base').pack(5, 6, pose, twist), Odometry)
    p, o, t = odom.pose.pose.position, odom.pose.pose.orientation, odom.twist.twist
    ok &= (odom.header.stamp.sec, odom.header.stamp.nanosec, odom.header.frame_id,
           odom.child_frame_id) == (5, 6, 'odom', 'base')
    ok &= (p.x, p.y, p.z, o.x, o.y, o.z, o.w) == pose
    ok &= (t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z) == twist
    ok &= not odom.pose.covariance.any() and not odom.twist.covariance.any()
    odom.header.frame_id, odom.child_frame_id = 'o', 'base_link'
    odom.pose.covariance[3] = 11.0
    ok &= decode_odometry(serialize_message(odom)) == (5_000_000_006, ('o', 'base_link'),
                                                       pose, twist)

    force, torque = (1.5, -2.5, 3.5), (0.25, 0.5, -0.75)
    w = deserialize_message(WrenchStampedCdr('tip').pack(7, 8, force, torque), WrenchStamped)
    f, m = w.wrench.force, w.wrench.torque
    ok &= (w.header.stamp.sec, w.header.stamp.nanosec, w.header.frame_id) == (7, 8, 'tip')
    ok &= (f.x, f.y, f.z, m.x, m.y, m.z) == force + torque
    w.header.frame_id = 'tip_ft_sensor'
    ok &= decode_wrench_stamped(serialize_message(w)) == (7_000_000_008, 'tip_ft_sensor',
                                                          force, torque)

    data = (1.0, -2.0, 3.5, 4.25, 1e10)
    for dims in ((), (('joints', 5, 5),), (('rows', 1, 5), ('a,b,c,d,e', 5, 5))):
        msg = deserialize_message(Float64ArrayCdr(dims).pack(data), Float64MultiArray)
        ok &= tuple(msg.data) == data and [
            (d.label, d.size, d.stride) for d in msg.layout.dim] == list(dims)
        msg.layout.dim = [MultiArrayDimension(label=a, size=b, stride=c) for a, b, c in dims]
        ok &= decode_float64_array(serialize_message(msg)) == data
    return bool(ok)


def batch_layout(fields, rows, row_label):
    """
    Return the layout (label, size, stride) of a Float64MultiArray of ``rows`` rows of fields.

    One row: [fields] (dim[0].label names the fields); more: [rows, fields]
    (dim[0].label is row_label, dim[1].label names the fields), row-major.
    """
    n = len(fields)
    named = (','.join(fields), n, n)
    return (named,) if rows == 1 else ((row_label, rows, rows * n), named)


def publish_rows(publisher, rows, n_fields, layout, writers, cdr):
    """
    Publish flat rows of n_fields values as one Float64MultiArray [steps, fields].

    layout(n) gives the (label, size, stride) of each dimension for n rows;
    writers caches a Float64ArrayCdr per n when cdr (the bytes are published),
    else a message object is built.
    """
    n = len(rows) // n_fields
    if cdr:
        writer = writers.get(n)
        if writer is None:
            writer = writers[n] = Float64ArrayCdr(layout(n))
        publisher.publish(writer.pack(array('d', rows)))
        return
    from std_msgs.msg import Float64MultiArray
    from std_msgs.msg import MultiArrayDimension
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=a, size=b, stride=c) for a, b, c in layout(n)]
    msg.data = array('d', rows)
    publisher.publish(msg)
