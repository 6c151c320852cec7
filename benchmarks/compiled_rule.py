"""One DBO rule as numpy calls against the same rule compiled, side by side in one process.

    .venv/bin/python benchmarks/compiled_rule.py [--calls 20000] [--rollers 6] [--dim 30]

Eq. 4 (ball rolling) plus the box clip, as the single run computes it (``dbo_rules.roll_into``,
then ``fmax`` / ``fmin``: eight numpy calls), against one numba ``njit`` loop and one numba
``vectorize`` ufunc over the same operations in the same order. Prints microseconds per call
and whether the three give the same bits. A measurement for the design of a compiled DBO
(``docs/notes/optim.md``); the project's DBO does not use these loops.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from vastpath.optim.optimisers.dbo_rules import roll_into


@numba.njit(cache=True)
def roll_clip_loop(x, prev, worst, b, signed_k, lo, hi, out):
    for i in range(x.shape[0]):
        for j in range(x.shape[1]):
            v = x[i, j] + abs(x[i, j] - worst[j]) * b + signed_k[i] * prev[i, j]
            out[i, j] = min(max(v, lo[i, j]), hi[i, j])
    return out


@numba.vectorize(["f8(f8, f8, f8, f8, f8, f8, f8)"], cache=True)
def roll_clip_ufunc(x, prev, worst, b, signed_k, lo, hi):
    v = x + abs(x - worst) * b + signed_k * prev
    return min(max(v, lo), hi)


def per_call_us(fn, calls: int) -> float:
    fn()
    t = time.perf_counter()
    for _ in range(calls):
        fn()
    return 1e6 * (time.perf_counter() - t) / calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--rollers", type=int, default=6)
    parser.add_argument("--dim", type=int, default=30)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    n, d = args.rollers, args.dim
    x, prev, worst = rng.random((n, d)), rng.random((n, d)), rng.random(d)
    signed_k = np.where(rng.random(n) > 0.1, 0.1, -0.1)
    lo, hi = np.full((n, d), 0.1), np.full((n, d), 0.9)
    outs = [np.empty((n, d)) for _ in range(4)]

    def numpy_calls():
        moved = roll_into(x, prev, worst, 0.3, signed_k, outs[0], outs[3])
        np.fmax(moved, lo, moved)
        return np.fmin(moved, hi, moved)

    variants = {
        "numpy (roll_into + clip)": numpy_calls,
        "numba njit loop": lambda: roll_clip_loop(x, prev, worst, 0.3, signed_k, lo, hi, outs[1]),
        "numba vectorize ufunc": lambda: roll_clip_ufunc(
            x, prev, worst, 0.3, signed_k[:, None], lo, hi, out=outs[2]
        ),
    }
    results = {name: fn().copy() for name, fn in variants.items()}
    base = per_call_us(numpy_calls, args.calls)
    print(f"Eq. 4 + clip, {n} rollers x {d} dimensions, {args.calls} calls each:")
    for name, fn in variants.items():
        us = base if fn is numpy_calls else per_call_us(fn, args.calls)
        same = np.array_equal(results[name], results["numpy (roll_into + clip)"])
        print(f"  {name:26s} {us:6.2f} us a call  ({base / us:4.2f}x)  bit-identical: {same}")


if __name__ == "__main__":
    main()
