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
The two-process lockstep graph: the nodes' command lines, and one run of them observed.

:func:`run_lockstep` starts ``python -m mobman_ros.controller_node`` and
``python -m mobman_ros.sim_node`` (lockstep: one physics step per command,
so the run is deterministic), spins an observer node of its own (in its
own rclpy Context) until a stop condition holds, and stops both processes.
What the observer subscribes to and what it does with the messages is the
caller's (plain callables; see :mod:`mobman_ros.observer`): mobman-demo
records rows with it, mobman-bench times the loop.

The nodes send the rows in batches (``state_batch``, ``ground_truth_batch``:
:data:`BATCH` steps per message) and ``/clock`` every :data:`CLOCK_PERIOD`
s of sim time, so the loop carries fewer messages per step.
"""

import os
import signal
import subprocess
import sys
import time

from mobman_control.params import load_config
import rclpy
from rclpy.context import Context
from rclpy.node import Node

from .runtime import make_executor
from .runtime import spin

#: The simulator's sensor topics, remapped for the controller (imu: read with force_tilt).
SIM_TOPICS = ('joint_states', 'odom', 'wrench', 'imu')
#: Steps per ~/state and ~/ground_truth message (every step is recorded).
BATCH = 50
#: Sim seconds between /clock messages (the controller's state_timeout is 0.1).
CLOCK_PERIOD = 0.01
#: Wall seconds the controller has to come up before the simulator starts.
START_TIMEOUT = 30.0
#: Wall seconds between two checks of the stop condition (and of the processes).
PERIOD = 0.01


def _takes_tilt(controller_yaml):
    """Return True when the controller's gains turn force_tilt on (it then waits for imu)."""
    return bool(load_config(controller_yaml).force_tilt)


def controller_command(controller_yaml, task_params=None, sim='/sim', state_batch=BATCH):
    """
    Return the argv of the controller process, wired to the simulator ``sim``.

    controller_yaml: its gains; task_params: a ros__parameters file of its
    robot.*, desired.* and control_period (the scenario's, so that plant and
    controller are one robot), loaded after the gains.
    """
    argv = [sys.executable, '-m', 'mobman_ros.controller_node', '--ros-args',
            '--params-file', controller_yaml]
    if task_params is not None:
        argv += ['--params-file', task_params]
    argv += ['-p', 'use_sim_time:=true', '-p', f'state_batch:={int(state_batch)}']
    for topic in SIM_TOPICS:
        argv += ['-r', f'{topic}:={sim}/{topic}']
    return argv + ['-r', f'~/effort_commands:={sim}/effort_commands']


def sim_command(scenario, ground_truth=True, truth_batch=BATCH, clock_period=CLOCK_PERIOD,
                params_file=None, lockstep_timeout=0.0, imu=True):
    """
    Return the argv of the simulator process (lockstep), with an optional params file.

    imu: publish ~/imu too (publish_imu, as by default), for a controller with
    force_tilt (its default); run_lockstep asks the controller's file.

    lockstep_timeout 0 (the default here) waits for every command however
    loaded the host is, so the run is the in-process run's whatever the
    machine; the graph's own timeout and process checks end a run that hangs.
    """
    argv = [sys.executable, '-m', 'mobman_ros.sim_node', '--ros-args']
    if params_file is not None:
        argv += ['--params-file', params_file]
    return argv + ['-p', f'scenario:={scenario}', '-p', 'mode:=lockstep',
                   '-p', f'publish_ground_truth:={"true" if ground_truth else "false"}',
                   '-p', f'ground_truth_batch:={int(truth_batch)}',
                   '-p', f'clock_period:={float(clock_period)!r}',
                   '-p', f'lockstep_timeout:={float(lockstep_timeout)!r}',
                   '-p', f'publish_imu:={"true" if imu else "false"}']


def child_env(domain_id=None, extra=None):
    """Return the environment of the child processes (discovery kept on this host)."""
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env['PYTHONUNBUFFERED'] = '1'
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    env.update(extra or {})
    return env


def private_domain():
    """Return a ROS_DOMAIN_ID of this process's own (40..89, within the safe 0..101)."""
    return 40 + os.getpid() % 50


def stop(proc, timeout=5.0):
    """Stop a child process: SIGINT, then SIGTERM, then SIGKILL; return its output."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        proc.send_signal(sig)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            continue
    out = proc.stdout.read() if proc.stdout else ''
    return out


def run_lockstep(scenario_path, controller_yaml, subscribe, done, *, task_params=None,
                 domain_id=None, sim_params=None, logs=None, timeout=None, on_period=None,
                 settle=None, settle_timeout=2.0, env=None, node_name='lockstep_observer',
                 drain=None, exits=None, started=None, spawned=None, sim_args=(),
                 sim_records=False):
    """
    Run the two nodes in lockstep, observed, until ``done()``; return {'wall_seconds': ...}.

    subscribe(node): makes the observer's subscriptions on ``node`` and
    returns one whose publisher is the controller: the simulator starts
    once the controller publishes it (the controller is up and matched).
    done(): true once enough is observed. on_period(): called between two
    checks (a progress display). settle(): after done, the observer spins
    on while it is true, for at most settle_timeout s (what is still on its
    way). task_params: the controller's robot and task (controller_command);
    domain_id: the observer's and the processes' ROS_DOMAIN_ID
    (default: the environment's); sim_params: a ros__parameters file of the
    simulator; logs: {'controller': file, 'sim': file} for their output
    (default: discarded); env: more environment of the processes.
    drain(executor): called once both processes are stopped, before the
    observer's context goes (to take what they sent last: a bag recorder).
    exits: a dict that gets each process's exit status once it is stopped.
    spawned(procs): called with {'controller': Popen, 'sim': Popen} once
    both are started (to read their CPU time, mobman_ros.cpu_time).
    started(): called once both processes are started (a bag recorder lowers
    this process's priority then, which the processes do not inherit).
    sim_args: more arguments of the simulator's ``--ros-args`` (e.g. ``-p
    bag:=DIR``). sim_records: the simulator records a bag; it is then stopped
    after the controller, so that the controller's last messages (its
    ``~/state`` rows still batched) reach the bag before it closes.
    wall_seconds runs from the simulator's start to the end of settling.

    Raises RuntimeError if a process exits or the controller does not come
    up, TimeoutError if done() is not true within timeout (wall s). Both
    processes are stopped and the observer's context shut down in any case.
    """
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    child = child_env(domain_id, env)
    logs = logs or {}
    context = Context()
    rclpy.init(context=context, **({} if domain_id is None else {'domain_id': domain_id}))
    procs = {}
    try:
        node = Node(node_name, context=context)
        wait_sub = subscribe(node)
        executor = make_executor(context)
        executor.add_node(node)

        def spawn(name, argv):
            # a session of its own: Ctrl-C (SIGINT to the terminal's process group)
            # reaches the observer only, which stops each node with one signal; a
            # second one, from the group, would cut the node's clean shutdown short
            procs[name] = subprocess.Popen(argv, env=child,
                                           stdout=logs.get(name) or subprocess.DEVNULL,
                                           stderr=subprocess.STDOUT, start_new_session=True)

        spawn('controller', controller_command(controller_yaml, task_params))
        deadline = time.monotonic() + START_TIMEOUT

        def controller_up():
            if procs['controller'].poll() is not None:
                raise RuntimeError('the controller node exited at start '
                                   f'({procs["controller"].returncode})')
            if time.monotonic() > deadline:
                raise RuntimeError(f'the controller node did not come up in {START_TIMEOUT:g} s')
            return wait_sub.get_publisher_count() > 0

        _spin(executor, controller_up, 0.05)
        spawn('sim', sim_command(scenario_path, params_file=sim_params,
                                 imu=_takes_tilt(controller_yaml)) + list(sim_args))
        if spawned is not None:
            spawned(dict(procs))
        if started is not None:
            started()
        t0 = time.perf_counter()
        deadline = None if timeout is None else time.monotonic() + timeout

        def finished():
            for name, p in procs.items():
                if p.poll() is not None:
                    raise RuntimeError(f'the {name} node exited ({p.returncode})')
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f'not done in {timeout:g} s')
            if on_period is not None:
                on_period()
            return done()

        _spin(executor, finished, PERIOD)
        if settle is not None:
            end = time.monotonic() + settle_timeout
            _spin(executor, lambda: not settle() or time.monotonic() > end, PERIOD)
        return {'wall_seconds': time.perf_counter() - t0}
    finally:
        for name in ('controller', 'sim') if sim_records else ('sim', 'controller'):
            if name in procs:
                stop(procs[name])
                if exits is not None:
                    exits[name] = procs[name].returncode
        if drain is not None and procs and context.ok():
            drain(executor)
        context.try_shutdown()


def _spin(executor, until, period):
    """Spin (mobman_ros.runtime.spin) until ``until()``; RuntimeError if shut down first."""
    spin(executor, until=until, period=period)
    if not executor.context.ok():
        raise RuntimeError('the observer was shut down')
