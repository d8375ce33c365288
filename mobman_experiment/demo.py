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
mobman-demo: the paper's scenario over ROS 2, simulator and controller in two processes.

Runs the two nodes in lockstep (one physics step per command, so the run is
deterministic; :func:`mobman_ros.graph.run_lockstep`), records the
controller's ``~/state`` and the simulator's ``~/ground_truth`` from the
topics, stops both when the scenario's duration is reached and writes what
``mobman-experiment`` writes: metrics.json, timeseries.csv and the three
figures.

Every control step is recorded, as the in-process runner records it, but
the nodes send the rows in batches (``state_batch``, ``ground_truth_batch``:
:data:`mobman_ros.graph.BATCH` steps per message) and ``/clock`` every
:data:`mobman_ros.graph.CLOCK_PERIOD` s of sim time, so the loop carries
fewer messages per step. Everything that touches ROS is in
:mod:`mobman_ros.graph` and :mod:`mobman_ros.observer`; this module holds
the rows and turns them into the runner's records.
"""

import argparse
import os
import signal
import sys
import tempfile
import time

from mobman_control.law_setup import law_setup
from mobman_control.params import load_config
from mobman_ros.bag_options import BAG_PLACES
from mobman_ros.bag_options import RELIABILITIES
from mobman_ros.cpu_time import cpu_seconds
from mobman_ros.priority import RECORDER_NICENESS
from mobman_sim.robot_description import generate_urdf
from mobman_sim.scenario import load_scenario
from mobman_sim.share import package_file

from .inputs import InputError
from .inputs import load_inputs
from .inputs import usage_error
from .metrics import compute_metrics
from .metrics import write_json
from .recorder import Recorder
from .task_check import controller_task


def write_sim_faults(path, faults_text):
    """
    Write a ros__parameters file giving the simulator node its ``faults`` string.

    A file rather than ``-p faults:=...``: on the command line the mapping
    would need YAML string quoting to stay a string, which a file makes
    unnecessary whatever the faults text holds.
    """
    import yaml
    with open(path, 'w', encoding='utf-8') as f:
        yaml.safe_dump({'sim': {'ros__parameters': {'faults': faults_text}}}, f)
    return path


class TopicRecorder:
    """
    Record /controller/state and /sim/ground_truth, one row per control step.

    A plain holder of rows (keyed by stamp, in ns): the observer of the run
    (:func:`mobman_ros.observer.subscribe_rows`) hands it the rows of each
    message through :meth:`on_state` and :meth:`on_truth`; rows are the raw
    Float64MultiArray data.
    """

    def __init__(self):
        """Start with no rows."""
        self.state = {}
        self.truth = {}
        self.first_wall = None
        self.first_rows = 0             # rows of the first ~/state message
        self.rows_seen = 0              # ~/state rows received (kept or passed on)
        self.last_stamp = -1            # newest ~/state stamp (ns)
        self.last_wall = None

    def on_state(self, rows):
        """Take the rows of one ~/state message."""
        now = time.perf_counter()
        if self.first_wall is None:
            self.first_wall = now
            self.first_rows = len(rows)
        self.last_wall = now
        for data in rows:
            ns = round(data[0] * 1e9)
            if ns not in self.state:
                self.rows_seen += 1
            self.state[ns] = data
            if ns > self.last_stamp:
                self.last_stamp = ns
        self._flush()

    def on_truth(self, rows):
        """Take the rows of one ~/ground_truth message."""
        for data in rows:
            self.truth[round(data[0] * 1e9)] = data
        self._flush()

    def _flush(self):
        """Pass rows on as they complete (StreamingRecorder); this class keeps them all."""

    def steps_recorded(self):
        """Return how many control steps have been recorded."""
        return self.rows_seen

    def waiting_for_truth(self, before_ns):
        """Return whether a kept state row stamped before before_ns lacks its ground truth."""
        return any(k < before_ns and k not in self.truth for k in self.state)

    def ordered(self, steps=None, before_ns=None):
        """Return the state rows in time order (the first ``steps``, stamps < before_ns)."""
        keys = sorted(self.state)
        if before_ns is not None:
            keys = [k for k in keys if k < before_ns]
        if steps is not None:
            keys = keys[:steps]
        return [(k, self.state[k], self.truth.get(k)) for k in keys]

    def rate(self):
        """Return the control steps recorded after the first message per wall second."""
        if self.first_wall is None or self.last_wall == self.first_wall:
            return 0.0
        return (self.rows_seen - self.first_rows) / (self.last_wall - self.first_wall)


class StreamingRecorder(TopicRecorder):
    """
    A TopicRecorder that hands each row to ``sink(ns, state, truth)`` and forgets it.

    A row goes out, in stamp order, once its ground truth has arrived, or with
    truth None once ground truth of a later step has (in lockstep the truth
    comes in order, so that one will not come). Memory holds only the rows in
    flight, whatever the length of the run; ``finish()`` passes on the rest.
    """

    def __init__(self, sink):
        """Pass completed rows to sink."""
        super().__init__()
        self.sink = sink
        self._newest_truth = -1

    def _flush(self):
        state, truth = self.state, self.truth
        if truth:
            newest = max(truth)
            if newest > self._newest_truth:
                self._newest_truth = newest
        while state:
            k = min(state)
            if k in truth:
                self.sink(k, state.pop(k), truth.pop(k))
            elif k < self._newest_truth:
                self.sink(k, state.pop(k), None)
            else:
                break
        if truth and state:
            oldest = min(state)
            for k in [k for k in truth if k < oldest]:
                del truth[k]            # a step with no state row (a lost state)
        elif truth and not state:
            for k in [k for k in truth if k <= self.last_stamp]:
                del truth[k]

    def finish(self):
        """Pass on every row still held, with the ground truth there is."""
        for k in sorted(self.state):
            self.sink(k, self.state.pop(k), self.truth.pop(k, None))
        self.truth.clear()

    def ordered(self, steps=None, before_ns=None):
        """Rows are not kept: read them where the sink put them."""
        raise TypeError('a StreamingRecorder keeps no rows; its sink has them')


def row_feeder(rec, reference):
    """
    Return feed(s, gt): one ~/state row and its ground truth row into Recorder rec.

    feed.last holds the last row fed (None before the first): the governed
    clock's lag at the end of the run is its ref_lag.
    """
    from mobman_ros.interface import STATE_FIELDS
    ix = {name: i for i, name in enumerate(STATE_FIELDS)}
    q_sl = slice(ix['x'], ix['theta3'] + 1)
    tau_sl = slice(ix['tau_l'], ix['tau_3'] + 1)
    c_sl = slice(ix['c_hat_1'], ix['c_hat_5'] + 1)
    i_lam, i_lam_d, i_alpha = ix['lambda_h'], ix['lambda_d'], ix['alpha_hat']
    i_omega, i_eta = ix['omega_hat'], ix['eta']
    pose_d = slice(ix['x_d'], ix['theta_d'] + 1)
    arm_d = (reference.theta1, reference.theta2)

    def feed(s, gt):
        feed.last = s
        t = s[0]
        truth = None
        if gt is not None:
            truth = {'force': gt[1], 'in_contact': gt[2] > 0.5, 'tilt': gt[3], 'alpha': gt[4]}
        rec.record(t, list(s[q_sl]), (*s[pose_d], *arm_d), s[i_lam], s[i_lam_d],
                   s[i_alpha], list(s[tau_sl]), list(s[c_sl]), s[i_omega], s[i_eta],
                   truth=truth)
    feed.last = None
    return feed


def governor_lag(row):
    """Return the ref_lag of a ~/state row (s), 0.0 without one (the runner's governor_lag_s)."""
    from mobman_ros.interface import STATE_INDEX
    return 0.0 if row is None else float(row[STATE_INDEX['ref_lag']])


def fill_recorder(rows, reference, dt, contact_threshold):
    """Feed recorded ~/state rows to a Recorder, as the in-process runner does."""
    rec = Recorder(dt, record_every=10, contact_threshold=contact_threshold)
    feed = row_feeder(rec, reference)
    for _, s, gt in rows:
        feed(s, gt)
    return rec


def write_controller_task(scenario_path, path, controller_path=None):
    """
    Write the controller's robot.*, desired.*, surface.* and control_period of a scenario.

    One robot description for both sides: the simulator builds its world
    from the scenario, the controller node takes these numbers as its
    parameters (the floats round-trip exactly through YAML). A
    computed-torque controller without a model of its own (model_urdf '')
    is given the true plant as mobman-experiment gives it: the scenario's
    URDF, written beside the task file, and the true alpha (on a plane the
    node has no parameter for the two slopes: it uses surface_initial for
    both). Return path.
    """
    import yaml
    scenario = load_scenario(scenario_path)
    values = controller_task(scenario)     # plant.incline from the true surface, too
    if controller_path is not None:
        config = load_config(controller_path)
        if config.law == 'computed_torque' and not config.model_urdf:
            urdf = os.path.join(os.path.dirname(path), 'model.urdf')
            with open(urdf, 'w', encoding='utf-8') as f:
                f.write(generate_urdf(scenario.robot))
            values['model_urdf'] = urdf
            if scenario.surface.shape == 'paraboloid':   # a plane's two slopes: no parameter
                values['surface_initial'] = float(scenario.surface.alpha)
    with open(path, 'w', encoding='utf-8') as f:
        yaml.safe_dump({'controller': {'ros__parameters': values}}, f)
    return path


class Interrupted(Exception):
    """The run was asked to stop by SIGINT or SIGTERM."""


def run_over_ros(scenario_path, controller_yaml, steps, domain_id=None, timeout=None,
                 progress=False, log_dir=None, sim_params=None, dt=None, recorder=None,
                 bag=None, exits=None, stop_requested=None, bag_niceness=0,
                 bag_reliability=RELIABILITIES[0], bag_in=BAG_PLACES[0]):
    """
    Run ``steps`` lockstep control steps over DDS; return (TopicRecorder, info dict).

    bag: a new folder to record every topic of the run into (a rosbag2 MCAP
    bag, :class:`mobman_ros.bag_recorder.BagRecorder`); the info's
    ``bag_counts`` then holds the messages written per (topic, type), and
    ``bag_lost`` those that never reached the recorder (BagRecorder.lost).
    bag_in: where it is recorded: ``simulator`` (the simulator node's ``bag``
    parameter: in its process, which the loop's messages reach at no extra
    wake-up; the counts are read back from the bag's metadata.yaml) or
    ``observer`` (in this process, a recorder apart from the loop, as ``ros2
    run mobman recorder`` records a graph).
    exits: a dict that gets the nodes' exit statuses once they are stopped.
    bag_niceness: with a bag in the observer, lower this process's CPU priority by this much
    once the nodes are started (mobman_ros.priority.yield_cpu: the loop's
    processes go first; mobman-demo does, by RECORDER_NICENESS; 0, the
    default, leaves it, for a caller that goes on with other work here).
    bag_reliability: how the bag's subscriptions take the loop's topics,
    ``reliable`` or ``best_effort`` (BagRecorder's reliability).
    stop_requested(): true to end the run early (:class:`Interrupted` is
    raised, after the nodes are stopped and the bag closed).

    sim_params: a ros__parameters file for the simulator (e.g. its faults).
    Without dt the run lasts until ``steps`` steps are answered; with dt (s)
    until a step stamped (steps - 1) dt or later is, so that steps the
    controller never saw (lost states) do not lengthen the run. recorder: a
    TopicRecorder (default) or a StreamingRecorder to fill. log_dir: where
    controller.log and sim.log go (default: nowhere).
    """
    # mobman_ros imports rclpy: only a run over ROS needs it.
    from mobman_ros.graph import run_lockstep
    from mobman_ros.observer import subscribe_rows
    from mobman_ros.priority import yield_cpu

    def lower():
        if yield_cpu(bag_niceness) is None:
            print(f'mobman-demo: the system refused to lower the priority by {bag_niceness}; '
                  "recording at the loop's", file=sys.stderr)
    recorder = TopicRecorder() if recorder is None else recorder
    last_ns = None if dt is None else round((steps - 1) * dt * 1e9)

    def recorded():
        if last_ns is None:
            return recorder.steps_recorded()
        return min(steps, int(round(recorder.last_stamp / (dt * 1e9))) + 1)

    bagged = []
    observed_bag = bag is not None and bag_in == 'observer'
    sim_args = [] if bag is None or observed_bag else [
        '-p', f'bag:={bag}', '-p', f'bag_reliability:={bag_reliability}']

    def subscribe(node):
        if observed_bag:
            # before the observer's own subscriptions: once the simulator has
            # matched those (it waits for ~/ground_truth's), it has the bag's too
            from mobman_ros.bag_recorder import BagRecorder
            bagged.append(BagRecorder(node, bag, custom_data={
                'scenario': scenario_path, 'controller': controller_yaml,
                'recorded_by': 'mobman-demo'}, reliability=bag_reliability))
        return subscribe_rows(node, recorder.on_state, recorder.on_truth)[0]

    scanned = [time.monotonic()]

    def check_stop():
        if stop_requested is not None and stop_requested():
            raise Interrupted('stop requested')

    children, cpu = {}, {}           # the loop's processes and their CPU time at two steps

    def mark(name):
        n = recorded()
        cpu[name] = (n, {k: cpu_seconds(p.pid) for k, p in children.items()})

    def done():
        check_stop()
        if children and 'first' not in cpu and recorded() >= 1:
            mark('first')               # the processes' start-up is over
        if bagged:
            bagged[0].take_pending()      # every PERIOD (10 ms) of the observer
            if time.monotonic() - scanned[0] > 1.0:
                scanned[0] = time.monotonic()
                bagged[0].discover()      # topics other than the package's own
        finished = recorded() >= steps
        if finished and children and 'last' not in cpu:
            mark('last')
        return finished

    last_pct = [-1]

    def show_progress():
        pct = int(100 * recorded() / steps)
        if pct != last_pct[0]:
            last_pct[0] = pct
            sys.stderr.write(f'\r[{"#" * (pct // 4):<25}] {pct:3d}%  '
                             f'{recorder.rate():6.0f} steps/s')
            sys.stderr.flush()

    until = []

    def truth_on_its_way():
        check_stop()
        if bagged:
            bagged[0].take_pending()
        # the ground truth of the last steps may still be on its way
        if not until:
            if last_ns is None:
                keys = sorted(recorder.state)[:steps]
                until.append(keys[-1] + 1 if keys else 0)
            else:
                until.append(last_ns + 1)
        return recorder.waiting_for_truth(until[0])

    seen = [0]

    def new_rows():
        came, seen[0] = recorder.rows_seen - seen[0], recorder.rows_seen
        return came

    def drain(executor):
        # the nodes' last messages: the bag's, or (a bag in the simulator, which
        # has the controller's last ~/state rows) the observer's own
        if bagged:
            drain_quiet(executor, bagged[0].take_pending)
        elif sim_args:
            drain_quiet(executor, new_rows)

    logs = {}
    task_dir = tempfile.TemporaryDirectory()
    try:
        if log_dir:
            for name in ('controller', 'sim'):
                logs[name] = open(os.path.join(log_dir, f'{name}.log'), 'w')
        task = write_controller_task(scenario_path, os.path.join(task_dir.name, 'task.yaml'),
                                     controller_yaml)
        try:
            run = run_lockstep(scenario_path, controller_yaml, subscribe,
                               done, task_params=task,
                               domain_id=domain_id,
                               sim_params=sim_params, logs=logs, timeout=timeout,
                               on_period=show_progress if progress else None,
                               settle=truth_on_its_way, node_name='demo_recorder',
                               drain=drain,
                               exits=exits,
                               started=lower if observed_bag and bag_niceness > 0 else None,
                               spawned=children.update, sim_args=sim_args,
                               sim_records=bool(sim_args))
        except TimeoutError:
            raise TimeoutError(f'{recorded()} of {steps} steps in {timeout} s') from None
    finally:
        for f in logs.values():
            f.close()
        task_dir.cleanup()
        bag_counts = bagged[0].close() if bagged else None
        bag_lost = bagged[0].lost() if bagged else None
    if sim_args:                  # the simulator closed it as it exited
        from mobman_ros.bag_recorder import BagError
        from mobman_ros.bag_recorder import bag_summary
        try:
            bag_counts, bag_lost = bag_summary(bag)
        except BagError as exc:
            raise RuntimeError(f"the simulator's bag: {exc}") from None
    if progress:
        sys.stderr.write('\n')
    info = {'steps_requested': steps, 'wall_seconds': run['wall_seconds'],
            'lockstep_rate_hz': recorder.rate(),
            'loop_cpu_us_per_step': loop_cpu_per_step(cpu)}
    if bag_counts is not None:
        info['bag_counts'] = bag_counts
        info['bag_lost'] = bag_lost
    return recorder, info


def loop_cpu_per_step(cpu):
    """
    Return {'sim': us, 'controller': us} of CPU per step between two marks, or None.

    cpu: {'first': (steps, {name: s}), 'last': (steps, {name: s})}, the
    processes' CPU time (mobman_ros.cpu_time) when the observer had seen that
    many steps; None where a mark or a reading is missing (not Linux).
    """
    if 'first' not in cpu or 'last' not in cpu:
        return None
    (n0, c0), (n1, c1) = cpu['first'], cpu['last']
    if n1 <= n0 or any(v is None for v in (*c0.values(), *c1.values())):
        return None
    return {k: 1e6 * (c1[k] - c0[k]) / (n1 - n0) for k in c0}


def drain_quiet(executor, taken, quiet=0.3, longest=5.0):
    """
    Spin until taken() (what came since its last call) has been 0 for ``quiet`` s.

    At most ``longest`` s. Called once both nodes have exited: what they
    published last (the simulator's final ground truth, the last command,
    the controller's last rows) is still on its way or in a bag's queues
    (taken: BagRecorder.take_pending).
    """
    start = last = time.monotonic()
    while executor.context.ok():
        executor.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        if taken():
            last = now
        elif now - last >= quiet or now - start >= longest:
            break


def prepare_bag_folder(path):
    """
    Make way for a new bag at path: remove an old bag there; InputError if it is not one.

    A bag folder holds metadata.yaml and .mcap files only; anything else is
    left alone and refused, so --bag never deletes a folder it did not write.
    """
    import shutil
    if not os.path.exists(path):
        return path
    entries = os.listdir(path) if os.path.isdir(path) else None
    if entries is None or any(e != 'metadata.yaml' and not e.endswith('.mcap') for e in entries):
        raise InputError(f'--bag: {path} exists and is not a bag (left as it is)')
    shutil.rmtree(path)
    return path


def interrupted(signum, exits, out, bag):
    """Say how an interrupted run ended; return 128 + signum (the shell's convention)."""
    name = signal.Signals(signum).name
    ended = ', '.join(f'{n} {exits[n]}' for n in ('sim', 'controller') if n in exits)
    kept = f'logs{" and the bag" if bag else ""} in {out}'
    print(f'mobman-demo: stopped by {name}; the nodes exited with status '
          f'{ended or "(not started)"}; no metrics written ({kept})', file=sys.stderr)
    return 128 + signum


def build_parser():
    """Return the argument parser of mobman-demo."""
    p = argparse.ArgumentParser(prog='mobman-demo', description=__doc__.strip().split('\n')[0])
    p.add_argument('--scenario', default=package_file('config', 'scenarios', 'paper.yaml'))
    p.add_argument('--controller', default=package_file('config', 'controller.yaml'),
                   help='controller parameters (ros__parameters YAML)')
    p.add_argument('--duration', type=float, default=None,
                   help="simulated seconds (default: the scenario's)")
    p.add_argument('--out', default='out/demo', help='output folder')
    p.add_argument('--domain-id', type=int, default=None,
                   help="ROS_DOMAIN_ID for the run (default: the environment's)")
    p.add_argument('--timeout', type=float, default=None,
                   help='give up after this many wall seconds')
    p.add_argument('--no-figures', action='store_true', help='skip the figures')
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.add_argument('--faults', default=None, metavar='YAML',
                   help='faults for the simulator node to inject, e.g. '
                   '"{force_noise_std: 0.5}" (its faults parameter; docs/reliability.md)')
    p.add_argument('--animate', action='store_true',
                   help='also write OUT/animation.mp4 of the run, seen from above '
                   '(a GIF without ffmpeg; docs/outputs.md)')
    p.add_argument('--bag', action='store_true',
                   help='record every topic of the run into OUT/bag/ (a rosbag2 MCAP bag, '
                   'as ros2 bag record -s mcap writes it; docs/outputs.md)')
    p.add_argument('--bag-in', choices=BAG_PLACES, default=BAG_PLACES[0],
                   help="with --bag, where the bag is recorded: in the simulator's process "
                   "(default; the loop's messages reach it without another process's "
                   "wake-ups) or in mobman-demo's own process, a recorder apart from the "
                   'loop (docs/outputs.md)')
    p.add_argument('--bag-niceness', type=int, default=RECORDER_NICENESS, metavar='N',
                   help="with --bag-in observer, lower the recording process's CPU priority "
                   f'by N (nice, 0-19; default {RECORDER_NICENESS}) once the nodes run, so '
                   'that the control loop goes first; 0 keeps it')
    p.add_argument('--bag-reliability', choices=RELIABILITIES, default=RELIABILITIES[0],
                   help="with --bag, how the recorder takes the loop's topics: reliable "
                   '(default; nothing lost) or best_effort (the loop re-sends the recorder '
                   'nothing; what it misses is counted; docs/outputs.md)')
    return p


def main(argv=None):
    """Run the demo; exit 2 on a configuration error, 1 if the run fails."""
    args = build_parser().parse_args(argv)
    if not 0 <= args.bag_niceness <= 19:
        return usage_error('mobman-demo', InputError(
            f'--bag-niceness: {args.bag_niceness}, expected 0 to 19'))
    try:                              # refused here, naming the key, not in a child
        inputs = load_inputs(args.scenario, args.controller, faults=args.faults)
        scenario, config = inputs.scenario, inputs.config
        _, reference, dt = law_setup(scenario)
    except (InputError, ValueError) as exc:
        return usage_error('mobman-demo', exc)
    duration = scenario.duration if args.duration is None else args.duration
    steps = int(round(duration / dt))
    os.makedirs(args.out, exist_ok=True)
    bag = None
    if args.bag:
        try:
            bag = prepare_bag_folder(os.path.join(os.path.abspath(args.out), 'bag'))
        except InputError as exc:
            return usage_error('mobman-demo', exc)
    sim_params = None
    if args.faults is not None:
        sim_params = write_sim_faults(os.path.join(args.out, 'sim_params.yaml'), args.faults)
    # Rows go to the Recorder as they arrive (memory flat in the run's length);
    # those stamped at or after the duration are left out, as the runner has none.
    rec = Recorder(dt, record_every=10, contact_threshold=config.contact_threshold)
    feed = row_feeder(rec, reference)
    before_ns = round((steps - 0.5) * dt * 1e9)
    counts = {'rows': 0, 'no_truth': 0}

    def sink(ns, s, gt):
        if ns < before_ns and counts['rows'] < steps:
            counts['rows'] += 1
            counts['no_truth'] += gt is None
            feed(s, gt)

    streaming = StreamingRecorder(sink)
    exits = {}
    # The first signal counts; the run raises Interrupted between two turns of its
    # spin loop, never inside a callback (a bag being written stays whole), and the
    # clean-up (both nodes stopped with SIGINT, the bag closed) cannot be cut short.
    # Python's default SIGTERM would end the demo at once and orphan both nodes.
    from mobman_ros.runtime import StopRequest
    interruption = StopRequest(second_interrupts=False)
    try:
        _, info = run_over_ros(os.path.abspath(args.scenario),
                               os.path.abspath(args.controller), steps,
                               domain_id=args.domain_id, timeout=args.timeout,
                               progress=not args.no_progress and sys.stderr.isatty(),
                               log_dir=args.out, sim_params=sim_params, dt=dt,
                               recorder=streaming, bag=bag, exits=exits,
                               stop_requested=interruption.requested,
                               bag_niceness=args.bag_niceness,
                               bag_reliability=args.bag_reliability, bag_in=args.bag_in)
    except (RuntimeError, TimeoutError, Interrupted) as exc:
        rec.close()
        if interruption.signum is None:
            print(f'mobman-demo: {exc} (logs in {args.out})', file=sys.stderr)
            return 1
        return interrupted(interruption.signum, exits, args.out, bag)
    finally:
        interruption.restore()
    streaming.finish()
    limits = [float(v) for v in scenario.effort_limits.as_list()]
    m = compute_metrics(rec, rec.summary(), alpha_true=scenario.surface.alpha,
                        effort_limits=limits, sim_seconds=rec.calls * dt,
                        wall_seconds=info['wall_seconds'])
    m['variant'] = config.variant
    m['governor_lag_s'] = governor_lag(feed.last)
    m['scenario'] = os.path.abspath(args.scenario)
    m['controller'] = os.path.abspath(args.controller)
    m['transport'] = 'ros2 (two processes, lockstep)'
    if args.faults is not None:
        m['faults'] = args.faults
    m['lockstep_rate_hz'] = info['lockstep_rate_hz']
    # CPU per step of each node process, between the first step the observer saw and the last
    m['loop_cpu_us_per_step'] = info['loop_cpu_us_per_step']
    m['steps_missing_ground_truth'] = counts['no_truth']
    m['steps_unanswered'] = steps - counts['rows']     # states lost (faults) or refused
    if bag is not None:
        m['bag'] = {'path': bag, 'recorded_in': args.bag_in,
                    'messages': sum(info['bag_counts'].values()),
                    'topics': {t: n for (t, _), n in sorted(info['bag_counts'].items())},
                    'lost': {t: n for (t, _), n in info['bag_lost'].items()}}
        for (topic, _), n in info['bag_lost'].items():
            print(f'mobman-demo: the bag misses {n} messages of {topic} (the recorder '
                  'did not receive them)', file=sys.stderr)
    write_json(m, os.path.join(args.out, 'metrics.json'))
    rec.save_csv(os.path.join(args.out, 'timeseries.csv'))
    if not args.no_figures:
        from .plots import make_figures
        make_figures(rec, args.out, effort_limits=limits,
                     title_suffix=f' ({config.variant}, over ROS 2)',
                     alpha_true=scenario.surface.alpha)
    if args.animate:
        from .animation import animate
        shown = animate(rec, scenario, os.path.join(args.out, 'animation.mp4'),
                        progress=not args.no_progress and sys.stderr.isatty(),
                        title=f'mobman ({config.variant}, over ROS 2)')
        print(f'animation: {shown["path"]} ({shown["frames"]} frames, {shown["fps"]} fps)')
    rec.close()                       # its temporary file of rows goes now
    for k in ('rms_position_error_m', 'rms_heading_error_rad', 'rms_arm_error_rad',
              'rms_force_error_n', 'final_alpha_hat', 'contact_lost_s', 'diverged',
              'all_targets_met', 'real_time_factor', 'lockstep_rate_hz'):
        print(f'{k}: {m.get(k)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
