"""A small scenario (95 km airspace, few iterations) for the end-to-end tests."""

from vastpath import scenario as sc

SYNTHETIC_FIELDS_TOML = """\
[environment.elevation]
source = "synthetic"
mean = 2000.0
std = 600.0
correlation_km = 20.0
[environment.visibility]
source = "synthetic"
mean = 8.0
std = 2.0
correlation_km = 30.0
min = 0.1
[environment.wind]
source = "synthetic"
mean = 8.0
std = 3.0
correlation_km = 30.0
min = 0.0
"""
"""The three ``[environment]`` field tables of the small TOML scenes: seeded synthetic fields,
no features."""


def shrink_features(d: dict, factor: float, width_km: float) -> None:
    """Bring the synthetic features of the scenario dict ``d`` ``factor`` times closer to the
    target, each ``width_km`` wide (in place)."""
    for kind in ("elevation", "visibility", "wind"):
        for feature in d["environment"][kind].get("features", []):
            feature["range_km"] /= factor
            feature["width_km"] = width_km


def small_scenario(**airspace) -> sc.Scenario:
    """The paper's scene shrunk eightfold, on a 2 km grid, with short searches."""
    d = sc.builtin("paper").model_dump(mode="json", exclude_none=True)
    d["airspace"] = {"start_km": [-90.0, 20.0], "radius_km": 95.0} | airspace
    d["environment"]["resolution_km"] = 2.0
    shrink_features(d, 8, 4.0)
    d["decomposition"] = {"sectors": [8, 16], "min_ring_km": 15.0, "max_ring_km": 40.0}
    d["planner"]["heading"].update(ants=10, iterations=10)
    d["planner"]["route"].update(population=10, iterations=15, waypoints_direct=6)
    return sc.from_dict(d)
