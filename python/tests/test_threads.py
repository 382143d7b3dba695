"""The GIL is released while an analysis runs: Python threads run analyses in
parallel. A benchmark printout, not a timed assertion (docs/validation.md)."""

import os
import threading
import time

import overturn
from conftest import EXAMPLES, plain


def best_of(rounds, f):
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def test_two_threads_run_two_tilt_tests_in_parallel(capsys):
    t = overturn.Tractor.from_file(EXAMPLES / "reference_4wd.toml")
    one = plain(t.tilt())  # the command's defaults: both sides at 0.01°
    results = []

    def work():
        results.append(plain(t.tilt()))

    def two_threads():
        threads = [threading.Thread(target=work) for _ in range(2)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()

    single = best_of(3, work)
    cpu, wall = time.process_time(), time.perf_counter()
    both = best_of(3, two_threads)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    assert len(results) == 3 + 2 * 3 and all(r == one for r in results)
    with capsys.disabled():
        print(
            f"\n[bench] tilt (reference 4WD, defaults): one {single:.3f} s; two in two threads {both:.3f} s "
            f"= {both / single:.2f} × one (best of 3; 2.00 would be serial); the two threads kept "
            f"{cpu / wall:.2f} cores busy ({os.cpu_count()} cores; load average {os.getloadavg()[0]:.1f})"
        )
