"""Explicit no-fly zones and a geofence in a scenario: the planned route avoids them, the
exact checks see them, bad zones name their field."""

import itertools

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.errors import InputError, PlanInfeasible
from vastpath.pipeline import plan

# on the straight line from the start (-90, 20) to the target
CYLINDER = {"name": "tower", "kind": "cylinder", "center_km": [-45.0, 10.0], "radius_m": 4000.0}
SQUARE = {"name": "range", "kind": "polygon", "margin_m": 1500.0,
          "vertices_km": [[-25.0, 0.0], [-15.0, 0.0], [-15.0, 10.0], [-25.0, 10.0]]}  # fmt: skip


def with_zones(**extra) -> sc.Scenario:
    d = small_scenario().model_dump(mode="json", exclude_none=True) | extra
    return sc.from_dict(d)


def inside_any(route: np.ndarray, scene: sc.Scenario) -> bool:
    """Dense oracle: 10 m samples of the route inside the cylinder or the square."""
    pts = np.concatenate([a + np.linspace(0, 1, 2000)[:, None] * (b - a)
                          for a, b in itertools.pairwise(route)])  # fmt: skip
    in_cyl = np.hypot(pts[:, 0] + 45.0, pts[:, 1] - 10.0) < 4.0
    in_sq = (pts[:, 0] > -25) & (pts[:, 0] < -15) & (pts[:, 1] > 0) & (pts[:, 1] < 10)
    return bool((in_cyl | in_sq).any())


def test_the_route_avoids_explicit_zones():
    scene = with_zones(zones=[CYLINDER, SQUARE])
    res = plan(scene, "two-layer", rng=5)
    assert not inside_any(res.route, scene)
    assert res.status == "safe", res.status_reason
    zone_names = {res.env.cylinders.label(k) for k in range(len(res.env.cylinders))}
    assert "zone tower" in zone_names and res.env.prisms.name.tolist() == ["range"]
    zones = res.to_json_dict()["zones"]  # plan.json carries them for the mission's fence
    assert zones[0] == {"name": "tower", "kind": "cylinder", "center_km": [-45.0, 10.0],
                        "radius_m": 4000.0, "floor_m": None, "ceiling_m": None,
                        "margin_m": None}  # fmt: skip
    assert zones[1]["kind"] == "polygon" and zones[1]["vertices_km"][0] == [-25.0, 0.0]


def test_the_checks_report_a_route_through_a_zone():
    scene = with_zones(zones=[CYLINDER, SQUARE])
    res = plan(scene, "two-layer", rng=5)
    from vastpath.layer2.constraints import Limits, check_route

    env = res.env
    limits = Limits.of(env)
    z = env.start[2] + 500
    straight = np.array([[-90.0, 20.0, z], [-20.0, 5.0, z], [0.0, 0.0, z]])
    details = [v.detail for v in check_route(straight, limits) if v.kind == "penetration"]
    assert "along the segment inside no-fly zone 'range'" in details
    assert "into zone 'tower'" in details


def test_a_geofence_keeps_the_route_inside():
    fence = {"vertices_km": [[-95.0, -10.0], [5.0, -10.0], [5.0, 30.0], [-95.0, 30.0]]}
    res = plan(with_zones(geofence=fence), "two-layer", rng=5)
    assert np.all((res.route[:, 1] > -10) & (res.route[:, 1] < 30))
    assert not [v for v in res.violations if v.kind == "geofence"]


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        ({"zones": [{"kind": "cylinder", "center_km": [0, 0]}]}, "zones[0]"),
        ({"zones": [{"kind": "polygon", "vertices_km": [[0, 0], [1, 0]]}]}, "zones[0]"),
        ({"zones": [CYLINDER | {"floor_m": 500.0, "ceiling_m": 400.0}]}, "zones[0]"),
        ({"zones": [{"kind": "cylinder", "center_latlon": [1, 2], "radius_m": 9.0}]}, "zones[0]"),
    ],
)
def test_bad_zones_name_their_field(extra, field):
    with pytest.raises(InputError) as err:
        plan(with_zones(**extra), "two-layer", rng=0)
    assert err.value.field.startswith(field), str(err.value)


@pytest.mark.parametrize(
    ("extra", "reason"),
    [
        ({"zones": [CYLINDER | {"center_km": [-90.0, 20.0]}]},
         "the start lies inside zone 'tower'"),
        ({"zones": [SQUARE | {"vertices_km": [[-1, -1], [1, -1], [1, 1], [-1, 1]]}]},
         "the target lies inside zone 'range'"),
        ({"geofence": {"vertices_km": [[-50, -50], [50, -50], [50, 50]]}},
         "the start lies outside the geofence"),
    ],
)  # fmt: skip
def test_ends_in_a_zone_or_outside_the_fence_are_infeasible(extra, reason):
    with pytest.raises(PlanInfeasible) as err:
        plan(with_zones(**extra), "two-layer", rng=0)
    assert err.value.reason == reason
