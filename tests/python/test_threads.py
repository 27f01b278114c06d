"""Concurrent calls from Python threads (the GIL is released during the
work) give the same results as serial calls."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import bumpkit


def job(seed):
    h = bumpkit.synth(pattern="noise", size=96, seed=seed)
    n = bumpkit.from_height(h, kernel="multiscale", strength=0.1, threads=2)
    s = bumpkit.shade(n, method="polar-lut", light=[(0.2, 0.3, 1), (-0.5, 0.1, 0.8)],
                      encoding="signed", threads=1)
    t = bumpkit.shade(n, geometry="sphere", size=48, method="tbn", encoding="signed")
    return n, s, t


def test_concurrent_from_height_and_shade_match_serial():
    seeds = list(range(1, 13))
    serial = [job(s) for s in seeds]
    with ThreadPoolExecutor(max_workers=6) as pool:
        concurrent = list(pool.map(job, seeds))
    for a, b in zip(serial, concurrent):
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
    # the inputs differ, so equal results are not trivially equal
    assert not np.array_equal(serial[0][0], serial[1][0])


def test_one_input_array_shared_by_threads_is_read_only():
    h = bumpkit.synth(pattern="steep", size=128)
    before = h.copy()
    want = bumpkit.from_height(h)
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda _: bumpkit.from_height(h, copy=False), range(8)))
    for r in results:
        np.testing.assert_array_equal(r, want)
    np.testing.assert_array_equal(h, before)


def test_threads_and_simd_keywords_change_nothing_but_speed():
    h = bumpkit.synth(pattern="noise", size=80, seed=9)
    want = bumpkit.from_height(h, kernel="sobel5")
    for threads, simd in ((1, "off"), (3, "auto"), (2, "off")):
        np.testing.assert_array_equal(bumpkit.from_height(h, kernel="sobel5", threads=threads,
                                                          simd=simd), want)
    s = bumpkit.shade(want, method="polar", encoding="signed")
    np.testing.assert_array_equal(
        bumpkit.shade(want, method="polar", encoding="signed", threads=1, simd="off"), s)
