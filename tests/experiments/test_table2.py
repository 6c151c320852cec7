"""Table 2, Figs. 6-9: the paper's numbers, hand statistics, CSV layout, shared runs."""

from __future__ import annotations

import csv
import re
import statistics

import numpy as np
import pytest

from vastpath.experiments import EXPERIMENTS, fig6, heading_runs, table2
from vastpath.experiments.heading_runs import HeadingRun
from vastpath.experiments.paper_values import TABLE2
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.runs import run_campaign
from vastpath.runs.executors import SerialExecutor
from vastpath.runs.store import ResultStore

PNG = b"\x89PNG\r\n\x1a\n"


def test_paper_table2_is_copied_exactly(paper_text):
    start = paper_text.index("Table 2. Evaluation indexes")
    block = paper_text[start:].split("significant than")[0]
    rows = re.findall(r"(M[12])?\s*(HL|HT|HP)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)", block)
    parsed: dict[str, dict[str, list[str]]] = {}
    current = ""
    for name, _metric, *values in rows:
        current = name.lower() or current
        for method, value in zip(("aco", "ga", "iaco", "dstar"), values, strict=True):
            parsed.setdefault(current, {}).setdefault(method, []).append(value)
    assert {m: {k: tuple(v) for k, v in d.items()} for m, d in parsed.items()} == TABLE2


def fake(name: str, method: str, Js: list[float]) -> list:
    return [
        (
            HeadingRun(name, method, i),
            {"J": J, "HL_km": 100.0 * (i + 1), "HT_rad": 0.5 * i, "HP": 0.4, "evaluations": 10},
        )
        for i, J in enumerate(Js)
    ]


def test_table_rows_by_hand(monkeypatch):
    monkeypatch.setattr(heading_runs, "MAPS", ("m1",))
    monkeypatch.setattr(heading_runs, "scenario_map", lambda name: ProbabilityMap.random(3))
    exact = heading_runs.exact_record("m1")["J"]
    results = fake("m1", "iaco", [exact, exact - 0.1, exact - 0.2]) + fake("m1", "ga", [exact])
    rows = {r["method"]: r for r in table2.table_rows(results)}
    assert set(rows) == {"iaco", "ga", "exact"}  # methods without runs are left out
    iaco = rows["iaco"]
    assert iaco["J"] == pytest.approx(exact - 0.1)
    assert iaco["J_std"] == pytest.approx(statistics.stdev([exact, exact - 0.1, exact - 0.2]))
    assert iaco["HL"] == pytest.approx(200.0) and iaco["HT_std"] == pytest.approx(0.5)
    assert iaco["hits"] == 1 and iaco["J_exact"] == exact
    assert np.isnan(rows["ga"]["J_std"]) and rows["ga"]["hits"] == 1
    assert rows["iaco"]["paper"] == ("1161", "0.322", "0.614")
    assert rows["exact"]["paper"] == ("", "", "")


class NoExecutor:
    """Fails if a run has to be computed: the figures must reuse Table 2's stored runs."""

    workers = 1

    def __enter__(self):
        return self

    def map_unordered(self, fn, tasks):
        raise AssertionError("a run was recomputed")

    def __exit__(self, *exc):
        return None


def test_table2_end_to_end_and_figures_reuse_its_runs(tmp_path):
    exp = EXPERIMENTS.get("table2")
    s = exp.settings(runs=2, iters=4)
    csv_path, md_path = run_campaign(exp, s, tmp_path, SerialExecutor(), progress=False)
    with csv_path.open() as handle:
        reader = csv.DictReader(handle)
        assert tuple(reader.fieldnames) == table2.CSV_COLUMNS
        rows = list(reader)
    assert [(r["map"], r["method"]) for r in rows] == [
        (m, k) for m in ("m1", "m2") for k in (*heading_runs.METHODS, "iaco-mean", "exact")
    ]
    for r in rows:
        assert float(r["J"]) <= float(r["J_exact"]) + 1e-12
    assert "| m2 | iaco |" in md_path.read_text()
    for name in ("fig8", "fig9"):  # fig7 is the same code on m1
        fig = EXPERIMENTS.get(name)
        (png,) = run_campaign(fig, s, tmp_path, NoExecutor(), progress=False)
        assert png.read_bytes()[:8] == PNG
    with ResultStore(tmp_path, heading_runs.NAMESPACE, s) as store:
        assert len(store.done_keys()) == 2 * 5 * 2


def test_fig6_varies_one_parameter_at_a_time(tmp_path, monkeypatch):
    specs = fig6.runs(EXPERIMENTS.get("fig6").settings(runs=2))
    assert len(specs) == 3 * 5 * 2
    monkeypatch.setattr(fig6, "VALUES", {"alpha": ("1", "3")})
    exp = EXPERIMENTS.get("fig6")
    s = exp.settings(runs=2, iters=3)
    csv_path, png = run_campaign(exp, s, tmp_path, SerialExecutor(), progress=False)
    rows = list(csv.DictReader(csv_path.open()))
    assert [(r["parameter"], r["value"]) for r in rows] == [("alpha", "1"), ("alpha", "3")]
    for r in rows:
        assert 0 <= float(r["mean_gap_pct"]) and int(r["hits"]) <= 2
    assert png.read_bytes()[:8] == PNG
