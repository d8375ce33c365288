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
mobman-bench: what the controller costs and how fast the loop closes.

For the paper scenario and the default law (config/controller.yaml):

1. the law's cost per call (median, p99) beside one physics step of the same
   world, timed in the same loop, and their ratio;
2. the in-process closed loop (``mobman_experiment.runner.run``) at dt = 1 ms,
   real-time factor with the ground-truth recording off and on, and the share
   of time in physics, law and everything else;
3. the lockstep loop over DDS (simulator and controller nodes, two processes,
   as ``mobman-demo`` runs them): real-time factor and the cycle time from the
   state's arrival to the command's arrival at an observer;
4. real-time factor at dt = 0.5, 1, 2, 4 ms and the peak RSS of fresh
   processes running 20 s and 600 s of sim time.

Ratios come from one run, side by side; the machine is named in the output.
``--json FILE`` writes the figures under stable keys. No figure is asserted
anywhere: this is a measurement, not a test.
"""

import argparse
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

from mobman_control.law import ForceMotionLaw
from mobman_control.law_setup import law_setup
from mobman_control.params import load_config
from mobman_sim.scenario import load_scenario
from mobman_sim.sensors import read_sensors
from mobman_sim.share import package_file
from mobman_sim.world import World
import numpy as np

from .bench_recording import recording_cost
from .bench_recording import report as recording_report
from .inputs import InputError
from .inputs import load_inputs
from .inputs import usage_error
from .recorder import Recorder
from .runner import desired_q, measurement_of, run

GOAL_LAW_TO_PHYSICS = 1.0      # the law costs no more than one physics step
GOAL_LAW_US = 100.0            # ... and a median well under 100 us
GOAL_INPROCESS_RTF = 10.0      # in-process loop at least 10x real time at 1 ms
GOAL_DDS_RTF = 1.0             # over DDS in lockstep: a 1 kHz loop ...
GOAL_DDS_P99_MS = 2.0          # ... with p99 cycle at most 2 ms
DTS_MS = (0.5, 1.0, 2.0, 4.0)
KEYS = ('law_us_median', 'law_us_p99', 'physics_us_median', 'law_to_physics_ratio',
        'inprocess_rtf', 'dds_rtf', 'dds_cycle_ms_p50', 'dds_cycle_ms_p99',
        'dds_cycle_ms_max', 'dds_to_inprocess_ratio', 'rtf_by_dt', 'peak_rss_mb_20s',
        'peak_rss_mb_600s')


def _pct(values, q):
    return float(np.percentile(np.asarray(values), q)) if len(values) else None


def machine():
    """Return what the figures came from: cores, CPU, Python, PyBullet, NumPy."""
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as f:
            for line in f:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        from importlib.metadata import version
        pybullet_version = version('pybullet')
    except Exception:       # noqa: B902 - a version string is optional
        pybullet_version = None
    load = os.getloadavg()[0] if hasattr(os, 'getloadavg') else None
    return {'nproc': os.cpu_count(), 'cpu': cpu, 'python': platform.python_version(),
            'pybullet': pybullet_version, 'numpy': np.__version__,
            'load_average_1min': load}


def _reference_law():
    """Return the frozen NumPy law class (test/support/law_reference.py) of a source tree."""
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'test',
                        'support')
    if not os.path.exists(os.path.join(path, 'law_reference.py')):
        return None
    sys.path.insert(0, path)
    try:
        import law_reference
        return law_reference.ForceMotionLaw
    except Exception:       # noqa: B902 - only an optional comparison
        return None
    finally:
        sys.path.remove(path)


# -- 1. the law beside one physics step ------------------------------------------

def law_vs_physics(scenario, config, steps, with_reference=True):
    """
    Time law.step and world.step alternately in one closed loop.

    The loop is the runner's (sensors, measurement, law, efforts, step). If
    the frozen NumPy law of the source tree is there, it is timed on the
    same measurements in the same loop (its efforts are not applied).
    """
    geometry, reference, dt = law_setup(scenario)
    law = ForceMotionLaw(config, geometry, reference, dt)
    ref_cls = _reference_law() if with_reference else None
    ref_law = ref_cls(config, geometry, reference, dt) if ref_cls else None
    pc = time.perf_counter
    t_law, t_phys, t_ref = [], [], []
    with World(scenario) as world:
        for _ in range(steps):
            meas = measurement_of(read_sensors(world), geometry.tool_mass)
            if ref_law is not None:
                t0 = pc()
                ref_law.step(meas)
                t_ref.append(pc() - t0)
            t0 = pc()
            tau = law.step(meas)
            t1 = pc()
            world.apply_efforts(tau if np.all(np.isfinite(tau)) else np.zeros(5))
            t2 = pc()
            world.step()
            t3 = pc()
            t_law.append(t1 - t0)
            t_phys.append(t3 - t2)
    us = 1e6
    out = {'law_us_median': _pct(t_law, 50) * us, 'law_us_p99': _pct(t_law, 99) * us,
           'physics_us_median': _pct(t_phys, 50) * us, 'physics_us_p99': _pct(t_phys, 99) * us,
           'law_steps_timed': steps}
    out['law_to_physics_ratio'] = out['law_us_median'] / out['physics_us_median']
    if t_ref:
        out['law_reference_us_median'] = _pct(t_ref, 50) * us
        out['law_reference_us_p99'] = _pct(t_ref, 99) * us
        out['law_speedup_vs_reference'] = out['law_reference_us_median'] / out['law_us_median']
    else:
        out['law_reference_us_median'] = out['law_reference_us_p99'] = None
        out['law_speedup_vs_reference'] = None
    return out


# -- 2. the in-process loop --------------------------------------------------------

def inprocess_shares(scenario, config, duration, truth=True):
    """
    Run the runner's loop (without faults) with a timer around each part.

    Physics is ``World.step`` (PyBullet's stepSimulation and the state read
    that follows it); law is ``ForceMotionLaw.step``; everything else is the
    sensor read and the measurement, the efforts, the contact truth and
    the recorder. Returns the RTF of this instrumented loop and the shares.
    """
    geometry, reference, dt = law_setup(scenario)
    steps = int(round(duration / dt))
    law = ForceMotionLaw(config, geometry, reference, dt)
    rec = Recorder(dt, record_every=10, contact_threshold=config.contact_threshold)
    alpha_true = scenario.surface.alpha
    tool_mass = float(geometry.tool_mass)
    pc = time.perf_counter
    t_meas = t_law = t_efforts = t_truth = t_record = t_phys = 0.0
    with World(scenario) as world:
        start = pc()
        for _ in range(steps):
            t0 = pc()
            meas = measurement_of(read_sensors(world), tool_mass)
            t1 = pc()
            tau = law.step(meas)
            t2 = pc()
            world.set_efforts(tau)
            t3 = pc()
            gt = None
            if truth:
                normal_force, tilt = world.read_contact_truth()
                gt = {'force': normal_force, 'in_contact': normal_force > 0.0,
                      'tilt': tilt, 'alpha': alpha_true}
            t4 = pc()
            rec.record(meas.t, meas.q, desired_q(law.reference, meas.t), law.telemetry.force,
                       reference.force, law.alpha_hat, tau, law.c_hat, law.omega_hat,
                       law.eta, truth=gt)
            t5 = pc()
            world.step()
            t6 = pc()
            t_meas += t1 - t0
            t_law += t2 - t1
            t_efforts += t3 - t2
            t_truth += t4 - t3
            t_record += t5 - t4
            t_phys += t6 - t5
        wall = pc() - start
    rec.close()
    return {'rtf': steps * dt / wall, 'wall_us_per_step': 1e6 * wall / steps,
            'share_physics': t_phys / wall, 'share_law': t_law / wall,
            'share_other': 1.0 - (t_phys + t_law) / wall,
            'other_us_per_step': {
                'measurement': 1e6 * t_meas / steps,
                'efforts': 1e6 * t_efforts / steps, 'ground_truth': 1e6 * t_truth / steps,
                'recorder': 1e6 * t_record / steps,
                'loop_and_timers': 1e6 * (wall - t_meas - t_law - t_efforts - t_truth
                                          - t_record - t_phys) / steps}}


def inprocess(scenario, config, duration):
    """RTF of runner.run with truth recording off and on, and the time shares."""
    off = run(scenario, config, duration=duration, truth=False).metrics['real_time_factor']
    on = run(scenario, config, duration=duration, truth=True).metrics['real_time_factor']
    shares = inprocess_shares(scenario, config, duration, truth=True)
    return {'inprocess_rtf': on, 'inprocess_rtf_truth_off': off,
            'inprocess_rtf_instrumented': shares['rtf'],
            'inprocess_us_per_step': shares['wall_us_per_step'],
            'share_physics': shares['share_physics'], 'share_law': shares['share_law'],
            'share_other': shares['share_other'],
            'other_us_per_step': shares['other_us_per_step'], 'inprocess_seconds': duration}


def rtf_by_dt(scenario_path, config, duration):
    """RTF of runner.run (truth on) for each dt of DTS_MS over the same sim time."""
    out = {}
    for dt_ms in DTS_MS:
        scenario = load_scenario(scenario_path, {'dt': dt_ms * 1e-3})
        m = run(scenario, config, duration=duration).metrics
        out[f'{dt_ms:g}'] = m['real_time_factor']
    return out


# -- 3. the loop over DDS ----------------------------------------------------------

def dds_loop(scenario_path, controller_yaml, steps, warmup, timeout):
    """
    Run the two nodes in lockstep over DDS and observe them from a third process.

    Returns (figures, None) or (None, reason). The observing process holds
    the demo's recorder (``/controller/state``, ``/sim/ground_truth``) and
    subscribes best effort and raw (it never holds the loop back) to ``/sim/odom``
    and ``/sim/effort_commands`` (``mobman_ros.observer.CycleObserver``); a
    cycle is the time from a state's odometry to the command that answers it,
    both as they arrive at the observer. The period is the time between two
    states (a whole lockstep step).
    """
    try:
        # Imported here: mobman_ros imports rclpy, which the in-process and
        # memory figures (fresh processes of this module) must not carry.
        from mobman_ros import graph
        from mobman_ros.observer import CycleObserver
        from mobman_ros.observer import subscribe_rows
    except ImportError as exc:
        return None, f'ROS 2 is not importable ({exc})'
    from .demo import TopicRecorder
    from .demo import write_controller_task
    obs = CycleObserver()
    recorder = TopicRecorder()          # the demo's recorder: the sim waits for it

    def subscribe(node):
        subscribe_rows(node, recorder.on_state, recorder.on_truth)
        return obs.attach(node)         # the controller publishes the commands

    logs = {name: tempfile.TemporaryFile('w+') for name in ('controller', 'sim')}
    task_dir = tempfile.TemporaryDirectory()
    task = write_controller_task(scenario_path, os.path.join(task_dir.name, 'task.yaml'))
    try:
        graph.run_lockstep(scenario_path, controller_yaml, subscribe,
                           lambda: len(obs.order) >= warmup + steps, task_params=task,
                           domain_id=graph.private_domain(), logs=logs, timeout=timeout,
                           env={'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'},
                           node_name='bench_observer')
    except TimeoutError:
        return None, (f'only {len(obs.order)} of {warmup + steps} lockstep steps '
                      f'in {timeout:g} s')
    except RuntimeError as exc:
        return None, str(exc)
    finally:
        task_dir.cleanup()
        for name, f in logs.items():
            f.seek(0)
            tail = f.read().strip().splitlines()[-3:]
            f.close()
            if tail and len(obs.order) < warmup + steps:      # failed: say what they said
                sys.stderr.write(f'mobman-bench: {name} node: ' + ' | '.join(tail) + '\n')
    window = sorted(obs.order)[warmup:warmup + steps]
    cycles = [obs.command_at[s] - obs.state_at[s] for s in window if s in obs.command_at]
    cycles = [c for c in cycles if c >= 0.0]
    arrivals = [obs.state_at[s] for s in window]
    periods = np.diff(arrivals)
    sim_seconds = (window[-1] - window[0]) * 1e-9
    wall = arrivals[-1] - arrivals[0]
    ms = 1e3
    return {'dds_rtf': sim_seconds / wall if wall > 0 else None,
            'dds_cycle_ms_p50': _pct(cycles, 50) * ms, 'dds_cycle_ms_p99': _pct(cycles, 99) * ms,
            'dds_cycle_ms_max': float(np.max(cycles)) * ms,
            'dds_period_ms_p50': _pct(periods, 50) * ms,
            'dds_period_ms_p99': _pct(periods, 99) * ms,
            'dds_period_ms_max': float(np.max(periods)) * ms,
            'dds_steps_observed': len(window), 'dds_cycles_paired': len(cycles)}, None


# -- 4. memory ----------------------------------------------------------------------

def _memory_mb():
    """
    Return (peak, current) resident set size of this process in MB.

    Peak is VmHWM of /proc/self/status where there is one: ru_maxrss would
    do, but Linux carries it over exec from the parent that forked us (the
    benchmark itself), so a fresh child would report its parent's peak.
    """
    try:
        with open('/proc/self/status', encoding='utf-8') as f:
            fields = dict(line.split(':', 1) for line in f if ':' in line)
        return (int(fields['VmHWM'].split()[0]) / 1024.0,
                int(fields['VmRSS'].split()[0]) / 1024.0)
    except (OSError, KeyError, ValueError):
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        return peak, peak


def _rss_child(scenario_path, controller_yaml, seconds):
    """In a fresh process: run the loop for seconds of sim time, print its memory (MB)."""
    scenario = load_scenario(scenario_path)
    config = load_config(controller_yaml)
    _, before = _memory_mb()
    result = run(scenario, config, duration=seconds)
    peak, after = _memory_mb()
    print(json.dumps({'peak_rss_mb': peak, 'rss_before_run_mb': before,
                      'rss_after_run_mb': after, 'recorder_rows': result.recorder.rows,
                      'rtf': result.metrics['real_time_factor'],
                      'sim_seconds': result.metrics['sim_seconds']}))


def peak_rss(scenario_path, controller_yaml, seconds_list):
    """Memory of fresh processes, one per sim duration, run two at a time."""
    procs = [subprocess.Popen(
        [sys.executable, '-m', 'mobman_experiment.bench', '--rss-child', str(seconds),
         '--scenario', scenario_path, '--controller', controller_yaml],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        for seconds in seconds_list]
    out = []
    for p in procs:
        text, _ = p.communicate()
        if p.returncode != 0:
            raise RuntimeError(f'the memory run exited with {p.returncode}')
        out.append(json.loads(text.strip().splitlines()[-1]))
    return out


# -- report ---------------------------------------------------------------------------

def _fmt(v, spec='.2f'):
    return 'n/a' if v is None else format(v, spec)


def goals(r):
    """Return (name, value, goal, met, margin text) for each goal of the issue."""
    out = []

    def add(name, value, goal, higher_is_better):
        if value is None:
            out.append((name, None, goal, None, 'not measured'))
            return
        met = value >= goal if higher_is_better else value <= goal
        factor = value / goal if higher_is_better else goal / value
        word = 'met' if met else 'missed'
        out.append((name, value, goal, met, f'{word}: {factor:.2f}x the goal'
                    if higher_is_better else f'{word}: {factor:.2f}x under the bound'
                    if met else f'{word}: {1 / factor:.2f}x over the bound'))
    add('law / physics step (<= 1.0)', r['law_to_physics_ratio'], GOAL_LAW_TO_PHYSICS, False)
    add('law median us (< 100)', r['law_us_median'], GOAL_LAW_US, False)
    add('in-process RTF at 1 ms (>= 10)', r['inprocess_rtf'], GOAL_INPROCESS_RTF, True)
    add('DDS lockstep RTF at 1 ms (>= 1)', r['dds_rtf'], GOAL_DDS_RTF, True)
    add('DDS cycle p99 ms (<= 2)', r['dds_cycle_ms_p99'], GOAL_DDS_P99_MS, False)
    phys = r.get('physics_us_median')
    if phys and r.get('inprocess_rtf') is not None and r['inprocess_rtf'] < GOAL_INPROCESS_RTF:
        # Where the time goes when the in-process goal is missed.
        name, value, goal, met, text = out[2]
        cap = 1e3 * (r['dt_ms'] if 'dt_ms' in r else 1.0) / phys
        out[2] = (name, value, goal, met,
                  f'{text}; World.step alone ({phys:.0f} us) caps it at {cap:.1f}, '
                  f'the rest of the step is {r["inprocess_us_per_step"] - phys:.0f} us')
    return out


def report(r):
    """Return the printed form of the figures."""
    m = r['machine']
    lines = [f'mobman-bench{" (quick)" if r["quick"] else ""}: paper scenario, '
             f'{os.path.basename(r["controller"])}',
             f'machine: {m["nproc"]} cores, {m["cpu"]}, Python {m["python"]}, '
             f'PyBullet {m["pybullet"]}, NumPy {m["numpy"]}, '
             f'load {_fmt(m["load_average_1min"])}', '',
             '1. law vs one physics step (same loop, '
             f'{r["law_steps_timed"]} steps)',
             f'   law      median {_fmt(r["law_us_median"], ".1f")} us   '
             f'p99 {_fmt(r["law_us_p99"], ".1f")} us',
             f'   physics  median {_fmt(r["physics_us_median"], ".1f")} us   '
             f'p99 {_fmt(r["physics_us_p99"], ".1f")} us   (World.step)',
             f'   ratio    {_fmt(r["law_to_physics_ratio"], ".3f")}']
    if r.get('law_reference_us_median') is not None:
        lines.append(f'   frozen NumPy law (test/support/law_reference.py) median '
                     f'{r["law_reference_us_median"]:.1f} us, p99 '
                     f'{r["law_reference_us_p99"]:.1f} us: '
                     f'{r["law_speedup_vs_reference"]:.1f}x slower')
    lines += ['', f'2. in-process loop, dt = 1 ms, {r["inprocess_seconds"]:g} s of sim time',
              f'   RTF {_fmt(r["inprocess_rtf"], ".1f")} (truth recording on, as '
              f'mobman-experiment), {_fmt(r["inprocess_rtf_truth_off"], ".1f")} (off)',
              f'   {_fmt(r["inprocess_us_per_step"], ".1f")} us per step: physics '
              f'{100 * r["share_physics"]:.0f} %, law {100 * r["share_law"]:.0f} %, '
              f'everything else {100 * r["share_other"]:.0f} %',
              '   everything else, us per step: ' + ', '.join(
                  f'{k.replace("_", " ")} {v:.1f}' for k, v in r['other_us_per_step'].items()),
              '',
              '3. lockstep over DDS (two processes), dt = 1 ms']
    if r['dds_rtf'] is None:
        lines.append(f'   not measured: {r["dds_reason"]}')
    else:
        lines += [f'   RTF {r["dds_rtf"]:.2f}   ({r["dds_steps_observed"]} steps after '
                  f'{r["dds_warmup_steps"]} of warm-up)',
                  f'   cycle (state -> command at an observer) p50 '
                  f'{r["dds_cycle_ms_p50"]:.3f} ms  p99 {r["dds_cycle_ms_p99"]:.3f} ms  '
                  f'max {r["dds_cycle_ms_max"]:.3f} ms',
                  f'   period (state -> next state) p50 {r["dds_period_ms_p50"]:.3f} ms  '
                  f'p99 {r["dds_period_ms_p99"]:.3f} ms  max {r["dds_period_ms_max"]:.3f} ms',
                  f'   DDS / in-process RTF {r["dds_to_inprocess_ratio"]:.3f}']
    rtf = ', '.join(f'{k} ms: {_fmt(v, ".1f")}' for k, v in r['rtf_by_dt'].items())
    lines += ['', f'4. RTF by dt ({r["rtf_by_dt_seconds"]:g} s of sim time each): {rtf}',
              f'   peak RSS, fresh process: {r["rss_short_seconds"]:g} s '
              f'{r["peak_rss_mb_20s"]:.1f} MB, {r["rss_long_seconds"]:g} s '
              f'{r["peak_rss_mb_600s"]:.1f} MB (baseline after imports '
              f'{r["rss_baseline_mb"]:.1f} MB)', f'   {r["memory_note"]}', '', 'goals:']
    for name, value, goal, met, text in goals(r):
        lines.append(f'   {name:34s} {_fmt(value, ".3g"):>8s}  {text}')
    return '\n'.join(lines)


def bench(scenario_path, controller_yaml, quick=False, dds=True):
    """Measure everything; return the figures as a dict (KEYS and more)."""
    scenario = load_scenario(scenario_path)
    config = load_config(controller_yaml)
    r = {'quick': quick, 'scenario': scenario_path, 'controller': controller_yaml,
         'machine': machine()}
    r.update(law_vs_physics(scenario, config, 2000 if quick else 10000))
    r.update(inprocess(scenario, config, 2.0 if quick else 10.0))
    r['dds_warmup_steps'] = 200 if quick else 500
    if dds:
        figures, reason = dds_loop(scenario_path, controller_yaml, 2000 if quick else 10000,
                                   r['dds_warmup_steps'], 120.0 if quick else 600.0)
    else:
        figures, reason = None, 'skipped (--no-dds)'
    dds_keys = ('dds_rtf', 'dds_cycle_ms_p50', 'dds_cycle_ms_p99', 'dds_cycle_ms_max',
                'dds_period_ms_p50', 'dds_period_ms_p99', 'dds_period_ms_max',
                'dds_steps_observed', 'dds_cycles_paired')
    r.update(figures or dict.fromkeys(dds_keys))
    r['dds_reason'] = reason
    r['dds_to_inprocess_ratio'] = (r['dds_rtf'] / r['inprocess_rtf']
                                   if r['dds_rtf'] is not None else None)
    r['rtf_by_dt_seconds'] = 2.0 if quick else 10.0
    r['rtf_by_dt'] = rtf_by_dt(scenario_path, config, r['rtf_by_dt_seconds'])
    short, long_ = (20.0, 60.0) if quick else (20.0, 600.0)
    a, b = peak_rss(scenario_path, controller_yaml, (short, long_))
    r['rss_short_seconds'], r['rss_long_seconds'] = short, long_
    r['peak_rss_mb_20s'] = a['peak_rss_mb']
    r['peak_rss_mb_600s'] = b['peak_rss_mb']
    r['rss_baseline_mb'] = a['rss_before_run_mb']
    r['rss_after_run_mb'] = {f'{short:g}': a['rss_after_run_mb'],
                             f'{long_:g}': b['rss_after_run_mb']}
    r['recorder_rows'] = {f'{short:g}': a['recorder_rows'], f'{long_:g}': b['recorder_rows']}
    growth = (b['peak_rss_mb'] - a['peak_rss_mb']) / (long_ - short) * 60.0
    r['rss_growth_mb_per_sim_minute'] = growth
    note = ('memory grows with the run: {:+.2f} MB per sim-minute between {:g} s and {:g} s '
            '({} recorder rows at {:g} s)'.format(
                growth, short, long_, b['recorder_rows'], long_)
            if growth > 0.5 else
            'memory stays flat ({:+.2f} MB per sim-minute between {:g} s and {:g} s)'.format(
                growth, short, long_))
    if quick:
        note += '; --quick: the 600 s case is a 60 s run (peak_rss_mb_600s holds it)'
    r['memory_note'] = note
    r['goals'] = [{'goal': name, 'value': value, 'bound': goal, 'met': met, 'margin': text}
                  for name, value, goal, met, text in goals(r)]
    return r


def build_parser():
    """Return the argument parser of mobman-bench."""
    p = argparse.ArgumentParser(prog='mobman-bench', description=__doc__.split('\n')[1])
    p.add_argument('--quick', action='store_true',
                   help='short runs (2 s; the 600 s memory case becomes 60 s)')
    p.add_argument('--json', metavar='FILE', help='also write the figures as JSON')
    p.add_argument('--no-dds', action='store_true', help='skip the loop over DDS')
    p.add_argument('--scenario', default=package_file('config', 'scenarios', 'paper.yaml'))
    p.add_argument('--controller', default=package_file('config', 'controller.yaml'))
    p.add_argument('--recording', type=int, default=None, metavar='ROUNDS',
                   help='instead: what --bag costs the lockstep loop, over ROUNDS '
                        'alternated rounds of mobman-demo without and with it')
    p.add_argument('--duration', type=float, default=10.0,
                   help='simulated seconds of each --recording run (default 10)')
    p.add_argument('--rss-child', type=float, default=None, help=argparse.SUPPRESS)
    return p


def main(argv=None):
    """Run the benchmark and print its figures."""
    args = build_parser().parse_args(argv)
    scenario_path = os.path.abspath(args.scenario)
    controller_yaml = os.path.abspath(args.controller)
    try:
        load_inputs(scenario_path, controller_yaml)
    except InputError as exc:
        return usage_error('mobman-bench', exc)
    if args.rss_child is not None:
        _rss_child(scenario_path, controller_yaml, args.rss_child)
        return 0
    if args.recording is not None:
        if args.recording < 1 or not args.duration > 0.0:
            return usage_error('mobman-bench', InputError(
                '--recording needs at least 1 round and --duration a positive time'))
        r = recording_cost(args.recording, scenario_path, controller_yaml,
                           duration=args.duration,
                           log=lambda line: print(line, file=sys.stderr, flush=True))
        r['machine'] = machine()
        print(f'machine: {r["machine"]["nproc"]} cores, {r["machine"]["cpu"]}')
        print(recording_report(r))
        _write_json(args.json, r)
        return 0
    r = bench(scenario_path, controller_yaml, quick=args.quick, dds=not args.no_dds)
    print(report(r))
    _write_json(args.json, r)
    return 0


def _write_json(path, r):
    if path:
        with open(path, 'w', encoding='utf-8') as f:
            json.dump(r, f, indent=2, allow_nan=False,
                      default=lambda v: None if isinstance(v, float) and math.isnan(v) else v)
            f.write('\n')


if __name__ == '__main__':
    sys.exit(main())
