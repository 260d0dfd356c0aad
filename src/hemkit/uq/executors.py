"""Run independent simulations through an ``executor=`` argument.

``executor`` may be

* ``None`` (default): a local :class:`concurrent.futures.ThreadPoolExecutor` with one worker
  per core - hemkit's kernels release the GIL (``nogil=True``), so threads run in parallel;
* ``'serial'``: a plain loop in the calling thread;
* any :class:`concurrent.futures.Executor` (thread or process pool);
* a ``dask.distributed.Client`` (recognised by its ``gather`` method; dask is imported by
  the client's owner, never here).

Tasks are module-level functions of plain data (parameter dataclasses and arrays), so they
pickle for process pools and dask workers; no compiled object is shipped. Results come back
in the order of the arguments and each task is a deterministic computation, so every
executor returns bit-identical results.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ThreadPoolExecutor

from ..exceptions import ParameterError

__all__ = ["default_workers", "map_tasks"]


def default_workers() -> int:
    """Threads of the default pool: the cores this process may use.

    Examples
    --------
    >>> default_workers() >= 1
    True
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def map_tasks(func: Callable, args: Sequence[tuple], executor=None) -> list:
    """``[func(*a) for a in args]``, evaluated through ``executor`` (see the module doc).

    Raises
    ------
    ParameterError
        If ``executor`` is none of the accepted kinds.

    Examples
    --------
    >>> map_tasks(pow, [(2, 3), (3, 2)])               # the default thread pool, order kept
    [8, 9]
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(2) as pool:
    ...     map_tasks(pow, [(2, 3), (3, 2)], executor=pool)
    [8, 9]
    """
    args = list(args)
    if executor == "serial" or len(args) <= 1 and executor is None:
        return [func(*a) for a in args]
    if executor is None:
        with ThreadPoolExecutor(max_workers=min(default_workers(), len(args))) as pool:
            return list(pool.map(func, *zip(*args, strict=True)))
    if hasattr(executor, "gather") and hasattr(executor, "submit"):  # dask.distributed.Client
        futures = [executor.submit(func, *a, pure=False) for a in args]
        return list(executor.gather(futures))
    if isinstance(executor, Executor):
        futures = [executor.submit(func, *a) for a in args]
        return [f.result() for f in futures]
    raise ParameterError(
        "executor must be None (local thread pool), 'serial', a concurrent.futures.Executor or a "
        f"dask.distributed.Client, got {type(executor).__name__}"
    )
