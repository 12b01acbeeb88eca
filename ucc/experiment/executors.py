"""Where experiment tasks run.  Each executor yields the rows of tasks as they finish.

``local``  a ``concurrent.futures.ProcessPoolExecutor`` of ``workers`` processes (the
           default; ``workers=1`` runs in this process, which tests use)
``dask``   a ``distributed.Client`` on a running scheduler (``pip install 'ucc[dask]'``);
           tasks are submitted with ``pure=False`` and gathered as they complete
"""
from __future__ import annotations

from typing import Iterator

from .runner import ExperimentError, Task, run_task


def _worker_init() -> None:
    """Linux: a worker ends with its parent (a killed `ucc experiment` leaves no
    orphans computing rows nobody records)."""
    try:
        import ctypes
        import signal
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGTERM))          # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def local(tasks: list[Task], workers: int) -> Iterator[list[dict]]:
    if workers <= 1:
        for t in tasks:
            yield run_task(t)
        return
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    ctx = mp.get_context("spawn" if mp.get_start_method(allow_none=True) == "spawn"
                         else "fork")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                             initializer=_worker_init) as pool:
        pending = {pool.submit(run_task, t) for t in tasks}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    yield f.result()
        except BaseException:
            for f in pending:
                f.cancel()
            raise


CONNECT_TIMEOUT = 10     # seconds


def connect_dask(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise ExperimentError("--executor dask needs the 'distributed' package: "
                              "pip install 'ucc[dask]'") from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as e:
        raise ExperimentError(f"--scheduler {address}: cannot connect ({e})") from None


def dask(tasks: list[Task], client) -> Iterator[list[dict]]:
    from distributed import as_completed
    futures = [client.submit(run_task, t, pure=False) for t in tasks]
    try:
        for f in as_completed(futures):
            yield f.result()
    except BaseException:
        client.cancel(futures)
        raise
