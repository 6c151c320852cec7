"""The ``[decomposition]`` and ``[probability]`` sections: the layer-1 map (Sec. 3.2)."""

from __future__ import annotations

import itertools
import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from vastpath.scenario.base import Finite, Fraction, NonNegative, Positive, Strict


class Decomposition(Strict):
    """Adaptive ring decomposition (Sec. 3.2.1).

    ``sectors`` lists sector counts from the innermost ring outward; the last count repeats
    for all further rings. Ring boundaries closer than ``min_ring_km`` merge; rings wider than
    ``max_ring_km`` split.
    """

    sectors: list[Annotated[int, Field(strict=True, ge=1, le=1024)]] = Field(
        default_factory=lambda: [8, 16, 32], min_length=1, max_length=64
    )
    min_ring_km: Positive = 60.0
    max_ring_km: Positive = 200.0

    @model_validator(mode="after")
    def _check(self) -> Decomposition:
        if self.max_ring_km < self.min_ring_km:
            raise ValueError("max_ring_km is smaller than min_ring_km")
        for inner, outer in itertools.pairwise(self.sectors):
            if outer not in (inner, 2 * inner):
                raise ValueError(
                    f"sectors {self.sectors}: each ring must keep or double the count "
                    "of the ring inside it (Eq. 11)"
                )
        return self


def _increasing(name: str, edges: list[float]) -> None:
    if any(b <= a for a, b in itertools.pairwise(edges)):
        raise ValueError(f"{name} must be strictly increasing, got {edges}")


class Probability(Strict):
    """Table 1 grades and Eq. 12 weights.

    Edges split each factor into four classes; ``grades`` are the class values from the best
    class to the worst (elevation and wind: low is good; visibility: high is good).
    """

    grading: Literal["crisp", "fuzzy"] = "crisp"
    elevation_edges_m: list[Finite] = Field(default_factory=lambda: [600.0, 2700.0, 4800.0])
    visibility_edges_km: list[Finite] = Field(default_factory=lambda: [1.5, 2.5, 6.0])
    wind_edges_ms: list[Finite] = Field(default_factory=lambda: [1.5, 10.0, 20.0])
    grades: list[Fraction] = Field(default_factory=lambda: [0.8, 0.6, 0.4, 0.2])
    weights: tuple[NonNegative, NonNegative, NonNegative] = (0.4, 0.3, 0.3)
    blocked_below: Fraction = 0.0

    @model_validator(mode="after")
    def _check(self) -> Probability:
        for name in ("elevation_edges_m", "visibility_edges_km", "wind_edges_ms"):
            edges = getattr(self, name)
            if len(edges) != 3:
                raise ValueError(f"{name} needs 3 edges (4 classes), got {len(edges)}")
            _increasing(name, edges)
        if len(self.grades) != 4:
            raise ValueError(f"grades needs 4 values, got {len(self.grades)}")
        if not math.isclose(sum(self.weights), 1.0, abs_tol=1e-9):
            raise ValueError(f"weights must sum to 1, got {sum(self.weights)}")
        return self
