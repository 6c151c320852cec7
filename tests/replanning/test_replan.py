"""Online replanning: a new no-fly zone on the corridor, the flown part, the incremental map."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.env.obstacles import Cylinders, segment_clearance_km
from vastpath.errors import InputError
from vastpath.layer1.decomposition import map_from_sums, subregion_sums
from vastpath.pipeline import plan
from vastpath.replanning import (
    Update,
    apply_updates,
    load_update,
    repaired_map,
    replan,
    seed_vector,
)


@pytest.fixture(scope="module")
def base():
    """The first safe plan of at least 5 waypoints of the small scenario over seeds 0, 1, ..."""
    for seed in range(10):  # the paper's method: a route inside its corridor
        result = plan(small_scenario(), rng=seed, refine=False)
        if result.status == "safe" and len(result.route) >= 5:
            return result
    raise AssertionError("no safe plan of 5 waypoints of the small scenario in seeds 0-9")


def cylinder(x: float, y: float, radius_km: float, **extra) -> sc.Zone:
    return sc.Zone(kind="cylinder", center_km=(x, y), radius_m=radius_km * 1e3, **extra)


def zone_on(route: np.ndarray, i: int, radius_km: float = 4.0) -> sc.Zone:
    """A no-fly zone centred on the middle of segment ``i`` of ``route``."""
    c = 0.5 * (route[i, :2] + route[i + 1, :2])
    return cylinder(float(c[0]), float(c[1]), radius_km)


def zone_clearance(route: np.ndarray, zone: sc.Zone) -> float:
    cyl = Cylinders(np.array([zone.center_km]), np.array([zone.radius_m / 1e3]),
                    np.array([np.inf]), np.array(["zone"]))  # fmt: skip
    return float(segment_clearance_km(route[:-1], route[1:], cyl).min())


def crossed_segment(route: np.ndarray, after: int) -> int:
    """A segment after waypoint ``after`` long enough to hold a 4 km zone away from its ends."""
    lengths = np.hypot(*np.diff(route[:, :2], axis=0).T)
    return after + int(np.argmax(lengths[after:]))


def test_new_no_fly_zone_gives_a_safe_plan_around_it(base) -> None:
    k = 1
    zone = zone_on(base.route, crossed_segment(base.route, k))
    assert zone_clearance(base.route[k:], zone) < 0  # the old route flies through it
    rr = replan(base, k, [Update(zones=(zone,), source="test")], rng=1)
    assert rr.status == "safe", rr.plan.status_reason
    remaining = rr.plan.route[k:]
    assert zone_clearance(remaining, zone) >= base.env.vehicle.safety_km - 1e-9
    assert rr.repair.action in ("kept", "replanned")  # the zone may leave the corridor passable
    assert np.array_equal(rr.plan.route[: k + 1], base.route[: k + 1])  # flown part unchanged
    data = rr.to_json_dict()
    assert data["status"] == "safe" and data["replan"]["flown_waypoints"] == k + 1
    assert "ceiling_m" not in data["replan"]["updates"][0]["zones"][0]  # no ceiling


def test_flown_part_is_unchanged_from_a_point_mid_segment(base) -> None:
    a, b = base.route[1], base.route[2]
    here = a + 0.5 * (b - a)
    rr = replan(base, here, [], rng=3)
    assert np.array_equal(rr.plan.route[:2], base.route[:2])
    assert np.array_equal(rr.plan.route[2], here)
    assert np.array_equal(rr.flown[-1], here)


def test_replan_is_deterministic(base) -> None:
    zone = zone_on(base.route, crossed_segment(base.route, 1))
    runs = [replan(base, 1, [Update(zones=(zone,))], rng=5).plan.route for _ in range(2)]
    assert np.array_equal(runs[0], runs[1])


def test_incremental_map_equals_a_full_rebuild(base) -> None:
    """The P recomputed in the changed sub-regions only equals a whole pass on the same rings."""
    env = base.env
    ds = env.dataset
    vis = ds["visibility"].values.copy()
    x, y = ds["x"].values, ds["y"].values
    vis[np.hypot(x[None, :] + 40, y[:, None] - 20) < 12] = 0.2  # a fog bank
    new_env, changed = apply_updates(env, [Update(grids={"visibility": vis})])
    assert changed.any() and not changed.all()
    old_map = base.corridor_plan.prob_map
    fresh, idx = repaired_map(new_env, old_map, changed, old_map.start_km)
    sums = subregion_sums(new_env.dataset, old_map.edges_km, old_map.sectors,
                          env.scenario.probability)  # fmt: skip
    full = map_from_sums(old_map.edges_km, old_map.sectors, sums, tuple(old_map.start_km),
                         env.scenario.probability)  # fmt: skip
    np.testing.assert_allclose(fresh.P, full.P, rtol=0, atol=1e-12)
    others = np.setdiff1d(np.arange(old_map.n_subregions), idx)
    assert np.array_equal(fresh.P[others], old_map.P[others])
    assert not np.array_equal(fresh.P[idx], old_map.P[idx])


def test_change_off_the_corridor_keeps_the_sequence(base) -> None:
    seq = base.corridor_plan.heading.sequence
    pm = base.corridor_plan.prob_map
    ring = pm.ring_of[seq[2]]
    far = [k for k in range(pm.n_subregions) if k not in seq and pm.ring_of[k] == ring]
    c = pm.centroid_km[far[len(far) // 2]]
    zone = cylinder(float(c[0]), float(c[1]), 1.0)
    rr = replan(base, 1, [Update(zones=(zone,))], rng=2)
    assert rr.repair.action == "kept"
    assert np.array_equal(rr.repair.plan.heading.sequence, rr.repair.old_remaining)


def test_seed_vector_decodes_onto_the_old_route(base) -> None:
    """Most seeded waypoints lie on the old route (the corridor is unchanged here)."""
    rr = replan(base, 0, [], rng=0, iterations=1)
    from vastpath.layer2.encoding import CorridorEncoding

    veh = base.env.vehicle
    enc = CorridorEncoding(rr.repair.plan.corridor, 2, base.env.terrain, veh.band,
                           veh.approach_km)  # fmt: skip
    wps = enc.decode(seed_vector(enc, base.route)[None])[0]
    cyl = Cylinders(wps[:, :2], np.zeros(len(wps)), np.full(len(wps), np.inf),
                    np.full(len(wps), "p"))  # fmt: skip
    d = segment_clearance_km(base.route[:-1], base.route[1:], cyl).min(axis=0)
    assert np.median(d) < 1.0  # on the old route (a crossing outside its sector: mid-sector)


def test_bad_inputs_name_the_field(base, tmp_path) -> None:
    with pytest.raises(InputError, match=r"^position: "):
        replan(base, len(base.route) - 1, [])
    bad = tmp_path / "u.toml"
    bad.write_text("[[no_fly]]\ncenter_km = [1, 2]\n")
    with pytest.raises(InputError, match="radius_km"):
        load_update(bad, base.env)
    frag = tmp_path / "v.toml"
    frag.write_text("[[no_fly]]\ncenter_km = [-40.0, 20.0]\nradius_km = 3\ntop_m = 4000\n")
    with pytest.warns(FutureWarning, match=r"\[\[no_fly\]\] is read as \[\[zones\]\]"):
        u = load_update(frag, base.env)
    assert u.zones == (cylinder(-40.0, 20.0, 3.0, ceiling_m=4000.0, name="no-fly"),)
    same = tmp_path / "w.toml"
    same.write_text('[[zones]]\nname = "no-fly"\ncenter_km = [-40.0, 20.0]\nradius_m = 3000\n'
                    "ceiling_m = 4000\n")  # fmt: skip
    assert load_update(same, base.env).zones == u.zones  # the one schema, the same zone
    with pytest.raises(InputError, match=r"^updates: "):
        load_update(tmp_path / "missing.nc", base.env)


def test_a_second_update_keeps_the_first_zone(base) -> None:
    z1, z2 = cylinder(-40.0, 20.0, 3.0), cylinder(-20.0, -10.0, 2.0)
    env1, _ = apply_updates(base.env, [Update(zones=(z1,))])
    env2, changed = apply_updates(env1, [Update(zones=(z2,))])
    assert list(env2.cylinders.cause).count("zone") == 2
    assert env2.scenario.zones == [z1, z2]
    gx, gy = np.meshgrid(env2.dataset["x"], env2.dataset["y"])
    assert not changed[np.hypot(gx + 40, gy - 20) < 2].any()  # the first zone is no change
    assert dataclasses.replace(env2).start is env2.start


def test_replan_cli_writes_the_plan_and_keeps_the_flown_part(base, tmp_path, run_cli) -> None:
    import json
    import subprocess

    from vastpath.atomic import json_text

    (tmp_path / "small.toml").write_text(small_scenario().to_toml())
    (tmp_path / "plan.json").write_text(json_text(base.to_json_dict()))
    z = zone_on(base.route, crossed_segment(base.route, 1))
    (tmp_path / "nofly.toml").write_text(
        f"[[zones]]\ncenter_km = [{z.center_km[0]}, {z.center_km[1]}]\nradius_m = 4000.0\n"
    )

    def run(*args: str) -> subprocess.CompletedProcess:
        return run_cli("replan", "plan.json", "--scenario", "small.toml", *args, cwd=tmp_path)

    proc = run("--from", "1", "--update", "nofly.toml", "--out", "o", "--seed", "1")
    data = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert proc.returncode == (0 if data["status"] == "safe" else 3), proc.stderr
    old = base.to_json_dict()["waypoints"]
    assert data["waypoints"][:2] == old[:2]
    assert data["replan"]["flown_waypoints"] == 2
    bad = run("--from", "1,2", "--out", "p")
    assert bad.returncode == 2 and "--from" in bad.stderr and len(bad.stderr.splitlines()) == 1


def test_seed_vector_from_a_position_on_a_ring_edge(base) -> None:
    """The position's slice has no depth when it sits on its ring's inner edge: no NaN."""
    from vastpath.layer1.corridor import Corridor
    from vastpath.layer2.encoding import CorridorEncoding

    pm, seq = base.corridor_plan.prob_map, base.corridor_plan.heading.sequence
    r_in, _, phi0, phi1 = pm.bounds[seq[1]]
    mid = 0.5 * (phi0 + phi1)
    p = np.array([r_in * np.cos(mid), r_in * np.sin(mid)])
    pm2 = dataclasses.replace(pm, start_km=p)
    corridor = Corridor.from_sequence(pm2, seq[1:])
    veh = base.env.vehicle
    enc = CorridorEncoding(corridor, 2, base.env.terrain, veh.band, veh.approach_km)
    route = np.array([[*p, 3000.0], [0.0, 0.0, 2000.0]])
    x = seed_vector(enc, route)
    assert np.all(np.isfinite(x)) and np.all((x >= 0) & (x <= 1))


def test_the_api_replans_from_update_files(base, tmp_path) -> None:
    import vastpath

    k = 1
    zone = zone_on(base.route, crossed_segment(base.route, k))
    frag = tmp_path / "zone.toml"
    frag.write_text(f"[[zones]]\ncenter_km = [{zone.center_km[0]}, {zone.center_km[1]}]\n"
                    f"radius_m = {zone.radius_m}\n")  # fmt: skip
    rr = vastpath.replan(base, k, [frag], seed=1)
    direct = replan(base, k, [load_update(frag, base.env)], rng=1)
    assert np.array_equal(rr.plan.route, direct.plan.route)  # the same run, through the API
    assert np.array_equal(rr.plan.route[: k + 1], base.route[: k + 1])  # flown part kept
    assert rr.status == direct.status


def test_a_replan_searches_and_checks_the_zones_and_the_geofence() -> None:
    from vastpath import scenario as sc
    from vastpath.layer2.constraints import Limits
    from vastpath.replanning.warm_start import warm_route

    fence = {"vertices_km": [[-95.0, -10.0], [5.0, -10.0], [5.0, 30.0], [-95.0, 30.0]]}
    square = {"kind": "polygon", "vertices_km": [[-25.0, 0.0], [-15.0, 0.0], [-15.0, 10.0],
                                                 [-25.0, 10.0]]}  # fmt: skip
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    res = plan(sc.from_dict(d | {"geofence": fence, "zones": [square]}), rng=5)
    env, whole = res.env, Limits.of(res.env)
    *_, final = warm_route(env, res.corridor_plan, res.route, np.random.default_rng(0), 2)
    assert final.geofence is whole.geofence is env.geofence is not None
    assert final.prisms is whole.prisms and len(final.prisms) == 1


def test_plan_json_with_the_old_impassable_key_is_still_read(base) -> None:
    from vastpath.replanning.plan_json import corridor_plan_from_json

    data = json.loads(json.dumps(base.to_json_dict()))
    heading = data["heading"]
    heading["impassable"] = [3, 5]
    new = corridor_plan_from_json(base.env, data)
    heading["blocked_impassable"] = heading.pop("impassable")
    old = corridor_plan_from_json(base.env, data)
    assert new.impassable == old.impassable == (3, 5)
    assert old.prob_map.blocked[[3, 5]].all()
