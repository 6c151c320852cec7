"""Corridor passability on planted walls: open cells against a brute-force oracle, the first
unreached sub-region, and replanning around a walled sub-region."""

import numpy as np
import xarray as xr

from vastpath.env.obstacles import Cylinders
from vastpath.layer1.passability import PassabilityGrid, open_cells, passable_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.layer1.stage import adapted_decompositions
from vastpath.rng import as_generator
from vastpath.scenario import Decomposition, HeadingSettings

RES = 1.0
AXIS = np.arange(-110.0, 110.0 + RES / 2, RES)


def grid_ds() -> xr.Dataset:
    return xr.Dataset(coords={"x": AXIS, "y": AXIS}, attrs={"resolution_km": RES})


def arc_wall(r_km: float, phi0: float, phi1: float, top: float = np.inf) -> Cylinders:
    """Touching cylinders of radius 1.5 km along an arc (a wall no route can pass below)."""
    phi = np.arange(phi0, phi1, 1.0 / r_km)
    xy = np.stack([r_km * np.cos(phi), r_km * np.sin(phi)], axis=-1)
    n = len(phi)
    return Cylinders(xy, np.full(n, 1.5), np.full(n, top), np.full(n, "wind"))


def test_open_cells_match_a_brute_force_oracle():
    gen = np.random.default_rng(4)
    m = 25
    cyl = Cylinders(
        gen.uniform(-100, 100, (m, 2)),
        gen.uniform(0.5, 6.0, m),
        np.where(gen.random(m) < 0.3, np.inf, gen.uniform(1000, 6000, m)),
        np.full(m, "elevation"),
    )
    band_top = gen.uniform(2000, 7000, (len(AXIS), len(AXIS)))
    got = open_cells(grid_ds(), cyl, 0.8, band_top)
    X, Y = np.meshgrid(AXIS, AXIS)
    want = np.ones_like(got)
    for k in range(m):
        reach = np.hypot(X - cyl.xy_km[k, 0], Y - cyl.xy_km[k, 1]) < cyl.radius_km[k] + 0.8
        if reach.any() and cyl.top_m[k] >= band_top[reach].min():
            want &= ~reach
    assert np.array_equal(got, want)


def test_an_overflyable_obstacle_leaves_its_cells_open():
    cyl = Cylinders(np.array([[0.0, 50.0]]), np.array([5.0]), np.array([3000.0]), ["elevation"])
    band_top = np.full((len(AXIS), len(AXIS)), 3500.0)
    assert open_cells(grid_ds(), cyl, 0.8, band_top).all()
    band_top[0, 0] = 2900.0  # far from the cylinder: does not matter
    assert open_cells(grid_ds(), cyl, 0.8, band_top).all()


# Rings 0-50 and 50-100 km with four sectors each; the start in ring 1, sector 0.
START = np.array([90.0 * np.cos(0.6), 90.0 * np.sin(0.6)])


def two_ring_map() -> ProbabilityMap:
    n = 8
    return ProbabilityMap(np.array([0.0, 50.0, 100.0]), np.array([4, 4]), np.full(n, 0.5),
                          np.zeros(n, dtype=bool), START)  # fmt: skip


def grid_with(cyl: Cylinders, pm: ProbabilityMap) -> PassabilityGrid:
    band_top = np.full((len(AXIS), len(AXIS)), 3000.0)
    return PassabilityGrid.build(grid_ds(), pm, open_cells(grid_ds(), cyl, 0.8, band_top), 0.8)


def test_an_open_corridor_passes_and_a_walled_one_names_its_sub_region():
    pm = two_ring_map()
    free = grid_with(arc_wall(30.0, 0.0, 0.1), pm)  # a short stub: no wall across
    assert free.first_unreached(np.array([4, 0])) is None
    # a wall across ring 0, sector 0 (0 to 90 degrees at 30 km) cuts the target off
    walled = grid_with(arc_wall(30.0, -0.05, np.pi / 2 + 0.05), pm)
    assert walled.first_unreached(np.array([4, 0])) == 2  # only the target is cut off
    assert walled.first_unreached(np.array([4, 1])) is None
    # a wall across ring 1 between the start and ring 0: the first inner sub-region is unreached
    cut = grid_with(arc_wall(70.0, -0.05, np.pi / 2 + 0.05), pm)
    assert cut.first_unreached(np.array([4, 0])) == 1


def test_replanning_blocks_the_walled_sub_region_and_returns_a_passing_corridor():
    pm = two_ring_map()
    grid = grid_with(arc_wall(30.0, -0.05, np.pi / 2 + 0.05), pm)
    settings = HeadingSettings(ants=10, iterations=5)
    found = passable_headings(pm, grid, settings, as_generator(3))
    assert found.passable
    assert grid.first_unreached(found.heading.sequence) is None
    assert 0 not in found.heading.sequence.tolist()
    assert set(found.impassable) <= {0, 1, 3} and found.prob_map.blocked[found.impassable].all()
    again = passable_headings(pm, grid, settings, as_generator(3))
    assert np.array_equal(again.heading.sequence, found.heading.sequence)


def test_no_passable_corridor_keeps_the_first_plan_and_says_so():
    pm = two_ring_map()
    grid = grid_with(arc_wall(70.0, -0.3, 2 * np.pi - 0.3), pm)  # a ring wall all round
    found = passable_headings(pm, grid, HeadingSettings(ants=10, iterations=5), as_generator(0))
    assert not found.passable and found.impassable == [] and found.prob_map is pm


def test_the_adaptations_halve_the_rings_and_drop_the_outermost_sector_count():
    dec = Decomposition(sectors=[8, 16, 32], min_ring_km=40.0, max_ring_km=200.0)
    names = [name for name, _ in adapted_decompositions(dec)]
    assert names[0] == "as configured" and len(names) == 4
    variants = dict(adapted_decompositions(dec))
    assert variants["as configured"] == dec
    assert (variants["finer rings"].min_ring_km, variants["finer rings"].max_ring_km) == (20, 100)
    assert variants["coarser outer sectors"].sectors == [8, 16]
    both = variants["finer rings, coarser outer sectors"]
    assert both.sectors == [8, 16] and both.max_ring_km == 100
    assert [n for n, _ in adapted_decompositions(Decomposition(sectors=[8]))] == [
        "as configured", "finer rings"]
