"""Table 6 / Fig. 16 summary helpers on hand-made records."""

import numpy as np
import pytest

from vastpath.experiments import plan_runs, table6
from vastpath.layer2.constraints import KINDS
from vastpath.runs.campaign import Settings


def test_iterations_to_converge_is_the_first_within_one_percent():
    assert plan_runs.iterations_to_converge(np.array([300.0, 150.0, 101.0, 100.5, 100.0])) == 3
    assert plan_runs.iterations_to_converge(np.array([5.0])) == 1


def test_first_reaching():
    h = np.array([9.0, 7.0, 4.0, 4.0])
    assert table6.first_reaching(h, 7.0) == 2
    assert table6.first_reaching(h, 3.0) is None


def record(best_f, history, nit=4, cost=None, safe=True):
    clean = {"penetration": 0, "clearance": 0, "band": 0, "pitch": 0, "yaw": 0}
    return {
        "metrics": {"L_km": 1.0, "H_m": 2.0, "T": 3.0, "Df_km": None},
        "cost": best_f if cost is None else cost,
        "status": "safe" if safe else "unsafe",
        "searched_violations": clean | {"clearance": 2},
        "best_f": best_f,
        "nit": nit,
        "nfev": 10,
        "converged_at": 1,
        "violations": {"penetration": 0, "clearance": 2, "band": 0, "pitch": 0, "yaw": 0},
        "timings_s": {"total": 1.0},
        "history": history,
        "history_nfev": [3, 6, 8, 10],
    }


def test_claim_and_outputs(tmp_path):
    results = [
        (plan_runs.PlanRun("two-layer", 0), record(50.0, [80.0, 60.0, 55.0, 50.0])),
        (plan_runs.PlanRun("two-layer", 1), record(70.0, [120.0, 90.0, 70.0, 70.0], cost=35.0)),
        (plan_runs.PlanRun("direct-amdbo", 0), record(100.0, [200, 150, 100, 100])),
        (plan_runs.PlanRun("direct-amdbo", 1), record(100.0, [200, 150, 100, 100])),
        (plan_runs.PlanRun("direct-dbo", 0), record(200.0, [300, 250, 200, 200])),
        (plan_runs.PlanRun("direct-dbo", 1), record(100.0, [300, 250, 100, 100], safe=False)),
    ]
    m = table6.claim(plan_runs.by_method(results))
    assert m["best_f_reduction_vs_direct-amdbo_mean"] == pytest.approx(0.4)  # 50% and 30%
    assert m["best_f_reduction_vs_direct-dbo_mean"] == pytest.approx((0.75 + 0.3) / 2)
    assert m["best_f_reduction_of_means_vs_direct-dbo"] == pytest.approx(1 - 60 / 150)
    # after the repair the second two-layer route costs 35: 50% and 65% below AMDBO's 100
    assert m["cost_reduction_vs_direct-amdbo_mean"] == pytest.approx((0.5 + 0.65) / 2)
    assert m["best_f_reduction_vs_direct-dbo_median"] == pytest.approx((0.75 + 0.3) / 2)
    assert m["best_f_lower_vs_direct-dbo"] == 2 and m["best_f_pairs_vs_direct-dbo"] == 2
    assert m["best_f_wilcoxon_p_vs_direct-dbo"] == pytest.approx(0.5)  # 2 of 2: exact p
    # AMDBO's mean final 100 is reached at iterations 1 and 2 of 4
    assert m["two_layer_reaching_amdbo_final"] == 2
    assert m["iteration_fraction_to_reach_amdbo_mean"] == pytest.approx((1 / 4 + 2 / 4) / 2)
    paths = table6.summarize(Settings(runs=2, iters=4), results, tmp_path)
    assert [p.name for p in paths] == ["table6.csv", "table6.md"]
    text = paths[1].read_text()
    assert "[3753]" in text and "40.00%" in text and "57.50%" in text
    rows = {line.split(" | ")[0]: line for line in text.splitlines() if line.startswith("| ")}
    assert rows["| direct-dbo"].endswith("| 1 of 2 | 0 of 2 |")  # safe; searched clean
    assert rows["| two-layer"].endswith("| 2 of 2 | 0 of 2 |")
    evals = table6.summarize(Settings(runs=2, iters=4, budget="evals"), results, tmp_path)
    assert evals[0].name == "table6_evals.csv"


@pytest.mark.parametrize("budget", ["iterations", "evals"])
def test_execute_plans_the_paper_scene_under_either_budget(budget):
    s = Settings(runs=1, iters=3, budget=budget)
    seed = np.random.SeedSequence(0)
    rec = plan_runs.execute(plan_runs.PlanRun("two-layer", 0), s, seed)
    assert rec["timings_s"].pop("total") > 0
    again = plan_runs.execute(plan_runs.PlanRun("two-layer", 0), s, seed)
    again["timings_s"].pop("total")
    assert {k: v for k, v in rec.items() if k != "timings_s"} == {
        k: v for k, v in again.items() if k != "timings_s"
    }  # seeded
    assert len(rec["history"]) == rec["nit"]
    if budget == "iterations":
        assert rec["nit"] == 3
    else:
        assert rec["nfev"] <= 30 * 3
    assert rec["history"][-1] == rec["best_f"] and rec["metrics"]["L_km"] > 690.0
    assert set(rec["violations"]) == set(KINDS)
