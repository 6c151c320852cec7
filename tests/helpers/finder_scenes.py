"""Small flat scenes for the route finder: a 20 km airspace on a 0.25 km grid, weather that
closes nothing, zones and fences by hand."""

import numpy as np

from vastpath import scenario as sc
from vastpath.env.environment import Environment, prepare_environment

RES_KM = 0.25
S_KM = 0.8
START_KM = [-15.0, 0.0]


def flat_env(start_km=START_KM, elevation=None, **extra) -> Environment:
    """The environment of a flat 20 km scene (target at the origin) with ``extra`` top-level
    tables (``zones``, ``geofence``, ``uav``); ``elevation`` replaces the flat ground."""
    calm = {"source": "synthetic", "std": 0.0, "correlation_km": 5.0}
    d = {
        "name": "finder",
        "airspace": {"start_km": list(start_km), "radius_km": 20.0},
        "environment": {"resolution_km": RES_KM,
                        "elevation": elevation or calm | {"mean": 300.0},
                        "visibility": calm | {"mean": 10.0},
                        "wind": calm | {"mean": 5.0}},
        "decomposition": {"sectors": [8, 16], "min_ring_km": 5.0, "max_ring_km": 10.0},
    } | extra  # fmt: skip
    return prepare_environment(sc.from_dict(d))


def box(name, x0, x1, y0, y1, **more) -> dict:
    """A polygon zone over the rectangle ``[x0, x1] x [y0, y1]`` km."""
    vertices = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    return {"name": name, "kind": "polygon", "vertices_km": vertices} | more


def wall(gate_km: float, centre_y_km: float = 5.0) -> list[dict]:
    """A 1 km thick wall across the airspace at x = -8 .. -7 km with one gate of ``gate_km``
    centred at ``y = centre_y_km``."""
    half = gate_km / 2
    return [box("wall north", -8.0, -7.0, centre_y_km + half, 25.0),
            box("wall south", -8.0, -7.0, -25.0, centre_y_km - half)]  # fmt: skip


def random_zones(rng):
    """Cylinders (some with their own margin) and rotated rectangles between the ends."""
    zones = []
    for k in range(int(rng.integers(3, 14))):
        c = rng.uniform(-14.0, 6.0, 2)
        if rng.random() < 0.5:
            extra = {"margin_m": float(rng.uniform(100, 1500))} if rng.random() < 0.3 else {}
            zones.append({"name": f"c{k}", "kind": "cylinder", "center_km": c.tolist(),
                          "radius_m": float(rng.uniform(300, 2500))} | extra)  # fmt: skip
        else:
            w, h = rng.uniform(0.5, 6.0, 2)
            a = rng.uniform(0.0, np.pi)
            turn = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            v = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2 @ turn.T + c
            zones.append({"name": f"p{k}", "kind": "polygon", "vertices_km": v.tolist()})
    return zones
