"""Where the harness's tasks run: in this process, in local worker processes, or on a Dask cluster.

Each is a ``concurrent.futures.Executor`` (``submit`` returns a ``concurrent.futures.Future``), so
the harness has one code path and only the executor differs:

- ``workers=1``: ``SerialExecutor``, every task runs in this process when submitted;
- ``workers=N`` (default: the CPU count): ``concurrent.futures.ProcessPoolExecutor``;
- ``scheduler="tcp://host:port"`` (or any address ``distributed.Client`` accepts): the
  ``concurrent.futures`` executor of a ``distributed.Client`` connected to that scheduler
  (the optional extra ``limbtrack[dask]``).

Stopping early: when the block using the executor ends with an exception (a ``KeyboardInterrupt``
from Ctrl-C, or SIGTERM turned into one by the command line), queued tasks are cancelled and the
local workers are killed at once instead of being waited for, so no worker outlives the run.
Local workers ignore SIGINT: a Ctrl-C in a terminal reaches the whole process group, and only
the main process decides what to keep.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any, Callable, Iterator


class SerialExecutor(Executor):
    """Runs each submitted call at once, in this process; returns a finished ``Future``."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as err:  # delivered through the future, as a pool would; an interrupt stops the caller
            future.set_exception(err)
        return future


def check_workers(workers: int | None) -> int:
    """Number of worker processes (None: the CPU count); raises ``ValueError`` below 1."""
    if workers is None:
        return max(1, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers: expected a whole number >= 1, got {workers!r}")
    return workers


WORKER_JOIN_TIMEOUT = 1.0
"""s, how long a killed local worker is waited for before the run goes on without it."""


def ignore_interrupts() -> None:
    """Worker initializer: SIGINT ignored (the main process handles Ctrl-C), SIGTERM back to default."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


class RecordingContext:
    """A multiprocessing context that remembers every ``Process`` it makes, so the pool's workers
    can be killed by the pool's owner (``ProcessPoolExecutor`` has no public way to do it before
    Python 3.14). Everything else is the wrapped context's."""

    def __init__(self, base: multiprocessing.context.BaseContext | None = None) -> None:
        self.base = base or multiprocessing.get_context()
        self.processes: list[multiprocessing.process.BaseProcess] = []

    def Process(self, *args: Any, **kwargs: Any) -> multiprocessing.process.BaseProcess:  # noqa: N802 (the context's name)
        process = self.base.Process(*args, **kwargs)
        self.processes.append(process)
        return process

    def __getattr__(self, name: str) -> Any:
        return getattr(self.base, name)

    def kill_all(self, timeout: float = WORKER_JOIN_TIMEOUT) -> None:
        """Kill every live process made here and wait up to ``timeout`` s for each to end."""
        for process in self.processes:
            if process.is_alive():
                process.kill()
        for process in self.processes:
            process.join(timeout)


@contextmanager
def local_pool(n: int) -> Iterator[ProcessPoolExecutor]:
    """``n`` local worker processes; on an exception in the block, cancel and kill instead of waiting."""
    context = RecordingContext()
    pool = ProcessPoolExecutor(max_workers=n, mp_context=context, initializer=ignore_interrupts)
    try:
        yield pool
    except BaseException:
        # the pool's manager thread (no public handle before Python 3.14) is joined once the workers
        # are dead: it closes the pool's wake-up pipe as it ends, and CPython's exit hook
        # (concurrent.futures.process._python_exit) writes to that pipe without the pool's lock,
        # which under load raced the close ("OSError: Bad file descriptor" printed at exit)
        manager = getattr(pool, "_executor_manager_thread", None)
        pool.shutdown(wait=False, cancel_futures=True)
        context.kill_all()
        if manager is not None:
            manager.join(WORKER_JOIN_TIMEOUT)
        raise
    pool.shutdown(wait=True)


@contextmanager
def make_executor(workers: int | None = None, scheduler: str | None = None,
                  connect_timeout: float = 10.0) -> Iterator[Executor]:
    """The executor for ``workers`` local processes, or for the Dask ``scheduler`` address
    (given up after ``connect_timeout`` s)."""
    if scheduler is not None:
        try:
            from distributed import Client
        except ImportError:
            raise ValueError(
                "scheduler: running on a Dask cluster needs the optional extra; install it with "
                "pip install 'limbtrack[dask]' (or drop --scheduler to use local processes)"
            ) from None
        try:
            client = Client(scheduler, timeout=f"{connect_timeout}s")
        except (OSError, TimeoutError) as err:
            raise ValueError(f"scheduler: cannot connect to the Dask scheduler at {scheduler!r} ({err}); "
                             "check the address (e.g. tcp://127.0.0.1:8786) and that the scheduler runs") from None
        try:
            executor = client.get_executor()
            try:
                yield executor
            except BaseException:
                executor.shutdown(wait=False)  # cancels the tasks not yet finished
                raise
            executor.shutdown(wait=True)
        finally:
            client.close()
        return
    n = check_workers(workers)
    if n == 1:
        yield SerialExecutor()
        return
    with local_pool(n) as pool:
        yield pool


__all__ = ["SerialExecutor", "RecordingContext", "check_workers", "ignore_interrupts", "local_pool", "make_executor"]
