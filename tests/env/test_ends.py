"""Ends that block every route: infeasible before any search, naming the constraint."""

import time

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import pipeline
from vastpath import scenario as sc
from vastpath.env.build import build_dataset
from vastpath.env.ends import blocked_ends
from vastpath.env.environment import prepare_environment
from vastpath.errors import PlanInfeasible

# the start is (-90, 20) km, the target (0, 0); S = 0.8 km
NEAR_START = {
    "name": "north",
    "kind": "polygon",
    "vertices_km": [[-89.6, 15.0], [-80.0, 15.0], [-80.0, 25.0], [-89.6, 25.0]],
}
NEAR_TARGET = {"name": "mast", "kind": "cylinder", "center_km": [3.5, 0.0], "radius_m": 3000.0}
AROUND_TARGET = {
    "name": "range",
    "kind": "polygon",
    "vertices_km": [[-1, -1], [1, -1], [1, 1], [-1, 1]],
}
TRIANGLE = {"vertices_km": [[-50, -50], [50, -50], [50, 50]]}  # leaves the start outside
WIDE_MARGIN = {"name": "far", "kind": "cylinder", "center_km": [-80.0, 20.0], "radius_m": 5000.0,
               "margin_m": 6000.0}  # fmt: skip


def scene(**extra) -> sc.Scenario:
    return sc.from_dict(small_scenario().model_dump(mode="json", exclude_none=True) | extra)


def over_no_data(s: sc.Scenario):
    """The scenario's grids with the cells within 3 km of the target outside the data."""
    ds = build_dataset(s)
    gx, gy = np.meshgrid(ds["x"].values, ds["y"].values)
    ds["no_data"] = (("y", "x"), np.hypot(gx, gy) < 3.0)
    return ds


CASES = {
    "start near a zone": (dict(zones=[NEAR_START]), None,
                          "the start lies 0.40 km from zone 'north' (margin 0.80 km)"),
    "target near a zone": (dict(zones=[NEAR_TARGET]), None,
                           "the target lies 0.50 km from zone 'mast' (margin 0.80 km)"),
    "target inside a zone": (dict(zones=[AROUND_TARGET]), None,
                             "the target lies inside zone 'range'"),
    "zone's own margin": (dict(zones=[WIDE_MARGIN]), None,
                          "the start lies 5.00 km from zone 'far' (margin 6.00 km)"),
    "start outside the fence": (dict(geofence=TRIANGLE), None,
                                "the start lies outside the geofence"),
    "target over no-data": ({}, over_no_data, "the target (0.00, 0.00) km lies over ground "
                            "outside the data"),
}  # fmt: skip


@pytest.mark.parametrize("case", CASES)
def test_a_blocked_end_is_infeasible_before_any_search(case, monkeypatch):
    extra, dataset, reason = CASES[case]

    def never(*args, **kwargs):
        raise AssertionError("searched although an end blocks every route")

    monkeypatch.setattr(pipeline, "plan_corridor", never)
    monkeypatch.setattr(pipeline, "_minimize", never)
    s = scene(**extra)
    env = prepare_environment(s, None if dataset is None else dataset(s))
    for method in ("two-layer", "direct-amdbo"):
        t0 = time.perf_counter()
        with pytest.raises(PlanInfeasible) as err:
            pipeline.plan(s, method, rng=0, environment=env)
        assert time.perf_counter() - t0 < 0.5
        assert err.value.reason.startswith(reason), err.value.reason
    with pytest.raises(PlanInfeasible):
        pipeline.plan_route(env, None, 0, method="direct-amdbo")


def test_open_ends_block_nothing():
    env = prepare_environment(scene(zones=[NEAR_START | {"margin_m": 300.0}]))
    assert blocked_ends(env) is None


def test_a_blocked_end_is_what_the_exact_checks_find_on_every_route():
    # the start 0.4 km from the zone: any first segment is at most 0.4 km from it
    from vastpath.layer2.constraints import Limits, check_route

    env = prepare_environment(scene(zones=[NEAR_START]))
    rng = np.random.default_rng(0)
    for _ in range(20):
        mid = np.array([*rng.uniform(-80, 0, 2), env.start[2] + 500.0])
        route = np.array([env.start, mid, env.target])
        first = [v for v in check_route(route, Limits.of(env)) if v.segment == 0]
        assert [v for v in first if v.detail.endswith("no-fly zone 'north'")]
