"""Local worker processes that never outlive the command that started them.

:func:`worker_pool` is a :class:`~concurrent.futures.ProcessPoolExecutor` with two guarantees:

- each worker runs :func:`die_with_parent` first: on Linux the kernel sends it ``SIGKILL`` when
  its parent dies (``prctl(PR_SET_PDEATHSIG)``), however the parent ends (``kill -9`` included);
  elsewhere a watchdog thread ends it within a second of the parent's death. Workers ignore
  Ctrl-C, which a terminal sends to the whole process group: the parent alone decides;
- when the block ends by an exception (Ctrl-C, ``SIGTERM`` turned into an exception, a crash,
  a consumer that stops early), the pending tasks are cancelled and the workers killed at once
  instead of being waited for.

Workers only compute: they return rows to the parent, the only process that writes results.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager

__all__ = ["die_with_parent", "worker_pool"]

PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def die_with_parent(parent: int) -> None:
    """Worker initializer: end this process when ``parent`` dies; leave Ctrl-C to the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    else:  # pragma: no cover - no prctl: poll for the parent instead
        threading.Thread(target=_watch, args=(parent,), daemon=True).start()
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)


def _watch(parent: int) -> None:  # pragma: no cover - non-Linux only
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(1)


@contextmanager
def worker_pool(jobs: int) -> Iterator[ProcessPoolExecutor]:
    """``jobs`` worker processes; killed, not awaited, when the block raises.

    Examples
    --------
    >>> from mwnav.experiments.workers import worker_pool
    >>> with worker_pool(2) as pool:
    ...     sorted(pool.map(abs, [-2, 1, -3]))
    [1, 2, 3]
    """
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(
        max_workers=jobs, initializer=die_with_parent, initargs=(os.getpid(),)
    )
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for process in set(multiprocessing.active_children()) - before:
            process.kill()
        raise
    finally:
        pool.shutdown(wait=True)
