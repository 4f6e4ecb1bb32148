"""One executor for every embarrassingly parallel piece of work: realizations, sweep points.

:class:`Executor` maps a function over items and returns the results in item order, calling
``on_result(index, result)`` in this process as each item finishes (to save it, to move a
progress bar). Two engines stand behind it:

* :class:`LocalExecutor` (the default): forked worker processes on this machine, or this
  process alone for one worker. The function is inherited by the fork (no pickling); only the
  items and the results travel. Workers ignore Ctrl-C, die with the parent (Linux), and are
  stopped and waited for on any exception or Ctrl-C before it goes on.
* :class:`DaskExecutor`: the workers of a running ``dask.distributed`` cluster. The function
  is pickled (cloudpickle) once and scattered to every worker once, so a study's set-up
  travels once per worker, not once per task; each worker thread unpickles its own copy (a
  study's set-up keeps scratch buffers, which two threads must not share). On an exception
  or Ctrl-C the remaining tasks are cancelled and the client closed (a task already running
  on a worker finishes there: Dask cannot stop a running thread).

Items go out in batches, a few per worker (at most ``largest_batch`` items each), so the
cost of scheduling a task stays small beside the work; results come back batch by batch.
Every task runs with one BLAS thread in every engine, this process included, so the numbers
are identical, value for value, for one worker, N local workers and a cluster.

The engine of a command is chosen once (:func:`executor_for`: ``--workers``,
``--scheduler``, ``DASK_SCHEDULER_ADDRESS``) and made the active one for the command
(:func:`use_executor`); the studies run through :func:`active_executor`.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import re
import signal
import threading
import uuid
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

from regensus import checks
from regensus.errors import InputError
from regensus.limits import MAX_WORKERS

__all__ = ["BATCHES_PER_WORKER", "CONNECT_TIMEOUT_S", "SCHEDULER_VARIABLE", "DaskExecutor",
           "Executor", "LocalExecutor", "active_executor", "default_workers", "executor_for",
           "use_executor"]

#: Batches each worker gets (when the items allow): enough to balance uneven items and keep
#: the progress moving, few enough that scheduling costs little beside the work.
BATCHES_PER_WORKER = 4
#: How long a Dask scheduler has to answer before its address is refused [s].
CONNECT_TIMEOUT_S = 5.0
#: The environment variable naming the Dask scheduler when ``--scheduler`` is not given.
SCHEDULER_VARIABLE = "DASK_SCHEDULER_ADDRESS"


def default_workers() -> int:
    """Local worker processes by default: the machine's cores, at most 8.

    Returns
    -------
    int
    """
    return max(1, min(8, os.cpu_count() or 1))


def _batches(count: int, workers: int, largest_batch: int | None) -> list[range]:
    """Item indices 0..count-1 in consecutive batches, at least BATCHES_PER_WORKER per worker."""
    # Rounded down: 20 items on 2 workers are 10 batches of 2 (5 each), not 7 of 3, which
    # leave one worker a whole batch longer (20 % on Fig. 17 at N = 20).
    size = max(1, count // (BATCHES_PER_WORKER * max(1, workers)))
    if largest_batch is not None:
        size = min(size, max(1, int(largest_batch)))
    return [range(i, min(i + size, count)) for i in range(0, count, size)]


def _limit_blas_threads() -> None:
    """One BLAS thread in this process from now on (the processes fill the cores)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)


class Executor:
    """Runs a function over items, in parallel where the engine offers it.

    Attributes
    ----------
    workers : int
        The parallelism it offers: local processes, or the threads of a Dask cluster.
    description : str
        Where the work runs, for messages (``"2 local processes"``).
    """

    workers: int = 1
    description: str = "this process"

    def map(self, function: Callable, items: Sequence, *, on_result=None,
            largest_batch: int | None = None) -> list:
        """``function(item)`` for every item; the results in item order.

        Parameters
        ----------
        function : callable
            Takes one item, returns a picklable result. For a Dask cluster it must pickle
            (cloudpickle: closures and lambdas do).
        items : sequence
            Picklable items.
        on_result : callable, optional
            ``on_result(index, result)``, called in this process as each item finishes
            (completion order; a batch's items together); default None.
        largest_batch : int, optional
            Most items per task; default None, at least :data:`BATCHES_PER_WORKER` batches per
            worker. 1 makes every item reach `on_result` as soon as it is done (an
            interruption then loses only the items under way).

        Returns
        -------
        list
            ``[function(item) for item in items]``.

        Notes
        -----
        On an exception in a task or in `on_result`, or on Ctrl-C, the remaining work is
        cancelled and the workers stopped before the exception goes on.
        """
        items = list(items)
        results: list = [None] * len(items)
        if not items:
            return results
        running = self._run(function, items, largest_batch)
        try:
            for index, result in running:
                results[index] = result
                if on_result is not None:
                    on_result(index, result)
        finally:
            running.close()  # an error in on_result stops the workers now, not at collection
        return results

    def _run(self, function, items: list, largest_batch) -> Iterator[tuple[int, object]]:
        """``(index, result)`` pairs in completion order (the engine's own part)."""
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1):  # as in a worker, so the numbers are the same
            for index, item in enumerate(items):
                yield index, function(item)

    def close(self) -> None:
        """Release what the engine holds (a Dask client, kept local workers); a later map
        connects or forks again."""

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# --------------------------------------------------------------------------------------------
# Local engine: forked processes
# --------------------------------------------------------------------------------------------

#: The function of the running local map, inherited by the forked workers.
_FUNCTION: Callable | None = None


def _run_local_batch(indexed_items):
    return [(index, _FUNCTION(item)) for index, item in indexed_items]


def _start_worker(parent_pid: int) -> None:
    """Initializer of a worker process: ignore Ctrl-C, die with the parent, one BLAS thread."""
    # A Ctrl-C at the terminal reaches the whole process group; the parent alone handles
    # it (stops the pool, says what was saved), so a worker prints no traceback.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent_pid)
    _limit_blas_threads()


def _die_with_parent(parent_pid: int) -> None:
    # Linux: a SIGKILL when the parent dies (killed with -9 it cannot stop its workers),
    # so no orphan keeps computing.
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        return
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


def _stop_processes(processes) -> None:
    """Terminate worker processes and wait for them (killed if they do not end)."""
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():  # pragma: no cover - a worker stuck in C code
            process.kill()
            process.join()


class _ForkPool:
    """Worker processes forked for one function, kept for its consecutive maps."""

    def __init__(self, function: Callable, workers: int, owner: "LocalExecutor") -> None:
        self.function, self.workers, self.owner = function, workers, owner
        self.before = set(multiprocessing.active_children())
        self.pool = ProcessPoolExecutor(max_workers=workers,
                                        mp_context=multiprocessing.get_context("fork"),
                                        initializer=_start_worker, initargs=(os.getpid(),))

    def serves(self, function: Callable, workers: int, owner: "LocalExecutor") -> bool:
        """Whether a map of `function` on `workers` by `owner` can run on these processes."""
        return self.function is function and self.workers >= workers and self.owner is owner

    def close(self) -> None:
        """Let the idle workers end (quick: no task is running), and wait for them."""
        self.pool.shutdown(wait=True)

    def stop(self) -> None:
        """End the workers now, tasks under way or not, and wait for them."""
        def started() -> list:
            return [p for p in multiprocessing.active_children() if p not in self.before]

        _stop_processes(started())  # not waiting for the tasks under way to end
        # The pool's manager thread may replace a stopped worker meanwhile: shut down and
        # waited for (quick, its workers are gone), it ends them all and starts no other.
        self.pool.shutdown(wait=True, cancel_futures=True)
        _stop_processes(started())


#: The fork pool kept after a map inside a :func:`use_executor` block (at most one in the
#: process: it is closed before any other pool is forked, so no fork happens while another
#: pool's threads run, and one idle study's memory at most stays in workers).
_KEPT: list[_ForkPool] = []


def _release_kept(owner: "LocalExecutor | None" = None) -> None:
    """Close the kept pool (only `owner`'s when given)."""
    if _KEPT and (owner is None or _KEPT[0].owner is owner):
        _KEPT.pop().close()


class LocalExecutor(Executor):
    """Forked worker processes on this machine; one worker runs in this process.

    Parameters
    ----------
    workers : int, optional
        Worker processes, 1 to :data:`regensus.limits.MAX_WORKERS`; default None,
        :func:`default_workers` (a study may use fewer when their memory would not fit).
        Where ``fork`` is not available (not Linux) the work runs in this process.

    Attributes
    ----------
    requested : int or None
        `workers` as given (None: the default).

    Notes
    -----
    The workers are forked with the map's function, which they inherit (nothing pickled but
    items and results). Outside a :func:`use_executor` block of this executor they are
    stopped when the map ends. Inside one, they are kept for the next map of the same
    function object (an optimizer's generations: forking a pool costs 0.1 to 0.2 s, more than
    a generation of quick designs), and closed when a map of another function starts, when
    the block ends, on :meth:`close`, and on any exception or Ctrl-C. The function must
    therefore not be changed between two maps of it: the kept workers hold it as it was at
    the first.
    """

    def __init__(self, workers: int | None = None) -> None:
        self.requested = (None if workers is None else
                          checks.integer("workers", workers, minimum=1, maximum=MAX_WORKERS))
        self.workers = default_workers() if workers is None else self.requested
        self.description = ("this process" if self.workers == 1 else
                            f"{self.workers} local processes")

    def _run(self, function, items: list, largest_batch):
        workers = min(self.workers, len(items))
        if workers <= 1 or "fork" not in multiprocessing.get_all_start_methods():
            yield from super()._run(function, items, largest_batch)
            return
        global _FUNCTION
        if _FUNCTION is not None:  # a map inside a map: the outer one owns the workers
            yield from super()._run(function, items, largest_batch)
            return
        _FUNCTION = function
        try:
            yield from self._forked(function, items, workers, largest_batch)
        finally:
            _FUNCTION = None

    def _forked(self, function, items: list, workers: int, largest_batch):
        batches = [[(i, items[i]) for i in b] for b in _batches(len(items), workers,
                                                                 largest_batch)]
        keep = any(executor is self for executor in _ACTIVE)
        if _KEPT and _KEPT[0].serves(function, workers, self):
            pool = _KEPT.pop()
        else:
            _release_kept()  # before forking: one pool at a time
            pool = _ForkPool(function, self.workers if keep else workers, self)
        try:
            futures = [pool.pool.submit(_run_local_batch, b) for b in batches]
            for future in as_completed(futures):
                yield from future.result()
        except BaseException:  # GeneratorExit too: the caller stopped (an error in on_result)
            pool.stop()
            raise
        if keep:
            _KEPT.append(pool)
        else:
            pool.close()

    def close(self) -> None:
        """Stop the workers kept for the next map, if any."""
        _release_kept(self)


# --------------------------------------------------------------------------------------------
# Dask engine
# --------------------------------------------------------------------------------------------

#: On a Dask worker, per thread: the token and the unpickled function of the map it runs.
_FUNCTIONS: dict[int, tuple[str, Callable]] = {}
_BLAS_LIMITED = {"done": False}


def _run_dask_batch(token: str, payload: bytes, items: list) -> list:
    """A batch on a Dask worker: the map's function unpickled once per thread, then run."""
    thread = threading.get_ident()
    if _FUNCTIONS.get(thread, ("",))[0] != token:
        _FUNCTIONS.pop(thread, None)  # one function per thread: the previous one dropped first
        _FUNCTIONS[thread] = (token, pickle.loads(payload))
    if not _BLAS_LIMITED["done"]:
        # For good (not a context per task): the worker's threads share the limit, and one
        # task restoring it would lift it under another (Dask's nannies set 1 thread too).
        _limit_blas_threads()
        _BLAS_LIMITED["done"] = True
    function = _FUNCTIONS[thread][1]
    return [function(item) for item in items]


def _forget(token: str) -> None:
    """Drop a finished map's functions on a worker (a study's set-up can be large)."""
    for thread, (held, _) in list(_FUNCTIONS.items()):
        if held == token:
            _FUNCTIONS.pop(thread, None)


def _worker_version() -> str:
    from regensus import __version__

    return __version__


class DaskExecutor(Executor):
    """The workers of a running Dask cluster (``dask.distributed``).

    Parameters
    ----------
    address : str
        The scheduler's address, e.g. ``tcp://10.0.0.5:8786``.
    option : str, optional
        The name the address came by, for messages; default ``"--scheduler"``.

    Notes
    -----
    It connects on first use (its :attr:`workers` or a map), not when made, so a command
    with no parallel work runs whatever the scheduler's state. Then it raises
    :class:`regensus.errors.InputError` when no scheduler answers at `address` within
    :data:`CONNECT_TIMEOUT_S`, it has no workers, or its workers cannot run this version of
    regensus.
    """

    def __init__(self, address: str, option: str = "--scheduler") -> None:
        self.address = str(address)
        self.option = option
        self.description = f"the Dask cluster at {self.address}"
        self._client = None
        self._workers = None

    @property
    def workers(self) -> int:
        """The threads of the cluster's workers (connecting first if it is not)."""
        self._connect()
        return self._workers

    def _connect(self):
        """The client, connected now if it is not (checking the cluster once)."""
        if self._client is not None:
            return self._client
        import logging

        from distributed import Client

        # Its retries, timeouts and cancellations log to stderr (for the rest of the process:
        # a cancelled run logs too); the one error line says it all.
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        self._probe()
        try:
            client = Client(self.address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise self._refused(f"no answer within {CONNECT_TIMEOUT_S:g} s") from exc
        try:
            self._workers = self._check_workers(client)
        except BaseException:
            client.close()
            raise
        self._client = client
        return client

    def _check_workers(self, client) -> int:
        from regensus import __version__

        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise self._refused(f"it has no workers (none joined within "
                                f"{CONNECT_TIMEOUT_S:g} s)") from exc
        try:
            versions = set(client.run(_worker_version).values())
        except Exception as exc:  # a worker without regensus cannot unpickle the task
            raise self._refused(f"its workers must run regensus {__version__} "
                                f"({type(exc).__name__}: {exc})") from exc
        if versions != {__version__}:
            raise self._refused(f"its workers must run regensus {__version__} (they run "
                                f"{', '.join(sorted(versions))})")
        return max(1, sum(client.nthreads().values()))

    def _probe(self) -> None:
        """Ask the address who it is before a Client is made: a server that answers, but not
        as a Dask scheduler (a frame length read from other bytes made a Client allocate
        exabytes, and its failed shutdown held the process 10 s with a traceback), is refused
        here with nothing left to close."""
        import asyncio

        from distributed.comm import connect

        async def identity():
            comm = await connect(self.address, timeout=CONNECT_TIMEOUT_S)
            try:
                await asyncio.wait_for(comm.write({"op": "identity", "reply": True}),
                                       CONNECT_TIMEOUT_S)
                return await asyncio.wait_for(comm.read(), CONNECT_TIMEOUT_S)
            finally:
                comm.abort()

        try:
            reply = asyncio.run(identity())
        except (OSError, TimeoutError, asyncio.TimeoutError) as exc:
            raise self._refused(f"no answer within {CONNECT_TIMEOUT_S:g} s") from exc
        except Exception as exc:  # bytes that are no scheduler's reply (MemoryError, ...)
            raise self._refused("it did not answer as one") from exc
        if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
            raise self._refused("it did not answer as one")

    def _refused(self, why: str) -> InputError:
        return checks.invalid(self.option, self.address,
                              f"must be the address of a running Dask scheduler ({why})")

    def _run(self, function, items: list, largest_batch):
        import cloudpickle
        from distributed import as_completed as completed

        client = self._connect()
        batches = _batches(len(items), self._workers, largest_batch)
        futures, batch_of, token = [], {}, uuid.uuid4().hex
        try:
            # The function once to every worker, then only the items per task.
            payload = client.scatter(cloudpickle.dumps(function), broadcast=True, hash=False)
            futures.append(payload)
            for batch in batches:
                future = client.submit(_run_dask_batch, token, payload,
                                       [items[i] for i in batch], pure=False)
                batch_of[future.key] = batch
                futures.append(future)
            for future, values in completed(futures[1:], loop=client.loop, with_results=True):
                yield from zip(batch_of[future.key], values)
        except BaseException:  # GeneratorExit too: the caller stopped (an error in on_result)
            self._abandon(futures, token)
            raise
        client.run(_forget, token)

    def _abandon(self, futures, token: str) -> None:
        """Cancel the tasks not yet done and close the client (Ctrl-C or an error)."""
        client, self._client = self._client, None
        with contextlib.suppress(Exception):
            client.cancel(futures)
        with contextlib.suppress(Exception):
            client.run(_forget, token)
        with contextlib.suppress(Exception):
            client.close(timeout=CONNECT_TIMEOUT_S)

    def close(self) -> None:
        """Close the client (a later map connects again)."""
        if self._client is not None:
            client, self._client = self._client, None
            with contextlib.suppress(Exception):
                client.close(timeout=CONNECT_TIMEOUT_S)


# --------------------------------------------------------------------------------------------
# The active executor
# --------------------------------------------------------------------------------------------

_ACTIVE: list[Executor] = []


def executor_for(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """The executor of a command's ``--workers`` and ``--scheduler``.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (``--workers``), 1 to :data:`regensus.limits.MAX_WORKERS`.
        Given, the work runs on this machine even when :data:`SCHEDULER_VARIABLE` is set.
    scheduler : str, optional
        A Dask scheduler's address (``--scheduler``). Default None: the address in the
        environment variable ``DASK_SCHEDULER_ADDRESS`` when it is set and `workers` is not
        given, else this machine.

    Returns
    -------
    Executor
        A :class:`DaskExecutor` (it connects on first use, refusing a scheduler that does
        not answer within :data:`CONNECT_TIMEOUT_S`) or a :class:`LocalExecutor`.

    Raises
    ------
    regensus.errors.InputError
        Both `workers` and `scheduler` given (the cluster's workers do the work), or an
        address that is not ``[PROTOCOL://]HOST:PORT``.
    """
    if scheduler is not None:
        if workers is not None:
            raise checks.invalid("--workers", workers, "must not be given with --scheduler "
                                 "(the cluster's workers do the work)")
        return _dask("--scheduler", scheduler)
    if workers is None and os.environ.get(SCHEDULER_VARIABLE, "").strip():
        return _dask(SCHEDULER_VARIABLE, os.environ[SCHEDULER_VARIABLE])
    if workers is not None:
        workers = checks.integer("--workers", workers, minimum=1, maximum=MAX_WORKERS)
    return LocalExecutor(workers)


#: ``[PROTOCOL://]HOST:PORT``, the host a name, an IPv4 or a bracketed IPv6 address.
_ADDRESS = re.compile(r"^([a-z][a-z0-9+.-]*://)?(\[[0-9a-fA-F:.]+\]|[^\s:/\[\]]+):\d{1,5}$")


def _dask(option: str, address: str) -> DaskExecutor:
    address = str(address).strip()
    if not _ADDRESS.match(address):
        # Checked here: distributed would spend its whole timeout on a malformed address.
        raise checks.invalid(option, address, "must be the address of a running Dask "
                             "scheduler, [PROTOCOL://]HOST:PORT such as tcp://10.0.0.5:8786")
    return DaskExecutor(address, option)


@contextlib.contextmanager
def use_executor(executor: Executor) -> Iterator[Executor]:
    """Make `executor` the one :func:`active_executor` returns inside the block.

    Parameters
    ----------
    executor : Executor
        The engine of the block. At the end a local executor's workers kept between maps
        are stopped; a Dask client is not closed (close it, or use the executor as a
        context manager).

    Yields
    ------
    Executor
        `executor`.
    """
    _ACTIVE.append(executor)
    try:
        yield executor
    finally:
        _ACTIVE.pop()
        if isinstance(executor, LocalExecutor) and not any(e is executor for e in _ACTIVE):
            executor.close()  # its workers kept between maps


def active_executor() -> Executor:
    """The executor of the enclosing :func:`use_executor` block, else local processes.

    Returns
    -------
    Executor
        The innermost active one, or ``LocalExecutor()`` (:func:`default_workers`).
    """
    return _ACTIVE[-1] if _ACTIVE else LocalExecutor()
