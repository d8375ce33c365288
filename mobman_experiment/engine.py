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
Where the cases of a sweep or an envelope run: local processes or a Dask cluster.

One interface for both commands::

    with open_engine(scheduler=None, workers=2) as engine:
        results = engine.run_all(fn, jobs, progress=callback)

``fn`` is a module-level function (sent by its importable name) and each job
a picklable value; ``run_all`` returns ``fn(job)`` for every job in the jobs'
order, calling ``progress(index, result)`` as each one ends (in the order
they end). A job that raises, wherever it ran, comes back as a
:class:`JobError` with the reason instead of its result, so one bad case
never ends the others.

The backends:

* no scheduler (the default): ``workers`` local processes
  (concurrent.futures.ProcessPoolExecutor), or this process for one worker
  or one job;
* a scheduler address (``tcp://host:8786``, from ``--scheduler`` or the
  environment variable ``MOBMAN_SCHEDULER``): the workers of a running Dask
  distributed cluster (the package ``distributed``, imported only then).
  ``workers`` is ignored: the cluster has the workers it has.

An address no scheduler answers at is an :class:`EngineError` (an
InputError: exit 2 from the command line) naming the address.
"""

import asyncio
from concurrent.futures import as_completed
from concurrent.futures import ProcessPoolExecutor
import contextlib
import dataclasses
import os
import socket

from .inputs import InputError

#: The environment variable of the default scheduler address.
SCHEDULER_ENV = 'MOBMAN_SCHEDULER'
#: Seconds to wait for a scheduler to answer before giving up on its address.
CONNECT_TIMEOUT = 10.0


class EngineError(InputError):
    """The engine cannot start: an unreachable scheduler or a missing package (says which)."""


@dataclasses.dataclass(frozen=True)
class JobError:
    """What a job that raised returns in place of its result: the exception, as text."""

    reason: str


def _reason(exc):
    return f'{type(exc).__name__}: {exc}'


def _probe(address, timeout):
    """
    Refuse an address that is malformed or where no Dask scheduler answers, naming it.

    A plain TCP connection first (it fails at once on a refused port, where a
    Dask client would retry until its timeout), then the scheduler's
    ``identity`` call, so that another service on that port is told apart.
    """
    from distributed.comm.addressing import parse_address
    from distributed.comm.addressing import parse_host_port
    from distributed.comm.registry import get_backend
    try:
        scheme, location = parse_address(address)
        get_backend(scheme)
        host, port = parse_host_port(location) if scheme in ('tcp', 'tls') else (None, None)
    except ValueError as exc:
        raise EngineError(f'--scheduler {address}: not a scheduler address such as '
                          f'tcp://HOST:8786 ({exc})') from None
    if host is not None:
        try:
            socket.create_connection((host, port), timeout=timeout).close()
        except OSError as exc:
            raise EngineError(f'--scheduler {address}: nothing listens there '
                              f'({exc.strerror or _reason(exc)})') from None
    try:
        identity = asyncio.run(_identity(address, timeout))
    except (OSError, TimeoutError) as exc:
        raise EngineError(f'--scheduler {address}: no Dask scheduler answered there '
                          f'within {timeout:g} s ({_reason(exc)})') from None
    except Exception:   # noqa: B902 -- whatever answered, it does not speak Dask
        raise EngineError(f'--scheduler {address}: what answered there is not a Dask '
                          'scheduler') from None
    if not isinstance(identity, dict) or identity.get('type') != 'Scheduler':
        raise EngineError(f'--scheduler {address}: what answered there is not a Dask '
                          'scheduler')


async def _identity(address, timeout):
    from distributed.core import rpc
    remote = rpc(address, timeout=timeout)
    try:
        return await asyncio.wait_for(remote.identity(), timeout)
    finally:
        await remote.close_rpc()


def scheduler_address(value=None):
    """Return the scheduler address to use: value, else $MOBMAN_SCHEDULER, else None (local)."""
    if value is None:
        value = os.environ.get(SCHEDULER_ENV, '')
    value = value.strip()
    return value or None


class LocalEngine:
    """Jobs in local processes (or in this one): the behaviour of a run on one machine."""

    name = 'local'

    def __init__(self, workers=2):
        """Use up to ``workers`` processes (1: this process)."""
        self.workers = max(1, int(workers))
        self._pool = None

    def describe(self):
        """Return where the jobs run, for a run's record."""
        return {'backend': self.name, 'scheduler': None, 'workers': self.workers}

    def run_all(self, fn, jobs, progress=None):
        """Return fn(job) (or a JobError) for every job, in order; see the module."""
        jobs = list(jobs)
        results = [None] * len(jobs)
        if self.workers == 1 or len(jobs) <= 1:
            for i, job in enumerate(jobs):
                try:
                    results[i] = fn(job)
                except Exception as exc:   # noqa: B902 -- a failed case, not a failed run
                    results[i] = JobError(_reason(exc))
                if progress:
                    progress(i, results[i])
            return results
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        futures = {}
        for i, job in enumerate(jobs):
            try:
                futures[self._pool.submit(fn, job)] = i
            except Exception as exc:   # noqa: B902 -- the pool broke: a process died
                results[i] = JobError(_reason(exc))
                if progress:
                    progress(i, results[i])
        for future in as_completed(futures):
            i = futures[future]
            try:
                results[i] = future.result()
            except Exception as exc:   # noqa: B902 -- also a worker process that died
                results[i] = JobError(_reason(exc))
            if progress:
                progress(i, results[i])
        if any(isinstance(r, JobError) and r.reason.startswith('BrokenProcessPool')
               for r in results):
            self.close()                           # a fresh pool for the next call
        return results

    def close(self):
        """Stop the processes."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


class DaskEngine:
    """Jobs on the workers of a running Dask distributed scheduler."""

    name = 'dask'

    def __init__(self, address, timeout=CONNECT_TIMEOUT):
        """Connect to the scheduler at ``address``; EngineError naming it if it does not answer."""
        try:
            import distributed
        except ImportError:
            raise EngineError(f'--scheduler {address}: needs the Python package distributed '
                              '(pip install -r requirements.txt)') from None
        self._distributed = distributed
        self.address = address
        _probe(address, timeout)
        try:
            self.client = distributed.Client(address, timeout=timeout, set_as_default=False)
        except Exception as exc:   # noqa: B902 -- it answered the probe, then not the client
            raise EngineError(f'--scheduler {address}: no Dask scheduler answered there '
                              f'within {timeout:g} s ({_reason(exc)})') from None
        try:
            self.client.wait_for_workers(1, timeout=timeout)
        except (OSError, TimeoutError):
            self.client.close()
            raise EngineError(f'--scheduler {address}: the scheduler has no worker (none '
                              f'joined within {timeout:g} s; start some with '
                              f'"dask worker {address} --nthreads 1")') from None

    def describe(self):
        """Return where the jobs run (the worker threads the cluster has now), for the record."""
        workers = self.client.scheduler_info()['workers'].values()
        return {'backend': self.name, 'scheduler': self.address,
                'workers': sum(w.get('nthreads', 1) for w in workers)}

    def run_all(self, fn, jobs, progress=None):
        """Return fn(job) (or a JobError) for every job, in order; see the module."""
        jobs = list(jobs)
        results = [None] * len(jobs)
        if not jobs:
            return results
        futures = self.client.map(fn, jobs, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for future in self._distributed.as_completed(futures, loop=self.client.loop):
            i = index[future.key]
            try:
                results[i] = future.result()
            except Exception as exc:   # noqa: B902 -- raised on a worker, or the worker died
                results[i] = JobError(_reason(exc))
            if progress:
                progress(i, results[i])
            future.release()
        return results

    def close(self):
        """Disconnect from the scheduler (the cluster keeps running)."""
        self.client.close()


@contextlib.contextmanager
def open_engine(scheduler=None, workers=2, timeout=CONNECT_TIMEOUT):
    """
    Yield the engine of a run: Dask at ``scheduler`` (or $MOBMAN_SCHEDULER), else local.

    Pass ``scheduler=''`` to run locally whatever the environment says.
    """
    address = scheduler_address(scheduler)
    engine = DaskEngine(address, timeout) if address else LocalEngine(workers)
    try:
        yield engine
    finally:
        engine.close()


def run_jobs(fn, jobs, workers=2, scheduler=None, progress=None, timeout=CONNECT_TIMEOUT):
    """Open an engine, run fn over the jobs (see the module), close it; return the results."""
    with open_engine(scheduler, workers, timeout) as engine:
        return engine.run_all(fn, jobs, progress)
