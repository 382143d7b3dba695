"""Studies on a Dask cluster (``dask.distributed``).

The study is cut into shards, the same deterministic case streams as
``overturn study --shard I/N`` (case ``i`` belongs to shard ``i mod N``); each
shard is one task that carries the study and the texts of the files it names,
so a worker needs only this package installed. The shards' chunks are merged
on the client into the same :class:`overturn.StudyResult` as a single-process
run, bit for bit.

A task that fails (an exception, a worker that dies) is retried by Dask; a
shard that fails again is reported in ``result.failed_shards`` with its case
indices, and the cases of the other shards are kept (``result.summary`` is
then ``None``: a summary is only made over a whole study).

Example, on a Slurm cluster through dask-jobqueue::

    from dask_jobqueue import SLURMCluster
    from distributed import Client
    import overturn.dask

    cluster = SLURMCluster(cores=16, processes=1, memory="16GB", walltime="01:00:00")
    cluster.scale(jobs=8)
    with Client(cluster) as client:
        result = overturn.dask.run_study("examples/studies/ballast_sweep.toml", client)
"""

from __future__ import annotations

import operator
import os
from typing import Any, Dict, List, Optional, Union

from . import InputError, StudyResult, _native


def _run_shard(bundle: str, index: int, count: int, threads: Optional[int]) -> bytes:
    """One shard on a worker: its chunks, as bytes for the merge."""
    if threads is None:
        threads = _worker_threads()
    return _native.run_shard(bundle, index, count, threads)


def _worker_threads() -> int:
    """Cores per task slot of this worker: the machine's cores shared among
    the worker's task threads (at least 1)."""
    cores = os.cpu_count() or 1
    try:
        from distributed import get_worker

        slots = max(1, int(get_worker().state.nthreads))
    except Exception:  # not on a worker (a test calling the task directly)
        slots = 1
    return max(1, cores // slots)


def run_study(
    study: Union[str, "os.PathLike[str]", Dict[str, Any]],
    client,
    shards: Optional[int] = None,
    *,
    retries: int = 1,
    threads_per_task: Optional[int] = None,
    base_dir: Union[str, "os.PathLike[str]", None] = None,
    _task=None,
) -> StudyResult:
    """Run a study on a ``distributed.Client``'s cluster.

    Args:
        study: a study file or a dict of its keys (as :func:`overturn.study`).
        client: a ``distributed.Client``.
        shards: number of tasks (default: four per worker thread of the
            cluster, at most one per case). The result does not depend on it.
        retries: how often Dask reruns a failed task (default 1: a shard that
            fails twice is reported).
        threads_per_task: worker threads of each task's analyses (default:
            the worker machine's cores divided among its task slots).

    Returns:
        the :class:`overturn.StudyResult` of a single-process run of the same
        study (``failed_shards`` and ``missing_cases`` say what a failure left out).
    """
    from distributed import as_completed

    bundle = _native.study_bundle(study, base_dir)
    count, digest, name = _native.study_info(bundle)
    if shards is None:
        slots = sum(client.nthreads().values()) or 1
        shards = max(1, min(4 * slots, count))
    try:
        count_ok = not isinstance(shards, bool) and operator.index(shards) >= 1
    except TypeError:
        count_ok = False
    if not count_ok:
        constraint = "must be a whole number of at least 1"
        raise InputError(f"`shards` = {shards!r}: {constraint}", "shards", repr(shards), constraint)
    shards = operator.index(shards)
    task = _task or _run_shard
    futures = {
        client.submit(
            task,
            bundle,
            i,
            shards,
            threads_per_task,
            key=f"overturn-shard-{digest[:16]}-{i}-of-{shards}",
            retries=retries,
            pure=False,
        ): i
        for i in range(shards)
    }
    done: Dict[int, bytes] = {}
    failed: List[Dict[str, Any]] = []
    for future in as_completed(list(futures)):
        i = futures[future]
        try:
            done[i] = future.result()
        except Exception as e:  # the shard failed for good: report it, keep the rest
            failed.append(
                {
                    "shard": f"{i}/{shards}",
                    "cases": _native.shard_cases(bundle, i, shards),
                    "error": f"{type(e).__name__}: {e}",
                }
            )
    failed.sort(key=lambda f: int(f["shard"].split("/")[0]))
    parquet, summary, missing = _native.merge_shards(bundle, [done[i] for i in sorted(done)])
    report = {"cases": count, "shards": shards, "shards_failed": len(failed)}
    return StudyResult(
        parquet,
        summary,
        name=name,
        hash=digest,
        report=report,
        missing_cases=missing,
        failed_shards=failed,
    )
