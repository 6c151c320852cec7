"""Paper tables and figures as experiments: run sets (``vastpath.runs``) filed by name.

Importing this package registers every experiment module listed in ``MODULES`` in
:data:`EXPERIMENTS`. A new experiment module adds its name to that list.
"""

import importlib

from vastpath.experiments.experiment import EXPERIMENTS, register

MODULES: list[str] = [
    "table3",
    "table4",
    "table5",
    "fig10",
    "table2",
    "fig6",
    "fig78",
    "fig9",
    "fig1",
    "table6",
    "fig16",
    "tradeoff",
    "heading_bench",
]

for _module in MODULES:
    importlib.import_module(f"{__name__}.{_module}")

__all__ = ["EXPERIMENTS", "MODULES", "register"]
