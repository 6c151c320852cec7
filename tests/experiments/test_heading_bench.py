"""Heading benchmark: exact sequence counts, the random-walk budget, the maps, the table."""

from __future__ import annotations

import csv
import itertools

import numpy as np
import pytest

from vastpath.experiments import EXPERIMENTS, bench_maps, heading_bench
from vastpath.experiments.bench_maps import count_sequences
from vastpath.experiments.heading_bench import BenchRun
from vastpath.experiments.random_walk import random_walk, uniform_walks
from vastpath.layer1.graph import successor_table
from vastpath.layer1.planners.base import viable_subregions
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.runs import run_campaign
from vastpath.runs.executors import SerialExecutor
from vastpath.scenario import HeadingSettings


def tiny_map(seed: int, blocked_fraction: float) -> ProbabilityMap:
    return ProbabilityMap.random(
        seed,
        edges_km=(0.0, 50.0, 100.0, 150.0, 200.0),
        sectors=(4, 8, 8, 16),
        start_km=(-190.0, 30.0),
        blocked_fraction=blocked_fraction,
    )


def brute_force_count(m: ProbabilityMap) -> int:
    succ = successor_table(m.sectors)
    seqs = [[m.start_subregion]]
    for _ in range(m.start_ring):
        seqs = [[*q, int(v)] for q in seqs for v in succ[q[-1]] if v >= 0 and not m.blocked[v]]
    return len(seqs)


@pytest.mark.parametrize("seed", range(6))
def test_sequence_count_equals_brute_force(seed):
    m = tiny_map(seed, 0.3)
    assert count_sequences(m) == brute_force_count(m)


def test_sequence_count_of_an_open_map_is_three_to_the_moves():
    assert count_sequences(tiny_map(0, 0.0)) == 3**3


def test_random_walk_spends_exactly_the_budget_on_allowed_sequences():
    m = tiny_map(1, 0.3)
    settings = HeadingSettings(ants=7, iterations=5)
    res = random_walk(m, settings, np.random.SeedSequence(4))
    assert res.evaluations == 7 * 5 and len(res.history) == 5
    assert np.all(np.diff(res.history) >= 0)
    succ = successor_table(m.sectors)
    seq = res.sequence
    assert seq[0] == m.start_subregion and m.ring_of[seq[-1]] == 0
    assert viable_subregions(m)[seq].all()
    assert all(b in succ[a] for a, b in itertools.pairwise(seq))
    again = random_walk(m, settings, np.random.SeedSequence(4))
    np.testing.assert_array_equal(again.sequence, seq)


def test_uniform_walks_draw_the_viable_moves_evenly():
    m = tiny_map(0, 0.0)
    succ = successor_table(m.sectors)
    viable = viable_subregions(m)
    first = succ[m.start_subregion]
    viable[first[0]] = False  # one of the three moves is closed: the other two get 1/2 each
    seqs = uniform_walks(
        succ, viable, m.start_subregion, m.start_ring, 20000, np.random.default_rng(0)
    )
    share = np.array([np.mean(seqs[:, 1] == v) for v in first])
    np.testing.assert_allclose(share, [0.0, 0.5, 0.5], atol=0.015)
    assert viable[seqs].all()
    viable = viable_subregions(m)
    seqs = uniform_walks(
        succ, viable, m.start_subregion, m.start_ring, 20000, np.random.default_rng(1)
    )
    share = np.array([np.mean(seqs[:, 1] == v) for v in first])
    np.testing.assert_allclose(share, [1 / 3] * 3, atol=0.015)


def test_benchmark_maps_meet_the_issue():
    rows = heading_bench.map_rows()
    assert len(rows) >= 20
    assert {r["kind"] for r in rows} == set(bench_maps.KINDS)
    for r in rows:
        assert r["sequences"] >= bench_maps.MIN_SEQUENCES
        assert r["radius_km"] >= 700.0 and r["rings"] >= 13
    assert any(r["blocked_share"] > 0.1 for r in rows)
    first = bench_maps.bench_map("h00")
    bench_maps.bench_map.cache_clear()
    again = bench_maps.bench_map("h00")
    np.testing.assert_array_equal(first.P, again.P)  # seeded, rebuilt identically


def test_result_rows_by_hand():
    results = [
        (BenchRun("h00", "ga", 0), {"J": 0.5, "evaluations": 10}),
        (BenchRun("h00", "ga", 1), {"J": 0.4, "evaluations": 20}),
        (BenchRun("h01", "ga", 0), {"J": 0.8, "evaluations": 30}),
    ]
    rows, totals = heading_bench.result_rows(results, {"h00": 0.5, "h01": 1.0})
    assert [(r["map"], r["hits"], r["runs"]) for r in rows] == [("h00", 1, 2), ("h01", 0, 1)]
    assert rows[0]["mean_gap_pct"] == pytest.approx(10.0)
    assert rows[0]["worst_gap_pct"] == pytest.approx(20.0)
    (total,) = totals
    assert total["hits"] == 1 and total["runs"] == 3
    assert total["mean_gap_pct"] == pytest.approx((0 + 20 + 20) / 3)
    assert total["worst_gap_pct"] == pytest.approx(20.0)
    assert total["evaluations"] == pytest.approx(20.0)
    assert total["maps_no_hit"] == 1 and total["maps_all_hit"] == 0


def test_experiment_is_registered_resumable_and_writes_the_tables(tmp_path, monkeypatch):
    monkeypatch.setattr(heading_bench, "MAPS", heading_bench.MAPS[:2])
    exp = EXPERIMENTS.get("heading_bench")
    settings = exp.settings(runs=2, iters=3)
    specs = exp.runs(settings)
    assert len(specs) == 2 * (len(heading_bench.STOCHASTIC) * 2 + 1)
    paths = run_campaign(exp, settings, tmp_path, SerialExecutor(), progress=False)
    assert {p.name for p in paths} == {
        "heading_bench.md",
        "heading_bench.csv",
        "heading_bench_maps.csv",
    }
    with open(tmp_path / "heading_bench.csv") as f:
        rows = list(csv.DictReader(f))
    assert {r["method"] for r in rows} == set(heading_bench.METHODS)
    assert len(rows) == 2 * len(heading_bench.METHODS)
    text = (tmp_path / "heading_bench.md").read_text()
    assert "| h00 | scatter | 1000 |" in text and "| random |" in text

    def boom(*args, **kwargs):
        raise AssertionError("a stored run was recomputed")

    monkeypatch.setattr(heading_bench, "run_method", boom)
    run_campaign(exp, settings, tmp_path, SerialExecutor(), progress=False)  # all stored
