"""The GIL is released while an analysis runs: Python threads run analyses in
parallel. A benchmark printout, not a timed assertion (docs/validation.md)."""

import os
import threading
import time

import overturn
from conftest import EXAMPLES, plain


def test_two_threads_run_two_tilt_tests_in_parallel(capsys):
    t = overturn.Tractor.from_file(EXAMPLES / "reference_4wd.toml")
    options = dict(increment_deg=0.1, side="right")
    start = time.perf_counter()
    one = t.tilt(**options)
    single = time.perf_counter() - start

    results = [None, None]

    def work(i):
        results[i] = t.tilt(**options)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    start = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    both = time.perf_counter() - start
    assert all(r is not None and plain(r) == plain(one) for r in results)
    with capsys.disabled():
        print(
            f"\n[bench] tilt (reference 4WD, 0.1°, right): one {single:.3f} s; two in two threads {both:.3f} s "
            f"= {both / single:.2f} × one ({os.cpu_count()} cores; 2.0 would be serial)"
        )
