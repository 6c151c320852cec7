"""Hard scenes: every method over seeds, and whether each scene got the answer its label asks.

    .venv/bin/python benchmarks/hard_scenes.py [--seeds 10] [--methods two-layer,direct-amdbo]
        [--scenes gate-wall,u-fence] [--iterations N] [--ompl [--budget CPU_S]]

The scenes are those of ``benchmarks/scenes/index.toml`` (name, file, solvable, what it tests).
For each scene and method, one plan a seed, ``vastpath.plan(scenario, method=..., seed=...)``
(the method is a name passed through as given; an unknown one stops the run before the table,
with the known ones), and one row of a markdown table:

- ``safe``: the share of seeds whose route is ``safe`` (no violation by the exact checks);
- ``infeasible``: the share that raised ``PlanInfeasible`` or returned status ``infeasible``;
- ``refused``: the share whose scenario the planner refused as input (``InputError``, such as a
  start outside the geofence);
- ``L/D``, ``T rad``: the median length over the straight start-target line and the median turn
  sum (Eq. 22) over the safe routes;
- ``cpu s``: the median ``time.process_time`` of one plan, environment included (every method is
  first run once untimed, so the numba kernels are loaded before the first timed plan);
- ``ok``: every seed got a safe route (a solvable scene) or ``infeasible`` (an unsolvable one).

Under the table: how many scenes each method got right, and for each scene and method the reason
given by the first seed that was infeasible or refused.

``--iterations N`` sets layer 2's iterations (``planner.route.iterations``) for a quick run.
``--ompl`` adds OMPL BIT* with its simplifier on equal terms, as ``ompl_compare.py`` sets it up
(its venv, validity checker and motion validator: band, cylinders, polygonal zones and geofence
in closed form; no pitch or yaw limits), on the scenes whose environment builds, one run a seed.
Its budget is ``--budget`` CPU seconds, by default the median CPU of the first method on that
scene (equal CPU); its ``cpu s`` is the solve and the simplifier. Its ``safe`` is a route the
same exact checks find no violation on, its ``infeasible`` no solution within the budget (OMPL
cannot prove there is none). CPU-bounded
OMPL runs depend on the machine's speed and are not replayable.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SCENES = HERE / "scenes"


@dataclass(frozen=True)
class Run:
    """One seed's outcome: ``safe``, ``unsafe``, ``infeasible`` or ``refused``; L / D, T and
    CPU seconds (L / D and T None without a route); why there is no route (one line)."""

    outcome: str
    length_ratio: float | None
    turns_rad: float | None
    cpu_s: float
    reason: str = ""


def load_index(names: str | None) -> list[dict]:
    """The index entries, in index order, of ``names`` (comma-separated; None: all)."""
    from vastpath import scenario as sc
    from vastpath.errors import InputError

    index = sc.read_toml(SCENES / "index.toml")["scenes"]
    if names is None:
        return index
    known = {entry["name"]: entry for entry in index}
    wanted = names.split(",")
    unknown = [n for n in wanted if n not in known]
    if unknown:
        raise InputError("--scenes", f"unknown {', '.join(unknown)} (known: {', '.join(known)})")
    return [known[n] for n in wanted]


def run_from_route(outcome: str, route: np.ndarray, start, target, cpu_s: float) -> Run:
    """A run with its route's length over the straight line and turn sum."""
    from vastpath.layer2.geometry import route_length_km, straight_km, yaw_angles

    r = np.asarray(route, dtype=float)[None]
    ratio = float(route_length_km(r)[0]) / straight_km(start, target)
    return Run(outcome, ratio, float(yaw_angles(r).sum()), cpu_s)


def plan_once(scenario, method: str, seed: int) -> Run:
    """One timed ``vastpath.plan``; an unknown method raises ``InputError`` (field method)."""
    import vastpath
    from vastpath.errors import InputError, PlanInfeasible

    t0 = time.process_time()
    try:
        res = vastpath.plan(scenario, method=method, seed=seed)
    except PlanInfeasible as err:
        return Run("infeasible", None, None, time.process_time() - t0, err.reason)
    except InputError as err:
        if err.field == "method":
            raise
        return Run("refused", None, None, time.process_time() - t0, str(err))
    cpu = time.process_time() - t0
    if res.status not in ("safe", "unsafe"):
        return Run(res.status, None, None, cpu, res.status_reason)
    return run_from_route(res.status, res.route, res.env.start, res.env.target, cpu)


def warm_up(scenario, methods: list[str]) -> None:
    """One untimed one-iteration plan per method (loads the kernels); InputError naming
    ``--methods`` for an unknown method."""
    from vastpath.errors import InputError

    quick = scenario.model_copy(deep=True)
    quick.planner.route.iterations = 1
    for method in methods:
        try:
            plan_once(quick, method, 0)
        except InputError as err:
            raise InputError("--methods", err.problem) from None


class Ompl:
    """OMPL BIT* plus the simplifier of ``ompl_compare.Problem`` on one scene's environment."""

    def __init__(self, seed: int) -> None:
        from ompl import util as ou

        ou.setLogLevel(ou.LOG_ERROR)
        ou.RNG.setSeed(seed)  # once per process, before the first draw (see ompl_compare)

    def runs(self, scenario, seeds: int, budget_s: float) -> list[Run]:
        from ompl_compare import Problem
        from vastpath.env.environment import prepare_environment
        from vastpath.errors import InputError
        from vastpath.layer2.constraints import Limits, check_route

        try:
            env = prepare_environment(scenario)
        except InputError as err:
            return [Run("refused", None, None, 0.0, str(err))] * seeds
        problem, limits = Problem(env, env.resolution_km), Limits.of(env)
        out = []
        for _ in range(seeds):
            route, cpu = problem.solve("BITstar", budget_s)
            if route is None:
                out.append(Run("infeasible", None, None, cpu, f"no solution in {budget_s:.2f} s"))
                continue
            outcome = "unsafe" if check_route(route, limits) else "safe"
            out.append(run_from_route(outcome, route, env.start, env.target, cpu))
        return out


def median(values: list[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return float(np.median(kept)) if kept else None


def row(entry: dict, method: str, runs: list[Run]) -> tuple[str, bool]:
    """The table row of one scene and method, and whether the label's answer was met."""
    n = len(runs)
    share = {k: sum(r.outcome == k for r in runs) / n for k in ("safe", "infeasible", "refused")}
    safe = [r for r in runs if r.outcome == "safe"]
    ok = share["safe" if entry["solvable"] else "infeasible"] == 1.0
    ratio = median([r.length_ratio for r in safe])
    turns = median([r.turns_rad for r in safe])
    cells = [
        entry["name"],
        "yes" if entry["solvable"] else "no",
        method,
        *(f"{share[k]:.2f}" for k in ("safe", "infeasible", "refused")),
        "-" if ratio is None else f"{ratio:.3f}",
        "-" if turns is None else f"{turns:.2f}",
        f"{median([r.cpu_s for r in runs]):.2f}",
        "yes" if ok else "no",
    ]
    return "| " + " | ".join(cells) + " |", ok


HEADER = ("scene", "solvable", "method", "safe", "infeasible", "refused", "L/D", "T rad",
          "cpu s", "ok")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--methods", default="two-layer,direct-amdbo")
    parser.add_argument("--scenes", default=None, help="comma-separated names (default: all)")
    parser.add_argument("--iterations", type=int, default=None, help="layer-2 iterations")
    parser.add_argument("--ompl", action="store_true", help="add OMPL BIT* (own venv)")
    parser.add_argument("--budget", type=float, default=None, help="OMPL CPU s per run")
    parser.add_argument("--ompl-seed", type=int, default=1)
    args = parser.parse_args()
    if args.seeds < 1 or (args.iterations is not None and args.iterations < 1):
        parser.error("--seeds and --iterations must be positive")
    if args.ompl:
        from ompl_compare import ensure_ompl

        ensure_ompl()
    from vastpath import scenario as sc
    from vastpath.errors import InputError

    methods = [m for m in args.methods.split(",") if m]
    try:
        entries = load_index(args.scenes)
        scenarios = [sc.load(SCENES / e["file"]) for e in entries]
        for s in scenarios:
            if args.iterations is not None:
                s.planner.route.iterations = args.iterations
        warm_up(scenarios[0], methods)
    except InputError as err:
        parser.error(str(err))
    ompl = Ompl(args.ompl_seed) if args.ompl else None
    print("| " + " | ".join(HEADER) + " |")
    print("|" + "|".join("---" for _ in HEADER) + "|", flush=True)
    met: dict[str, list[bool]] = {}
    reasons: list[str] = []

    def report(entry: dict, method: str, runs: list[Run]) -> None:
        line, ok = row(entry, method, runs)
        print(line, flush=True)
        met.setdefault(method, []).append(ok)
        for outcome in ("infeasible", "refused"):
            first = next((r for r in runs if r.outcome == outcome), None)
            if first is not None:
                reasons.append(f"- {entry['name']}, {method}, {outcome}: {first.reason}")

    for entry, s in zip(entries, scenarios, strict=True):
        cpu = []
        for method in methods:
            runs = [plan_once(s, method, seed) for seed in range(args.seeds)]
            cpu.append(median([r.cpu_s for r in runs]))
            report(entry, method, runs)
        if ompl is not None:
            budget = cpu[0] if args.budget is None else args.budget
            report(entry, "OMPL BIT*", ompl.runs(s, args.seeds, budget))
    print(f"\n{args.seeds} seeds; ok = every solvable scene safe on every seed and every "
          "unsolvable one infeasible:")  # fmt: skip
    for method, oks in met.items():
        print(f"- {method}: {sum(oks)} of {len(oks)} scenes ok"
              + (" (all)" if all(oks) else ""))  # fmt: skip
    if reasons:
        print("\nwhy there is no route (the first seed of each outcome):", *reasons, sep="\n")


if __name__ == "__main__":
    main()
