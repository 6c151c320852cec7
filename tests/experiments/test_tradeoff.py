"""The trade-off sweep's summary on hand-made records."""

from vastpath.experiments import tradeoff
from vastpath.runs.campaign import Settings


def test_table_and_outputs(tmp_path):
    results = [
        (tradeoff.TradeoffRun(1, 0), {"L_km": 700.0, "T": 6.0, "status": "safe", "F": 1.0}),
        (tradeoff.TradeoffRun(1, 1), {"L_km": 710.0, "T": 4.0, "status": "unsafe", "F": 1.0}),
        (tradeoff.TradeoffRun(100, 0), {"L_km": 760.0, "T": 1.0, "status": "safe", "F": 1.0}),
    ]
    rows = tradeoff.table(results)
    assert [r["km_per_rad"] for r in rows] == [1, 100]
    assert rows[0]["L_mean"] == 705.0 and rows[0]["T_mean"] == 5.0 and rows[0]["safe"] == 1
    assert rows[1]["L_std"] == 0.0
    paths = tradeoff.summarize(Settings(runs=2, iters=3), results, tmp_path)
    assert [p.name for p in paths] == ["tradeoff.csv", "tradeoff.md", "tradeoff.png"]
    assert "| 1 | 705.0 ± 7.1 | 5.00 ± 1.41 | 1 of 2 |" in paths[1].read_text()
    assert len(tradeoff.runs(Settings(runs=2, iters=3))) == 2 * len(tradeoff.VALUES_KM_PER_RAD)
