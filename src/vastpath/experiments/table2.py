"""Table 2: ACO, GA, IACO and D* Lite heading sequences on the m1 and m2 maps.

The runs are the run set ``headings`` (:mod:`vastpath.experiments.heading_runs`), which Figs.
7-9 share, so they are computed once. The table gives the mean and standard deviation of HL,
HT, HP and J, the exact optimum J (the ``exact`` DP planner) beside them, and the paper's
Table 2 values as printed.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vastpath.experiments import heading_runs, report
from vastpath.experiments.experiment import register
from vastpath.experiments.heading_runs import HeadingRun
from vastpath.experiments.paper_values import TABLE2
from vastpath.experiments.run_sets import RUN_SETS
from vastpath.runs.campaign import Results, Settings

CSV_COLUMNS = ("map", "method", "HL", "HT", "HP", "J", "J_std", "J_exact", "paper_HL",
               "paper_HT", "paper_HP")  # fmt: skip
TERMS = (("HL_km", "HL"), ("HT_rad", "HT"), ("HP", "HP"), ("J", "J"))
"""Record field and column of each averaged term."""


def table_rows(results: Results[HeadingRun]) -> list[dict]:
    """One row per (map, method) and one for the exact optimum of each map."""
    groups = report.grouped(results, lambda spec: (spec.map, spec.method))
    rows = []
    for name in heading_runs.MAPS:
        exact = heading_runs.exact_record(name)
        for method in (*heading_runs.METHODS, *heading_runs.VARIANTS, "exact"):
            records = groups.get((name, method), [exact] if method == "exact" else [])
            if not records:
                continue
            row: dict = {"map": name, "method": method, "runs": len(records)}
            for field, term in TERMS:
                row[term], row[f"{term}_std"] = report.mean_std(report.column(records, field))
            row["J_exact"] = exact["J"]
            row["hits"] = report.hits(report.column(records, "J"), exact["J"])
            row["evaluations"] = float(np.mean(report.column(records, "evaluations")))
            row["paper"] = TABLE2[name].get(method, ("", "", ""))
            rows.append(row)
    return rows


def rows_csv(rows: Sequence[dict]) -> str:
    """Our means in full precision beside the paper's values as printed."""
    ours = ("map", "method", "HL", "HT", "HP", "J", "J_std", "J_exact")
    return report.csv_text(
        [dict(zip(CSV_COLUMNS, (*(row[c] for c in ours), *row["paper"]), strict=True))
         for row in rows]
    )  # fmt: skip


def _cells(row: dict) -> list[object]:
    ours = [report.plus_minus(row[c], row[f"{c}_std"], f".{d}f") for c, d in
            (("HL", 1), ("HT", 3), ("HP", 3))]  # fmt: skip
    return [row["map"], row["method"], *report.interleave(ours, row["paper"]),
            report.plus_minus(row["J"], row["J_std"], ".4f"), f"{row['J_exact']:.4f}",
            f"{row['hits']}/{row['runs']}", f"{row['evaluations']:.0f}"]  # fmt: skip


def rows_markdown(rows: Sequence[dict], settings: Settings) -> str:
    """Our means ± std beside the paper's values, with the exact optimum and its hits."""
    header = ["map", "method", *report.beside_paper(["HL", "HT", "HP"]), "J", "J_exact",
              "hits", "evals"]  # fmt: skip
    return report.markdown_text(
        [
            "# Table 2: heading sequences, ours beside the paper's",
            "",
            f"{settings.runs} seeded runs per method and map, {settings.iters} iterations, base "
            f"seed {settings.seed}; mean ± sample std (ddof={report.DDOF}). HL = course length "
            "(km), HT = sum of heading changes (rad), HP = mean P of the sequence, J = Eq. 13. "
            "J_exact is the true optimum (DP); hits = runs whose J reaches it. The maps are "
            "those the layer-1 stage of `vastpath plan` leaves for the built-in scenarios `m1` "
            "and `m2` (its rings, sectors, any adaptation, and the sub-regions the passability "
            "check blocked), not the paper's (its maps are not published), so only the ranking "
            "of the methods can be compared with the paper's values.",
            "",
            *report.markdown_table(header, (_cells(row) for row in rows)),
        ]
    )


def summarize(settings: Settings, results: Results[HeadingRun], out: Path) -> list[Path]:
    """Write ``table2.csv`` and ``table2.md``."""
    rows = table_rows(results)
    return report.write_tables(out, "table2", rows_csv(rows), rows_markdown(rows, settings))


DESCRIPTION = "Table 2: ACO, GA, IACO, D* Lite heading sequences on m1 and m2 vs the optimum"
register(RUN_SETS["headings"].experiment("table2", DESCRIPTION, summarize))
