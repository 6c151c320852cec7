"""Fig. 9: mean best-so-far J per iteration of GA, ACO and IACO on m1 and m2.

Declares Table 2's runs of those methods and of IACO with mean pooling (the run set
``headings``); the exact optimum is drawn as a dashed line.
"""

from __future__ import annotations

from pathlib import Path

from vastpath.experiments import report
from vastpath.experiments.curves import mean_curve
from vastpath.experiments.experiment import register
from vastpath.experiments.heading_runs import MAPS, HeadingRun, exact_record
from vastpath.experiments.run_sets import RUN_SETS
from vastpath.runs.campaign import Results, Settings

METHODS = ("ga", "aco", "iaco", "iaco-mean")


def summarize(settings: Settings, results: Results[HeadingRun], out: Path) -> list[Path]:
    """Draw ``fig9.png``."""
    from vastpath.viz.experiments import plot_heading_convergence

    groups = report.grouped(results, lambda spec: (spec.map, spec.method))
    curves = {
        name: {m: mean_curve(groups[name, m], "iterations")[1] for m in METHODS} for name in MAPS
    }
    optima = {name: exact_record(name)["J"] for name in MAPS}
    title = f"Fig. 9: convergence, mean over {settings.runs} runs (seed {settings.seed})"
    return [plot_heading_convergence(curves, optima, title, out / "fig9.png")]


DESCRIPTION = "Fig. 9: mean convergence of GA, ACO, IACO on m1 and m2 (PNG)"
RUNS = RUN_SETS["headings"].only(lambda spec: spec.method in METHODS)
register(RUNS.experiment("fig9", DESCRIPTION, summarize))
