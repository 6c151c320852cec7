"""Tables 3-5 and Fig. 10: statistics against hand oracles, the paper's numbers, shared runs."""

from __future__ import annotations

import csv
import re
import statistics
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import ranksums

from vastpath.experiments import EXPERIMENTS
from vastpath.experiments import table3 as t3
from vastpath.experiments.comparison import (
    comparison_rows,
    rows_csv,
    rows_markdown,
)
from vastpath.experiments.curves import mean_curve
from vastpath.experiments.function_suite import OptimRun
from vastpath.experiments.paper_values import POP_SIZE, TABLE4, TABLE5
from vastpath.runs import run_campaign
from vastpath.runs.executors import ProcessExecutor, SerialExecutor
from vastpath.runs.store import ResultStore


def fake_results(finals: dict[tuple[str, str], list[float]]):
    return [
        (OptimRun(function, algorithm, POP_SIZE, i), {"f": f, "nfev": 100 + i, "nit": 10})
        for (function, algorithm), values in finals.items()
        for i, f in enumerate(values)
    ]


def test_comparison_rows_match_hand_statistics_and_ranksums():
    amdbo = [0.1, 0.2, 0.15, 0.05, 0.12]
    dbo = [1.0, 2.0, 1.5, 0.9, 3.0]
    igwo = [0.11, 0.21, 0.14, 0.06, 0.13]
    paper = {"F1": {"dbo": ("1", "2", "3"), "igwo": ("4", "5", "6"), "amdbo": ("7", "8", "9")}}
    results = fake_results({("F1", "dbo"): dbo, ("F1", "igwo"): igwo, ("F1", "amdbo"): amdbo})
    rows = comparison_rows(results, ["F1"], ["dbo", "igwo", "amdbo"], paper)
    by = {r.algorithm: r for r in rows}
    for name, values in {"dbo": dbo, "igwo": igwo, "amdbo": amdbo}.items():
        assert by[name].ave == pytest.approx(statistics.fmean(values), rel=1e-15)
        assert by[name].best == min(values)
        assert by[name].std == pytest.approx(statistics.stdev(values), rel=1e-12)  # ddof=1
        assert by[name].nfev == 102
    assert by["dbo"].p_value == ranksums(amdbo, dbo).pvalue
    assert by["dbo"].verdict == "AMDBO better"
    assert by["igwo"].verdict == "no significant difference"
    assert by["amdbo"].p_value is None
    worse = comparison_rows(
        fake_results({("F1", "dbo"): amdbo, ("F1", "amdbo"): dbo}), ["F1"], ["dbo", "amdbo"], paper
    )
    assert worse[0].verdict == "AMDBO worse"


def test_round_off_differences_are_ties_but_tiny_values_are_not():
    camel = -1.031628453489877
    paper = {"F": {"dbo": ("", "", ""), "amdbo": ("", "", "")}}
    cases = [
        ([camel] * 6, [camel + 2e-16] * 6, "equal within round-off"),  # p < 0.05 all the same
        ([0.0] * 6, [0.0] * 6, "equal within round-off"),
        ([0.0] * 6, [1e-84] * 6, "AMDBO better"),  # F1-like: tiny is not round-off
    ]
    for amdbo, dbo, verdict in cases:
        results = fake_results({("F", "dbo"): dbo, ("F", "amdbo"): amdbo})
        row = comparison_rows(results, ["F"], ["dbo", "amdbo"], paper)[0]
        assert row.verdict == verdict
        assert (row.p_value < 0.05) == (dbo != amdbo)


def test_csv_has_exactly_the_columns_and_markdown_names_budget_and_ddof():
    results = fake_results({("F1", "dbo"): [1.0, 2.0], ("F1", "amdbo"): [0.5, 0.25]})
    paper = {"F1": {"dbo": ("1.59E-109", "b", "c"), "amdbo": ("d", "e", "f")}}
    rows = comparison_rows(results, ["F1"], ["dbo", "amdbo"], paper)
    table = list(csv.reader(rows_csv(rows).splitlines()))
    assert table[0] == ["function", "algorithm", "ave", "best", "std", "paper_ave",
                        "paper_best", "paper_std", "p_value"]  # fmt: skip
    dbo, amdbo = ({k: v for k, v in zip(table[0], row, strict=True)} for row in table[1:])
    assert (dbo["function"], dbo["algorithm"], amdbo["algorithm"]) == ("F1", "dbo", "amdbo")
    assert [float(dbo[k]) for k in ("ave", "best", "std")] == [1.5, 1.0, 0.5**0.5]  # ddof=1
    assert [float(amdbo[k]) for k in ("ave", "best")] == [0.375, 0.25]
    assert float(amdbo["std"]) == pytest.approx(0.125 * 2**0.5, rel=1e-15)
    assert (dbo["paper_ave"], dbo["paper_best"], dbo["paper_std"]) == ("1.59E-109", "b", "c")
    assert float(dbo["p_value"]) == ranksums([1.0, 2.0], [0.5, 0.25]).pvalue
    assert amdbo["p_value"] == ""  # AMDBO is the reference of the test
    s = EXPERIMENTS.get("table4").settings(runs=2, iters=20, budget="evals")
    text = rows_markdown("Table 4", rows, s)
    assert "600 function evaluations per run" in text and "ddof=1" in text


def paper_rows(text: str, title: str, algorithms: tuple[str, ...]) -> dict:
    """Table 4 or 5 parsed from the paper's text."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(title))
    table: dict = {}
    function = ""
    for line in lines[start + 3 :]:
        cells = line.split("\t")
        if len(cells) != 6:
            break
        function = cells[0].replace("F_", "F") or function
        index = ("AVE", "BEST", "STD").index(cells[1])
        for algorithm, value in zip(algorithms, cells[2:], strict=True):
            table.setdefault(function, {}).setdefault(algorithm, ["", "", ""])[index] = value
    return {f: {a: tuple(v) for a, v in row.items()} for f, row in table.items()}


def test_paper_values_are_copied_exactly(paper_text):
    assert paper_rows(paper_text, "Table 4.", ("dbo", "ssa", "igwo", "amdbo")) == TABLE4
    assert paper_rows(paper_text, "Table 5.", ("dbo1", "dbo2", "dbo3", "amdbo")) == TABLE5


def test_printed_precision_check():
    assert t3.agrees_to_printed_precision("-12569.5", -12569.486618)
    assert t3.agrees_to_printed_precision("1", 0.998003837794449)
    assert not t3.agrees_to_printed_precision("1.0316285", -1.031628453489877)
    assert not t3.agrees_to_printed_precision("0.998", 0.9974)


def test_table3_evaluates_every_function_at_its_minimiser(tmp_path):
    exp = EXPERIMENTS.get("table3")
    run_campaign(exp, exp.settings(), tmp_path, SerialExecutor(), progress=False)
    rows = {r["function"]: r for r in csv.DictReader((tmp_path / "table3.csv").open())}
    assert list(rows) == ["F1", "F2", "F3", "F4", "F5", "F6"]
    for r in rows.values():
        assert int(r["dimension"]) == int(r["paper_dimension"])
        assert f"[{float(r['lower']):g}, {float(r['upper']):g}]" == r["paper_search_space"]
        assert float(r["value_at_minimiser"]) == pytest.approx(float(r["optimum"]), rel=1e-9)
    assert rows["F6"]["paper_value_agrees"] == "False"  # the paper drops the minus sign
    assert rows["F3"]["paper_value_agrees"] == "True"


def test_table3_minimisers_are_local_minima():
    from vastpath.optim import FUNCTIONS

    rng = np.random.default_rng(3)
    for name in t3.FUNCTIONS:
        problem = FUNCTIONS.get(name)
        x = t3.minimiser(name, problem.dim)
        near = problem.clip(x + rng.normal(scale=1e-3, size=(200, problem.dim)))
        assert np.all(problem.func(near) >= problem.func(x[None])[0] - 1e-12)


def test_table3_refuses_a_value_that_misses_the_optimum(monkeypatch):
    monkeypatch.setattr(t3, "minimiser", lambda name, dim: np.full(dim, 0.5))
    with pytest.raises(ValueError, match="F2: f"):
        t3.execute(t3.FunctionCheck("F2"), None, None)


def test_mean_curve_by_iterations_and_by_evaluations():
    records = [
        {"history": [5.0, 3.0, 1.0], "history_nfev": [10, 20, 30]},
        {"history": [4.0, 2.0], "history_nfev": [15, 25]},
    ]
    x, y = mean_curve(records, "iterations")
    assert x.tolist() == [1, 2, 3] and y.tolist() == [4.5, 2.5, 1.5]
    x, y = mean_curve(records, "evals")
    assert x[0] == 15 and x[-1] == 30
    assert y[0] == 4.5 and y[-1] == 1.5  # (5 + 4) / 2 at 15; (1 + 2) / 2 at 30: run 2 holds 2
    assert y[(x >= 20) & (x < 25)] == pytest.approx(3.5)  # (3 + 4) / 2: run 2 still at 4


class NoExecutor:
    """Fails if anything is left to compute."""

    workers = 1

    def __enter__(self):
        raise AssertionError("a run was recomputed")

    def __exit__(self, *exc):
        return None


def test_fig10_and_table5_reuse_the_stored_runs(tmp_path):
    table4, table5, fig10 = (EXPERIMENTS.get(n) for n in ("table4", "table5", "fig10"))
    s = table4.settings(runs=2, iters=15)
    run_campaign(table4, s, tmp_path, SerialExecutor(), progress=False)
    (png,) = run_campaign(fig10, s, tmp_path, NoExecutor(), progress=False)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with ResultStore(tmp_path, fig10.namespace, s) as store:
        before = store.done_keys()
    run_campaign(table5, s, tmp_path, SerialExecutor(), progress=False)
    with ResultStore(tmp_path, fig10.namespace, s) as store:
        added = store.done_keys() - before
    assert len(before) == 6 * 4 * 2
    assert len(added) == 3 * 3 * 2  # AMDBO's F2, F4, F6 runs came from table4
    assert all("algorithm=amdbo" not in key for key in added)


def test_optimiser_runs_agree_between_serial_and_process(tmp_path):
    table5 = EXPERIMENTS.get("table5")
    s = table5.settings(runs=2, iters=10)
    run_campaign(table5, s, tmp_path / "serial", SerialExecutor(), progress=False)
    run_campaign(table5, s, tmp_path / "process", ProcessExecutor(2), progress=False)
    serial = (tmp_path / "serial/table5.csv").read_text()
    assert serial == (tmp_path / "process/table5.csv").read_text()
    assert len(serial.splitlines()) == 1 + 3 * 4


def test_evaluation_budget_is_equal_and_never_exceeded(tmp_path):
    table5 = EXPERIMENTS.get("table5")
    s = table5.settings(runs=2, iters=12, budget="evals")
    run_campaign(table5, s, tmp_path, SerialExecutor(), progress=False)
    with ResultStore(tmp_path, table5.namespace, s) as store:
        keys = sorted(store.done_keys())
        records = dict(zip(keys, store.records(keys), strict=True))
    assert all(r["nfev"] <= POP_SIZE * 12 for r in records.values())
    nit = {re.search("algorithm=(\\w+)", k)[1]: r["nit"] for k, r in records.items()}
    assert nit["dbo1"] > nit["dbo2"]  # reverse learning pays for its extra evaluations
    assert "360 function evaluations per run" in (tmp_path / "table5_evals.md").read_text()
    assert not (tmp_path / "table5.md").exists()  # the iteration-budget table keeps its name


def stored_records(out: Path, namespace: str, s) -> dict:
    with ResultStore(out, namespace, s) as store:
        keys = sorted(store.done_keys())
        return dict(zip(keys, store.records(keys), strict=True))


def test_batched_runs_are_stored_apart_name_their_stream_and_never_mix(tmp_path, capsys):
    """``--executor batched``: records in ``functions@batched-v1`` with ``stream``; a rerun
    computes nothing; the process executor afterwards recomputes every run in its own stream
    (and says so) instead of reusing the batched ones."""
    from vastpath.runs.executors import BatchedExecutor

    exp = EXPERIMENTS.get("table4")
    s = exp.settings(runs=2, iters=6)
    batched = BatchedExecutor(SerialExecutor())
    run_campaign(exp, s, tmp_path, batched, progress=False)
    records = stored_records(tmp_path, "functions@batched-v1", s)
    assert len(records) == 48 and {r["stream"] for r in records.values()} == {"batched-v1"}
    assert stored_records(tmp_path, "functions", s) == {}
    run_campaign(exp, s, tmp_path, batched, progress=False)
    assert stored_records(tmp_path, "functions@batched-v1", s) == records
    capsys.readouterr()
    run_campaign(exp, s, tmp_path, SerialExecutor(), progress=False)
    assert "48 runs of table4 are stored under 'functions@batched-v1'" in capsys.readouterr().err
    single = stored_records(tmp_path, "functions", s)
    assert set(single) == set(records) and {r["stream"] for r in single.values()} == {"single"}
    assert all(single[k]["f"] != records[k]["f"] for k in records if "F6" not in k)


def test_batched_records_depend_only_on_the_run(tmp_path):
    """A batched run's record is the same whether its cell is computed at once or resumed in
    parts (other batch sizes), and on a process pool."""
    from vastpath.runs.executors import BatchedExecutor

    exp = EXPERIMENTS.get("table5")
    whole = exp.settings(runs=4, iters=5)
    run_campaign(exp, whole, tmp_path / "whole", BatchedExecutor(SerialExecutor()), progress=False)
    run_campaign(exp, exp.settings(runs=1, iters=5), tmp_path / "parts",
                   BatchedExecutor(SerialExecutor()), progress=False)  # fmt: skip
    run_campaign(exp, whole, tmp_path / "parts", BatchedExecutor(ProcessExecutor(2)),
                   progress=False)  # fmt: skip
    a = stored_records(tmp_path / "whole", "functions@batched-v1", whole)
    b = stored_records(tmp_path / "parts", "functions@batched-v1", whole)
    assert a == b and len(a) == 48
    assert (tmp_path / "whole/table5.csv").read_bytes() == (
        tmp_path / "parts/table5.csv"
    ).read_bytes()


def test_batched_stream_name_matches_the_optimisers():
    from vastpath.experiments.function_suite import BATCH_STREAM
    from vastpath.optim.batch import STREAM

    assert BATCH_STREAM == STREAM
