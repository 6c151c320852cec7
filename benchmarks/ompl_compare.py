"""vastpath's two-layer planner beside OMPL's RRT*, Informed RRT* and BIT* on the same scene.

    .venv/bin/python benchmarks/ompl_compare.py [--seeds 5] [--budget 10] [--scenario paper]

OMPL runs in its own venv, ``benchmarks/.venv-ompl`` (created from
``benchmarks/ompl_requirements.txt`` plus this project when missing); the script re-runs itself
there. OMPL plans in (x_km, y_km, alt_km) over the box [-R, R]^2 x [0, ceiling] with a validity
checker that rejects a state outside the Eq. 28 band or inside an obstacle cylinder (below its
top), motions checked every raster cell, path length minimised, ``--budget`` seconds per run.
The safety distance S and the pitch and yaw limits are not given to OMPL (its planners have no
notion of them); every path, OMPL's and ours, is then re-checked by vastpath's exact checks and
measured with the Table 6 metrics. Printed side by side: length, minimum clearance, turn sum,
violations by kind, time.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from vastpath.layer2.constraints import KINDS, count_kinds

HERE = Path(__file__).resolve().parent
VENV = HERE / ".venv-ompl"
PYTHON = VENV / "bin" / "python"
PLANNERS = ("RRTstar", "InformedRRTstar", "BITstar")


def ensure_ompl() -> None:
    """Re-run this script in the OMPL venv (creating it first) unless ompl imports here."""
    try:
        import ompl  # noqa: F401
    except ImportError:
        if not PYTHON.exists():
            print(f"creating {VENV} ...", file=sys.stderr)
            subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
            pip = [str(PYTHON), "-m", "pip", "install", "-q"]
            subprocess.run([*pip, "-r", str(HERE / "ompl_requirements.txt")], check=True)
            subprocess.run([*pip, "-e", str(HERE.parent)], check=True)
        os.execv(str(PYTHON), [str(PYTHON), __file__, *sys.argv[1:]])


def scene(name: str):
    """Everything both sides plan against: limits with all cylinders, start and target."""
    from vastpath import scenario as sc
    from vastpath.env.build import build_environment
    from vastpath.env.obstacles import cylinders_from_mask
    from vastpath.layer2.constraints import Limits
    from vastpath.layer2.encoding import AltitudeBand
    from vastpath.pipeline import terrain_of

    s = sc.resolve(name)
    ds = build_environment(s)
    uav = s.uav
    terrain = terrain_of(ds)
    limits = Limits(
        terrain=terrain,
        band=AltitudeBand(uav.altitude_min_m, uav.altitude_max_m, uav.ceiling_m),
        cylinders=cylinders_from_mask(ds),
        safety_km=uav.safety_distance_m / 1e3,
        max_pitch_rad=math.radians(uav.max_pitch_deg),
        max_yaw_rad=math.radians(uav.max_yaw_deg),
        step_km=float(ds.attrs["resolution_km"]),
    )
    xy = np.array([ds.attrs["start_x_km"], ds.attrs["start_y_km"]])
    start = np.array([*xy, float(terrain(*xy)) + uav.altitude_min_m])
    target = np.array([0.0, 0.0, float(terrain(0.0, 0.0)) + uav.altitude_min_m])
    return s, ds, limits, start, target


def ompl_route(planner: str, budget_s: float, ds, limits, start, target):
    """One OMPL plan: the route (N, 3) in (x_km, y_km, alt_m), or None if none was found."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    from vastpath.env.obstacles import point_clearance_km

    ou.setLogLevel(ou.LOG_WARN)
    radius = float(ds.attrs["radius_km"])
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for i, (lo, hi) in enumerate([(-radius, radius)] * 2 + [(0.0, limits.band.ceiling_m / 1e3)]):
        bounds.setLow(i, lo)
        bounds.setHigh(i, hi)
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)

    def valid(state) -> bool:
        p = np.array([state[0], state[1], state[2] * 1e3])
        lo, hi = limits.band.limits(limits.terrain(p[0], p[1]))
        if not lo <= p[2] <= hi:
            return False
        return bool(np.all(point_clearance_km(p, limits.cylinders) > 0))

    setup.setStateValidityChecker(valid)
    ends = []
    for p in (start, target):
        st = space.allocState()
        st[0], st[1], st[2] = float(p[0]), float(p[1]), float(p[2]) / 1e3
        ends.append(st)
    setup.setStartAndGoalStates(ends[0], ends[1])
    si = setup.getSpaceInformation()
    si.setStateValidityCheckingResolution(limits.step_km / space.getMaximumExtent())
    setup.setPlanner(getattr(og, planner)(si))
    setup.getProblemDefinition().setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    solved = setup.solve(budget_s)
    if not setup.haveExactSolutionPath() or not solved:
        return None
    path = setup.getSolutionPath()
    pts = [(path.getState(i)[0], path.getState(i)[1], path.getState(i)[2] * 1e3)
           for i in range(path.getStateCount())]  # fmt: skip
    return np.array(pts)


def measure(route, limits) -> dict[str, object]:
    from vastpath.layer2.constraints import check_route
    from vastpath.layer2.metrics import table6_metrics

    m = table6_metrics(route, limits.cylinders)
    return m | count_kinds(check_route(route, limits)) | {"nodes": len(route)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budget", type=float, default=10.0, help="seconds per OMPL run")
    parser.add_argument("--scenario", default="paper")
    parser.add_argument("--ompl-seed", type=int, default=1)
    args = parser.parse_args()
    ensure_ompl()
    from ompl import util as ou

    from vastpath.pipeline import plan

    # OMPL takes one seed per process, before its first draw; the runs then follow in a fixed
    # order. Time-bounded runs still depend on the machine's speed, so they are not replayable.
    ou.RNG.setSeed(args.ompl_seed)

    s, ds, limits, start, target = scene(args.scenario)
    rows = []
    for seed in range(args.seeds):
        res = plan(s, "two-layer", rng=seed, environment=ds)
        rows.append(("vastpath two-layer", seed, res.timings_s["layer1"] + res.timings_s["layer2"],
                     measure(res.route, limits)))  # fmt: skip
        for planner in PLANNERS:
            t = time.perf_counter()
            route = ompl_route(planner, args.budget, ds, limits, start, target)
            elapsed = time.perf_counter() - t
            rows.append((f"OMPL {planner}", seed, elapsed,
                         None if route is None else measure(route, limits)))  # fmt: skip
            print(".", end="", flush=True, file=sys.stderr)
    print(file=sys.stderr)
    head = f"{'planner':22s} {'seed':>4s} {'L km':>8s} {'Df km':>7s} {'T rad':>7s} {'nodes':>5s} "
    head += " ".join(f"{k[:5]:>5s}" for k in KINDS) + f" {'time s':>7s}"
    print(head)
    for name, seed, elapsed, m in rows:
        if m is None:
            print(f"{name:22s} {seed:4d} {'no solution':>30s} {elapsed:7.2f}")
            continue
        df = "-" if m["Df_km"] is None else f"{m['Df_km']:.2f}"
        print(f"{name:22s} {seed:4d} {m['L_km']:8.1f} {df:>7s} {m['T']:7.2f} {m['nodes']:5d} "
              + " ".join(f"{m[k]:5d}" for k in KINDS) + f" {elapsed:7.2f}")  # fmt: skip
    print("\nmedians over seeds (solved runs):")
    for name in dict.fromkeys(r[0] for r in rows):
        ms = [r[3] for r in rows if r[0] == name and r[3] is not None]
        times = [r[2] for r in rows if r[0] == name]
        if not ms:
            print(f"{name:22s} no solution in {len(times)} runs")
            continue
        med = {k: float(np.median([m[k] for m in ms])) for k in ("L_km", "T", *KINDS)}
        print(
            f"{name:22s} solved {len(ms)}/{len(times)}  L {med['L_km']:.1f} km  "
            f"T {med['T']:.2f} rad  penetrations {med['penetration']:.0f}  "
            f"band {med['band']:.0f}  yaw {med['yaw']:.0f}  time {np.median(times):.2f} s"
        )


if __name__ == "__main__":
    main()
