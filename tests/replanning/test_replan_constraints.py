"""A replan keeps every constraint of the plan's scenario and adds the update's: the zones of
each kind survive, the replanned route is checked against their union (the bug where a replan
dropped the scenario's cylinder zones and called a route through one safe)."""

from __future__ import annotations

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.env.environment import prepare_environment
from vastpath.errors import InputError
from vastpath.layer2.constraints import Limits, check_route
from vastpath.pipeline import plan
from vastpath.replanning import Update, apply_updates, load_update, replan

TOWER = {"name": "tower", "kind": "cylinder", "center_km": [-45.0, 10.0], "radius_m": 4000.0,
         "floor_m": 100.0, "ceiling_m": 9000.0, "margin_m": 900.0}  # fmt: skip
MAST = {"name": "mast", "kind": "cylinder", "center_km": [-60.0, 25.0], "radius_m": 2000.0}
SQUARE = {"name": "range", "kind": "polygon", "margin_m": 1500.0,
          "vertices_km": [[-25.0, 0.0], [-15.0, 0.0], [-15.0, 10.0], [-25.0, 10.0]]}  # fmt: skip
FENCE = {"vertices_km": [[-95.0, -30.0], [10.0, -30.0], [10.0, 45.0], [-95.0, 45.0]]}


@pytest.fixture(scope="module")
def planned():
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    scene = sc.from_dict(d | {"zones": [TOWER, MAST, SQUARE], "geofence": FENCE})
    return plan(scene, rng=0)


def zone_names(env) -> tuple[list[str], list[str]]:
    cyl = env.cylinders
    return sorted(cyl.name[cyl.cause == "zone"]), sorted(env.prisms.name)


def test_an_update_keeps_the_scenarios_zones_and_adds_its_own(planned, tmp_path) -> None:
    frag = tmp_path / "zones.toml"
    frag.write_text('[[zones]]\nname = "storm"\nkind = "polygon"\n'
                    "vertices_km = [[-35.0, -5.0], [-30.0, -5.0], [-30.0, 5.0]]\n"
                    '[[zones]]\nname = "crane"\ncenter_km = [-10.0, 5.0]\nradius_m = 1500\n')
    env, changed = apply_updates(planned.env, [load_update(frag, planned.env)])
    assert zone_names(env) == (["crane", "mast", "tower"], ["range", "storm"])
    assert env.geofence is not None
    k = list(env.cylinders.name).index("tower")
    cyl = env.cylinders
    assert (cyl.bottom_m[k], cyl.top_m[k], cyl.margin_km[k]) == (100.0, 9000.0, 0.9)
    assert changed.any()  # layer 1 sees the added zones as obstacle cells
    # the same union as a scenario that had all five zones from the start
    whole = sc.from_dict(planned.env.scenario.model_dump(mode="json", exclude_none=True)
                         | {"zones": [z.model_dump(mode="json", exclude_none=True)
                                      for z in env.scenario.zones]})  # fmt: skip
    fresh = prepare_environment(whole)
    for field in ("xy_km", "radius_km", "top_m", "bottom_m", "margin_km", "name"):
        a, b = getattr(env.cylinders, field), getattr(fresh.cylinders, field)
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), field
    assert np.array_equal(env.prisms.edges, fresh.prisms.edges)


def test_a_replanned_route_is_checked_against_the_union(planned) -> None:
    zone = sc.Zone(name="crane", kind="cylinder", center_km=(-10.0, 5.0), radius_m=1500.0)
    rr = replan(planned, 1, [Update(zones=(zone,))], rng=0)
    env = rr.plan.env
    assert zone_names(env) == (["crane", "mast", "tower"], ["range"])
    union = Limits.of(env)
    junction = 1
    again = [v for v in check_route(rr.plan.route, union) if v.segment >= junction]
    assert [str(v) for v in again] == [str(v) for v in rr.plan.violations]
    names = [z["name"] for z in rr.to_json_dict()["zones"]]
    assert sorted(names) == ["crane", "mast", "range", "tower"]


def test_a_route_through_a_scenario_zone_is_not_safe_after_a_replan(planned) -> None:
    """Replanning with no update must not forget the scenario's cylinder zones: a route forced
    through the tower is reported, not called safe."""
    env, _ = apply_updates(planned.env, [])
    through = np.array([planned.env.start, [-45.0, 10.0, 3000.0], planned.env.target])
    hits = [v for v in check_route(through, Limits.of(env)) if v.kind == "penetration"]
    assert any("tower" in v.detail for v in hits)


def test_a_replan_takes_the_complete_finders_route_when_it_is_safe(planned) -> None:
    """A new zone on the remaining route: the finder's route from the position, refined with
    the flown heading kept, is safe, so no layer-1 repair and no search run; the turn at the
    position is within the yaw limit and the flown part is unchanged."""
    from vastpath.layer2.geometry import yaw_angles

    k = 1
    a, b = planned.route[k], planned.route[k + 1]
    mid = a + 0.5 * (b - a)
    zone = sc.Zone(name="crane", kind="cylinder", center_km=(float(mid[0]), float(mid[1])),
                   radius_m=2000.0)  # fmt: skip
    rr = replan(planned, k, [Update(zones=(zone,))], rng=0)
    assert rr.status == "safe", rr.plan.status_reason
    assert rr.layer2 == "complete finder, refined" and rr.repair.action == "not needed"
    assert np.array_equal(rr.plan.route[: k + 1], planned.route[: k + 1])
    turn = yaw_angles(rr.plan.route[None])[0][k - 1]  # at the position
    assert turn <= planned.env.vehicle.max_yaw_rad
    assert check_route(rr.plan.route, Limits.of(rr.plan.env)) == []
    searched = replan(planned, k, [Update(zones=(zone,))], rng=0, iterations=2)
    assert searched.layer2 != "complete finder, refined"  # a fixed budget searches


def test_an_updates_swapped_lat_lon_is_named_like_a_scenarios(tmp_path) -> None:
    # the update's zone written (lon, lat), both in range: outside the airspace, but inside it
    # swapped; the same check as the scenario's own zones get, named by file and field
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["airspace"]["target_latlon"] = [10.0, 20.0]
    env = prepare_environment(sc.from_dict(d))
    frag = tmp_path / "u.toml"
    zone = '[[zones]]\nname = "storm"\ncenter_latlon = [{}, {}]\nradius_m = 2000\n'
    frag.write_text(zone.format(20.05, 10.05))
    with pytest.raises(InputError, match=r"u\.toml: zones\[0\]\.center_latlon: .*swapped\?"):
        load_update(frag, env)
    frag.write_text(zone.format(10.05, 20.05))
    assert load_update(frag, env).zones[0].center_latlon == (10.05, 20.05)
    with pytest.raises(InputError, match="swapped"):  # the scenario's own, for comparison
        sc.from_dict(d | {"zones": [{"name": "s", "center_latlon": [20.05, 10.05],
                                     "radius_m": 2000}]})  # fmt: skip
