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
The wire format of a node, chosen once: one reader and one writer per message.

A node builds one :class:`Wire` from its ``wire_format`` parameter and takes
from it a reader for each topic it subscribes and a writer for each it
publishes; its callbacks then call the reader and the writer and never ask
which format is in use.

* ``cdr``: subscriptions are raw and readers decode the bytes with
  ``mobman_ros.cdr``; writers return serialised bytes, which rclpy publishes
  as they are. Bytes the codec cannot read (another encapsulation) go to
  rclpy's deserialiser. Refused at start-up if the codec's self-check fails.
* ``messages``: ordinary message objects both ways.
* ``auto``: ``cdr`` where the self-check passes, else ``messages``.

Readers return plain values (stamps in ns, tuples of floats); both formats
give the same floats, since CDR carries float64 exactly.
"""

from array import array
import struct

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension

from . import cdr

WIRE_FORMATS = ('auto', 'cdr', 'messages')


class WireError(ValueError):
    """A received message could not be read (says why)."""


def resolve_format(wire_format):
    """Return 'cdr' or 'messages' for a wire_format value; ValueError if it cannot be had."""
    if wire_format not in WIRE_FORMATS:
        raise ValueError(f'wire_format: expected one of {", ".join(WIRE_FORMATS)}, '
                         f'got {wire_format!r}')
    if wire_format == 'messages':
        return 'messages'
    supported = cdr.cdr_supported()
    if wire_format == 'cdr' and not supported:
        raise ValueError('wire_format: cdr was asked for, but the CDR codec does not agree '
                         "with this middleware's serialisation (use auto or messages)")
    return 'cdr' if supported else 'messages'


def stamp_ns(stamp):
    """Return a builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


# -- what a reader returns, from a message object ----------------------------------------
def _joint_state_values(msg):
    return stamp_ns(msg.header.stamp), tuple(msg.name), msg.position, msg.velocity


def _odometry_values(msg):
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return (stamp_ns(msg.header.stamp), (msg.header.frame_id, msg.child_frame_id),
            (p.x, p.y, p.z, o.x, o.y, o.z, o.w), (lin.x, lin.y, lin.z, ang.x, ang.y, ang.z))


def _wrench_values(msg):
    f, m = msg.wrench.force, msg.wrench.torque
    return stamp_ns(msg.header.stamp), msg.header.frame_id, (f.x, f.y, f.z), (m.x, m.y, m.z)


def _imu_values(msg):
    o = msg.orientation
    return stamp_ns(msg.header.stamp), msg.header.frame_id, (o.x, o.y, o.z, o.w)


def _array_values(msg):
    return msg.data


_READERS = {
    # type: (values of a message object, decoder class of its CDR)
    JointState: (_joint_state_values, cdr.JointStateDecoder),
    Odometry: (_odometry_values, cdr.OdometryDecoder),
    WrenchStamped: (_wrench_values, cdr.WrenchStampedDecoder),
    Imu: (_imu_values, cdr.ImuDecoder),
    Float64MultiArray: (_array_values, cdr.Float64ArrayDecoder),
}


def _cdr_reader(msg_type, values, decoder):
    def read(data):
        try:
            return decoder(data)
        except (cdr.CdrError, struct.error):
            pass
        try:
            msg = deserialize_message(data, msg_type)
        except Exception as exc:     # noqa: B902 - whatever rclpy raises: not readable
            raise WireError(f'{msg_type.__name__} not readable: {exc}') from None
        return values(msg)
    return read


# -- writers of message objects (the same interface as the CDR writers) ------------------
class _JointStateMessage:
    def __init__(self, names, frame_id=''):
        self._msg = JointState(name=list(names))
        self._msg.header.frame_id = frame_id

    def pack(self, sec, nanosec, positions, velocities, efforts):
        msg = self._msg
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        msg.position = array('d', positions)
        msg.velocity = array('d', velocities)
        msg.effort = array('d', efforts)
        return msg


class _OdometryMessage:
    def __init__(self, frame_id, child_frame_id):
        self._msg = Odometry()
        self._msg.header.frame_id = frame_id
        self._msg.child_frame_id = child_frame_id

    def pack(self, sec, nanosec, pose, twist):
        msg = self._msg
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        p, tw = msg.pose.pose, msg.twist.twist
        (p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y,
         p.orientation.z, p.orientation.w) = pose
        (tw.linear.x, tw.linear.y, tw.linear.z,
         tw.angular.x, tw.angular.y, tw.angular.z) = twist
        return msg


class _WrenchMessage:
    def __init__(self, frame_id):
        self._msg = WrenchStamped()
        self._msg.header.frame_id = frame_id

    def pack(self, sec, nanosec, force, torque):
        msg = self._msg
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        w = msg.wrench
        w.force.x, w.force.y, w.force.z = force
        w.torque.x, w.torque.y, w.torque.z = torque
        return msg


class _ImuMessage:
    def __init__(self, frame_id):
        self._msg = Imu()
        self._msg.header.frame_id = frame_id
        self._msg.angular_velocity_covariance[0] = -1.0      # not given
        self._msg.linear_acceleration_covariance[0] = -1.0

    def pack(self, sec, nanosec, orientation):
        msg = self._msg
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        o = msg.orientation
        o.x, o.y, o.z, o.w = orientation
        return msg


class _ArrayMessage:
    def __init__(self, dims=()):
        self._msg = Float64MultiArray()
        self._msg.layout.dim = [MultiArrayDimension(label=a, size=b, stride=c)
                                for a, b, c in dims]

    def pack(self, values):
        msg = self._msg                 # one message, its data replaced (rclpy copies it out)
        msg.data = values if isinstance(values, array) else array('d', values)
        return msg


class RowsWriter:
    """
    Writes flat rows of fields as one Float64MultiArray [rows, fields] per message.

    ``layout(n)`` gives the (label, size, stride) of each dimension for n
    rows; one array writer is kept per row count met.
    """

    def __init__(self, wire, layout, n_fields):
        """Write rows of ``n_fields`` values in ``wire``'s format, laid out by ``layout``."""
        self._wire = wire
        self._layout = layout
        self._n_fields = n_fields
        self._writers = {}

    def pack(self, rows):
        """Return the message of ``rows`` (a flat sequence of floats)."""
        n = len(rows) // self._n_fields
        writer = self._writers.get(n)
        if writer is None:
            writer = self._writers[n] = self._wire.array_writer(self._layout(n))
        return writer.pack(array('d', rows))


class Wire:
    """The readers and writers of one node, all in one format."""

    def __init__(self, wire_format='auto'):
        """Resolve the format (raises ValueError naming wire_format if it cannot be had)."""
        self.format = resolve_format(wire_format)
        self.raw = self.format == 'cdr'          # the subscriptions' raw flag

    def reader(self, msg_type):
        """
        Return a function from what a subscription of msg_type gets to plain values.

        JointState: (stamp ns, names, positions, velocities); Odometry: (stamp
        ns, (frame_id, child_frame_id), pose (7), twist (6)); WrenchStamped:
        (stamp ns, frame_id, force, torque); Imu: (stamp ns, frame_id,
        orientation (4)); Float64MultiArray: its data.
        Raises WireError on a message that cannot be read.
        """
        values, decoder = _READERS[msg_type]
        if self.raw:
            return _cdr_reader(msg_type, values, decoder())
        return values

    def joint_state_writer(self, names, frame_id=''):
        """Return a writer: ``pack(sec, nanosec, positions, velocities, efforts)``."""
        return cdr.JointStateCdr(names, frame_id) if self.raw else _JointStateMessage(
            names, frame_id)

    def odometry_writer(self, frame_id, child_frame_id):
        """Return a writer: ``pack(sec, nanosec, pose, twist)`` (zero covariances)."""
        return cdr.OdometryCdr(frame_id, child_frame_id) if self.raw else _OdometryMessage(
            frame_id, child_frame_id)

    def wrench_writer(self, frame_id):
        """Return a writer: ``pack(sec, nanosec, force, torque)``."""
        return cdr.WrenchStampedCdr(frame_id) if self.raw else _WrenchMessage(frame_id)

    def imu_writer(self, frame_id):
        """Return a writer: ``pack(sec, nanosec, orientation)`` (an orientation-only Imu)."""
        return cdr.ImuCdr(frame_id) if self.raw else _ImuMessage(frame_id)

    def array_writer(self, dims=()):
        """Return a Float64MultiArray writer of a fixed layout: ``pack(values)``."""
        return cdr.Float64ArrayCdr(dims) if self.raw else _ArrayMessage(dims)

    def rows_writer(self, layout, n_fields):
        """Return a :class:`RowsWriter` of this format."""
        return RowsWriter(self, layout, n_fields)
