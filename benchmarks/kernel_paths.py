"""The default plan through the kernels' extension against numba's dispatchers, side by side.

    .venv/bin/python benchmarks/kernel_paths.py [--rounds 5]

In one process (the extension built: ``python -m vastpath.precompile``), plans ``paper`` once
per path to load both, then ``--rounds`` times each, alternating: every kernel from the
extension, then every kernel from numba's dispatcher (the same functions, cached; the
wrapper's ``_native`` set aside). Prints the medians of the plan's CPU seconds and of layer 2's
wall seconds (``timings_s``), whether the routes are equal, and the argument check's cost per
call (``Kernel.accepts`` on a band kernel call of 17 arguments).
"""

from __future__ import annotations

import argparse
import time
import timeit
from statistics import median

import numpy as np

from vastpath import compiled, scenario
from vastpath.layer2.kernels import _band_sums
from vastpath.pipeline import plan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    if compiled.extension() is None:
        raise SystemExit("no extension for these sources: run python -m vastpath.precompile")
    kernels = compiled.kernels()
    native = {k: k.native for k in kernels}
    s = scenario.builtin("paper")

    def run(ahead: bool) -> tuple[float, float, np.ndarray]:
        for k in kernels:
            k._native = native[k] if ahead else None
        t = time.process_time()
        result = plan(s)
        return time.process_time() - t, result.timings_s["layer2"], result.route

    run(True), run(False)
    rows = {True: [], False: []}
    for _ in range(args.rounds):
        for ahead in (True, False):
            rows[ahead].append(run(ahead))
    for k in kernels:
        k._native = native[k]
    print(f"median of {args.rounds}        plan CPU s  layer 2 s")
    for ahead, name in ((True, "extension"), (False, "numba")):
        cpu, layer2 = (median(r[i] for r in rows[ahead]) for i in (0, 1))
        print(f"{name:20s} {cpu:10.3f} {layer2:10.3f}")
    same = all(np.array_equal(a[2], b[2]) for a, b in zip(rows[True], rows[False], strict=True))
    print(f"routes equal: {same}")
    a2, a1 = np.zeros((3, 3)), np.zeros(3)
    call = (a2, a2, a2, 1.0, 1.0, 1.0, 1.0, 1.0, a2, a2, 1.0, 1.0, 1.0, 1.0, 3, a1, a1)
    n = 20_000
    check_us = timeit.timeit(lambda: _band_sums.accepts(call), number=n) / n * 1e6
    print(f"argument check: {check_us:.1f} us a call of {len(call)} arguments")


if __name__ == "__main__":
    main()
