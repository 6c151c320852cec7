"""Table 3: the test functions, their dimension, bounds and optimum, each evaluated at its
known minimiser (a value that misses the declared optimum is an error)."""

from __future__ import annotations

from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path

import numpy as np

from vastpath.experiments import report
from vastpath.experiments.experiment import register
from vastpath.experiments.paper_values import TABLE3
from vastpath.runs.campaign import Campaign, Record, Results, Settings

FUNCTIONS = ("F1", "F2", "F3", "F4", "F5", "F6")
RTOL = 1e-9
"""Relative tolerance of f(x*) against the declared optimum."""

CSV_COLUMNS = (
    "function",
    "definition",
    "dimension",
    "lower",
    "upper",
    "optimum",
    "minimiser",
    "value_at_minimiser",
    "paper_dimension",
    "paper_search_space",
    "paper_value",
    "paper_value_agrees",
)


def minimiser(name: str, dim: int) -> np.ndarray:
    """The known global minimiser of a test function (one of the two, for F6), to the digits
    needed to reach the optimum within RTOL."""
    from vastpath.optim.functions import SCHWEFEL_X

    points = {
        "F1": np.zeros(dim),
        "F2": np.ones(dim),
        "F3": np.full(dim, SCHWEFEL_X),
        "F4": np.zeros(dim),
        # near the (-32, -32) foxhole, not on it: f(-32, -32) = 0.998003838818649
        "F5": np.array([-31.978336, -31.978338]),
        "F6": np.array([0.08984201368301331, -0.7126564032704135]),
    }
    return points[name]


def agrees_to_printed_precision(printed: str, value: float) -> bool:
    """Whether ``value`` rounds to ``printed`` (within half a unit of its last digit)."""
    exponent = Decimal(printed).as_tuple().exponent
    assert isinstance(exponent, int)
    return abs(float(printed) - value) <= 0.5 * 10.0**exponent


def _point_text(x: np.ndarray) -> str:
    if x.size > 2 and np.all(x == x[0]):
        return f"{float(x[0])!r} in all {x.size} coordinates"
    return "(" + ", ".join(repr(float(v)) for v in x) + ")"


@dataclass(frozen=True)
class FunctionCheck:
    """Evaluate one test function at its known minimiser."""

    function: str


def runs(settings: Settings) -> list[FunctionCheck]:
    return [FunctionCheck(name) for name in FUNCTIONS]


def execute(spec: FunctionCheck, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """f(x*), checked against the declared optimum (a miss is a ValueError)."""
    from vastpath.optim import FUNCTIONS as PROBLEMS

    problem = PROBLEMS.get(spec.function)
    x = minimiser(spec.function, problem.dim)
    value = float(problem.func(x[None, :])[0])
    if problem.optimum is None or not np.isclose(value, problem.optimum, rtol=RTOL, atol=0):
        raise ValueError(
            f"{spec.function}: f(x*) = {value!r} but the declared optimum is {problem.optimum!r}"
        )
    return {
        "dimension": problem.dim,
        "lower": float(problem.lower.min()),
        "upper": float(problem.upper.max()),
        "optimum": problem.optimum,
        "minimiser": _point_text(x),
        "value_at_minimiser": value,
    }


def table_rows(results: Results[FunctionCheck]) -> list[dict[str, object]]:
    """One row per function: our record beside the paper's Table 3 entry."""
    table = []
    for spec, record in results:
        definition, paper_dim, paper_space, paper_value = TABLE3[spec.function]
        table.append(
            {
                "function": spec.function,
                "definition": definition,
                **record,
                "paper_dimension": paper_dim,
                "paper_search_space": paper_space,
                "paper_value": paper_value,
                "paper_value_agrees": agrees_to_printed_precision(
                    paper_value, record["value_at_minimiser"]
                ),
            }
        )
    return table


def _cells(r: dict[str, object]) -> list[object]:
    return [r["function"], f"${r['definition']}$", r["dimension"],
            f"[{r['lower']:g}, {r['upper']:g}]", repr(r["optimum"]), r["minimiser"],
            repr(r["value_at_minimiser"]), r["paper_dimension"], r["paper_search_space"],
            r["paper_value"], "yes" if r["paper_value_agrees"] else "no"]  # fmt: skip


def summarize(settings: Settings, results: Results[FunctionCheck], out: Path) -> list[Path]:
    """Write ``table3.csv`` and ``table3.md``."""
    table = table_rows(results)
    header = ["F", "definition (paper)", "dim", "bounds", "optimum", "x*", "f(x*)",
              "paper dim", "paper space", "paper value", "agrees"]  # fmt: skip
    markdown = report.markdown_text(
        [
            "# Table 3: test functions, ours beside the paper's",
            "",
            "f(x*) is each function evaluated at its known minimiser x*; it must equal the "
            f"declared optimum to rtol {RTOL} or the table is not written. 'agrees' says "
            "whether the paper's printed value rounds to f(x*).",
            "",
            *report.markdown_table(header, (_cells(r) for r in table)),
        ]
    )
    return report.write_tables(out, "table3", report.csv_text(table, CSV_COLUMNS), markdown)


DESCRIPTION = "Test functions F1-F6: bounds, optimum, value at the known minimiser"
register(Campaign("table3", DESCRIPTION, runs, execute, summarize, 1, 1))
