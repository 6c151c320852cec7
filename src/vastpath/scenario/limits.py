"""Size limits checked from the settings before anything is allocated (``[limits]``)."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Annotated

from pydantic import Field

from vastpath.errors import InputError
from vastpath.scenario.base import Strict

if TYPE_CHECKING:
    from vastpath.scenario.model import Scenario

LIMITS = {"max_cells": 10_000_000, "max_evaluations": 10_000_000, "max_subregions": 100_000}
"""Default size limits, checked from the settings before anything is allocated: cells of the
environment grid (and of a synthetic field's noise lattice; about 75 bytes per cell for the
environment and map, so 10 million cells peak under 1 GB), optimiser evaluations (population x
iterations, ants x iterations), layer-1 sub-regions. Override per scenario (``[limits]``) or
per process (environment variables ``VASTPATH_MAX_CELLS``, ...)."""


class SizeLimits(Strict):
    """Overrides of :data:`LIMITS` for this scenario (unset: the environment variable
    ``VASTPATH_<NAME>``, else the default)."""

    max_cells: Annotated[int, Field(strict=True, ge=1, le=10**12)] | None = None
    max_evaluations: Annotated[int, Field(strict=True, ge=1, le=10**12)] | None = None
    max_subregions: Annotated[int, Field(strict=True, ge=1, le=10**9)] | None = None


def limit(scenario: Scenario, name: str) -> int:
    """The limit ``name`` of :data:`LIMITS` for ``scenario``: its ``[limits]`` value, else
    the environment variable ``VASTPATH_<NAME>``, else the default."""
    own = getattr(scenario.limits, name) if scenario.limits is not None else None
    if own is not None:
        return own
    var = f"VASTPATH_{name.upper()}"
    text = os.environ.get(var)
    if text is None:
        return LIMITS[name]
    try:
        value = int(text)
    except ValueError:
        raise InputError(var, f"must be a positive integer, got {text!r}") from None
    if value < 1:
        raise InputError(var, f"must be a positive integer, got {text!r}")
    return value


def check_work(scenario: Scenario) -> None:
    """Optimiser work within ``limits.max_evaluations``, checked before any run starts."""
    cap = limit(scenario, "max_evaluations")
    h, p = scenario.planner.heading, scenario.planner.path
    for field, n in (("planner.path.population", p.population * p.iterations),
                     ("planner.heading.ants", h.ants * h.iterations)):  # fmt: skip
        if n > cap:
            raise InputError(
                field,
                f"{n:,} evaluations (x iterations) exceed limits.max_evaluations {cap:,} "
                "(raise it in [limits] or with VASTPATH_MAX_EVALUATIONS)",
            )
