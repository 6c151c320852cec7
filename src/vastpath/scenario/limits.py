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

CEILINGS = {"max_cells": 10**12, "max_evaluations": 10**12, "max_subregions": 10**9}
"""The largest value an override may take (a ``[limits]`` value or an environment variable)."""

BYTES_PER_CELL = 75
"""Peak bytes per grid cell of the environment and layer-1 map (measured, see :data:`LIMITS`)."""


def memory_bytes() -> int:
    """This machine's physical memory in bytes (``sysconf``; 2**40 where it is unknown)."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return 2**40


def ceiling(name: str) -> int:
    """The hard ceiling of limit ``name``: :data:`CEILINGS`, and for ``max_cells`` no more
    cells than this machine's memory holds at :data:`BYTES_PER_CELL`."""
    if name == "max_cells":
        return min(CEILINGS[name], memory_bytes() // BYTES_PER_CELL)
    return CEILINGS[name]


class SizeLimits(Strict):
    """Overrides of :data:`LIMITS` for this scenario (unset: the environment variable
    ``VASTPATH_<NAME>``, else the default)."""

    max_cells: Annotated[int, Field(strict=True, ge=1, le=CEILINGS["max_cells"])] | None = None
    max_evaluations: (
        Annotated[int, Field(strict=True, ge=1, le=CEILINGS["max_evaluations"])] | None
    ) = None
    max_subregions: (
        Annotated[int, Field(strict=True, ge=1, le=CEILINGS["max_subregions"])] | None
    ) = None


def limit(scenario: Scenario, name: str) -> int:
    """The limit ``name`` of :data:`LIMITS` for ``scenario``: its ``[limits]`` value, else
    the environment variable ``VASTPATH_<NAME>``, else the default; an override above
    :func:`ceiling` is refused, naming where it was set."""
    own = getattr(scenario.limits, name) if scenario.limits is not None else None
    var = f"VASTPATH_{name.upper()}"
    if own is not None:
        where, value = f"limits.{name}", own
    else:
        text = os.environ.get(var)
        if text is None:
            return LIMITS[name]
        try:
            where, value = var, int(text)
        except ValueError:
            raise InputError(var, f"must be a positive integer, got {text!r}") from None
        if value < 1:
            raise InputError(var, f"must be a positive integer, got {text!r}")
    top = ceiling(name)
    if value > top:
        why = (
            f" ({BYTES_PER_CELL} bytes a cell in this machine's memory)"
            if name == "max_cells"
            else ""
        )
        raise InputError(where, f"{value:,} is above the ceiling {top:,}{why}")
    return value


def check_work(scenario: Scenario) -> None:
    """Optimiser work within ``limits.max_evaluations``, checked before any run starts."""
    cap = limit(scenario, "max_evaluations")
    h, p = scenario.planner.heading, scenario.planner.route
    for field, n in (("planner.route.population", p.population * p.iterations),
                     ("planner.heading.ants", h.ants * h.iterations)):  # fmt: skip
        if n > cap:
            raise InputError(
                field,
                f"{n:,} evaluations (x iterations) exceed limits.max_evaluations {cap:,} "
                "(raise it in [limits] or with VASTPATH_MAX_EVALUATIONS)",
            )
