"""Tables and statistics of the experiments: runs grouped, mean and sample std, CSV and
Markdown tables written atomically, our values beside the paper's.

Every experiment writes its tables through this module, so all of them agree on the
statistics (numpy's, ``ddof=1``), on the CSV dialect (pandas, ``\\n`` line ends, ``nan`` for
a missing number) and on the Markdown layout.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vastpath.atomic import write_text
from vastpath.runs.campaign import Record, Results

DDOF = 1
"""Standard deviations are sample standard deviations over the runs."""


def grouped(results: Results[Any], key: Callable[[Any], Hashable]) -> dict[Any, list[Record]]:
    """Records by ``key(spec)``, each group's runs in index order (specs without an
    ``index`` field keep their order)."""
    groups: dict[Any, list[Record]] = {}
    for spec, record in sorted(results, key=lambda item: getattr(item[0], "index", 0)):
        groups.setdefault(key(spec), []).append(record)
    return groups


def column(records: Iterable[Record], name: str) -> np.ndarray:
    """The values of field ``name`` over ``records``, as an array."""
    return np.array([r[name] for r in records])


def sample_std(values: np.ndarray, alone: float = float("nan")) -> float:
    """Sample standard deviation (``ddof=1``); ``alone`` for fewer than two values."""
    return float(np.std(values, ddof=DDOF)) if np.size(values) > DDOF else alone


def mean_std(values: np.ndarray, alone: float = float("nan")) -> tuple[float, float]:
    """Mean and :func:`sample_std` of ``values``."""
    return float(np.mean(values)), sample_std(values, alone)


def hits(values: np.ndarray, optimum: float | np.ndarray, tol: float = 1e-12) -> int:
    """How many of ``values`` (maximised) reach ``optimum`` within ``tol``."""
    return int(np.sum(values >= optimum - tol))


def plus_minus(mean: float, std: float, fmt: str, keep_nan: bool = False) -> str:
    """``mean ± std`` in format ``fmt``; the mean alone where the std is NaN, unless
    ``keep_nan``."""
    spread = "" if np.isnan(std) and not keep_nan else f" ± {std:{fmt}}"
    return f"{mean:{fmt}}{spread}"


def csv_text(rows: Sequence[Mapping[str, Any]], columns: Sequence[str] | None = None) -> str:
    """CSV of ``rows`` (``columns`` in that order, default every key of the rows in order of
    first appearance); a float is written in full precision, a NaN as ``nan``."""
    import pandas as pd

    if columns is None:
        columns = list(dict.fromkeys(key for row in rows for key in row))
    frame = pd.DataFrame.from_records([[row[c] for c in columns] for row in rows], columns=columns)
    return frame.to_csv(index=False, lineterminator="\n", na_rep="nan")


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> list[str]:
    """The lines of a Markdown table: ``header``, the rule, one line per row."""
    return [
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
        *("| " + " | ".join(str(cell) for cell in row) + " |" for row in rows),
    ]


def beside_paper(names: Sequence[str]) -> list[str]:
    """Header cells of the side-by-side layout: each name, then ``paper <name>``."""
    return [cell for name in names for cell in (name, f"paper {name}")]


def interleave(ours: Sequence[object], paper: Sequence[object]) -> list[object]:
    """Row cells of the side-by-side layout: each of ours, then the paper's."""
    return [cell for pair in zip(ours, paper, strict=True) for cell in pair]


def markdown_text(lines: Iterable[str]) -> str:
    """Lines joined into a Markdown document ending in a newline."""
    return "\n".join(lines) + "\n"


def write_tables(out: Path, name: str, csv: str, markdown: str) -> list[Path]:
    """Write ``<name>.csv`` and ``<name>.md`` atomically."""
    return [write_text(out / f"{name}.csv", csv), write_text(out / f"{name}.md", markdown)]
