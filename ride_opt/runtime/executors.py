"""Executors that evaluate sweep points in parallel: a local process pool, Dask, in-process.

Every executor has the same small interface: ``results(fn, items)`` yields
``(item, result, exception)`` in completion order (``exception`` is None when the call
returned), ``close()`` releases the workers, and the executor is a context manager.
``fn`` must be importable by the workers (a module-level function of ``ride_opt``) and
``items`` plain picklable data -- the sweep sends point dicts and each worker builds its
own CasADi model, since CasADi objects cannot be pickled.

* :class:`LocalPoolExecutor` -- ``concurrent.futures.ProcessPoolExecutor`` with the
  ``spawn`` start method: no worker inherits the parent's threads or CasADi state, and
  each runs with one BLAS thread (the pool already uses every core).
* :class:`DaskExecutor` -- a Dask distributed cluster (``dask scheduler`` and
  ``dask worker`` processes on one or many machines); ``dask.distributed`` is imported
  only when this executor is created.
* :class:`SerialExecutor` -- in the calling process, for debugging and tests.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ride_opt import validation as val
from ride_opt.errors import RideOptError
from ride_opt.runtime import interrupts

DASK_INSTALL_HINT = "pip install -e '.[dask]'"


def default_workers() -> int:
    """Number of cores this process may use (``os.sched_getaffinity`` where available)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


#: one BLAS/OpenMP thread per worker process: the workers already use every core, and a numpy that
#: threads its small 30x30 products would oversubscribe them (Dask's nanny does the same)
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _worker_ready():
    return os.getpid()


#: ``prctl`` option that delivers a signal to this process when its parent dies (linux/prctl.h)
PR_SET_PDEATHSIG = 1


def _worker_init(parent_pid):
    """Initializer of every local worker: die with the parent, leave SIGINT to the parent.

    On Linux the kernel is asked (``prctl(PR_SET_PDEATHSIG, SIGKILL)``) to kill the
    worker the moment its parent dies, however the parent died (``SIGKILL``, a crash):
    this holds even while the worker is inside a long C call (IPOPT, OSQP) that keeps
    the interpreter from running any Python watchdog.  If the parent is already gone
    when this runs (the race before ``prctl``), the worker exits at once.  Elsewhere a
    daemon thread polls ``os.getppid()`` once a second instead.

    Ctrl-C reaches the whole process group; the workers ignore it and the parent, which
    handles it, kills them after saving the finished rows.  A worker starts with SIGINT
    blocked (a Ctrl-C while it imports would kill it with a traceback); it is ignored
    here, which also drops one that arrived meanwhile, and then unblocked.
    """
    import signal as _signal

    _signal.signal(_signal.SIGINT, _signal.SIG_IGN)
    if hasattr(_signal, "pthread_sigmask"):  # started with SIGINT blocked (LocalPoolExecutor._start_workers)
        _signal.pthread_sigmask(_signal.SIG_UNBLOCK, {_signal.SIGINT})
    armed = False
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(PR_SET_PDEATHSIG, int(_signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):  # pragma: no cover - no prctl in this libc
            armed = False
    if os.getppid() != parent_pid:
        os._exit(1)
    if not armed:  # pragma: no cover - not Linux
        import threading
        import time

        def watchdog() -> None:
            while os.getppid() == parent_pid:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watchdog, name="ride_opt-parent-watchdog", daemon=True).start()


def _worker_version():
    import ride_opt

    return ride_opt.__version__


class SerialExecutor:
    """Evaluate the items one after the other in this process."""

    name = "serial"

    def __init__(self):
        self.workers = 1

    def results(self, fn: Callable[..., Any], items: Sequence[Any]) -> Iterator[Any]:
        for item in items:
            try:
                yield item, fn(item), None
            except Exception as exc:  # noqa: BLE001
                yield item, None, exc

    def close(self, abort: bool = False) -> None:
        pass

    def describe(self) -> dict[str, Any]:
        return {"executor": self.name, "workers": 1}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class WorkerLost(RideOptError):
    """A worker process died (killed, out of memory, a crash in C code) while evaluating a point."""


class LocalPoolExecutor(SerialExecutor):
    """A local pool of worker processes (``concurrent.futures.ProcessPoolExecutor``).

    Parameters
    ----------
    workers : int, optional
        Number of processes (default: every core this process may use).
    start_method : {"spawn", "forkserver"}, optional
        Multiprocessing start method (default ``spawn``: a fresh interpreter that
        inherits neither threads nor CasADi state, and takes the environment below).
    single_thread : bool
        Start the workers with ``OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = MKL_NUM_THREADS = 1``
        unless already set (the pool itself keeps every core busy).  This process's
        environment is restored once the workers are started.
    max_retries : int
        How many times a point whose worker died is evaluated again (default 2).

    Notes
    -----
    The workers die with this process (see :func:`_worker_init`: ``PR_SET_PDEATHSIG``
    on Linux).  The kernel ties that to the *thread* that started them, so create and
    use the executor from one long-lived thread (the main thread of the CLI).


    A worker that dies breaks a ``ProcessPoolExecutor``: every pending call fails with
    ``BrokenProcessPool``.  Here at most ``workers`` points are in flight, and when the
    pool breaks it is restarted and the points that were in flight are evaluated again,
    *one at a time*: a point that kills its worker while alone is the culprit and is
    charged one retry; the others then complete normally.  After ``max_retries``
    retries a point is given up as failed with :class:`WorkerLost` (and the reason);
    every loss is recorded in :attr:`events` (and passed to :attr:`on_event`).
    """

    name = "local"

    def __init__(self, workers=None, start_method=None, single_thread=True, max_retries=2):
        self.workers = default_workers() if workers is None else val.positive_int("workers", workers, 1)
        self.start_method = val.one_of("start_method", start_method or "spawn", ("spawn", "forkserver"))
        self.single_thread = bool(single_thread)
        self.max_retries = val.positive_int("max_retries", max_retries, 0)
        self.events = []
        self.on_event = None
        self.n_worker_losses = 0
        self.n_retried = 0
        self._pool = None
        self._new_pool()

    def _new_pool(self):
        from concurrent.futures import ProcessPoolExecutor

        self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                         mp_context=multiprocessing.get_context(self.start_method),
                                         initializer=_worker_init, initargs=(os.getpid(),))
        self._procs = {}
        self._start_workers()
        self._processes()

    def _start_workers(self):
        """Start every worker now, with one BLAS thread each (the environment a spawned child inherits)
        and SIGINT blocked (the signal mask it inherits) until :func:`_worker_init` ignores it."""
        saved = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}
        if self.single_thread:
            for k, v in SINGLE_THREAD_ENV.items():
                os.environ.setdefault(k, v)
        masked = hasattr(signal, "pthread_sigmask")
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if masked else None
        try:
            for _ in range(self.workers):  # each submit to a pool without an idle worker starts a process
                self._pool.submit(_worker_ready)
        finally:
            if masked:  # a Ctrl-C meanwhile went to another thread: raised at the next wait (see _wait_first)
                signal.pthread_sigmask(signal.SIG_SETMASK, held)
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v

    def _processes(self):
        """The worker processes started so far (kept here: a broken pool forgets its own)."""
        self._procs.update(getattr(self._pool, "_processes", None) or {})
        return dict(self._procs)

    def _lost(self, procs, n_points, retried, note):
        """Record a broken pool and restart it; returns the description of the dead worker(s)."""
        self._pool.shutdown(wait=True, cancel_futures=True)  # joins the workers: their exit codes are known
        dead = []
        for pid, proc in procs.items():
            proc.join(timeout=1.0)
            code = proc.exitcode
            if code not in (None, 0, -signal.SIGTERM):  # SIGTERM: the pool terminating the survivors
                dead.append(f"pid {pid} {_exit_text(code)}")
        what = ", ".join(dead) or "a worker process died"
        self.n_worker_losses += 1
        self.n_retried += retried
        self.events.append({"worker": what, "points_in_flight": n_points, "retried": retried, "note": note})
        self._new_pool()
        if self.on_event is not None:
            self.on_event(f"worker lost ({what}) with {n_points} point{'s' if n_points != 1 else ''} in flight; "
                          f"pool restarted, {note}")
        return what

    def results(self, fn: Callable[..., Any], items: Sequence[Any]) -> Iterator[Any]:
        from collections import deque
        from concurrent.futures import wait
        from concurrent.futures.process import BrokenProcessPool

        items = list(items)
        queue, suspects = deque(range(len(items))), deque[int]()
        deaths: dict[Any, Any] = {}
        inflight: dict[Any, Any] = {}
        try:
            while queue or suspects or inflight:
                source, limit = (suspects, 1) if suspects else (queue, self.workers)
                broken = False
                while source and len(inflight) < limit and not (source is suspects and inflight):
                    i = source.popleft()
                    try:
                        inflight[self._pool.submit(fn, items[i])] = i
                        self._processes()  # a replacement worker may have started
                    except BrokenProcessPool:
                        source.appendleft(i)
                        broken = True
                        break
                if not broken:
                    done = _wait_first(inflight)
                    for fut in done:
                        if isinstance(fut.exception(), BrokenProcessPool):
                            broken = True
                            break
                        i = inflight.pop(fut)
                        exc = fut.exception()
                        yield items[i], (None if exc is not None else fut.result()), exc
                if not broken:
                    continue
                procs = self._processes()
                wait(inflight, timeout=60.0)  # a broken pool fails every pending call at once
                unfinished = []
                for fut, i in list(inflight.items()):
                    exc = fut.exception() if fut.done() else BrokenProcessPool("not finished when the pool broke")
                    if isinstance(exc, BrokenProcessPool):
                        unfinished.append(i)
                    else:  # finished before the worker died
                        yield items[i], (None if exc is not None else fut.result()), exc
                inflight.clear()
                if len(unfinished) > 1:  # which one killed its worker is not known: retry each alone
                    self._lost(procs, len(unfinished), len(unfinished), "retrying them one at a time")
                    suspects.extend(unfinished)
                    continue
                i = unfinished[0]  # alone: its own death
                deaths[i] = deaths.get(i, 0) + 1
                give_up = deaths[i] > self.max_retries
                note = (f"giving the point up after {self.max_retries} retries" if give_up else
                        f"retrying the point (retry {deaths[i]} of {self.max_retries})")
                what = self._lost(procs, 1, 0 if give_up else 1, note)
                if give_up:
                    yield items[i], None, WorkerLost(
                        f"the worker process evaluating this point died {deaths[i]} times ({what}); given up after "
                        f"{self.max_retries} retries")
                else:
                    suspects.appendleft(i)
        except BaseException:
            for fut in inflight:
                fut.cancel()
            raise

    def close(self, abort: bool = False) -> None:
        """Shut the pool down; ``abort`` (interrupted runs) kills the workers instead of waiting for them."""
        if abort:
            for proc in self._processes().values():
                try:
                    proc.kill()
                except (OSError, AttributeError):  # already gone
                    pass
        self._pool.shutdown(wait=True, cancel_futures=True)

    def describe(self) -> dict[str, Any]:
        return {"executor": self.name, "workers": self.workers, "start_method": self.start_method,
                "single_thread_blas": self.single_thread, "max_retries": self.max_retries}


#: longest time the main thread sleeps in one wait for the workers (s); see :func:`_wait_first`
POLL_S = 0.25


def _wait_first(futures):
    """The futures of ``futures`` that are done, waiting until there is one, in waits of at most :data:`POLL_S`.

    A signal sent to this process (Ctrl-C to the process group, ``kill``) may be taken by a
    thread other than the main one -- the pool's management and queue threads, a BLAS
    thread -- while the main thread blocks it, and CPython then runs its Python handler
    (``KeyboardInterrupt``, the SIGTERM handler of the sweep) only once the main thread
    runs again; and an interrupt that a C extension swallowed is only raised again by
    :func:`ride_opt.runtime.interrupts.check`.  An untimed wait would hold either until a
    point finishes (minutes); this one returns to the interpreter, and checks, every
    :data:`POLL_S`.
    """
    from concurrent.futures import FIRST_COMPLETED, wait

    while True:
        done, _ = wait(futures, timeout=POLL_S, return_when=FIRST_COMPLETED)
        if done:
            return done
        interrupts.check()  # an interrupt swallowed by a C extension before the wait (see ride_opt.runtime.interrupts)


def _exit_text(code):
    if code is None:
        return "still running"
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with status {code}"


class DaskExecutor(SerialExecutor):
    """A Dask distributed cluster.

    Parameters
    ----------
    address : str or object, optional
        Scheduler address (``tcp://HOST:8786``) or a ``LocalCluster``-like object.
    client : distributed.Client, optional
        An existing client (not closed by :meth:`close`); overrides ``address``.
    check_versions : bool
        Check that every worker imports the same ``ride_opt.__version__`` (the results
        are keyed by it).

    Raises
    ------
    RideOptError
        If ``dask.distributed`` is not installed, the scheduler cannot be reached, or a
        worker lacks ``ride_opt`` or runs another version.
    """

    name = "dask"

    def __init__(self, address=None, client=None, check_versions=True, timeout_s=20.0):
        try:
            import distributed
        except ImportError:
            raise RideOptError("the Dask executor needs dask.distributed, which is not installed: "
                               f"{DASK_INSTALL_HINT}") from None
        self._distributed = distributed
        self._own_client = client is None
        if client is None:
            if address is None:
                raise RideOptError("DaskExecutor needs a scheduler address (tcp://HOST:8786) or a client")
            try:
                client = distributed.Client(address, timeout=timeout_s)
            except (OSError, TimeoutError) as exc:
                raise RideOptError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from None
        self.client = client
        self.address = getattr(client, "scheduler", None) and client.scheduler.address
        info = client.scheduler_info()
        self.workers = max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))
        if check_versions:
            self._check_versions()

    def _check_versions(self):
        import ride_opt

        try:
            versions = self.client.run(_worker_version)
        except Exception as exc:  # noqa: BLE001 -- a worker without ride_opt fails to unpickle the function
            raise RideOptError(f"Dask workers cannot import ride_opt ({type(exc).__name__}: {exc}); install it on every "
                               f"worker machine: {DASK_INSTALL_HINT}") from None
        bad = {w: v for w, v in versions.items() if v != ride_opt.__version__}
        if bad:
            w, v = next(iter(bad.items()))
            raise RideOptError(f"Dask worker {w} runs ride_opt {v}, this client {ride_opt.__version__}; install the "
                               "same version on every worker")

    def results(self, fn: Callable[..., Any], items: Sequence[Any]) -> Iterator[Any]:
        items = list(items)
        futures = [self.client.submit(fn, item, pure=False) for item in items]
        index = {fut.key: item for fut, item in zip(futures, items)}
        try:
            for fut in self._distributed.as_completed(futures):
                item = index[fut.key]
                try:
                    yield item, fut.result(), None
                except Exception as exc:  # noqa: BLE001 -- e.g. KilledWorker: record it, go on
                    yield item, None, exc
                finally:
                    fut.release()
        except BaseException:
            self.client.cancel(futures)
            raise

    def close(self, abort: bool = False) -> None:
        if self._own_client:
            self.client.close()

    def describe(self) -> dict[str, Any]:
        return {"executor": self.name, "workers": self.workers, "scheduler": self.address}


class _Borrowed:
    """A shared :class:`LocalPoolExecutor` lent to one batch: ``close()`` leaves the workers running."""

    def __init__(self, pool):
        self._pool = pool
        self.workers = pool.workers
        self.name = pool.name

    def results(self, fn: Any, items: Any) -> Any:
        return self._pool.results(fn, items)

    def close(self, abort: bool = False) -> None:
        if abort:
            self._pool.close(abort=True)

    def describe(self) -> dict[str, Any]:
        return dict(self._pool.describe(), shared=True)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        self.close(abort=exc_type is not None and not issubclass(exc_type, Exception))
        return False


_SHARED: list[Any] = []


class shared_pool:
    """``with shared_pool(workers):`` -- every :func:`local_pool` batch inside uses one process pool.

    A job of many batches (``ride-opt reproduce``) then starts its workers, and imports numpy,
    SciPy and CasADi in them, once instead of once per batch; the workers keep what they built
    (compiled Functions) between batches.  :meth:`worker_cpu_s` is the CPU time of the live
    workers (they are reaped, and counted in ``RUSAGE_CHILDREN``, only when the block ends).
    """

    def __init__(self, workers=None):
        self.workers = default_workers() if workers is None else val.positive_int("workers", workers, 1)
        self.pool = None

    def __enter__(self):
        if self.workers > 1:
            self.pool = LocalPoolExecutor(self.workers)
            _SHARED.append(self.pool)
        return self

    def __exit__(self, exc_type, *exc):
        if self.pool is not None:
            _SHARED.remove(self.pool)
            self.pool.close(abort=exc_type is not None and not issubclass(exc_type, Exception))
            self.pool = None
        return False

    def worker_cpu_s(self) -> float:
        """User + system CPU s of the live workers (``/proc/<pid>/stat``; 0 where there is no /proc)."""
        if self.pool is None:
            return 0.0
        total = 0.0
        tick = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
        for pid in self.pool._processes():
            try:
                with open(f"/proc/{pid}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
                total += (int(fields[11]) + int(fields[12])) / tick   # utime, stime (fields 14, 15)
            except (OSError, IndexError, ValueError):   # gone (reaped: counted in RUSAGE_CHILDREN) or no /proc
                continue
        return total


def local_pool(workers: int) -> LocalPoolExecutor | _Borrowed:
    """A local process pool of ``workers`` for one batch: the open :class:`shared_pool`'s when it has at
    least as many workers, else a new :class:`LocalPoolExecutor` (closed with the batch)."""
    for pool in reversed(_SHARED):
        if pool.workers >= workers:
            return _Borrowed(pool)
    return LocalPoolExecutor(workers)


def make_executor(workers: int | None = None, scheduler: str | None = None, serial: bool = False) -> SerialExecutor:
    """The executor for ``workers`` / ``scheduler``: Dask if a scheduler is named, else a local pool."""
    if scheduler is not None:
        return DaskExecutor(scheduler)
    if serial:
        return SerialExecutor()
    return LocalPoolExecutor(workers)


def _indexed_call(job):
    fn, index, item = job
    return index, fn(item)


def map_ordered(fn: Callable[..., Any], items: Any, workers: int | None = None, progress: Any | None = None,
                label: str = "runs") -> Any:
    """``[fn(item) for item in items]`` on a local process pool (or in this process for one worker).

    The one pool runner for work that is not a sweep point (e.g. the time-domain damping grid of
    :mod:`ride_opt.design.damping`); a worker lost beyond the pool's retries or an exception in
    ``fn`` is raised (the first one, with its item's position), never skipped.

    Parameters
    ----------
    fn : callable
        A module-level (picklable) function of one item.
    items : sequence
        The inputs.
    workers : int, optional
        Worker processes (default: all cores, at most one per item).
    progress : ride_opt.runtime.progress.Progress, optional
        Advanced once per finished item.
    label : str
        The progress label.

    Returns
    -------
    list
        The results in the order of ``items``.
    """
    items = list(items)
    workers = workers or min(default_workers(), len(items)) or 1
    executor = SerialExecutor() if workers <= 1 or len(items) <= 1 else local_pool(workers)
    out = [None] * len(items)
    with executor:
        jobs = [(fn, i, item) for i, item in enumerate(items)]
        for done, (job, res, exc) in enumerate(executor.results(_indexed_call, jobs), 1):
            if exc is not None:
                raise RideOptError(f"{label}: item {job[1]} failed: {type(exc).__name__}: {exc}") from exc
            out[res[0]] = res[1]
            if progress:
                progress.bar(label, done, len(items))
    return out
