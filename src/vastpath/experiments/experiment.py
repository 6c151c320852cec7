"""The registry of the paper's experiments, and the repeated runs most of them declare.

An experiment is a :class:`vastpath.runs.Campaign` filed under its name in :data:`EXPERIMENTS`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from vastpath.registry import Registry
from vastpath.runs.campaign import Campaign, Settings, Spec

EXPERIMENTS: Registry[Campaign] = Registry("experiment")


def register(experiment: Campaign) -> Campaign:
    """File ``experiment`` under its name (a second one with the same name is an error)."""
    return EXPERIMENTS.register(experiment.name)(experiment)


def repeated(spec: Callable[..., Spec], cases: Iterable[Any], settings: Settings) -> list[Spec]:
    """``settings.runs`` runs of every case, the index innermost: ``spec(*case, index)`` (a
    case that is not a tuple fills the spec's first field)."""
    return [
        spec(*(case if isinstance(case, tuple) else (case,)), index)
        for case in cases
        for index in range(settings.runs)
    ]
