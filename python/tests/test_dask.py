"""Studies on a Dask cluster: the result equals the single-process study bit
for bit; a worker killed mid-study still ends with every case exactly once; a
shard that fails twice is reported with its cases (docs/validation.md)."""

import os
import signal
import threading
import time

import pytest

distributed = pytest.importorskip("distributed")

import overturn
import overturn.dask
from conftest import EXAMPLES

STUDY = EXAMPLES / "studies" / "cog_height_uncertainty.toml"


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as cluster, Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def single():
    return overturn.study(STUDY, progress=False)


def test_the_cluster_gives_the_single_process_result(client, single):
    r = overturn.dask.run_study(STUDY, client, shards=5)
    assert r.complete and not r.failed_shards
    assert r.summary == single.summary
    assert r.to_parquet_bytes() == single.to_parquet_bytes()


def test_a_killed_worker_loses_no_case(client, single):
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]

    def kill_when_busy():
        # Kill one worker while it runs a shard (its task is then rerun elsewhere).
        deadline = time.time() + 60
        while time.time() < deadline:
            busy = client.processing()
            if any(busy.values()):
                time.sleep(0.3)
                os.kill(victim, signal.SIGKILL)
                return
            time.sleep(0.05)

    killer = threading.Thread(target=kill_when_busy)
    killer.start()
    r = overturn.dask.run_study(STUDY, client, shards=8, retries=2)
    killer.join()
    assert r.complete, r.failed_shards
    cases = r.cases["case"].tolist()
    assert cases == list(range(len(single.cases)))  # every case exactly once
    assert r.summary == single.summary
    assert r.to_parquet_bytes() == single.to_parquet_bytes()
    client.wait_for_workers(2, timeout=60)


def failing_task(bundle, index, count, threads):
    """Shard 1 always fails; the others run."""
    if index == 1:
        raise RuntimeError("shard 1 fails on purpose")
    return overturn.dask._run_shard(bundle, index, count, threads)


def test_a_shard_that_fails_twice_is_reported(client, single):
    import cloudpickle
    import sys

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    r = overturn.dask.run_study(STUDY, client, shards=4, _task=failing_task)
    assert not r.complete and r.summary is None
    assert [f["shard"] for f in r.failed_shards] == ["1/4"]
    lost = r.failed_shards[0]["cases"]
    assert lost == list(range(1, len(single.cases), 4)) and r.missing_cases == lost
    assert "fails on purpose" in r.failed_shards[0]["error"]
    kept = set(r.cases["case"])
    assert kept.isdisjoint(lost) and len(kept) + len(lost) == len(single.cases)
