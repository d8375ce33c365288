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
Record topics into a rosbag2 bag (MCAP storage), as ``ros2 bag record -s mcap`` does.

:class:`BagRecorder` puts raw (serialised) subscriptions on a node and writes
each message's CDR bytes unchanged, stamped with its reception time, through the
``rosbags`` writer: a folder holding ``metadata.yaml`` (rosbag2 version 9,
Jazzy's) and one ``.mcap`` file whose schemas carry the full message
definitions, so rosbag2, Foxglove and the mcap readers open it. mobman-demo
attaches one to its observer node; :class:`RecorderNode` is the same
recorder as a node of its own (``ros2 run mobman recorder --ros-args -p
out:=DIR``; ``bag:=DIR`` of the launch file starts it).

Nothing is lost on the recorder's side, and what would be is counted: every
subscription is reliable (best effort only where a publisher offers no more)
with a deep queue, and transient-local where every publisher is, so a late
recorder still gets what those kept. ``reliability='best_effort'`` makes
the volatile topics' subscriptions best effort (the latched ones stay as
their publishers offer): the loop's publishers then handle no
acknowledgements from the recorder and re-send it nothing, and what the
recorder misses is lost, counted as below. Every message taken carries its
writer's sequence number: on a topic with one writer, a number skipped is a
message lost, counted in :meth:`BagRecorder.lost` and written into
metadata.yaml (``custom_data``, ``messages_lost``). The package's own topics
(:data:`KNOWN_TOPICS`) are subscribed at once, before their publishers
exist, so the first message of each is recorded too; any other topic is
found by a scan of the graph every ``discovery_period`` s. No executor runs
a callback per message: the owner calls :meth:`BagRecorder.take_pending`
every 10 ms or so, which takes all that waits, several messages per call.
"""

import importlib
import os
import sys
import time

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.qos import HistoryPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
import yaml

from .bag_options import RELIABILITIES
from .priority import NICEST
from .priority import RECORDER_NICENESS
from .priority import yield_cpu

#: Queue depth of every recording subscription.
DEPTH = 10000
#: Seconds between two takes of the recorder node (well within DEPTH messages).
TAKE_PERIOD = 0.01
#: Seconds between two looks at how many writers a recorded topic has.
WRITERS_RECHECK = 0.1

#: The package's topics, as the launch file and mobman-demo wire them:
#: name -> (type, durability of their publishers).
KNOWN_TOPICS = {
    '/clock': ('rosgraph_msgs/msg/Clock', DurabilityPolicy.VOLATILE),
    '/sim/joint_states': ('sensor_msgs/msg/JointState', DurabilityPolicy.VOLATILE),
    '/sim/odom': ('nav_msgs/msg/Odometry', DurabilityPolicy.VOLATILE),
    '/sim/wrench': ('geometry_msgs/msg/WrenchStamped', DurabilityPolicy.VOLATILE),
    '/sim/imu': ('sensor_msgs/msg/Imu', DurabilityPolicy.VOLATILE),
    '/sim/ground_truth': ('std_msgs/msg/Float64MultiArray', DurabilityPolicy.VOLATILE),
    '/sim/effort_commands': ('std_msgs/msg/Float64MultiArray', DurabilityPolicy.VOLATILE),
    '/controller/state': ('std_msgs/msg/Float64MultiArray', DurabilityPolicy.VOLATILE),
    '/diagnostics': ('diagnostic_msgs/msg/DiagnosticArray', DurabilityPolicy.VOLATILE),
    '/sim/markers': ('visualization_msgs/msg/MarkerArray', DurabilityPolicy.VOLATILE),
    # latched: the URDF is there for any subscriber that comes later
    '/robot_description': ('std_msgs/msg/String', DurabilityPolicy.TRANSIENT_LOCAL),
    # rcl's log publisher keeps its last 1000 lines for late subscribers (Jazzy)
    '/rosout': ('rcl_interfaces/msg/Log', DurabilityPolicy.TRANSIENT_LOCAL),
    '/parameter_events': ('rcl_interfaces/msg/ParameterEvent', DurabilityPolicy.VOLATILE),
}


class BagError(ValueError):
    """A bag that cannot be written (the folder exists, a type is unknown)."""


def message_class(type_name):
    """Return the Python class of a message type 'pkg/msg/Name'; BagError if none."""
    try:
        pkg, kind, name = type_name.split('/')
        return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    except (ValueError, ImportError, AttributeError):
        raise BagError(f'message type {type_name} is not installed') from None


def _qos_time(duration):
    """Return an rclpy Duration as the rosbags QoS time (sec, nsec)."""
    from rosbags.interfaces import QosTime
    ns = duration.nanoseconds
    return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)


def offered_qos(profile):
    """Return an rclpy QoSProfile as the rosbags Qos written in metadata.yaml."""
    from rosbags.interfaces import Qos
    from rosbags.interfaces import QosDurability
    from rosbags.interfaces import QosHistory
    from rosbags.interfaces import QosLiveliness
    from rosbags.interfaces import QosReliability
    return Qos(QosHistory(int(profile.history)), int(profile.depth),
               QosReliability(int(profile.reliability)),
               QosDurability(int(profile.durability)),
               _qos_time(profile.deadline), _qos_time(profile.lifespan),
               QosLiveliness(int(profile.liveliness)),
               _qos_time(profile.liveliness_lease_duration),
               bool(profile.avoid_ros_namespace_conventions))


def recording_qos(publishers, durability=None, reliability=RELIABILITIES[0]):
    """
    Return the QoS that records everything the publishers send.

    Reliable unless a publisher is best effort (a reliable reader would not
    match it), transient-local only if every publisher is (else volatile, which
    matches both), keep-last DEPTH. durability: imposed (a topic subscribed
    before its publishers exist). reliability ``'best_effort'``: a volatile
    topic is subscribed best effort whatever its publishers offer (a
    transient-local one keeps the above, so that what its publishers kept
    still comes to a late recorder).
    """
    if reliability not in RELIABILITIES:
        raise BagError(f'reliability: {reliability!r}, expected one of '
                       f'{", ".join(RELIABILITIES)}')
    profiles = [p.qos_profile for p in publishers]
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
    if durability is None:
        durability = DurabilityPolicy.VOLATILE
        if profiles and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles):
            durability = DurabilityPolicy.TRANSIENT_LOCAL
    if reliability == 'best_effort' and durability == DurabilityPolicy.VOLATILE:
        reliable = False
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DEPTH,
                      reliability=(ReliabilityPolicy.RELIABLE if reliable
                                   else ReliabilityPolicy.BEST_EFFORT),
                      durability=durability)


class BagWriter:
    """
    A rosbag2 bag being written (rosbags' writer, MCAP storage, metadata version 9).

    Chunks are zstd-compressed inside the MCAP file (the bag itself is not, as
    rosbag2's own MCAP storage does it); ``custom_data`` goes into
    metadata.yaml (rosbag2 reads it as a map, so it is never left empty).
    """

    def __init__(self, path, custom_data=None):
        """Create the bag folder ``path`` (BagError if it exists)."""
        from rosbags.rosbag2 import StoragePlugin
        from rosbags.rosbag2 import Writer
        from rosbags.rosbag2 import WriterError
        from rosbags.rosbag2.enums import CompressionFormat
        from rosbags.rosbag2.enums import CompressionMode
        from rosbags.typesys import get_typestore
        from rosbags.typesys import Stores
        if os.path.exists(path):
            raise BagError(f'{path} exists already (a bag is written to a new folder)')
        self.path = path
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self._writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        data = {'recorded_by': 'mobman'}
        data.update(custom_data or {})
        for key, value in data.items():
            self._writer.set_custom_data(str(key), str(value))
        try:
            self._writer.open()
        except WriterError as exc:
            raise BagError(str(exc)) from None
        self.counts = {}
        self._open = True

    def knows(self, type_name):
        """Return whether the message definition of type_name can be written."""
        return type_name in self.typestore.fielddefs

    def add(self, topic, type_name, offered=()):
        """Add a connection (topic, type, the publishers' QoS profiles); return it."""
        if not self.knows(type_name):
            raise BagError(f'{topic}: no message definition of {type_name} to write')
        conn = self._writer.add_connection(topic, type_name, typestore=self.typestore,
                                           offered_qos_profiles=list(offered))
        self.counts[(topic, type_name)] = 0
        return conn

    def write(self, conn, stamp_ns, data):
        """Write one serialised message of connection conn, stamped stamp_ns."""
        self._writer.write(conn, stamp_ns, data)
        self.counts[(conn.topic, conn.msgtype)] += 1

    def set_custom_data(self, key, value):
        """Set one more custom_data entry of metadata.yaml (before close)."""
        self._writer.set_custom_data(str(key), str(value))

    def close(self):
        """Write the summary and metadata.yaml (once)."""
        if self._open:
            self._open = False
            self._writer.close()


class SequenceCheck:
    """
    Messages lost, counted from their writers' sequence numbers (1, 2, 3, ... per writer).

    :meth:`note` gets the number of each message of a topic in the order
    taken (a subscription's queue keeps its writer's order): a number
    skipped between two noted ones is a message that never arrived. Only a
    topic with one writer can be checked so: once a number goes back (a
    second writer, or a new one) or the recorder sees a second writer
    matched, the topic is *shared* and left out of :meth:`lost`.
    """

    def __init__(self):
        """Start with no topic seen."""
        self.first = {}                   # key -> number of its first message noted
        self.last = {}                    # key -> highest number noted
        self.skipped = {}                 # key -> numbers skipped
        self.shared = set()

    def note(self, key, number):
        """Note a message of key numbered number (None or 0: no number, ignored)."""
        if not number:
            return
        last = self.last.get(key)
        if last is None:
            self.first[key] = number
            self.skipped[key] = 0
        elif number > last + 1:
            self.skipped[key] += number - last - 1
        elif number <= last:
            self.shared.add(key)
            return
        self.last[key] = number

    def checked(self):
        """Return the keys followed from one writer (those lost() speaks for)."""
        return sorted(k for k in self.last if k not in self.shared)

    def lost(self):
        """Return {key: messages lost} of the checked keys where any were."""
        return {k: self.skipped[k] for k in self.checked() if self.skipped[k]}


class BagRecorder:
    """
    Raw subscriptions of ``node`` whose messages go into a :class:`BagWriter`.

    topics: the names to record (None: every topic the graph shows); the
    package's own (:data:`KNOWN_TOPICS`) among them are subscribed at once.
    reliability: ``'reliable'`` or ``'best_effort'`` (:func:`recording_qos`;
    written into metadata.yaml's ``custom_data`` as ``recording_reliability``).
    in_process: topics that only publishers of this process write (the
    simulator's own, for its bag): taken best effort whatever reliability
    says. Within one process the middleware hands each message straight to
    the subscription's queue (DEPTH deep, emptied by every take), so a
    reliable reader there would be safe for nothing and still cost the
    writer the reliable protocol's bookkeeping; the sequence numbers still
    check that nothing was lost.
    Call :meth:`discover` now and then to pick up the others, and
    :meth:`close` at the end (after the publishers are gone and the last
    messages taken, for a complete bag).
    """

    def __init__(self, node, path, topics=None, custom_data=None,
                 reliability=RELIABILITIES[0], in_process=()):
        """Open the bag at path and subscribe the known topics at once."""
        recording_qos((), reliability=reliability)     # BagError before any folder is made
        self.node = node
        self.reliability = reliability
        data = dict(custom_data or {}, recording_reliability=reliability)
        if in_process:
            data['taken_best_effort_in_process'] = ' '.join(sorted(in_process))
        self.writer = BagWriter(path, data)
        # The subscriptions are on a node of their own that no executor spins:
        # take_pending() takes their messages in one go, several per call, at
        # a fraction of the cost of one executor callback per message.
        # (no global arguments: a launch file's __node:= remap names every node of
        # the process, and two nodes of one name would share one /rosout publisher)
        self._takes = Node(node.get_name() + '_bag', context=node.context,
                           use_global_arguments=False, enable_rosout=False,
                           start_parameter_services=False)
        self._conns = {}
        self.topics = None if topics is None else set(topics)
        self.subscribed = {}              # (topic, type) -> subscription
        self._taking = ()                 # its items, as take_pending goes through them
        self._recheck = {}                # key -> when to ask its writers' count again
        self.skipped = set()
        self.messages = 0
        self.sequences = SequenceCheck()
        self.in_process = frozenset(in_process)
        for topic, (type_name, durability) in KNOWN_TOPICS.items():
            if self._wanted(topic):
                self._subscribe(topic, type_name,
                                recording_qos((), durability, self._reliability(topic)))

    def own_node(self):
        """Return (name, namespace) of the node its subscriptions are on (to tell them apart)."""
        return self._takes.get_name(), self._takes.get_namespace()

    def _reliability(self, topic):
        return RELIABILITIES[1] if topic in self.in_process else self.reliability

    def _wanted(self, topic):
        return self.topics is None or topic in self.topics

    def discover(self):
        """Subscribe every wanted topic of the graph not yet recorded; return how many."""
        added = 0
        for topic, types in self.node.get_topic_names_and_types():
            if not self._wanted(topic):
                continue
            for type_name in types:
                key = (topic, type_name)
                if key in self.subscribed or key in self.skipped:
                    continue
                publishers = [p for p in self.node.get_publishers_info_by_topic(topic)
                              if p.topic_type == type_name]
                if not publishers:
                    continue              # only subscribers so far
                try:
                    qos = recording_qos(publishers, reliability=self._reliability(topic))
                    self._subscribe(topic, type_name, qos)
                    added += 1
                    self.node.get_logger().info(
                        f'recording {topic} ({type_name}, {qos.reliability.name.lower()}, '
                        f'{qos.durability.name.lower()})')
                except BagError as exc:
                    self.skipped.add(key)
                    self.node.get_logger().warning(f'not recorded: {exc}')
        return added

    def _subscribe(self, topic, type_name, qos):
        if not self.writer.knows(type_name):
            raise BagError(f'{topic}: no message definition of {type_name}')
        self.subscribed[(topic, type_name)] = self._takes.create_subscription(
            message_class(type_name), topic, _never_called, qos, raw=True)
        self._taking = tuple(self.subscribed.items())

    def _connection(self, key):
        """Return the bag's connection of (topic, type), made at its first message."""
        conn = self._conns.get(key)
        if conn is None:
            conn = self._conns[key] = self.writer.add(key[0], key[1], self._offered(*key))
        return conn

    def _offered(self, topic, type_name):
        """Return the QoS profiles the topic's publishers offer (for metadata.yaml)."""
        return [offered_qos(p.qos_profile)
                for p in self.node.get_publishers_info_by_topic(topic)
                if p.topic_type == type_name]

    def taking(self, topics):
        """Return the subscriptions of the topics, for :meth:`take_pending` to go through."""
        return tuple((key, sub) for key, sub in self._taking if key[0] in topics)

    def take_pending(self, subscriptions=None):
        """
        Record every message waiting in the subscriptions' queues; return how many.

        Call it often (every 10 ms or so) while recording, and once more at
        the end. The messages are written in the order they were received,
        each stamped with its reception time (the middleware's, system clock),
        as rosbag2 stamps them. subscriptions: only those (:meth:`taking`;
        default all), for an owner that takes its busiest topics more often
        than the rest.
        """
        got = []
        note = self.sequences.note
        shared, recheck, now = self.sequences.shared, self._recheck, None
        for key, sub in self._taking if subscriptions is None else subscriptions:
            before = len(got)
            try:
                with sub.handle:
                    while True:
                        taken = sub.handle.take_message(sub.msg_type, True)
                        if taken is None:
                            break
                        data, info = taken
                        got.append((info.get('received_timestamp') or time.time_ns(), key,
                                    data))
                        note(key, info.get('publication_sequence_number'))
                if len(got) > before and key not in shared:
                    # two writers' numbers are not checked (asked of the graph at most
                    # every WRITERS_RECHECK s a topic: the query costs more than a take)
                    now = time.monotonic() if now is None else now
                    if now >= recheck.get(key, 0.0):
                        recheck[key] = now + WRITERS_RECHECK
                        if sub.get_publisher_count() > 1:
                            shared.add(key)
            except Exception:    # noqa: B902 - a subscription or context already gone
                continue
        got.sort(key=_first)
        write = self.writer.write
        for stamp, key, data in got:
            write(self._connection(key), stamp, data)
        self.messages += len(got)
        return len(got)

    def lost(self):
        """Return {(topic, type): messages lost} where any were (:class:`SequenceCheck`)."""
        return self.sequences.lost()

    def close(self, logger=None):
        """
        Take what is waiting, destroy the subscriptions, write the bag's index and metadata.

        Returns the counts {(topic, type): messages}; with a logger, says what
        the bag holds (info) and each topic's losses (a warning).
        """
        if self.node.context.ok():
            self.take_pending()
        # what the writers' sequence numbers say, in metadata.yaml for any reader
        self.writer.set_custom_data('messages_lost', '; '.join(
            f'{topic} {n}' for (topic, _), n in self.lost().items()) or 'none')
        self.writer.set_custom_data('messages_lost_checked_on', ' '.join(
            topic for topic, _ in self.sequences.checked()) or 'none')
        try:
            self._takes.destroy_node()
        except Exception:        # noqa: B902 - shutting down: the context may be gone
            pass
        self.subscribed.clear()
        self._taking = ()
        self.writer.close()
        counts = dict(self.writer.counts)
        if logger is not None:
            logger.info(f'bag {self.writer.path}: {sum(counts.values())} messages on '
                        f'{len(counts)} topics')
            for (topic, _), n in self.lost().items():
                logger.warning(f'bag: {n} messages of {topic} were lost '
                               '(skipped in the sequence numbers of its writer)')
        return counts


def bag_summary(folder):
    """
    Return (counts, lost) of a closed bag, from its metadata.yaml: {(topic, type): n} each.

    counts: the messages of each topic; lost: what the writers' sequence
    numbers said was lost (custom_data ``messages_lost``, as :meth:`BagRecorder.close`
    writes it). For a bag another process wrote (the simulator node's ``bag``).
    BagError if the folder has no readable metadata.yaml (the bag was not closed).
    """
    path = os.path.join(folder, 'metadata.yaml')
    try:
        with open(path, encoding='utf-8') as f:
            meta = yaml.safe_load(f)['rosbag2_bagfile_information']
        listed = [(t['topic_metadata']['name'], t['topic_metadata']['type'],
                   int(t['message_count'])) for t in meta['topics_with_message_count']]
        said = (meta.get('custom_data') or {}).get('messages_lost', 'none')
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        raise BagError(f'{path}: not the metadata of a closed bag ({exc})') from None
    counts = {(topic, type_name): n for topic, type_name, n in listed}
    types = {topic: type_name for topic, type_name, _ in listed}
    lost = {}
    for item in ([] if said == 'none' else said.split('; ')):
        topic, _, n = item.rpartition(' ')
        lost[(topic, types.get(topic, ''))] = int(n)
    return counts, lost


def _never_called(data):
    """Stand in for a subscription callback: no executor spins the recorder's node."""


def _first(item):
    return item[0]


def default_bag_name():
    """Return rosbag2's default folder name: rosbag2_YYYY_MM_DD-HH_MM_SS."""
    return time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S')


class RecorderNode(Node):
    """
    The recorder as a node: ``ros2 run mobman recorder --ros-args -p out:=DIR``.

    Parameters: ``out`` (the bag's folder, new; default rosbag2_<date-time>
    here), ``topics`` (names to record; empty: all), ``discovery_period``
    (s between two scans of the graph), ``niceness`` (how much the process
    lowers its CPU priority at start, so that the control loop goes first:
    mobman_ros.priority; 0 keeps it), ``reliability`` (``reliable``, the
    default, or ``best_effort`` for the volatile topics: :func:`recording_qos`).
    The bag is closed when the node is
    destroyed (SIGINT or SIGTERM).
    """

    def __init__(self, **kwargs):
        """Declare the parameters, open the bag, subscribe, start the scans."""
        super().__init__('recorder', **kwargs)
        out = self.declare_parameter('out', '').value or default_bag_name()
        topics = list(self.declare_parameter('topics', ['']).value)
        period = self.declare_parameter('discovery_period', 0.5).value
        niceness = self.declare_parameter('niceness', RECORDER_NICENESS).value
        reliability = self.declare_parameter('reliability', RELIABILITIES[0]).value
        topics = [t for t in topics if t] or None
        if period <= 0.0:
            raise ValueError(f'discovery_period: {period} s, expected > 0')
        if not isinstance(niceness, int) or not 0 <= niceness <= NICEST:
            raise ValueError(f'niceness: {niceness!r}, expected an integer from 0 to {NICEST}')
        if reliability not in RELIABILITIES:
            raise ValueError(f'reliability: {reliability!r}, expected one of '
                             f'{", ".join(RELIABILITIES)}')
        try:
            self.recorder = BagRecorder(self, os.path.abspath(out), topics,
                                        reliability=reliability)
        except BagError as exc:
            raise ValueError(f'out: {exc}') from None
        from rclpy.clock import Clock
        from rclpy.clock import ClockType
        self.recorder.discover()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(period, self.recorder.discover, clock=steady)
        self.create_timer(TAKE_PERIOD, self.recorder.take_pending, clock=steady)
        if niceness:                    # the middleware's threads exist by now
            now = yield_cpu(niceness)
            if now is None:
                self.get_logger().warning(f'niceness: the system refused to lower the '
                                          f"priority by {niceness}; recording at the loop's")
        self.get_logger().info(f'recording to {out} (MCAP, {reliability})')

    def destroy_node(self):
        """Close the bag (its metadata.yaml is written now), then destroy the node."""
        recorder = getattr(self, 'recorder', None)
        if recorder is not None:
            recorder.close(self.get_logger())
        return super().destroy_node()


def main(args=None):
    """Run the recorder node until SIGINT or SIGTERM; return the exit status."""
    from .runtime import run_node
    return run_node(RecorderNode, args, name='recorder')


if __name__ == '__main__':
    sys.exit(main())
