"""Run independent, deterministic tasks in order: in-process, in a local process pool, or on a Dask cluster.

One function, :func:`run_tasks`, used by ``firetwin coverage`` (the twin for many probes) and ``firetwin sweep``.
The caller gives a module-level (picklable) function and the task values; the results come back in task order,
whichever executor ran them, so a run on a cluster gives exactly the result of a run on one core (each task builds
everything it needs, e.g. its own PyBullet scene, and depends on nothing but its argument).

* ``jobs=1``: a plain loop in this process (no pool, no pickling; errors keep their traceback).
* ``jobs=N`` or ``None`` (all cores): a :class:`concurrent.futures.ProcessPoolExecutor` with the ``spawn`` start
  method (no fork of a process that holds PyBullet clients or numba/OpenMP threads; each worker imports the
  packages afresh and loads the compiled planner kernels from numba's on-disk cache).
* ``scheduler="tcp://host:port"``: the same tasks sent to a Dask ``distributed`` scheduler (the optional
  ``firetwin[cluster]`` extra); the workers need the same Firetwin installed.

A failing task re-raises its own exception in the caller (the remaining tasks are cancelled); Ctrl-C cancels the
pending tasks and stops the pool's workers before ``KeyboardInterrupt`` propagates.
"""
from __future__ import annotations

import concurrent.futures as cf
import contextlib
import ctypes
import importlib
import multiprocessing
import os
import re
import signal
import socket
import sys
import threading
from collections.abc import Iterator
from typing import Any, Callable, Sequence, TypeVar

from basis.checks import check_int
from basis.errors import ConfigError
from basis.text import one_line

T = TypeVar("T")
R = TypeVar("R")

#: callback ``progress(done, total)``: tasks finished so far and the number of tasks
ProgressCallback = Callable[[int, int], None]

#: how long to wait for a Dask scheduler to answer, seconds
SCHEDULER_TIMEOUT_S = 5.0

#: prctl option: the signal a process gets when its parent dies (linux/prctl.h)
PR_SET_PDEATHSIG = 1


def default_jobs() -> int:
    """The number of local worker processes used when ``jobs`` is not given: every core (at least 1)."""
    return max(1, os.cpu_count() or 1)


def resolve_jobs(jobs: int | None) -> int:
    """``jobs`` validated (a whole number >= 1), or :func:`default_jobs` for ``None``.

    Raises
    ------
    ConfigError
        For a bool, a non-integer or a value below 1 (names ``jobs``).
    """
    if jobs is None:
        return default_jobs()
    return check_int(jobs, "jobs", minimum=1)


def run_tasks(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    *,
    jobs: int | None = None,
    scheduler: str | None = None,
    progress: ProgressCallback | None = None,
) -> list[R]:
    """Apply ``fn`` to every task and return the results in task order.

    Parameters
    ----------
    fn : callable
        A module-level function of one argument (picklable by reference; a lambda or a nested function only works
        with ``jobs=1``). It must not depend on state of the calling process.
    tasks : sequence
        The arguments, each picklable.
    jobs : int, optional
        Local worker processes: 1 runs in this process, ``None`` uses every core. Ignored with ``scheduler``. A pool
        never starts more workers than there are tasks.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``"tcp://host:8786"``): the tasks run on its workers.
    progress : callable, optional
        ``progress(done, total)``, called once with ``done = 0`` and then each time a result arrives (in this
        process, in completion order).

    Returns
    -------
    list
        ``[fn(task) for task in tasks]``.

    Raises
    ------
    ConfigError
        For a bad ``jobs``, a ``scheduler`` without the ``distributed`` package (``pip install "firetwin[cluster]"``)
        or a scheduler that cannot be reached.
    Exception
        The first exception a task raised (in completion order), re-raised here.

    Examples
    --------
    >>> import math
    >>> run_tasks(math.isqrt, [16, 81, 100], jobs=1)
    [4, 9, 10]
    """
    items = list(tasks)
    total = len(items)
    if scheduler is not None:
        if not isinstance(scheduler, str) or not scheduler.strip():
            raise ConfigError(f"scheduler: {scheduler!r} is not a scheduler address (use e.g. tcp://10.0.0.5:8786)")
        return _run_dask(fn, items, scheduler.strip(), progress)
    workers = resolve_jobs(jobs)
    if progress is not None:
        progress(0, total)
    if workers == 1 or total <= 1:
        return _run_inline(fn, items, progress)
    return _run_pool(fn, items, min(workers, total), progress)


def _run_inline(fn: Callable[[T], R], items: list[T], progress: ProgressCallback | None) -> list[R]:
    results: list[R] = []
    for item in items:
        results.append(fn(item))
        if progress is not None:
            progress(len(results), len(items))
    return results


def _worker_init() -> None:
    """In each pool worker: leave SIGINT/SIGTERM to the parent (Ctrl-C reaches the whole process group; the parent
    stops the workers itself, so a task never ends in BrokenProcessPool), and die with the parent (Linux)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):  # no prctl: the workers still end when the parent closes their pipes
            pass
        if os.getppid() == 1:  # the parent died before prctl took effect
            os._exit(1)


def _stop_workers(pool: cf.ProcessPoolExecutor) -> None:
    """Kill the pool's worker processes (after Ctrl-C the running tasks must not go on; they ignore SIGTERM)."""
    processes: dict[int, Any] = getattr(pool, "_processes", None) or {}  # CPython's pool keeps them here
    for process in list(processes.values()):
        if process.is_alive():
            process.kill()


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """SIGINT/SIGTERM blocked while the pool starts its processes: a child inherits the mask, so a Ctrl-C to the
    process group cannot hit a worker (or the resource tracker) half-started, and the parent gets it right after."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _run_pool(fn: Callable[[T], R], items: list[T], workers: int, progress: ProgressCallback | None) -> list[R]:
    context = multiprocessing.get_context("spawn")
    with _signals_held():
        pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_init)
    results: list[Any] = [None] * len(items)
    try:
        with _signals_held():
            futures = {pool.submit(fn, item): index for index, item in enumerate(items)}
        done = 0
        for future in cf.as_completed(futures):
            results[futures[future]] = future.result()  # a task's exception is re-raised here
            done += 1
            if progress is not None:
                progress(done, len(items))
    except KeyboardInterrupt:
        _stop_workers(pool)  # first: the pool's manager thread then sees the workers gone and ends at once
        pool.shutdown(wait=True, cancel_futures=True)  # its queues closed: no leaked semaphores at exit
        raise
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return results


_ADDRESS = re.compile(r"^(?:(?P<scheme>[a-z]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+)(?::(?P<port>\d{1,5}))?$")


def check_scheduler(address: str, *, name: str = "scheduler", timeout_s: float = 3.0) -> str:
    """``address`` as a Dask scheduler address whose port answers (a TCP connect, at most ``timeout_s``).

    Raises
    ------
    ConfigError
        Naming ``name``: not an address (``tcp://host:port``), or nothing answers there.
    """
    text = str(address).strip()
    if re.match(r"^(inproc|ucx|ws|wss)://\S+$", text):  # not a plain TCP endpoint: Dask checks it on connect
        return text
    match = _ADDRESS.match(text)
    if not match or (match.group("scheme") or "tcp") not in ("tcp", "tls"):
        raise ConfigError(f"{name}: {address!r} is not a scheduler address (use e.g. tcp://10.0.0.5:8786)")
    scheme = match.group("scheme") or "tcp"
    if match.group("port") is None or not 0 < int(match.group("port")) < 65536:
        raise ConfigError(f"{name}: {address!r} is not a scheduler address: use tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786")
    host = match.group("host").strip("[]")
    try:
        with socket.create_connection((host, int(match.group("port"))), timeout=timeout_s) as probe:
            header = _first_bytes(probe, 8) if scheme == "tcp" else b""
    except OSError as error:
        reason = "timed out" if isinstance(error, TimeoutError) else (error.strerror or str(error))
        raise ConfigError(f"{name}: cannot reach the scheduler at {text} ({reason}; is it running?)") from None
    if scheme == "tcp" and (len(header) < 8 or int.from_bytes(header, "little") > MAX_HANDSHAKE_BYTES):
        raise ConfigError(f"{name}: {text} answers, but not as a Dask scheduler (check the address and port)")
    return text if match.group("scheme") else f"tcp://{text}"


#: a Dask scheduler greets a new connection with a handshake message; its 8-byte length prefix is far below this
MAX_HANDSHAKE_BYTES = 1 << 26


def _first_bytes(sock: socket.socket, count: int) -> bytes:
    data = b""
    while len(data) < count:
        chunk = sock.recv(count - len(data))
        if not chunk:
            break
        data += chunk
    return data


def _connect(distributed: Any, address: str) -> Any:
    """A Dask client, or ConfigError at once: a client that failed to connect is closed here, quietly (left to
    ``Client.__del__`` it would wait 2 x the timeout and print a traceback)."""
    client = distributed.Client.__new__(distributed.Client)
    try:
        client.__init__(address, timeout=SCHEDULER_TIMEOUT_S, set_as_default=False)
    except BaseException as error:
        _abandon(client)
        if isinstance(error, MemoryError):  # a length prefix read from something that is not a scheduler
            raise ConfigError(f"scheduler: {address} answers, but not as a Dask scheduler") from None
        if isinstance(error, Exception):
            raise ConfigError(f"scheduler: cannot connect to {address}: {one_line(error)}") from None
        raise
    return client


def _abandon(client: Any) -> None:
    with contextlib.suppress(Exception):
        client.status = "closed"  # Client.__del__ then has nothing to close
    with contextlib.suppress(Exception):
        client._loop_runner.stop(timeout=1.0)


def _run_dask(fn: Callable[[T], R], items: list[T], address: str, progress: ProgressCallback | None) -> list[R]:
    try:
        distributed: Any = importlib.import_module("distributed")  # untyped package: used through Any
    except ImportError:
        raise ConfigError(
            f"scheduler: running on {address} needs the 'distributed' package: pip install \"firetwin[cluster]\""
        ) from None
    client = _connect(distributed, address)
    total = len(items)
    try:
        if progress is not None:
            progress(0, total)
        futures = client.map(fn, items, pure=False)
        index = {future.key: i for i, future in enumerate(futures)}
        results: list[Any] = [None] * total
        done = 0
        try:
            for future in distributed.as_completed(futures, loop=client.loop):
                results[index[future.key]] = future.result()  # a task's exception is re-raised here
                done += 1
                if progress is not None:
                    progress(done, total)
        except BaseException:
            client.cancel(futures)
            raise
        return results
    finally:
        client.close()
