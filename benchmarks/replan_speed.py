"""Replanning against a cold plan of the same remaining mission (issue 13).

On the paper scenario, for every seed: plan, fly to the waypoint a third of the way along the
route, then fog (visibility 0.3 km, below the 0.8 km threshold) fills the next sub-region of
the corridor (the one after it if the fog's cylinders would reach the UAV), which blocks it. The
replan (``vastpath.replanning.replan``: map repair, exact heading repair from the current ring,
warm-started layer 2 at a tenth of the budget, the rest only if that is not safe) is timed
against a cold plan of the remaining mission (the updated environment prepared from its
Dataset, layer 1 and layer 2 in full, from the UAV's position), and both remaining routes are
costed (F of Eq. 20 with penalties). The cold plan starts as if the UAV stood still: its turn
at the position, joined to the flown part, is reported (``cold_flyable``: safe and that turn
within the yaw limit); the replan's turn there is part of its checks.

    .venv/bin/python benchmarks/replan_speed.py --seeds 10 [--out replan_speed.json]

Target: replan time at most a fifth of the cold time, cost no worse than the cold median.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import time
from pathlib import Path

import numpy as np

from vastpath import scenario as sc
from vastpath.atomic import write_json
from vastpath.env.obstacles import point_clearance_km
from vastpath.layer1.probmap import subregion_labels
from vastpath.layer2.geometry import yaw_angles
from vastpath.pipeline import plan, plan_corridor, plan_route, prepare_environment, stage_generators
from vastpath.replanning import Update, apply_updates, replan

FOG_KM = 0.3


def scenario_case(base: sc.Scenario, seed: int) -> dict:
    """One seed: the original plan, the fog update, the replan and the cold plan."""
    first = plan(base, rng=seed)
    cp = first.corridor_plan
    pm = cp.prob_map
    seq = list(cp.heading.sequence)
    k = max(1, len(first.route) // 3)
    here = first.route[k]
    where = int(pm.locate(here[:2]))
    j = seq.index(where) if where in seq else 0
    ds = first.env.dataset
    labels = subregion_labels(ds["x"].values[None, :], ds["y"].values[:, None], pm.edges_km,
                              pm.sectors)  # fmt: skip
    safety = first.env.vehicle.safety_km
    for block in seq[j + 1 :]:  # the next sub-region whose fog leaves the UAV clear of it
        vis = np.where(labels == block, FOG_KM, ds["visibility"].values)
        update = Update(grids={"visibility": vis}, source=f"fog over sub-region {block}")
        fogged_env, _ = apply_updates(first.env, [update])
        if np.all(point_clearance_km(here, fogged_env.cylinders) > safety):
            break
    else:
        raise RuntimeError(f"seed {seed}: every sub-region ahead puts the UAV in the fog")
    block = int(block)

    t0 = time.perf_counter()
    warm = replan(first, k, [update], rng=seed)
    t_replan = time.perf_counter() - t0

    t0 = time.perf_counter()
    new_env, _ = apply_updates(first.env, [update])
    start = {"start_km": (float(here[0]), float(here[1])), "start_latlon": None,
             "start_alt_m": float(here[2])}  # fmt: skip
    s_cold = base.model_copy(update={"airspace": base.airspace.model_copy(update=start)})
    t_update = time.perf_counter() - t0
    t0 = time.perf_counter()
    ds_cold = new_env.dataset.copy(deep=False)
    ds_cold.attrs = dict(ds_cold.attrs, start_x_km=float(here[0]), start_y_km=float(here[1]))
    env = prepare_environment(s_cold, ds_cold)
    env = dataclasses.replace(env, cylinders=new_env.cylinders)
    t_env = time.perf_counter() - t0
    g1, g2 = stage_generators(s_cold, seed)
    t0 = time.perf_counter()
    cold_cp = plan_corridor(env, g1)
    cold = plan_route(env, cold_cp, g2)
    t_cold = time.perf_counter() - t0
    fogged = np.isin(warm.repair.plan.heading.sequence, [block]).any()
    # the cold plan starts from the position as if standing still: its first turn, joined to
    # the flown part, may break the yaw limit (Eq. 27); the replan's may not
    joined = np.vstack([first.route[:k], cold.route])
    cold_turn = float(np.degrees(yaw_angles(joined[None])[0][k - 1]))
    limit = float(np.degrees(first.env.vehicle.max_yaw_rad))
    return {
        "seed": seed,
        "from_waypoint": k,
        "blocked_subregion": block,
        "replan_s": t_replan,
        "replan_layer1": warm.repair.action,
        "replan_layer2": warm.layer2,
        "replan_timings_s": warm.timings_s,
        "replan_cost": warm.remaining_terms["F"],
        "replan_status": warm.status,
        "replan_uses_blocked": bool(fogged),
        "cold_s": t_cold,
        "cold_env_s": t_env,
        "update_s": t_update,
        "cold_cost": cold.terms["F"],
        "cold_status": cold.status,
        "cold_turn_at_position_deg": cold_turn,
        "cold_flyable": cold.status == "safe" and cold_turn <= limit,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--scenario", default="paper")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    base = sc.resolve(args.scenario)
    cases = []
    for seed in range(args.seeds):
        c = scenario_case(base, seed)
        cases.append(c)
        print(f"seed {seed}: replan {c['replan_s']:.2f} s F {c['replan_cost']:.4g} "
              f"({c['replan_status']}, layer 1 {c['replan_layer1']}, "
              f"layer 2 {c['replan_layer2']}); "
              f"cold {c['cold_s']:.2f} s "
              f"(+{c['cold_env_s']:.2f} s env) F {c['cold_cost']:.4g} ({c['cold_status']}, "
              f"turn at the position {c['cold_turn_at_position_deg']:.0f} deg)",
              flush=True)  # fmt: skip
    med = statistics.median
    summary = {
        "seeds": args.seeds,
        "replan_s_median": med(c["replan_s"] for c in cases),
        "cold_s_median": med(c["cold_s"] for c in cases),
        "cold_with_env_s_median": med(c["cold_s"] + c["cold_env_s"] for c in cases),
        "replan_cost_median": med(c["replan_cost"] for c in cases),
        "cold_cost_median": med(c["cold_cost"] for c in cases),
        "replan_safe": sum(c["replan_status"] == "safe" for c in cases),
        "cold_safe": sum(c["cold_status"] == "safe" for c in cases),
        "cold_flyable": sum(c["cold_flyable"] for c in cases),
    }
    summary["time_ratio"] = summary["replan_s_median"] / summary["cold_s_median"]
    summary["cost_target_met"] = summary["replan_cost_median"] <= summary["cold_cost_median"]
    summary["time_target_met"] = summary["time_ratio"] <= 0.2
    print(json.dumps(summary, indent=1))
    if args.out is not None:
        write_json(args.out, {"summary": summary, "cases": cases})


if __name__ == "__main__":
    main()
