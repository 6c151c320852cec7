"""The scene the route figures' tests draw: coarse, so that a figure costs little."""

from __future__ import annotations

import numpy as np
import xarray as xr

from vastpath.env.build import build_dataset
from vastpath.env.obstacles import Cylinders, cylinders_from_mask
from vastpath.scenario import builtin


def coarse_paper_scene(nodes: int) -> tuple[xr.Dataset, Cylinders, np.ndarray]:
    """The paper environment on a 10 km grid, its cylinders and a straight route of ``nodes``
    waypoints from the start to the target at 6 km."""
    s = builtin("paper")
    s.environment.resolution_km = 10.0
    ds = build_dataset(s)
    start = np.array([ds.attrs["start_x_km"], ds.attrs["start_y_km"]])
    xy = start + np.linspace(0, 1, nodes)[:, None] * (0 - start)
    return ds, cylinders_from_mask(ds), np.c_[xy, np.full(nodes, 6000.0)]
