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


def test_a_killed_worker_loses_no_case(client, tmp_path):
    # A study long enough (16000 cases) that a worker can be killed while it runs a shard.
    text = STUDY.read_text()
    assert "samples = 2000" in text
    study = tmp_path / "cog_mc_16000.toml"
    study.write_text(text.replace("samples = 2000", "samples = 16000"))
    single = overturn.study(study, base_dir=STUDY.parent, progress=False)
    pids = client.run(os.getpid)
    victim_address, victim = sorted(pids.items())[0]
    killed = []

    def kill_when_busy():
        deadline = time.time() + 60
        while time.time() < deadline:
            if client.processing().get(victim_address):
                time.sleep(0.2)
                os.kill(victim, signal.SIGKILL)
                killed.append(time.time())
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_when_busy)
    killer.start()
    r = overturn.dask.run_study(study, client, shards=16, base_dir=STUDY.parent)
    killer.join()
    assert killed, "the worker was not killed mid-study"
    assert r.complete, r.failed_shards
    assert r.cases["case"].tolist() == list(range(16000))  # every case exactly once
    assert r.summary == single.summary
    assert r.to_parquet_bytes() == single.to_parquet_bytes()
    client.wait_for_workers(2, timeout=60)
    assert victim not in client.run(os.getpid).values()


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
