"""Fig. 7 and Fig. 8: the ACO, GA, IACO and D* Lite sequences drawn on the m1 and m2 maps.

Each figure declares Table 2's runs on its map (the run set ``headings``), and draws the
sequence of each method's first run (index 0), one polar panel per method, with its J in the
panel title.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vastpath.experiments.experiment import register
from vastpath.experiments.heading_runs import METHODS, HeadingRun, scenario_map
from vastpath.experiments.run_sets import RUN_SETS
from vastpath.runs.campaign import Campaign, Results, Settings


def figure(number: int, name: str) -> Campaign:
    """The experiment that draws ``fig{number}.png`` for map ``name``."""

    def summarize(settings: Settings, results: Results[HeadingRun], out: Path) -> list[Path]:
        from vastpath.viz.headings import plot_heading_panels

        first = {spec.method: rec for spec, rec in results if spec.index == 0}
        sequences = {m: np.asarray(first[m]["sequence"]) for m in METHODS}
        J = ", ".join(f"{m} {first[m]['J']:.4f}" for m in METHODS)
        title = f"Fig. {number}: heading sequences on {name} (run 0 of each method; J: {J})"
        return [plot_heading_panels(scenario_map(name), sequences, out / f"fig{number}.png", title)]

    description = f"Fig. {number}: ACO, GA, IACO, D* Lite sequences on the {name} map (PNG)"
    runs = RUN_SETS["headings"].only(lambda spec: spec.map == name)
    return runs.experiment(f"fig{number}", description, summarize)


register(figure(7, "m1"))
register(figure(8, "m2"))
