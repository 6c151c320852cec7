"""Ends no route can leave or reach: known before any search.

Every route starts at the start and ends at the target, so an end inside an obstacle or a
zone, or closer to one than its safety distance (S, or the zone's margin), outside the geofence
or over ground outside the data fails the exact checks of
:func:`vastpath.layer2.constraints.check_route` whatever the waypoints between: the plan is
``infeasible`` from the outset.
"""

from __future__ import annotations

import numpy as np

from vastpath.env.environment import Environment
from vastpath.env.obstacles import point_clearance_km
from vastpath.errors import PlanInfeasible


def _near(name: str, d: float, margin: float, what: str) -> str:
    if d <= 0:
        return f"the {name} lies inside {what}"
    return f"the {name} lies {d:.2f} km from {what} (margin {margin:.2f} km)"


def _blocked(name: str, p: np.ndarray, env: Environment) -> str | None:
    """Why the end ``p (3,)`` blocks every route, None when it does not."""
    safety = env.vehicle.safety_km
    cyl = env.cylinders
    if len(cyl):
        slack = point_clearance_km(p, cyl) - cyl.margins(safety)
        k = int(np.argmin(slack))
        if slack[k] < 0:
            d = float(slack[k] + cyl.margins(safety)[k])
            what = (f"zone '{cyl.name[k]}'" if cyl.cause[k] == "zone" else
                    f"obstacle {k} ({cyl.label(k)} cylinder of radius "
                    f"{cyl.radius_km[k]:.2f} km)")  # fmt: skip
            return _near(name, d, float(cyl.margins(safety)[k]), what)
    prisms = env.prisms
    if len(prisms):
        d = prisms.clearance_km(p[None], p[None])[0]
        slack = d - prisms.margins(safety)
        k = int(np.argmin(slack))
        if slack[k] < 0:
            return _near(name, float(d[k]), float(prisms.margins(safety)[k]),
                         f"zone '{prisms.name[k]}'")  # fmt: skip
    if env.geofence is not None and not env.geofence.contains(p[None, :2])[0]:
        return f"the {name} lies outside the geofence"
    if env.coverage is not None and not env.coverage.contains(p[None, :2])[0]:
        return (f"the {name} ({p[0]:.2f}, {p[1]:.2f}) km lies over ground outside the data "
                "(no raster covers its cell)")  # fmt: skip
    return None


def blocked_ends(env: Environment) -> str | None:
    """The first constraint that the start or the target breaks for every route, in words
    with its numbers; None when neither end blocks."""
    for name, p in (("start", env.start), ("target", env.target)):
        reason = _blocked(name, np.asarray(p, dtype=float), env)
        if reason is not None:
            return reason
    return None


def require_open_ends(env: Environment) -> None:
    """Raise :class:`~vastpath.errors.PlanInfeasible` with :func:`blocked_ends`'s reason."""
    reason = blocked_ends(env)
    if reason is not None:
        raise PlanInfeasible(reason)
