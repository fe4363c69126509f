#!/usr/bin/python3
"""The fk figure of issue 11: hexapose.fk on N rows (default 100,000) against the plain C++
loop over the same rows (hexapose._fk_loop_cpp_seconds: std::vector in and out, each row
seeded by the previous solution, timed around the loop alone), the two interleaved. The Python time is the whole
call: numpy in, the loop, the (N, 7) array and the status list out. Best of --repeats each.

    PYTHONPATH=build/release/python /usr/bin/python3 python/bench_fk.py [--rows N] [--repeats R] [--geometry G]

The rows are a smooth trajectory (a controller's stream: each row's seed is the previous
row's pose, 1 ms apart along a 60 mm / 3 deg Lissajous path)."""
import argparse
import sys
import time

import numpy as np

import hexapose


def trajectory(geometry, n):
    s = np.linspace(0.0, 2.0 * np.pi, n)
    p = geometry.home[:3] + np.stack([0.06 * np.sin(s), 0.04 * np.sin(2 * s), 0.02 * np.cos(3 * s)], axis=1)
    phi = np.stack([0.05 * np.sin(3 * s), 0.04 * np.cos(2 * s), 0.05 * np.sin(s)], axis=1)
    angle = np.linalg.norm(phi, axis=1, keepdims=True)
    q = np.hstack([np.cos(angle / 2), np.sin(angle / 2) * phi / np.maximum(angle, 1e-300)])
    return np.hstack([p, q])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--geometry", help="geometry YAML (default: the built-in machine-tool hexapod)")
    args = parser.parse_args()
    geometry = hexapose.Geometry.load(args.geometry) if args.geometry else hexapose.Geometry.default()
    lengths = hexapose.ik(geometry, trajectory(geometry, args.rows))

    # Interleaved, so a change of machine load hits both alike; best of each.
    python_best = cpp_best = float("inf")
    for _ in range(args.repeats):
        start = time.perf_counter()
        poses, statuses = hexapose.fk(geometry, lengths)
        python_best = min(python_best, time.perf_counter() - start)
        cpp_best = min(cpp_best, hexapose._fk_loop_cpp_seconds(geometry, lengths))
    converged = statuses.count("converged")
    ratio = python_best / cpp_best
    print(f"fk, {args.rows} rows, geometry {geometry.name}, best of {args.repeats}: "
          f"python {python_best * 1e3:.2f} ms ({python_best / args.rows * 1e9:.0f} ns/row), "
          f"C++ loop {cpp_best * 1e3:.2f} ms ({cpp_best / args.rows * 1e9:.0f} ns/row), ratio {ratio:.3f}; "
          f"{converged}/{args.rows} converged")
    if converged != args.rows or not np.all(np.isfinite(poses)):
        print("bench_fk: not every row converged", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
