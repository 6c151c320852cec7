"""vastpath's two-layer planner beside OMPL's RRT*, Informed RRT* and BIT* on equal terms.

    .venv/bin/python benchmarks/ompl_compare.py [--seeds 10] [--budget 5] [--scenario paper]

OMPL runs in its own venv, ``benchmarks/.venv-ompl`` (created when missing from
``benchmarks/ompl_requirements.txt`` plus this project with its ``geo`` extra, which DEM scenes
need); the script re-runs itself there. Both sides plan against the environment of
``vastpath.pipeline.prepare_environment``.

What OMPL is given (the terms of issue 10):

- states (x_km, y_km, alt_km) in [-R, R]^2 x [0, ceiling], path length minimised;
- a numpy validity checker (:func:`validity_checker`): the Eq. 28 band over the terrain (the
  environment's bilinear ``TerrainGrid``) and every cylinder grown by the safety distance S
  (so a valid state keeps the clearance that Eq. 25 asks for), polygonal zones kept at their
  margin and the geofence not left (:func:`zones_ok`);
- a numpy motion validator (:func:`motion_checker`): the band in closed form along the motion
  (the check of ``check_route``; ``--band sampled``: every ``--resolution`` km, 0.1 by
  default), the grown cylinders, the zones and the geofence in closed form along the whole
  segment;
- a CPU-time budget (``time.process_time`` in a termination condition), ``--budget`` s;
- then ``PathSimplifier``: vertex reduction, partial shortcuts and B-spline smoothing
  (``Problem.simplify``), whose CPU time counts too.

The pitch and yaw limits are not given to OMPL (its geometric planners have no notion of
them). Every route, OMPL's and vastpath's, is re-checked by ``check_route`` with all cylinders
and measured with the Table 6 metrics. Printed: length, turn sum, minimum clearance,
violations by kind, CPU time; then the medians over seeds.

``--hybrid`` adds "vastpath + shortcut": vastpath's route handed to the same OMPL simplifier,
as one way to combine the two.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
VENV = HERE / ".venv-ompl"
PYTHON = VENV / "bin" / "python"
PLANNERS = ("RRTstar", "InformedRRTstar", "BITstar")
KINDS = ("penetration", "clearance", "geofence", "band", "pitch", "yaw")


def ensure_ompl() -> None:
    """Re-run the running script (this one, or one that imports it) in the OMPL venv, creating
    it first, unless ompl imports here."""
    try:
        import ompl  # noqa: F401
    except ImportError:
        if not PYTHON.exists():
            print(f"creating {VENV} ...", file=sys.stderr)
            subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
            pip = [str(PYTHON), "-m", "pip", "install", "-q"]
            subprocess.run([*pip, "-r", str(HERE / "ompl_requirements.txt")], check=True)
            subprocess.run([*pip, "-e", f"{HERE.parent}[geo]"], check=True)  # DEM scenes
        script = str(Path(sys.argv[0]).resolve())
        os.execv(str(PYTHON), [str(PYTHON), script, *sys.argv[1:]])


def full_limits(env):
    """Limits with every cylinder (the exact checks of ``plan_route``)."""
    from vastpath.layer2.constraints import Limits

    return Limits.of(env)


def zones_ok(env, p0: np.ndarray, p1: np.ndarray) -> bool:
    """Whether the straight motion ``p0 -> p1`` (x_km, y_km, alt_m) keeps every polygonal zone
    at its margin and stays inside the geofence, in closed form as ``check_route`` decides it
    (``Prisms.clearance_km``, ``Geofence.excursion_km``; a point when ``p0`` is ``p1``)."""
    prisms, fence = env.prisms, env.geofence
    if len(prisms):
        gap = prisms.clearance_km(p0[None], p1[None])[0]
        if np.any(gap < prisms.margins(env.vehicle.safety_km)):
            return False
    return fence is None or bool(fence.excursion_km(p0[None], p1[None])[0] == 0)


def validity_checker(env) -> Callable[[float, float, float], bool]:
    """``valid(x_km, y_km, alt_m)``: inside the Eq. 28 band over the terrain, outside every
    cylinder grown by its safety distance (``point_clearance_km`` >= the margin), and
    :func:`zones_ok`."""
    from vastpath.env.obstacles import point_clearance_km

    terrain, band, cyl = env.terrain, env.vehicle.band, env.cylinders
    margins = cyl.margins(env.vehicle.safety_km)

    def valid(x: float, y: float, z_m: float) -> bool:
        lo, hi = band.limits(terrain(np.asarray(x), np.asarray(y)))
        if not lo <= z_m <= hi:
            return False
        p = np.array([x, y, z_m])
        return bool(np.all(point_clearance_km(p, cyl) >= margins)) and zones_ok(env, p, p)

    return valid


def motion_checker(
    env, resolution_km: float, exact_band: bool = True
) -> Callable[[np.ndarray, np.ndarray], bool]:
    """``valid(p0, p1)`` of a straight motion in (x_km, y_km, alt_m), in numpy: the Eq. 28
    band in closed form along the segment (``band_profile``, the check ``check_route`` makes;
    with ``exact_band=False`` at points every ``resolution_km`` instead, 3D with altitude in
    km) and the closed-form segment clearance (``near_clearance_km``) to the cylinders near the
    track, against each cylinder's safety distance."""
    from vastpath.layer2.band import band_profile
    from vastpath.layer2.kernels import near_clearance_km

    terrain, band, cyl = env.terrain, env.vehicle.band, env.cylinders
    margins = cyl.margins(env.vehicle.safety_km)
    reach = float(margins.max(initial=0.0))

    def band_ok(p0: np.ndarray, p1: np.ndarray) -> bool:
        if exact_band:
            profile = band_profile(np.stack([p0, p1])[None], terrain, band)
            return not np.any(profile.excess_m > 0)
        d = p1 - p0
        n = max(1, int(np.ceil(np.sqrt(d[0] ** 2 + d[1] ** 2 + (d[2] / 1e3) ** 2) / resolution_km)))
        pts = p0 + np.linspace(0.0, 1.0, n + 1)[:, None] * d
        lo, hi = band.limits(terrain(pts[:, 0], pts[:, 1]))
        return not (np.any(pts[:, 2] < lo) or np.any(pts[:, 2] > hi))

    def valid(p0: np.ndarray, p1: np.ndarray) -> bool:
        if not band_ok(p0, p1):
            return False
        gap = near_clearance_km(np.stack([p0, p1])[None], cyl, reach)[0]
        return bool(np.all(gap >= margins)) and zones_ok(env, p0, p1)

    return valid


def numpy_motion_validator(si, check: Callable[[np.ndarray, np.ndarray], bool]):
    """An OMPL ``MotionValidator`` that checks a whole motion with one numpy call."""
    from ompl import base as ob

    class NumpyMotionValidator(ob.MotionValidator):
        def checkMotion(self, s1, s2, *last_valid) -> bool:
            p0 = np.array([s1[0], s1[1], s1[2] * 1e3])
            p1 = np.array([s2[0], s2[1], s2[2] * 1e3])
            return check(p0, p1)

    return NumpyMotionValidator(si)


class Problem:
    """One OMPL problem on the environment: space, setup, start and goal, the simplifier."""

    def __init__(self, env, resolution_km: float, exact_band: bool = True) -> None:
        from ompl import base as ob
        from ompl import geometric as og

        self.env = env
        radius = env.radius_km
        self.space = ob.RealVectorStateSpace(3)
        bounds = ob.RealVectorBounds(3)
        box = [(-radius, radius)] * 2 + [(0.0, env.vehicle.band.ceiling_m / 1e3)]
        for i, (lo, hi) in enumerate(box):
            bounds.setLow(i, lo)
            bounds.setHigh(i, hi)
        self.space.setBounds(bounds)
        self.setup = og.SimpleSetup(self.space)
        check = validity_checker(env)
        self.setup.setStateValidityChecker(lambda s: check(s[0], s[1], s[2] * 1e3))
        self.si = self.setup.getSpaceInformation()
        self.si.setStateValidityCheckingResolution(resolution_km / self.space.getMaximumExtent())
        self.validator = numpy_motion_validator(
            self.si, motion_checker(env, resolution_km, exact_band)
        )
        self.si.setMotionValidator(self.validator)
        self.objective = ob.PathLengthOptimizationObjective(self.si)
        self.setup.setOptimizationObjective(self.objective)
        self.ends = [self.state(p) for p in (env.start, env.target)]
        self.setup.setStartAndGoalStates(self.ends[0], self.ends[1])

    def state(self, p: np.ndarray):
        st = self.space.allocState()
        st[0], st[1], st[2] = float(p[0]), float(p[1]), float(p[2]) / 1e3
        return st

    def route(self, path) -> np.ndarray:
        """An OMPL path as a route (N, 3) in (x_km, y_km, alt_m)."""
        states = [path.getState(i) for i in range(path.getStateCount())]
        return np.array([(s[0], s[1], s[2] * 1e3) for s in states])

    def path(self, route: np.ndarray):
        from ompl import geometric as og

        path = og.PathGeometric(self.si)
        for p in route:
            path.append(self.state(p))
        return path

    def simplify(self, path) -> None:
        """Three rounds of vertex reduction and partial shortcuts, then B-spline smoothing
        (every new motion checked by the motion validator). Rope shortcuts are left out: on
        a 700 km path their 1 km interpolation cost minutes for under 0.2 % of length."""
        from ompl import geometric as og

        ps = og.PathSimplifier(self.si, self.setup.getGoal(), self.objective)
        for _ in range(3):
            ps.reduceVertices(path)
            ps.partialShortcutPath(path)
        ps.smoothBSpline(path, 5)

    def solve(self, planner: str, budget_cpu_s: float):
        """Plan with ``planner`` for ``budget_cpu_s`` CPU seconds, then simplify."""
        from ompl import base as ob
        from ompl import geometric as og

        self.setup.clear()
        self.setup.setPlanner(getattr(og, planner)(self.si))
        t0 = time.process_time()
        ptc = ob.PlannerTerminationCondition(lambda: time.process_time() - t0 > budget_cpu_s)
        self.setup.solve(ptc)
        if not self.setup.haveExactSolutionPath():
            return None, time.process_time() - t0
        path = self.setup.getSolutionPath()
        self.simplify(path)
        return self.route(path), time.process_time() - t0


def measure(route: np.ndarray, limits) -> dict[str, object]:
    from vastpath.layer2.constraints import check_route, count_kinds
    from vastpath.layer2.metrics import route_metrics

    m = route_metrics(route, limits.cylinders)
    return m | count_kinds(check_route(route, limits)) | {"nodes": len(route)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--budget", type=float, default=5.0, help="CPU seconds per OMPL run")
    parser.add_argument("--resolution", type=float, default=0.1, help="motion check step, km")
    parser.add_argument("--scenario", default="paper")
    parser.add_argument("--planners", default=",".join(PLANNERS))
    parser.add_argument("--hybrid", action="store_true")
    parser.add_argument(
        "--band",
        choices=("exact", "sampled"),
        default="exact",
        help="band along a motion: closed form, or every --resolution km",
    )
    parser.add_argument("--ompl-seed", type=int, default=1)
    args = parser.parse_args()
    ensure_ompl()
    from ompl import util as ou

    from vastpath import scenario as sc
    from vastpath.pipeline import plan, prepare_environment

    ou.setLogLevel(ou.LOG_WARN)
    # OMPL takes one seed per process, before its first draw; the runs then follow in a fixed
    # order. CPU-time-bounded runs still depend on the machine's speed: not replayable.
    ou.RNG.setSeed(args.ompl_seed)
    s = sc.resolve(args.scenario)
    env = prepare_environment(s)
    limits = full_limits(env)
    problem = Problem(env, args.resolution, args.band == "exact")
    rows = []
    for seed in range(args.seeds):
        t0 = time.process_time()
        res = plan(s, "two-layer", rng=seed, environment=env)
        cpu = time.process_time() - t0
        rows.append(("vastpath two-layer", seed, cpu, measure(res.route, limits)))
        if args.hybrid:
            t1 = time.process_time()
            path = problem.path(res.route)
            problem.simplify(path)
            rows.append(("vastpath + shortcut", seed, cpu + time.process_time() - t1,
                         measure(problem.route(path), limits)))  # fmt: skip
        for planner in args.planners.split(","):
            route, cpu = problem.solve(planner, args.budget)
            rows.append((f"OMPL {planner}", seed, cpu,
                         None if route is None else measure(route, limits)))  # fmt: skip
        print(".", end="", flush=True, file=sys.stderr)
    print(file=sys.stderr)
    print(f"scenario {args.scenario}, {args.seeds} seeds, OMPL budget {args.budget} CPU s, "
          f"band along motions {args.band} (resolution {args.resolution} km), "
          f"S = {env.vehicle.safety_km} km")  # fmt: skip
    head = f"{'planner':22s} {'seed':>4s} {'L km':>8s} {'Df km':>7s} {'T rad':>7s} {'nodes':>5s} "
    head += " ".join(f"{k[:5]:>5s}" for k in KINDS) + f" {'cpu s':>7s}"
    print(head)
    for name, seed, cpu, m in rows:
        if m is None:
            print(f"{name:22s} {seed:4d} {'no solution':>30s} {cpu:7.2f}")
            continue
        df = "-" if m["Df_km"] is None else f"{m['Df_km']:.2f}"
        print(f"{name:22s} {seed:4d} {m['L_km']:8.1f} {df:>7s} {m['T']:7.2f} {m['nodes']:5d} "
              + " ".join(f"{m[k]:5d}" for k in KINDS) + f" {cpu:7.2f}")  # fmt: skip
    print("\nmedians over seeds (solved runs); clean = runs with no violation of any kind:")
    for name in dict.fromkeys(r[0] for r in rows):
        ms = [r[3] for r in rows if r[0] == name and r[3] is not None]
        cpus = [r[2] for r in rows if r[0] == name]
        if not ms:
            print(f"{name:22s} no solution in {len(cpus)} runs")
            continue
        med = {k: float(np.median([m[k] for m in ms])) for k in ("L_km", "T")}
        dfs = [m["Df_km"] for m in ms if m["Df_km"] is not None]  # None: no cylinder passed
        df = f"{np.median(dfs):.2f} km" if dfs else "-"
        clean = sum(1 for m in ms if not any(m[k] for k in KINDS))
        total = {k: sum(int(m[k]) for m in ms) for k in KINDS}
        print(
            f"{name:22s} solved {len(ms)}/{len(cpus)} clean {clean}  L {med['L_km']:.1f} km  "
            f"T {med['T']:.3f} rad  Df {df}  violations "
            + " ".join(f"{k} {v}" for k, v in total.items())
            + f"  cpu {np.median(cpus):.2f} s"
        )


if __name__ == "__main__":
    main()
