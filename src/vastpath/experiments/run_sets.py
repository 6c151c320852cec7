"""Named run sets: the runs that tables and figures share, one store namespace each.

An experiment built from a run set (:meth:`RunSet.experiment`) declares that set's runs (or a
part of them, :meth:`RunSet.only`) with its ``execute`` and namespace, so an experiment run
after another one of the same set with the same settings recomputes nothing. Tables and
figures import the run sets, never each other.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from vastpath.experiments import function_suite, heading_runs, plan_runs
from vastpath.experiments.function_suite import Cells
from vastpath.runs.campaign import Campaign, Execute, Settings, Summarize


@dataclass(frozen=True)
class RunSet:
    """Runs declared by ``runs`` and computed by ``execute``, stored under ``namespace``."""

    namespace: str
    runs: Callable[[Settings], list[Any]]
    execute: Execute
    default_runs: int
    default_iters: int

    def only(self, keep: Callable[[Any], bool]) -> RunSet:
        """The same set restricted to the runs ``keep`` accepts."""

        def runs(settings: Settings) -> list[Any]:
            return [spec for spec in self.runs(settings) if keep(spec)]

        return dataclasses.replace(self, runs=runs)

    def experiment(self, name: str, description: str, summarize: Summarize) -> Campaign:
        """The experiment ``name`` that summarises these runs with ``summarize``."""
        return Campaign(name, description, self.runs, self.execute, summarize,
                          self.default_runs, self.default_iters, self.namespace)  # fmt: skip


TABLE4_CELLS = Cells(("F1", "F2", "F3", "F4", "F5", "F6"), ("dbo", "ssa", "igwo", "amdbo"))
"""Table 4 and Fig. 10: DBO, SSA, IGWO and AMDBO on F1-F6."""
TABLE5_CELLS = Cells(("F2", "F4", "F6"), ("dbo1", "dbo2", "dbo3", "amdbo"))
"""Table 5, the ablation: DBO1 (Tent), DBO2 (reverse learning), DBO3 (adaptive variation)
and AMDBO on F2, F4, F6."""


def function_runs(cells: Cells) -> RunSet:
    """The optimiser runs of ``cells`` (pop 30, 500 iterations, 30 runs by default)."""
    return RunSet(function_suite.NAMESPACE, cells, function_suite.execute, 30, 500)


RUN_SETS: dict[str, RunSet] = {
    "functions": function_runs(TABLE4_CELLS),
    "headings": RunSet(heading_runs.NAMESPACE, heading_runs.runs, heading_runs.execute, 30, 100),
    "two-layer": RunSet(plan_runs.NAMESPACE, plan_runs.runs, plan_runs.execute, 10, 300),
}
"""The shared run sets by name ("functions": Table 4's cells, shared with Fig. 10). Table 5's
cells (:func:`function_runs` of ``TABLE5_CELLS``) share the functions' namespace, so its AMDBO
runs are Table 4's."""
