"""Benchmark: bumpkit.from_height on a 4096^2 float32 array against the C++
library call it makes (build/python/bumpkit_py_baseline), same input and
options. PRINTS the medians, their ratio and the load; asserts nothing (a
timing is no unit test).

    PYTHONPATH=build/python python3 tests/python/bench_from_height.py \
        build/python/bumpkit_py_baseline [size=4096] [runs=9] [rounds=3] [threads=0]
"""

import os
import statistics
import subprocess
import sys
import time

import bumpkit


def python_ms(heights, runs, threads):
    times = []
    for i in range(runs + 1):  # the first run warms up
        t0 = time.perf_counter()
        out = bumpkit.from_height(heights, copy=False, threads=threads)
        t1 = time.perf_counter()
        del out
        if i:
            times.append((t1 - t0) * 1e3)
    return times


def cpp_ms(exe, size, runs, threads):
    line = subprocess.run([exe, str(size), str(runs), str(threads)], check=True, capture_output=True,
                          text=True).stdout.split()
    return float(line[1])


def main():
    exe = sys.argv[1]
    size = int(sys.argv[2]) if len(sys.argv) > 2 else 4096
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 9
    rounds = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    threads = int(sys.argv[5]) if len(sys.argv) > 5 else 0
    heights = bumpkit.synth(size=size)  # float32 (size, size, 1), read in place
    cpp, py = [], []
    print("load before:", os.getloadavg())
    for r in range(rounds):  # interleaved, so both see the same machine
        cpp.append(cpp_ms(exe, size, runs, threads))
        py.append(statistics.median(python_ms(heights, runs, threads)))
        print(f"round {r}: cpp median {cpp[-1]:.1f} ms, python median {py[-1]:.1f} ms")
    c, p = statistics.median(cpp), statistics.median(py)
    print(f"from_height {size}x{size} float32 -> float32 normals, threads={threads or 'all'} "
          f"({os.cpu_count()} cpus)")
    print(f"median C++ {c:.1f} ms, Python {p:.1f} ms, ratio python/cpp {p / c:.3f}")
    print("load after:", os.getloadavg())


if __name__ == "__main__":
    main()
