"""``plan.json``, owned in one place: a versioned, validated model (:class:`PlanFile`), its
writer (:func:`plan_document`), its reader (:func:`read_plan_file`) and the constraint objects
a plan was checked against (:func:`constraints`).

Modules: ``model`` (the layout), ``zones`` (zones, geofence and no-fly zones, written exactly
and rebuilt), ``io`` (writing and reading).
"""

from vastpath.planfile.io import (
    MAX_PLAN_BYTES,
    infeasible_document,
    plan_document,
    plan_file_of,
    read_plan_file,
)
from vastpath.planfile.model import FORMAT_VERSION, MAX_WAYPOINTS, STATUSES, PlanFile
from vastpath.planfile.zones import Constraints, NoFlyRecord, ZoneRecord, constraints

__all__ = [
    "FORMAT_VERSION",
    "MAX_PLAN_BYTES",
    "MAX_WAYPOINTS",
    "STATUSES",
    "Constraints",
    "NoFlyRecord",
    "PlanFile",
    "ZoneRecord",
    "constraints",
    "infeasible_document",
    "plan_document",
    "plan_file_of",
    "read_plan_file",
]
