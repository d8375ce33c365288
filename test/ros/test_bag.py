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
The rosbag2 MCAP bag of a run, read back by another library than the writer.

The bag is written with ``rosbags``; here it is read with the ``mcap``
reader and decoded with ``mcap_ros2`` (from the message definitions stored
in the file, as Foxglove does), and its metadata.yaml is checked against
the fields rosbag2 Jazzy decodes. What was published is known two ways:
the observer's own rows (``~/state`` and ``~/ground_truth``, every row
compared bit for bit) and the lockstep itself (one odometry, joint state and
wrench per step, stamped k dt: no stamp may be missing).
"""

import os
import signal
import subprocess
import sys
import time

from mobman_experiment.demo import prepare_bag_folder
from mobman_experiment.demo import run_over_ros
from mobman_experiment.inputs import InputError
from mobman_ros.bag_recorder import BagError
from mobman_ros.bag_recorder import recording_qos
from mobman_ros.bag_recorder import SequenceCheck
from mobman_ros.graph import CLOCK_PERIOD
from mobman_sim.share import package_file
import pytest
from ros_fixtures import domain_id
from ros_fixtures import ros_context
from ros_fixtures import ros_env
import yaml

pytestmark = pytest.mark.ros

CONTROLLER = package_file('config', 'controller.yaml')
SCENARIO = package_file('config', 'scenarios', 'paper.yaml')
STEPS = 300
DT_NS = 1_000_000
LOOP_TOPICS = ('/sim/joint_states', '/sim/odom', '/sim/wrench')
#: Every topic of the loop, each with one writer.
ONE_WRITER = frozenset(LOOP_TOPICS + ('/clock', '/sim/effort_commands'))


def read_bag(folder):
    """Return (metadata dict, {topic: [(log_time, decoded message)]}, channel counts)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with open(os.path.join(folder, 'metadata.yaml'), encoding='utf-8') as f:
        meta = yaml.safe_load(f)['rosbag2_bagfile_information']
    (name,) = meta['relative_file_paths']
    topics = {}
    with open(os.path.join(folder, name), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        counts = {summary.channels[cid].topic: n
                  for cid, n in summary.statistics.channel_message_counts.items()}
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            topics.setdefault(channel.topic, []).append((message.log_time, decoded))
    return meta, topics, counts


def rows(msgs):
    """Return {stamp ns: row} of decoded Float64MultiArray batches (as the observer keys)."""
    out = {}
    for _, m in msgs:
        n = m.layout.dim[-1].size
        data = list(m.data)
        for i in range(0, len(data), n):
            out[round(data[i] * 1e9)] = data[i:i + n]
    return out


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


@pytest.fixture(scope='module', params=['simulator', 'observer'])
def bagged_run(tmp_path_factory, request):
    """
    Run STEPS lockstep steps over DDS with a bag; return (observer, info, bag contents).

    Recorded in the simulator's process (mobman-demo's default) and in the
    observer's (--bag-in observer): every test of the bag holds for both.
    """
    folder = str(tmp_path_factory.mktemp('bagged') / 'bag')
    recorder, info = run_over_ros(SCENARIO, CONTROLLER, STEPS, domain_id=domain_id(11),
                                  timeout=120.0, bag=folder, bag_in=request.param)
    return recorder, info, read_bag(folder), folder


def test_the_bag_is_a_rosbag2_jazzy_mcap_bag(bagged_run):
    """metadata.yaml: version 9 with every field Jazzy decodes; counts = the file's own."""
    _, info, (meta, topics, counts), folder = bagged_run
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    assert sorted(os.listdir(folder)) == sorted(['metadata.yaml'] + meta['relative_file_paths'])
    for key in ('duration', 'starting_time', 'message_count', 'topics_with_message_count',
                'compression_format', 'compression_mode', 'files', 'ros_distro'):
        assert key in meta, key
    assert isinstance(meta['custom_data'], dict) and meta['custom_data']
    listed = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    assert {name: t['message_count'] for name, t in listed.items()} == counts
    assert {name: len(msgs) for name, msgs in topics.items()} == counts
    assert meta['message_count'] == sum(counts.values())
    assert {t: n for (t, _), n in info['bag_counts'].items() if n} == counts
    for name, t in listed.items():
        md = t['topic_metadata']
        assert md['serialization_format'] == 'cdr'
        assert md['type_description_hash'].startswith('RIHS01_')
        assert md['offered_qos_profiles'], name          # the publishers' QoS, as a list
        for qos in md['offered_qos_profiles']:
            assert qos['reliability'] in ('reliable', 'best_effort')
            assert qos['durability'] in ('volatile', 'transient_local')
            assert set(qos['deadline']) == {'sec', 'nsec'}


def test_every_step_of_the_loop_is_in_the_bag(bagged_run):
    """
    Odometry, joint states and wrench of every step, stamped k dt: none missing.

    At the stop the topics may end one step apart, never more: the lockstep
    keeps one step in flight, and the simulator's process can exit with its
    last step's messages still on their way (a loaded CI run recorded the
    answer to a state whose odometry it never got: 1263 commands for 1262
    states). Gaps inside the run are what these checks and the sequence
    numbers below would show.
    """
    _, _, (_, topics, _), _ = bagged_run
    stamps = {}
    for topic in LOOP_TOPICS:
        seen = sorted({stamp_ns(m) for _, m in topics[topic]})
        assert seen == [k * DT_NS for k in range(len(seen))], topic
        assert len(seen) >= STEPS
        stamps[topic] = seen
    lengths = [len(s) for s in stamps.values()]
    assert max(lengths) - min(lengths) <= 1, lengths
    # one command per state answered, within the one step in flight at the stop
    published = max(lengths)
    assert published - 1 <= len(topics['/sim/effort_commands']) <= published + 1
    clock = sorted({m.clock.sec * 1_000_000_000 + m.clock.nanosec for _, m in topics['/clock']})
    period = round(CLOCK_PERIOD * 1e9)
    assert clock == [k * period for k in range(len(clock))]
    assert clock[-1] >= stamps['/sim/odom'][-1] - period


def test_no_writer_skipped_a_sequence_number(bagged_run):
    """
    The loop's topics: their writers' own numbers say none was lost.

    Each of them has one writer, whose sequence numbers (1, 2, 3, ...) the
    recorder follows; metadata.yaml says which topics it checked and that no
    number was skipped. With the stamps above, this is two independent
    counts of the same thing, the second covering the effort commands too
    (whose count alone may be one short at the stop).
    """
    _, info, (meta, topics, _), _ = bagged_run
    assert info['bag_lost'] == {}
    custom = meta['custom_data']
    assert custom['messages_lost'] == 'none'
    checked = set(custom['messages_lost_checked_on'].split())
    assert ONE_WRITER <= checked
    assert ONE_WRITER <= topics.keys()


def test_sequence_check_counts_the_numbers_skipped():
    """One writer: each number skipped is a message lost; two writers: not checked."""
    check = SequenceCheck()
    for n in (3, 4, 5, 8, 9, 12):
        check.note('a', n)
    for n in (1, 2, 1, 3):            # a second writer starting over
        check.note('b', n)
    for n in (1, 2, 3):
        check.note('c', n)
    check.note('c', None)             # no number: ignored
    assert check.lost() == {'a': 4}
    assert check.checked() == ['a', 'c']
    assert check.first == {'a': 3, 'b': 1, 'c': 1}


def test_the_bag_holds_exactly_the_rows_the_observer_got(bagged_run):
    """~/state and ~/ground_truth decoded from the bag = the observer's rows, bit for bit."""
    observer, _, (_, topics, _), _ = bagged_run
    state = rows(topics['/controller/state'])
    truth = rows(topics['/sim/ground_truth'])
    assert len(state) >= STEPS
    assert state.keys() == observer.state.keys()
    assert all(list(observer.state[k]) == state[k] for k in state)
    assert truth.keys() == observer.truth.keys()
    assert all(list(observer.truth[k]) == truth[k] for k in truth)


def test_the_bag_says_which_process_recorded_it(bagged_run):
    """custom_data: the simulator node, its per-step topics taken best effort; or the demo."""
    _, _, (meta, _, _), folder = bagged_run
    custom = meta['custom_data']
    if custom['recorded_by'] == 'mobman sim node':
        own = set(custom['taken_best_effort_in_process'].split())
        assert set(LOOP_TOPICS) | {'/clock', '/sim/ground_truth'} <= own
        assert '/sim/effort_commands' not in own        # the controller's: reliable
    else:
        assert custom['recorded_by'] == 'mobman-demo'
        assert 'taken_best_effort_in_process' not in custom


@pytest.mark.parametrize('place', ['observer', 'simulator'])
def test_only_a_bag_in_the_observer_lowers_its_priority(monkeypatch, tmp_path, place):
    """
    --bag-niceness: run_over_ros asks for the lowering with a bag in the observer only.

    The graph is a stand-in that records what it was given (no process is
    started, and this process's priority is not touched); with the bag in
    the simulator, its bag parameter goes to the simulator instead.
    """
    import mobman_ros.graph
    given = {}

    def graph(*args, **kwargs):
        given.update(kwargs)
        return {'wall_seconds': 1.0}
    monkeypatch.setattr(mobman_ros.graph, 'run_lockstep', graph)
    folder = str(tmp_path / 'bag')
    try:
        run_over_ros(SCENARIO, CONTROLLER, STEPS, bag=folder, bag_in=place, bag_niceness=3)
    except RuntimeError as exc:           # no simulator ran, so it closed no bag
        assert place == 'simulator' and 'metadata.yaml' in str(exc)
    assert (given['started'] is not None) == (place == 'observer')
    assert given['sim_args'] == ([] if place == 'observer' else [
        '-p', f'bag:={folder}', '-p', 'bag_reliability:=reliable'])
    assert given['sim_records'] == (place == 'simulator')


def test_the_simulator_refuses_a_bag_folder_that_exists(tmp_path):
    """ros2 run mobman sim -p bag:=DIR that exists: one line naming bag, status 2, untouched."""
    (tmp_path / 'keep').write_text('x')
    argv = [sys.executable, '-m', 'mobman_ros.sim_node', '--ros-args', '-p', f'bag:={tmp_path}']
    proc = subprocess.run(argv, env=ros_env(domain_id(12)), capture_output=True, text=True,
                          timeout=60.0)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 2, output
    assert 'bag:' in output and 'exists' in output and 'Traceback' not in output
    assert os.listdir(tmp_path) == ['keep']


def test_the_simulator_records_in_realtime_mode_too(tmp_path):
    """
    mode:=realtime with bag:=DIR, a controller beside it, both stopped by SIGINT.

    The bag is closed (its metadata says nothing was lost), every step the
    simulator made is in it once, stamped k dt from 0, and there are no more
    effort commands than states. Nothing here depends on how fast the
    machine is: the run lasts until the controller has computed, then stops.
    """
    from mobman_ros.graph import controller_command
    from mobman_ros.graph import sim_command
    folder = tmp_path / 'bag'
    env = ros_env(domain_id(13))
    logs = {name: open(tmp_path / f'{name}.log', 'w') for name in ('controller', 'sim')}
    procs = {
        'controller': subprocess.Popen(controller_command(CONTROLLER), env=env,
                                       stdout=logs['controller'], stderr=subprocess.STDOUT),
        'sim': subprocess.Popen(sim_command(SCENARIO, ground_truth=False) + [
            '-p', 'mode:=realtime', '-p', f'bag:={folder}'], env=env,
            stdout=logs['sim'], stderr=subprocess.STDOUT)}
    try:
        _wait(lambda: 'state ok' in (tmp_path / 'controller.log').read_text(),
              lambda: time.sleep(0.05))
    finally:
        for name in ('controller', 'sim'):          # the controller's last answers first
            procs[name].send_signal(signal.SIGINT)
            procs[name].wait(timeout=60.0)
        for f in logs.values():
            f.close()
    output = (tmp_path / 'sim.log').read_text()
    assert procs['sim'].returncode == 0 and 'Traceback' not in output, output[-2000:]
    meta, topics, _ = read_bag(str(folder))
    assert meta['custom_data']['messages_lost'] == 'none'
    for topic in LOOP_TOPICS:
        seen = [stamp_ns(m) for _, m in topics[topic]]
        assert seen == [k * DT_NS for k in range(len(seen))], topic
    assert len(topics.get('/sim/effort_commands', ())) <= len(topics['/sim/odom'])


def test_log_lines_from_before_the_recorder_matched_are_kept(bagged_run):
    """/rosout is recorded transient-local: the simulator's start-up line is there."""
    _, _, (_, topics, _), _ = bagged_run
    lines = [(m.name, m.msg) for _, m in topics['/rosout']]
    assert any(name == 'sim' and msg.startswith('sim ready') for name, msg in lines), lines
    assert any(name == 'controller' and 'ready' in msg for name, msg in lines), lines


def test_an_old_bag_is_replaced_and_anything_else_refused(tmp_path):
    """--bag writes over its own bag folder only."""
    old = tmp_path / 'bag'
    old.mkdir()
    (old / 'metadata.yaml').write_text('x')
    (old / 'bag.mcap').write_text('x')
    assert prepare_bag_folder(str(old)) == str(old) and not old.exists()
    other = tmp_path / 'other'
    other.mkdir()
    (other / 'notes.txt').write_text('keep me')
    with pytest.raises(InputError, match='not a bag'):
        prepare_bag_folder(str(other))
    assert (other / 'notes.txt').exists()


def _recorder(out, domain, *params):
    argv = [sys.executable, '-m', 'mobman_ros.bag_recorder', '--ros-args',
            '-p', f'out:={out}', '-p', 'discovery_period:=0.1', *params]
    return subprocess.Popen(argv, env=ros_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _wait(predicate, spin, timeout=60.0):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline
        spin()


def test_the_recorder_node_records_a_topic_it_discovers(tmp_path):
    """
    ros2 run mobman recorder: a topic of any node, found by its scan, recorded whole.

    A transient-local publisher's messages sent before the recorder existed
    are recorded (it subscribes transient-local), then every one sent after;
    SIGINT closes the bag (status 0). The publisher keeps all it sends (a
    shorter history would drop samples not yet acknowledged, for any reader).
    """
    from rclpy.duration import Duration
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    from std_msgs.msg import String
    domain = domain_id(12)
    out = tmp_path / 'rec'
    with ros_context(domain) as context:
        node = Node('bag_test_talker', context=context)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        pub = node.create_publisher(String, '/bag_test/chatter', qos)
        sent = [f'early {i}' for i in range(5)]
        for text in sent:
            pub.publish(String(data=text))
        proc = _recorder(str(out), domain)
        try:
            _wait(lambda: pub.get_subscription_count() > 0, lambda: time.sleep(0.05))
            for i in range(200):
                sent.append(f'late {i}')
                pub.publish(String(data=sent[-1]))
            # the recorder has them all once it has acknowledged them (reliable)
            assert pub.wait_for_all_acked(Duration(seconds=30))
            proc.send_signal(signal.SIGINT)
            output, _ = proc.communicate(timeout=30.0)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
        node.destroy_node()
    assert proc.returncode == 0 and 'Traceback' not in output, output
    meta, topics, counts = read_bag(str(out))
    assert [m.data for _, m in topics['/bag_test/chatter']] == sent
    listed = {t['topic_metadata']['name']: t['topic_metadata']
              for t in meta['topics_with_message_count']}
    (offered,) = listed['/bag_test/chatter']['offered_qos_profiles']
    assert offered['durability'] == 'transient_local'


def test_the_recorder_node_refuses_a_folder_that_exists(tmp_path):
    """out:=DIR that exists: one line naming out, status 2, the folder untouched."""
    (tmp_path / 'keep').write_text('x')
    proc = _recorder(str(tmp_path), domain_id(12))
    output, _ = proc.communicate(timeout=60.0)
    assert proc.returncode == 2, output
    assert 'out:' in output and 'exists' in output and 'Traceback' not in output
    assert os.listdir(tmp_path) == ['keep']


def test_the_recorder_node_lowers_its_priority_by_niceness(tmp_path):
    """The niceness parameter (default 5): once it records, its threads run lower."""
    base = os.getpriority(os.PRIO_PROCESS, 0)
    proc = _recorder(str(tmp_path / 'rec'), domain_id(12), '-p', 'niceness:=3')
    try:
        for line in proc.stdout:
            if 'recording to' in line:
                break
        threads = os.listdir(f'/proc/{proc.pid}/task')
        assert threads and all(os.getpriority(os.PRIO_PROCESS, int(t)) == min(19, base + 3)
                               for t in threads)
    finally:
        proc.send_signal(signal.SIGINT)
        output, _ = proc.communicate(timeout=60.0)
    assert proc.returncode == 0, output


def test_best_effort_takes_the_streams_best_effort_and_keeps_the_latched_reliable():
    """Best effort: the volatile topics taken best effort, the transient-local ones as offered."""
    from rclpy.qos import DurabilityPolicy
    from rclpy.qos import ReliabilityPolicy
    volatile, latched = DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL
    assert recording_qos((), volatile).reliability == ReliabilityPolicy.RELIABLE
    stream = recording_qos((), volatile, 'best_effort')
    assert stream.reliability == ReliabilityPolicy.BEST_EFFORT
    assert stream.durability == volatile
    kept = recording_qos((), latched, 'best_effort')
    assert (kept.reliability, kept.durability) == (ReliabilityPolicy.RELIABLE, latched)
    with pytest.raises(BagError, match="reliability: 'lossy'"):
        recording_qos((), volatile, 'lossy')


def test_a_best_effort_bag_counts_what_it_lost_and_says_how_it_recorded(tmp_path):
    """
    A best-effort bag: every loop topic checked by its sequence numbers, what got in whole.

    Whether a best-effort recorder misses a message depends on the machine's
    load: the test asserts what holds either way. Every stamp the bag holds
    is one of the loop's, none twice but the last: a lockstep simulator
    sends its waiting state again every 0.1 s, and with the bag in the
    simulator the controller is stopped first. Between a loop topic's first
    and last message in the bag (one a step, its writer numbering them 1,
    2, 3, ...), the messages there plus those the check counts as lost are
    exactly the steps spanned and those copies; metadata.yaml names the
    reliability and the losses.
    """
    folder = str(tmp_path / 'bag')
    _, info = run_over_ros(SCENARIO, CONTROLLER, STEPS, domain_id=domain_id(11),
                           timeout=120.0, bag=folder, bag_reliability='best_effort')
    meta, topics, _ = read_bag(folder)
    custom = meta['custom_data']
    assert custom['recording_reliability'] == 'best_effort'
    lost = {t: n for (t, _), n in info['bag_lost'].items()}
    for topic in LOOP_TOPICS:
        assert topic in custom['messages_lost_checked_on'].split()
        stamps = [stamp_ns(m) for _, m in topics.get(topic, ())]
        assert stamps, topic                   # a subscription that took nothing at all
        copies = len(stamps) - len(set(stamps))
        assert stamps.count(max(stamps)) == 1 + copies, topic    # only the last one again
        assert all(s % DT_NS == 0 and s >= 0 for s in stamps)
        spanned = (max(stamps) - min(stamps)) // DT_NS + 1
        assert len(stamps) + lost.get(topic, 0) == spanned + copies, (topic, len(stamps), lost)
    assert (custom['messages_lost'] == 'none') == (not lost)


def test_the_recorder_node_refuses_an_unknown_reliability(tmp_path):
    """reliability:=lossy: one line naming reliability, status 2, no bag."""
    proc = _recorder(str(tmp_path / 'rec'), domain_id(12), '-p', 'reliability:=lossy')
    output, _ = proc.communicate(timeout=60.0)
    assert proc.returncode == 2, output
    assert 'reliability' in output and 'best_effort' in output and 'Traceback' not in output
    assert not (tmp_path / 'rec').exists()


@pytest.mark.parametrize('value', ['-1', '20', '2.5'])
def test_the_recorder_node_refuses_a_niceness_out_of_range(tmp_path, value):
    """niceness:=-1, 20 or 2.5: one line naming niceness, status 2, no bag."""
    proc = _recorder(str(tmp_path / 'rec'), domain_id(12), '-p', f'niceness:={value}')
    output, _ = proc.communicate(timeout=60.0)
    assert proc.returncode == 2, output
    assert 'niceness' in output and 'Traceback' not in output
    assert not (tmp_path / 'rec').exists()
