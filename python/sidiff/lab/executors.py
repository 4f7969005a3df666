"""Executors for the lab's jobs and tunings: a local process pool (spawned
workers, one BLAS thread each) or a dask.distributed local cluster."""

from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import Executor, ProcessPoolExecutor
from typing import TYPE_CHECKING, Tuple

if TYPE_CHECKING:
    from distributed import Client  # Any here: distributed has no type information

__all__ = ["process_executor", "dask_executor"]


def process_executor(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes (fresh interpreters: no state inherited by fork).

    Parameters
    ----------
    workers : int
        Worker processes.

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
        The pool; shut it down when done (or use it as a context manager).
    """
    return ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"))


def dask_executor(n_workers: int = 2) -> Tuple[Client, Executor]:
    """A dask.distributed local cluster and its concurrent.futures executor.

    Parameters
    ----------
    n_workers : int, optional
        Worker processes, one thread each (default 2).

    Returns
    -------
    client : distributed.Client
        The client of the cluster; close it (and its cluster) when done.
    executor : concurrent.futures.Executor
        ``client.get_executor()``.
    """
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    return client, client.get_executor()
