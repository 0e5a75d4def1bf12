#!/usr/bin/env python3
"""A 10^6-waypoint toolpath into numpy (issue 18: <= 0.1 s), beside the bare
numpy references measured in the same run: np.load of the same path's
toolpath.npy bytes (from memory) and one copy of as many float64 values.

Run: PYTHONPATH=build/python /usr/bin/python3 bench/python_arrays.py
Prints medians of 7 runs, in seconds, and the core count.
"""

import io
import os
import statistics
import time

import numpy as np

import nde5d

N = 1_000_000
RUNS = 7


def median_seconds(fn):
    times = []
    for _ in range(RUNS):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(N, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    path = nde5d.Toolpath(rng.uniform(-1, 1, (N, 3)), q, normals=np.tile([0, 0, 1.0], (N, 1)),
                          kinds=np.zeros(N, np.int32), segments=rng.integers(0, 4, N),
                          rows=rng.integers(0, 1000, N))
    npy = path._c.encode("npy")

    def crossing():  # every array the issue names, made contiguous numpy arrays
        for a in (path.positions, path.quaternions, path.normals, path.kinds, path.rows,
                  path.segments):
            np.ascontiguousarray(a)

    def views_only():
        return (path.positions, path.normals, path.kinds, path.rows, path.segments)

    def np_load():
        r = np.load(io.BytesIO(npy))
        for f in (("x", "y", "z"), ("qw", "qx", "qy", "qz"), ("nx", "ny", "nz")):
            np.column_stack([r[k] for k in f])
        for f in ("kind", "row", "segment"):
            np.ascontiguousarray(r[f])

    values = np.zeros((N, 10))
    t_cross = median_seconds(crossing)
    t_views = median_seconds(views_only)
    t_quat = median_seconds(lambda: path.quaternions)
    t_load = median_seconds(np_load)
    t_copy = median_seconds(values.copy)
    print(f"== {os.cpu_count()} cores; {N:,} waypoints; median of {RUNS} runs")
    print(f"toolpath to numpy (positions, quaternions, normals, kinds, rows, segments): "
          f"{t_cross:.4f} s (target <= 0.1 s)")
    print(f"  views alone (no copy): {t_views * 1e6:.0f} us; quaternions (computed): "
          f"{t_quat:.4f} s")
    print(f"  reference: np.load of the same toolpath.npy from memory + the same arrays: "
          f"{t_load:.4f} s (ratio {t_cross / t_load:.2f})")
    print(f"  reference: one copy of N x 10 float64: {t_copy:.4f} s "
          f"(ratio {t_cross / t_copy:.2f})")


if __name__ == "__main__":
    main()
