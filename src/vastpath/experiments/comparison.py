"""The comparison table of Tables 4 and 5: AVE, BEST and STD of the final values, our values
beside the paper's, and the rank-sum test of AMDBO against every other algorithm."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.experiments import report
from vastpath.experiments.function_suite import Cells, OptimRun
from vastpath.experiments.paper_values import POP_SIZE
from vastpath.experiments.run_sets import function_runs
from vastpath.runs.campaign import Campaign, Results, Settings

REFERENCE = "amdbo"
"""The algorithm every other one is tested against."""
ALPHA = 0.05
"""Significance level of the verdict column."""
TIE_RTOL = 1e-9
"""Two samples whose pooled values all lie within this relative spread are called equal: the
rank-sum test would only rank round-off."""

CSV_COLUMNS = (
    "function",
    "algorithm",
    "ave",
    "best",
    "std",
    "paper_ave",
    "paper_best",
    "paper_std",
    "p_value",
)
Paper = Mapping[str, Mapping[str, tuple[str, ...]]]


@dataclass(frozen=True)
class Row:
    """One (function, algorithm) line of a comparison table."""

    function: str
    algorithm: str
    ave: float
    best: float
    std: float
    paper: tuple[str, ...]
    p_value: float | None
    statistic: float | None
    tied: bool
    nfev: float
    nit: float

    @property
    def verdict(self) -> str:
        """How the reference algorithm compares with this one (two-sided rank-sum test)."""
        if self.p_value is None or self.statistic is None:
            return "reference"
        if self.tied:
            return "equal within round-off"
        if self.p_value >= ALPHA:
            return "no significant difference"
        return f"{REFERENCE.upper()} better" if self.statistic < 0 else f"{REFERENCE.upper()} worse"


def comparison_rows(
    results: Results[OptimRun],
    functions: Sequence[str],
    algorithms: Sequence[str],
    paper: Paper,
) -> list[Row]:
    """AVE, BEST, STD of the final values and the rank-sum p-value of REFERENCE vs each."""
    from scipy.stats import ranksums

    groups = report.grouped(results, lambda spec: (spec.function, spec.algorithm))
    rows = []
    for function in functions:
        reference = report.column(groups[function, REFERENCE], "f")
        for algorithm in algorithms:
            records = groups[function, algorithm]
            finals = report.column(records, "f")
            p_value = statistic = None
            if algorithm != REFERENCE:
                test = ranksums(reference, finals)
                p_value, statistic = float(test.pvalue), float(test.statistic)
            pooled = np.concatenate([reference, finals])
            rows.append(
                Row(
                    function=function,
                    algorithm=algorithm,
                    ave=float(np.mean(finals)),
                    best=float(np.min(finals)),
                    std=report.sample_std(finals),
                    paper=paper[function][algorithm],
                    p_value=p_value,
                    statistic=statistic,
                    tied=bool(np.ptp(pooled) <= TIE_RTOL * np.max(np.abs(pooled))),
                    nfev=float(np.mean(report.column(records, "nfev"))),
                    nit=float(np.mean(report.column(records, "nit"))),
                )
            )
    return rows


def rows_csv(rows: Sequence[Row]) -> str:
    """The CSV of ``CSV_COLUMNS``: our values in full precision, the paper's as printed."""
    return report.csv_text(
        [
            dict(zip(CSV_COLUMNS, (row.function, row.algorithm, row.ave, row.best, row.std,
                                   *row.paper, "" if row.p_value is None else repr(row.p_value)),
                     strict=True))
            for row in rows
        ]
    )  # fmt: skip


def _g(value: float) -> str:
    return f"{value:.4g}"


def _cells(row: Row) -> list[object]:
    p_value = "" if row.p_value is None else f"{row.p_value:.3g}"
    ours = [_g(row.ave), _g(row.best), _g(row.std)]
    return [row.function, row.algorithm.upper(), *report.interleave(ours, row.paper), p_value,
            row.verdict, f"{row.nfev:.0f}", f"{row.nit:.0f}"]  # fmt: skip


def _verdicts(rows: Sequence[Row]) -> list[str]:
    """One line per algorithm tested: the functions of each verdict."""
    lines = []
    for algorithm in dict.fromkeys(row.algorithm for row in rows if row.p_value is not None):
        verdicts: dict[str, list[str]] = {}
        for row in rows:
            if row.algorithm == algorithm:
                verdicts.setdefault(row.verdict, []).append(row.function)
        said = "; ".join(f"{v} on {', '.join(fs)}" for v, fs in verdicts.items())
        lines.append(f"- vs {algorithm.upper()}: {said}.")
    return lines


def rows_markdown(title: str, rows: Sequence[Row], settings: Settings) -> str:
    """Our values beside the paper's, with the budget, the statistics used and a verdict."""
    if settings.budget == "iterations":
        budget = f"{settings.iters} iterations per run (as the paper)"
    else:
        budget = f"{POP_SIZE * settings.iters} function evaluations per run (pop x iters)"
    header = ["F", "algorithm", *report.beside_paper(["AVE", "BEST", "STD"]), "p",
              f"{REFERENCE.upper()} vs it", "evals", "iters"]  # fmt: skip
    return report.markdown_text(
        [
            f"# {title}: ours beside the paper's",
            "",
            f"Budget: {budget}; population {POP_SIZE}; {settings.runs} runs; base seed "
            f"{settings.seed}.",
            "",
            f"AVE = mean, BEST = minimum, STD = standard deviation with ddof={report.DDOF} "
            "(sample) of the final best values. p = two-sided Wilcoxon rank-sum test "
            f"(scipy.stats.ranksums) of {REFERENCE.upper()}'s final values against that "
            f"algorithm's; the verdict uses p < {ALPHA} and the sign of the statistic "
            f"(minimisation), except that two samples spread over less than {TIE_RTOL:g} "
            "(relative) are called equal within round-off whatever p says. evals and iters "
            "are the mean spent per run. A run is keyed by (function, algorithm, population, "
            "index) and seeded by that key, so Tables 4 and 5 and Fig. 10 share the runs they "
            "have in common.",
            "",
            *report.markdown_table(header, (_cells(row) for row in rows)),
            "",
            f"## {REFERENCE.upper()} against each algorithm",
            "",
            *_verdicts(rows),
        ]
    )


def comparison_experiment(
    name: str, title: str, description: str, cells: Cells, paper: Paper
) -> Campaign:
    """A table like Table 4 or 5: ``<name>.csv`` and ``<name>.md`` from the shared runs
    (``<name>_evals.*`` under the evaluation budget)."""

    def summarize(settings: Settings, results: Results[OptimRun], out: Path) -> list[Path]:
        rows = comparison_rows(results, cells.functions, cells.algorithms, paper)
        csv, markdown = rows_csv(rows), rows_markdown(title, rows, settings)
        return report.write_tables(out, f"{name}{settings.budget_suffix}", csv, markdown)

    return function_runs(cells).experiment(name, description, summarize)
