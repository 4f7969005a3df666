# SPDX-License-Identifier: MIT
"""Executors for the lab's jobs and tunings: a local process pool (spawned
workers, one BLAS thread each) or a dask.distributed local cluster."""

from __future__ import annotations

import csv
import multiprocessing as mp
from concurrent.futures import Executor, ProcessPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Sequence, Tuple, TypeVar

from .rows import CsvRecord

if TYPE_CHECKING:
    from distributed import Client  # Any here: distributed has no type information

__all__ = ["process_executor", "dask_executor", "map_rows", "pool_map"]

_R = TypeVar("_R")

_J = TypeVar("_J")
_C = TypeVar("_C", bound=CsvRecord)


def process_executor(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes: fresh interpreters, which inherit no state by fork (no
    thread pool of the parent, no half-initialised module).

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


def pool_map(fn: Callable[[_J], _R], work: Sequence[_J], jobs: int) -> List[_R]:
    """``fn`` of every job, in the jobs' order: in a pool of ``jobs`` spawned processes when there are several.

    Parameters
    ----------
    fn : callable
        A picklable function of one job.
    work : sequence
        The jobs.
    jobs : int
        Worker processes (1: in this process).

    Returns
    -------
    list
        The results.
    """
    if jobs > 1 and len(work) > 1:
        with mp.get_context("spawn").Pool(jobs) as pool:
            return pool.map(fn, work, chunksize=1)
    return [fn(w) for w in work]


def map_rows(fn: Callable[[_J], _C], work: Sequence[_J], jobs: int, csv_path: Path) -> List[_C]:
    """Run ``fn`` on every job, in a pool of ``jobs`` spawned processes when there are several, and write
    the rows (one record per job, in the jobs' order) to ``csv_path``.

    Parameters
    ----------
    fn : callable
        A picklable function of one job returning one row (:class:`~sidiff_lab.rows.CsvRecord`).
    work : sequence
        The jobs (at least one).
    jobs : int
        Worker processes (1: in this process).
    csv_path : Path
        The CSV written (its folder is made), columns those of the first row.

    Returns
    -------
    list of CsvRecord
        The rows.
    """
    rows = pool_map(fn, work, jobs)
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        cells = [r.to_csv() for r in rows]
        writer = csv.DictWriter(fh, fieldnames=list(cells[0]))
        writer.writeheader()
        writer.writerows(cells)
    return rows
