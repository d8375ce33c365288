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
A CDR codec for the four message types of the lockstep loop, with ``struct``.

sensor_msgs/JointState, nav_msgs/Odometry, geometry_msgs/WrenchStamped and
std_msgs/Float64MultiArray are written and read as serialised CDR, the
bytes a DDS middleware carries, so no Python message objects are built on
the hot path. The topics and types stay the standard ones: any other
subscriber or publisher sees ordinary messages.

Only plain little-endian CDR (encapsulation 0x0001, the layout Fast DDS and
Cyclone DDS use for ROS 2 messages) is read here; anything else raises
:class:`CdrError`. :func:`cdr_supported` checks both directions against
rclpy's own serialisation at start-up (``mobman_ros.wire`` falls back to
message objects when it fails). The decoders are instances: each keeps what
it has learnt (the last joint names, the struct of each sequence length) for
its own stream, and nothing is cached at module level.
"""

import struct
import sys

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
_d4 = struct.Struct('<4d').unpack_from
_IMU_DOUBLES = 4 + 9 + 3 + 9 + 3 + 9  # Imu: orientation, rates, accelerations, covariances
_IMU_RATE_COV = (4 + 9 + 3) * 8       # offsets from the orientation
_IMU_ACCEL_COV = (4 + 9 + 3 + 9 + 3) * 8
_NATIVE_ARRAY = sys.byteorder == 'little'


class CdrError(ValueError):
    """Bytes that are not the plain little-endian CDR of the expected message."""


class _Doubles:
    """The struct of n little-endian doubles for each n met, kept for the few sizes of a stream."""

    KEEP = 256                          # a stream of odd lengths is not kept

    def __init__(self):
        self._of = {}

    def __call__(self, n):
        s = self._of.get(n)
        if s is None:
            s = struct.Struct(f'<{n}d')
            if len(self._of) < self.KEEP:
                self._of[n] = s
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


def _double_seq(b, p, doubles):
    """Return (tuple of floats, offset after) of the sequence<double> at offset ``p``."""
    n = _u32(b, p)[0]
    p += 4
    if n == 0:
        return (), p
    p = _align8(p)
    end = p + 8 * n
    if end > len(b):
        raise CdrError('sequence beyond the message')
    return doubles(n).unpack_from(b, p), end


def _header(b):
    """Return (stamp in ns, offset after frame_id) of a message that starts with a Header."""
    if b[:2] != CDR_LE[:2]:
        raise CdrError('not plain little-endian CDR')
    sec, nanosec = _stamp(b, 4)
    return sec * 1_000_000_000 + nanosec, 12


def stamp_of_cdr(b):
    """Return the stamp (ns) of a serialised message that starts with a std_msgs/Header."""
    return _header(b)[0]


class JointStateDecoder:
    """
    Reads serialised JointStates: ``decoder(b)`` is (stamp ns, names, positions, velocities).

    A publisher sends the same frame_id and names every time: the decoder
    keeps the bytes of the last ones and decodes them again only when they
    change.
    """

    def __init__(self):
        """Start with no names seen."""
        self._names_seen = (b'', 0, ())     # (bytes of frame_id and names, end, names)
        self._doubles = _Doubles()

    def __call__(self, b):
        """Decode one message; raises CdrError (or struct.error) on bytes it cannot read."""
        ns, p = _header(b)
        key, end, names = self._names_seen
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
            self._names_seen = (b[12:p], p, names)
        positions, p = _double_seq(b, p, self._doubles)
        velocities, p = _double_seq(b, p, self._doubles)
        return ns, names, positions, velocities


class OdometryDecoder:
    """
    Reads serialised Odometry: ``decoder(b)`` is (stamp ns, frames, pose, twist).

    frames = (frame_id, child_frame_id); pose = (x, y, z, qx, qy, qz, qw);
    twist = (vx, vy, vz, wx, wy, wz).
    """

    def __call__(self, b):
        """Decode one message; raises CdrError (or struct.error) on bytes it cannot read."""
        ns, p = _header(b)
        frame, p = _string(b, p)
        child, p = _string(b, p)
        p = _align8(p)
        if p + _ODOM_END > len(b):
            raise CdrError('odometry beyond the message')
        return ns, (frame, child), _d7(b, p), _d6(b, p + _POSE_TO_TWIST)


class WrenchStampedDecoder:
    """Reads serialised WrenchStamped: ``decoder(b)`` is (stamp ns, frame_id, force, torque)."""

    def __call__(self, b):
        """Decode one message; raises CdrError (or struct.error) on bytes it cannot read."""
        ns, p = _header(b)
        frame, p = _string(b, p)
        p = _align8(p)
        if p + 48 > len(b):
            raise CdrError('wrench beyond the message')
        w = _d6(b, p)
        return ns, frame, w[:3], w[3:]


class ImuDecoder:
    """Reads serialised sensor_msgs/Imu: ``decoder(b)`` is (stamp ns, frame_id, orientation)."""

    def __call__(self, b):
        """Decode one message; raises CdrError (or struct.error) on bytes it cannot read."""
        ns, p = _header(b)
        frame, p = _string(b, p)
        p = _align8(p)
        if p + 8 * _IMU_DOUBLES > len(b):
            raise CdrError('imu beyond the message')
        return ns, frame, _d4(b, p)


class Float64ArrayDecoder:
    """Reads serialised Float64MultiArrays: ``decoder(b)`` is the data (tuple of floats)."""

    def __init__(self):
        """Start with no sequence struct made."""
        self._doubles = _Doubles()

    def __call__(self, b):
        """Decode one message; raises CdrError (or struct.error) on bytes it cannot read."""
        if b[:2] != CDR_LE[:2]:
            raise CdrError('not plain little-endian CDR')
        p = 8
        for _ in range(_u32(b, 4)[0]):
            p = _skip_string(b, p) + 8          # label, size, stride
        return _double_seq(b, p + 4, self._doubles)[0]     # after data_offset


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
        self._pack = struct.Struct(f'<{n}d').pack_into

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


class ImuCdr:
    """
    A sensor_msgs/Imu of a fixed frame that gives an orientation only, serialised.

    The rates and accelerations are not given: their covariances' first
    entries are -1, as the message's definition asks; the orientation's
    covariance is zero (known exactly, a simulator's).
    """

    def __init__(self, frame_id):
        """Lay out the message."""
        w = _Writer()
        w.header(frame_id)
        self._at = w.doubles(_IMU_DOUBLES, seq=False)
        self._buf = w.buf
        struct.pack_into('<d', self._buf, self._at + _IMU_RATE_COV, -1.0)
        struct.pack_into('<d', self._buf, self._at + _IMU_ACCEL_COV, -1.0)
        self._pack4 = struct.Struct('<4d').pack_into

    def pack(self, sec, nanosec, orientation):
        """Return the serialised message with orientation (qx, qy, qz, qw)."""
        buf = self._buf
        _pack_stamp(buf, 4, sec, nanosec)
        self._pack4(buf, self._at, *orientation)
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
        self._doubles = _Doubles()

    def pack(self, values):
        """Return the serialised message with ``values`` (floats, or an array of doubles)."""
        n = len(values)
        if not n:
            return self._prefix + _u32_bytes(0)
        data = values.tobytes() if _NATIVE_ARRAY and hasattr(values, 'typecode') \
            else self._doubles(n).pack(*values)
        return b''.join((self._prefix, _u32_bytes(n), self._pad, data))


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
    from sensor_msgs.msg import Imu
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
    ok &= JointStateDecoder()(serialize_message(js)) == (3_000_000_004, names, pos, vel)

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
    ok &= OdometryDecoder()(serialize_message(odom)) == (5_000_000_006, ('o', 'base_link'),
                                                         pose, twist)

    force, torque = (1.5, -2.5, 3.5), (0.25, 0.5, -0.75)
    w = deserialize_message(WrenchStampedCdr('tip').pack(7, 8, force, torque), WrenchStamped)
    f, m = w.wrench.force, w.wrench.torque
    ok &= (w.header.stamp.sec, w.header.stamp.nanosec, w.header.frame_id) == (7, 8, 'tip')
    ok &= (f.x, f.y, f.z, m.x, m.y, m.z) == force + torque
    w.header.frame_id = 'tip_ft_sensor'
    ok &= WrenchStampedDecoder()(serialize_message(w)) == (7_000_000_008, 'tip_ft_sensor',
                                                           force, torque)

    att = (0.01, -0.02, 0.7, 0.71)
    imu = deserialize_message(ImuCdr('base_link').pack(9, 10, att), Imu)
    o = imu.orientation
    ok &= (imu.header.stamp.sec, imu.header.stamp.nanosec, imu.header.frame_id) == (
        9, 10, 'base_link')
    ok &= (o.x, o.y, o.z, o.w) == att and not imu.orientation_covariance.any()
    ok &= imu.angular_velocity_covariance[0] == -1.0 == imu.linear_acceleration_covariance[0]
    imu.header.frame_id = 'imu_link'
    imu.angular_velocity.z = 3.0
    ok &= ImuDecoder()(serialize_message(imu)) == (9_000_000_010, 'imu_link', att)

    data = (1.0, -2.0, 3.5, 4.25, 1e10)
    decode = Float64ArrayDecoder()
    for dims in ((), (('joints', 5, 5),), (('rows', 1, 5), ('a,b,c,d,e', 5, 5))):
        msg = deserialize_message(Float64ArrayCdr(dims).pack(data), Float64MultiArray)
        ok &= tuple(msg.data) == data and [
            (d.label, d.size, d.stride) for d in msg.layout.dim] == list(dims)
        msg.layout.dim = [MultiArrayDimension(label=a, size=b, stride=c) for a, b, c in dims]
        ok &= decode(serialize_message(msg)) == data
    return bool(ok)
