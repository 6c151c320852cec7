"""The hard scenes of benchmarks/scenes: every file a valid scenario, every index entry a file
with a boolean label that the file's description repeats; each solvable scene has a witness
route the exact checks pass, and the narrow places of the unsolvable ones are narrower than the
safety distance asks (no planning here)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vastpath import scenario as sc
from vastpath.env.environment import prepare_environment
from vastpath.layer2.constraints import Limits, check_route

SCENES = Path(__file__).resolve().parent.parent / "benchmarks" / "scenes"
INDEX = sc.read_toml(SCENES / "index.toml")["scenes"]
BY_NAME = {entry["name"]: entry for entry in INDEX}
WITNESSES = sc.read_toml(SCENES / "witnesses.toml")
SOLVABLE = [e["name"] for e in INDEX if e["solvable"]]


def scene(name: str) -> sc.Scenario:
    return sc.load(SCENES / BY_NAME[name]["file"])


def test_the_index_lists_every_scene_file_once_with_a_label():
    files = sorted(p.name for p in SCENES.glob("*.toml"))
    assert sorted([entry["file"] for entry in INDEX] + ["index.toml", "witnesses.toml"]) == files
    assert len(BY_NAME) == len(INDEX) >= 14
    for entry in INDEX:
        assert set(entry) == {"name", "file", "solvable", "tests"}, entry
        assert isinstance(entry["solvable"], bool) and entry["tests"], entry
    assert {True, False} <= {entry["solvable"] for entry in INDEX}


@pytest.mark.parametrize("entry", INDEX, ids=[e["name"] for e in INDEX])
def test_every_scene_validates_and_repeats_its_label(entry):
    s = sc.load(SCENES / entry["file"])
    assert s.name == entry["name"]
    label = "[solvable]" if entry["solvable"] else "[unsolvable]"
    assert s.description.startswith(f"{label} ")
    for kind in ("elevation", "visibility", "wind"):  # a relative DEM path is resolved
        src = getattr(s.environment, kind)
        assert not isinstance(src, sc.RasterField) or src.path.is_file()


def test_the_solvable_scenes_and_only_they_have_witnesses():
    assert sorted(WITNESSES) == sorted(SOLVABLE)


@pytest.mark.parametrize("name", SOLVABLE)
def test_each_witness_passes_the_exact_checks(name):
    env = prepare_environment(scene(name))
    route = np.vstack([env.start, WITNESSES[name]["waypoints"], env.target])
    assert check_route(route, Limits.of(env)) == []


def wall_gaps_km(s: sc.Scenario) -> list[float]:
    """The gates of a scene's walls: the gap between the facing ends of each wall's two
    pieces (the zones come in pairs, south piece first)."""
    ys = [np.asarray(z.vertices_km)[:, 1] for z in s.zones]
    return [
        float(north.min() - south.max()) for south, north in zip(ys[::2], ys[1::2], strict=True)
    ]


def test_the_gates_are_2s_plus_1_km_or_narrower_than_2s():
    two_s = 2 * scene("gate-wall").uav.safety_distance_m / 1e3
    assert wall_gaps_km(scene("gate-wall")) == pytest.approx([two_s + 1.0])
    assert wall_gaps_km(scene("zigzag-walls")) == pytest.approx([two_s + 1.0] * 2)
    assert all(g < two_s for g in wall_gaps_km(scene("gate-narrow")))


def test_the_ring_round_the_target_leaves_gaps_below_2s():
    s = scene("ringed-target")
    centres = np.array([z.center_km for z in s.zones])
    order = np.argsort(np.arctan2(centres[:, 1], centres[:, 0]))
    ring = centres[order]
    gaps = np.hypot(*(np.roll(ring, -1, axis=0) - ring).T) - 2 * s.zones[0].radius_m / 1e3
    # 12 posts of 1 km on a 6 km circle (centres to 0.1 m): chord 12 sin(15 deg) less 2 km
    assert gaps == pytest.approx(12 * math.sin(math.radians(15)) - 2.0, abs=1e-3)
    assert gaps.max() < 2 * s.uav.safety_distance_m / 1e3


def test_the_ends_next_to_zones_lie_closer_than_s():
    s = scene("start-near-zone")
    (zone,) = s.zones
    gap = math.dist(s.airspace.start_km, zone.center_km) - zone.radius_m / 1e3
    assert gap == pytest.approx(0.4) and gap < s.uav.safety_distance_m / 1e3
    s = scene("target-near-zone")
    (zone,) = s.zones
    (x0, y0), (_, y1) = np.min(zone.vertices_km, axis=0), np.max(zone.vertices_km, axis=0)
    assert len(zone.vertices_km) == 4 and y0 < 0.0 < y1  # a box east of the target (origin)
    assert x0 == pytest.approx(0.5) and x0 < s.uav.safety_distance_m / 1e3


def test_the_start_lies_outside_the_square_fence():
    s = scene("start-outside-fence")
    fence = np.asarray(s.geofence.vertices_km)
    (x0, y0), (x1, y1) = fence.min(axis=0), fence.max(axis=0)
    x, y = s.airspace.start_km
    assert not (x0 < x < x1 and y0 < y < y1)
