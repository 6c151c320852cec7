"""Optimisers on the test functions F1-F6 (Sec. 4.2): the runs and the comparison tables.

Tables 4 and 5 and Fig. 10 all declare :class:`OptimRun` runs in the one store namespace
``functions``, so a run (function, algorithm, pop, index) is computed once for all of them.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vastpath.atomic import write_text
from vastpath.experiments.experiment import Experiment, Record, Settings
from vastpath.experiments.runner import register_batching

if TYPE_CHECKING:
    from vastpath.optim import OptimizeResult

NAMESPACE = "functions"
POP_SIZE = 30
"""Population of every algorithm in Tables 4 and 5."""
REFERENCE = "amdbo"
"""The algorithm every other one is tested against."""
DDOF = 1
"""STD is the sample standard deviation of the final values."""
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


@dataclass(frozen=True)
class OptimRun:
    """One run of ``algorithm`` on test function ``function``."""

    function: str
    algorithm: str
    pop: int
    index: int


def optim_runs(
    functions: Sequence[str], algorithms: Sequence[str], settings: Settings
) -> list[OptimRun]:
    """``settings.runs`` runs of every algorithm on every function."""
    return [
        OptimRun(function, algorithm, POP_SIZE, index)
        for function in functions
        for algorithm in algorithms
        for index in range(settings.runs)
    ]


def execute(spec: OptimRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """Minimise one function with one algorithm; budget ``iters`` iterations or pop x iters
    evaluations. Returns the final value, the cost and the best-so-far history."""
    from vastpath.optim import FUNCTIONS, minimize

    result = minimize(
        FUNCTIONS.get(spec.function),
        spec.algorithm,
        pop_size=spec.pop,
        rng=seed,
        **_budget(spec, settings),
    )
    return _record(result, SINGLE_STREAM)


SINGLE_STREAM = "single"
"""Stream name in the records of single runs (``minimize``, the reference codes' draws)."""


def _budget(spec: OptimRun, settings: Settings) -> dict[str, int]:
    if settings.budget == "iterations":
        return {"max_iter": settings.iters}
    return {"max_evals": spec.pop * settings.iters}


def _record(result: OptimizeResult, stream: str) -> Record:
    return {
        "f": float(result.f),
        "nfev": int(result.nfev),
        "nit": int(result.nit),
        "history": np.asarray(result.history, float).tolist(),
        "history_nfev": np.asarray(result.history_nfev, int).tolist(),
        "stream": stream,
    }


def execute_batch(
    specs: Sequence[OptimRun], settings: Settings, seeds: Sequence[np.random.SeedSequence]
) -> list[Record]:
    """The runs ``specs`` (one function, algorithm and population) as one batch
    (``vastpath.optim.minimize_batch``), each seeded by its own seed; an algorithm without a
    batched form runs one by one (``execute``)."""
    from vastpath.optim import BATCHED, FUNCTIONS, minimize_batch

    first = specs[0]
    if first.algorithm not in BATCHED:
        return [execute(spec, settings, seed) for spec, seed in zip(specs, seeds, strict=True)]
    results = minimize_batch(
        FUNCTIONS.get(first.function),
        first.algorithm,
        seeds,
        pop_size=first.pop,
        **_budget(first, settings),
    )
    return [_record(result, BATCH_STREAM) for result in results]


def batch_group(spec: OptimRun) -> tuple[str, str, int]:
    """Runs batched together: same function, algorithm and population."""
    return spec.function, spec.algorithm, spec.pop


BATCH_STREAM = "batched-v1"
"""``vastpath.optim.batch.STREAM``, named here so that importing the experiments does not import
the optimisers."""


def run_cost(spec: OptimRun) -> float:
    """Rough relative cost of one run: evaluations per iteration times (dimension + 5)."""
    from vastpath.optim import ALGORITHMS, FUNCTIONS

    algorithm = ALGORITHMS.get(spec.algorithm)
    per_iter = algorithm.evals_per_iter(spec.pop, **algorithm.options)
    return per_iter * (FUNCTIONS.get(spec.function).dim + 5)


register_batching(execute, execute_batch, batch_group, stream=BATCH_STREAM, cost=run_cost)


def group_records(
    results: Sequence[tuple[OptimRun, Record]],
) -> dict[tuple[str, str], list[Record]]:
    """Records by (function, algorithm), runs in index order."""
    groups: dict[tuple[str, str], list[Record]] = {}
    for spec, record in sorted(results, key=lambda item: item[0].index):
        groups.setdefault((spec.function, spec.algorithm), []).append(record)
    return groups


@dataclass(frozen=True)
class Row:
    """One (function, algorithm) line of a comparison table."""

    function: str
    algorithm: str
    ave: float
    best: float
    std: float
    paper: tuple[str, str, str]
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
    results: Sequence[tuple[OptimRun, Record]],
    functions: Sequence[str],
    algorithms: Sequence[str],
    paper: Mapping[str, Mapping[str, tuple[str, str, str]]],
) -> list[Row]:
    """AVE, BEST, STD of the final values and the rank-sum p-value of REFERENCE vs each."""
    from scipy.stats import ranksums

    groups = group_records(results)
    rows = []
    for function in functions:
        reference = np.array([r["f"] for r in groups[function, REFERENCE]])
        for algorithm in algorithms:
            records = groups[function, algorithm]
            finals = np.array([r["f"] for r in records])
            p_value = statistic = None
            if algorithm != REFERENCE:
                test = ranksums(reference, finals)
                p_value, statistic = float(test.pvalue), float(test.statistic)
            pooled = np.concatenate([reference, finals])
            tied = bool(np.ptp(pooled) <= TIE_RTOL * np.max(np.abs(pooled)))
            rows.append(
                Row(
                    function=function,
                    algorithm=algorithm,
                    ave=float(np.mean(finals)),
                    best=float(np.min(finals)),
                    std=float(np.std(finals, ddof=DDOF)) if finals.size > DDOF else float("nan"),
                    paper=paper[function][algorithm],
                    p_value=p_value,
                    statistic=statistic,
                    tied=tied,
                    nfev=float(np.mean([r["nfev"] for r in records])),
                    nit=float(np.mean([r["nit"] for r in records])),
                )
            )
    return rows


def rows_csv(rows: Sequence[Row]) -> str:
    """The CSV of ``CSV_COLUMNS``: our values in full precision, the paper's as printed."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in rows:
        p_value = "" if row.p_value is None else repr(row.p_value)
        ours = [repr(row.ave), repr(row.best), repr(row.std)]
        writer.writerow([row.function, row.algorithm, *ours, *row.paper, p_value])
    return buffer.getvalue()


def _g(value: float) -> str:
    return f"{value:.4g}"


def rows_markdown(title: str, rows: Sequence[Row], settings: Settings) -> str:
    """Our values beside the paper's, with the budget, the statistics used and a verdict."""
    if settings.budget == "iterations":
        budget = f"{settings.iters} iterations per run (as the paper)"
    else:
        budget = f"{POP_SIZE * settings.iters} function evaluations per run (pop x iters)"
    lines = [
        f"# {title}: ours beside the paper's",
        "",
        f"Budget: {budget}; population {POP_SIZE}; {settings.runs} runs; base seed "
        f"{settings.seed}.",
        "",
        f"AVE = mean, BEST = minimum, STD = standard deviation with ddof={DDOF} (sample) of the "
        "final best values. p = two-sided Wilcoxon rank-sum test (scipy.stats.ranksums) of "
        f"{REFERENCE.upper()}'s final values against that algorithm's; the verdict uses "
        f"p < {ALPHA} and the sign of the statistic (minimisation), except that two samples "
        f"spread over less than {TIE_RTOL:g} (relative) are called equal within round-off "
        "whatever p says. evals and iters are the "
        "mean spent per run. A run is keyed by (function, algorithm, population, index) and "
        "seeded by that key, so Tables 4 and 5 and Fig. 10 share the runs they have in common.",
        "",
        "| F | algorithm | AVE | paper AVE | BEST | paper BEST | STD | paper STD | p "
        f"| {REFERENCE.upper()} vs it | evals | iters |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        p_value = "" if row.p_value is None else f"{row.p_value:.3g}"
        lines.append(
            f"| {row.function} | {row.algorithm.upper()} | {_g(row.ave)} | {row.paper[0]} "
            f"| {_g(row.best)} | {row.paper[1]} | {_g(row.std)} | {row.paper[2]} | {p_value} "
            f"| {row.verdict} | {row.nfev:.0f} | {row.nit:.0f} |"
        )
    lines += ["", f"## {REFERENCE.upper()} against each algorithm", ""]
    for algorithm in dict.fromkeys(row.algorithm for row in rows if row.p_value is not None):
        verdicts: dict[str, list[str]] = {}
        for row in rows:
            if row.algorithm == algorithm:
                verdicts.setdefault(row.verdict, []).append(row.function)
        said = "; ".join(f"{v} on {', '.join(fs)}" for v, fs in verdicts.items())
        lines.append(f"- vs {algorithm.upper()}: {said}.")
    return "\n".join(lines) + "\n"


def comparison_experiment(
    name: str,
    title: str,
    description: str,
    functions: Sequence[str],
    algorithms: Sequence[str],
    paper: Mapping[str, Mapping[str, tuple[str, str, str]]],
) -> Experiment:
    """A table like Table 4 or 5: ``<name>.csv`` and ``<name>.md`` from the shared runs
    (``<name>_evals.*`` under the evaluation budget)."""

    def runs(settings: Settings) -> list[OptimRun]:
        return optim_runs(functions, algorithms, settings)

    def summarize(
        settings: Settings, results: Sequence[tuple[OptimRun, Record]], out: Path
    ) -> list[Path]:
        rows = comparison_rows(results, functions, algorithms, paper)
        return [
            write_text(out / f"{name}{settings.budget_suffix}.csv", rows_csv(rows)),
            write_text(
                out / f"{name}{settings.budget_suffix}.md", rows_markdown(title, rows, settings)
            ),
        ]

    return Experiment(
        name=name,
        description=description,
        runs=runs,
        execute=execute,
        summarize=summarize,
        store=NAMESPACE,
    )
