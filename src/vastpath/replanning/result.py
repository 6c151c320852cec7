"""What a replan returns: the replanned plan and what changed."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vastpath.pipeline import PlanResult
from vastpath.planfile import PlanFile, plan_document
from vastpath.replanning.corridor import CorridorRepair
from vastpath.replanning.updates import Update


@dataclass(frozen=True)
class ReplanResult:
    """The replanned :class:`PlanResult` (``plan.route``: the flown part, then the new
    remaining route) and what changed."""

    plan: PlanResult
    flown: np.ndarray
    remaining: np.ndarray
    remaining_terms: dict[str, float]
    repair: CorridorRepair
    updates: list[Update]
    timings_s: dict[str, float]
    layer2: str = "warm"

    @property
    def status(self) -> str:
        return self.plan.status

    def to_json_dict(self) -> dict[str, Any]:
        """The ``plan.json`` of the replanned plan, with a ``replan`` section."""
        return self.document().to_json_dict()

    def document(self, earlier: Sequence[str] = ()) -> PlanFile:
        """The :class:`~vastpath.planfile.PlanFile` of the replanned plan, with a ``replan``
        section and the replan's timings; ``earlier`` are the update files of the replans
        before this one (listed first, by their source only)."""
        r = self.repair
        replan = {
            "flown_waypoints": len(self.flown),
            "position": [float(v) for v in self.flown[-1]],
            "updates": [{"source": p} for p in earlier] + [u.describe() for u in self.updates],
            "changed_subregions": [int(k) for k in r.changed_subregions],
            "layer1": r.action,
            "layer2": self.layer2,
            "old_remaining_sequence": [int(k) for k in r.old_remaining],
            "new_sequence": [int(k) for k in r.plan.heading.sequence],
            "remaining_cost_terms": self.remaining_terms,
        }
        return plan_document(self.plan, timings_s=self.timings_s, replan=replan)


def plan_result(**fields: Any) -> PlanResult:
    """A :class:`PlanResult` of ``fields``; fields given as callables are computed only when
    the pipeline's PlanResult has them (it grows fields; this keeps the replan in step)."""
    known = {f.name for f in dataclasses.fields(PlanResult)}
    lazy = {k for k, v in fields.items() if callable(v)}
    kwargs = {k: (v() if k in lazy else v) for k, v in fields.items() if k in known}
    return PlanResult(**kwargs)
