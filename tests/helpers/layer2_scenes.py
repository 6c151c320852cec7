"""Small hand-made scenes for the layer-2 tests: flat or ridged terrain, a few cylinders."""

import math

import numpy as np

from vastpath.env.obstacles import Cylinders
from vastpath.env.terrain import TerrainGrid
from vastpath.layer2.constraints import Limits
from vastpath.layer2.cost import RouteCost, Weights
from vastpath.vehicle import AltitudeBand

BAND = AltitudeBand(h_min_m=200.0, h_max_m=3000.0, ceiling_m=9000.0)
WEIGHTS = Weights(w=(0.4, 0.3, 0.3), scale_smoothness=100.0, scale_safety=100.0, penalty=1e4)


def flat(x, y):
    return np.zeros(np.broadcast(np.asarray(x), np.asarray(y)).shape)


def cylinders(*rows):
    """Cylinders from ``(x_km, y_km, radius_km, top_m)`` rows."""
    a = np.asarray(rows, dtype=float).reshape(-1, 4)
    return Cylinders(a[:, :2], a[:, 2], a[:, 3], np.full(len(a), "visibility"))


def grid_of(terrain, step_km=0.25, extent_km=30.0):
    """A terrain function as the bilinear grid the planner flies over (centres every
    ``step_km`` over ``[-extent, extent]^2``)."""
    axis = np.arange(-extent_km, extent_km + step_km / 2, step_km)
    return TerrainGrid.from_function(terrain, axis, axis)


def limits(terrain=flat, cyl=None, step_km=0.5):
    return Limits(
        terrain=terrain if isinstance(terrain, TerrainGrid) else grid_of(terrain),
        band=BAND,
        cylinders=cylinders() if cyl is None else cyl,
        safety_km=0.8,
        max_pitch_rad=math.radians(30.0),
        max_yaw_rad=math.radians(60.0),
        step_km=step_km,
    )


def cost_for(route, **kw):
    """A RouteCost from the first to the last waypoint of ``route``."""
    route = np.asarray(route, dtype=float)
    return RouteCost(start=route[0], target=route[-1], limits=limits(**kw), weights=WEIGHTS)
