"""The route finder on the built-in scenarios: CPU seconds of the passable raster, the search
and the whole find (after one call that compiles or loads the kernels), and the route it gives.

    .venv/bin/python benchmarks/finder_speed.py [paper m1 m2 salish] [--repeat 5]

Per scenario: cells, first-call seconds, median CPU seconds of ``passable_cells`` (grown by
half a cell diagonal), of ``any_angle_path`` on it and of ``find_route`` end to end; expanded
nodes, horizontal length against the straight line, turn sum (rad) and the exact checks'
violations.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import vastpath
from vastpath.env.environment import prepare_environment
from vastpath.finder import find_route, passable_cells
from vastpath.finder.raster import grid_cell, grid_position, safe_growth_km
from vastpath.finder.search import any_angle_path
from vastpath.layer2.geometry import yaw_angles


def cpu(fn, repeat: int) -> tuple[float, object]:
    """Median CPU seconds of ``fn()`` over ``repeat`` calls, and its last result."""
    times, out = [], None
    for _ in range(repeat):
        t = time.process_time()
        out = fn()
        times.append(time.process_time() - t)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["paper", "m1", "m2", "salish"])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"{'scenario':8} {'cells':>7} {'first s':>7} {'raster s':>8} {'search s':>8} "
          f"{'find s':>7} {'expanded':>8} {'length km':>9} {'straight':>8} {'turns':>6} "
          "viol")  # fmt: skip
    for name in args.scenarios:
        env = prepare_environment(vastpath.load_scenario(name))
        first, _ = cpu(lambda env=env: find_route(env), 1)
        grow = safe_growth_km(env)
        t_raster, is_open = cpu(lambda env=env, g=grow: passable_cells(env, g), args.repeat)
        ends = [grid_position(env, p[:2]) for p in (env.start, env.target)]
        for p in ends:  # as find_route does: the ends' own test is exact
            is_open[tuple(grid_cell(p))] = True
        t_search, _ = cpu(lambda o=is_open, e=ends: any_angle_path(o, *e), args.repeat)
        t_find, found = cpu(lambda env=env: find_route(env), args.repeat)
        r = found.route
        length = float(np.hypot(*np.diff(r[:, :2], axis=0).T).sum())
        straight = float(np.hypot(*(env.start[:2] - env.target[:2])))
        turns = float(yaw_angles(r[None])[0].sum())
        print(f"{name:8} {is_open.size:7d} {first:7.3f} {t_raster:8.3f} {t_search:8.3f} "
              f"{t_find:7.3f} {found.expanded:8d} {length:9.1f} {straight:8.1f} {turns:6.2f} "
              f"{len(found.violations)}")  # fmt: skip


if __name__ == "__main__":
    main()
