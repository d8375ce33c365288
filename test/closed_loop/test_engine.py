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
The engine: local processes and a Dask cluster give the same cases, bit for bit.

The cluster is a distributed.LocalCluster of two single-threaded worker
processes on this machine, reached by its address as a lab's would be; the
cases are short (1 s or less of simulated time).
"""

import json
import logging
import math
import os
import socket
import threading

import distributed
from mobman_experiment import cli
from mobman_experiment import envelope
from mobman_experiment import sweep
from mobman_experiment.engine import EngineError, JobError, LocalEngine, open_engine
from mobman_experiment.engine import scheduler_address, SCHEDULER_ENV
import pytest
from repo_paths import ROOT
import yaml

STANDARD = os.path.join(ROOT, 'config', 'envelopes', 'standard.yaml')
SCENARIO = os.path.join(ROOT, 'config', 'scenarios', 'paper.yaml')
CONTROLLER = os.path.join(ROOT, 'config', 'controller.yaml')
WALL = ('wall_seconds', 'real_time_factor')


@pytest.fixture(scope='module')
def cluster():
    """Yield the address of a LocalCluster of 2 worker processes, 1 thread each."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=':0',
                                  silence_logs=logging.ERROR) as c:
        yield c.scheduler_address


def _bits(metrics):
    """Return the metrics but the wall-clock ones as text with every float's exact repr."""
    return json.dumps({k: v for k, v in metrics.items() if k not in WALL}, sort_keys=True,
                      default=repr)


def test_jobs_come_back_in_order_and_a_raising_job_is_its_reason(cluster):
    jobs = [4.0, 9.0, -1.0, 16.0]
    seen = []
    with open_engine(cluster) as engine:
        got = engine.run_all(math.sqrt, jobs, progress=lambda i, r: seen.append(i))
        assert engine.describe() == {'backend': 'dask', 'scheduler': cluster, 'workers': 2}
    assert got[:2] == [2.0, 3.0] and got[3] == 4.0
    assert got[2] == JobError('ValueError: math domain error')
    assert sorted(seen) == [0, 1, 2, 3]
    for workers in (1, 2):
        with open_engine('', workers=workers) as engine:
            assert engine.run_all(math.sqrt, jobs) == got


def test_a_local_worker_process_that_dies_is_a_failed_job():
    engine = LocalEngine(workers=2)
    try:
        got = engine.run_all(os._exit, [3, 3])
        again = engine.run_all(math.sqrt, [4.0, 9.0])                # a new pool
    finally:
        engine.close()
    assert all(isinstance(r, JobError) and 'BrokenProcessPool' in r.reason for r in got)
    assert again == [2.0, 3.0]


def test_envelope_on_a_cluster_is_the_local_envelope_case_by_case(cluster, tmp_path, capsys):
    docs = {}
    for name, extra in (('local', ['--jobs', '1']), ('cluster', ['--scheduler', cluster])):
        out = tmp_path / name
        assert cli.main(['--envelope', STANDARD, '--samples', '2', '--seed', '5',
                         '--duration', '1.0', '--corners', 'none', '--worst', '1',
                         '--no-progress', '--no-figures', '--out', str(out)] + extra) == 0
        docs[name] = json.loads((out / 'envelope.json').read_text())
    capsys.readouterr()
    local, remote = docs['local'], docs['cluster']
    assert local['engine']['backend'] == 'local'
    assert remote['engine'] == {'backend': 'dask', 'scheduler': cluster, 'workers': 2}
    assert [r['id'] for r in remote['results']] == ['lhs-0', 'lhs-1']
    for a, b in zip(local['results'], remote['results']):
        assert (a['id'], a['class'], a['reasons']) == (b['id'], b['class'], b['reasons'])
        assert 'error' not in b['metrics']
        assert _bits(a['metrics']) == _bits(b['metrics'])
    assert remote['worst'][0]['identical']
    worst = tmp_path / 'cluster' / remote['worst'][0]['folder']       # written by the client
    assert (worst / 'timeseries.csv').read_bytes() == (
        tmp_path / 'local' / local['worst'][0]['folder'] / 'timeseries.csv').read_bytes()


def test_a_sweep_on_a_cluster_is_the_local_sweep(cluster, tmp_path):
    path = tmp_path / 'sweep.yaml'
    path.write_text('duration: 0.5\ncases:\n  - name: nominal\n'
                    '  - name: noisy\n    faults: {force_noise_std: 0.5, seed: 3}\n'
                    '  - name: heavier arm\n    set: [robot.link3_mass=0.75, k0=2.0]\n')
    data = {}
    for name, kw in (('local', {'jobs': 1}), ('cluster', {'scheduler': cluster})):
        sweep.run_sweep(str(path), str(tmp_path / name), SCENARIO, CONTROLLER, **kw)
        data[name] = json.loads((tmp_path / name / 'sweep.json').read_text())
        assert (tmp_path / name / 'noisy' / 'metrics.json').exists()
    assert list(data['cluster']) == ['nominal', 'noisy', 'heavier arm']
    for case in data['local']:
        assert _bits(data['local'][case]) == _bits(data['cluster'][case]), case


def test_a_job_that_raises_on_a_worker_is_a_failed_case(cluster):
    duration, cases = sweep.load_sweep(os.path.join(ROOT, 'config', 'sweeps', 'faults.yaml'))
    with open(SCENARIO, encoding='utf-8') as f:
        raw = yaml.safe_load(f)
    good = sweep.case_job(cases[0], 0.2, raw, SCENARIO, CONTROLLER)
    bad = good[:3] + ({'no_such_gain': 1.0},) + good[4:]       # the worker's make_config raises
    with open_engine(cluster) as engine:
        got = engine.run_all(sweep.run_case, [good, bad])
    assert got[0][0] == cases[0]['name'] and got[0][1]['sim_seconds'] == pytest.approx(0.2)
    assert isinstance(got[1], JobError) and 'no_such_gain' in got[1].reason
    name, m = sweep._failed_case(bad, got[1].reason)
    assert m['error'] == got[1].reason and not m['safe'] and not m['converged']
    assert f'| {name} (error: ConfigError' in sweep.table([(name, m)])
    env = envelope.load_envelope(STANDARD)
    case = envelope.corner_cases(env)[0]
    job = envelope.case_job(env, case, envelope.case_overrides(env, case))
    with open_engine(cluster) as engine:
        got = engine.run_all(envelope.run_one, [job[:3]])                # a malformed job
    assert isinstance(got[0], JobError)
    failed = envelope._failed_job(job, got[0].reason)
    assert failed['class'] == 'error' and failed['metrics'] == {'error': got[0].reason}


def test_an_unreachable_scheduler_is_exit_2_naming_it(tmp_path, capsys, monkeypatch):
    for address in ('tcp://127.0.0.1:1', 'nonsense', 'http://127.0.0.1:8786'):
        rc = cli.main(['--envelope', STANDARD, '--samples', '1', '--duration', '0.1',
                       '--scheduler', address, '--out', str(tmp_path / 'o')])
        err = capsys.readouterr().err
        assert rc == 2 and address in err and 'Traceback' not in err, err
    assert not (tmp_path / 'o').exists()                              # nothing ran
    monkeypatch.setenv(SCHEDULER_ENV, 'tcp://127.0.0.1:1')
    assert scheduler_address() == 'tcp://127.0.0.1:1' and scheduler_address('') is None
    sweep_file = os.path.join(ROOT, 'config', 'sweeps', 'faults.yaml')
    assert cli.main(['--sweep', sweep_file, '--out', str(tmp_path / 's')]) == 2
    assert 'tcp://127.0.0.1:1' in capsys.readouterr().err


def test_a_port_that_is_not_a_scheduler_and_one_with_no_worker():
    server = socket.create_server(('127.0.0.1', 0))
    port = server.getsockname()[1]

    def answer():                                       # a service that speaks no Dask
        for _ in range(2):                              # the engine's probe, then Dask's
            conn, _ = server.accept()
            conn.sendall(b'\xff' * 64)
            conn.close()

    thread = threading.Thread(target=answer, daemon=True)
    thread.start()
    with pytest.raises(EngineError, match=f'127.0.0.1:{port}.*not a Dask scheduler'):
        open_engine(f'tcp://127.0.0.1:{port}', timeout=5.0).__enter__()
    thread.join()
    server.close()
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=':0',
                                  silence_logs=logging.ERROR) as empty:
        with pytest.raises(EngineError, match='no worker'):
            open_engine(empty.scheduler_address, timeout=0.5).__enter__()
