"""Issue 23, coordinates out of range where the user wrote them (airspace, zones, geofence):
a latitude outside [-90, 90] or a longitude outside [-180, 180] (with a hint when the swap
would be one), a point outside the airspace whose swap lies inside it, a point beyond a
quarter of the globe; each refused by ``scenario check`` and ``plan`` naming the field, and
``plan`` leaves no plan.json behind on an error."""

from __future__ import annotations

import numpy as np
import pytest
from tests.cli.test_bad_inputs import files, one_line, scene, write_scene

from vastpath.errors import InputError
from vastpath.scenario.geo import FARTHEST_KM, distance_km

TARGET = [30.0, 90.0]  # the scene's 45 km airspace around it
NEAR = [[30.0, 90.1], [30.1, 90.1], [30.1, 90.0]]


def cylinder(latlon):
    return {"kind": "cylinder", "center_latlon": latlon, "radius_m": 500.0}


def polygon(vertices):
    return {"kind": "polygon", "vertices_latlon": vertices}


BAD = [  # (changes, field, words of the message)
    ({"zones": [cylinder([95.0, 88.0])]}, "zones[0].center_latlon", ["latitude", "swapped"]),
    ({"zones": [cylinder([-91.0, 0.0])]}, "zones[0].center_latlon", ["[-91, 0]"]),
    ({"zones": [cylinder([30.0, 181.0])]}, "zones[0].center_latlon", ["longitude"]),
    ({"zones": [cylinder([30.0, -180.5])]}, "zones[0].center_latlon", ["longitude"]),
    ({"zones": [cylinder([30.0, 90.1]), cylinder([90.0, 30.05])]}, "zones[1].center_latlon",
     ["swapped", "[30.05, 90]"]),
    ({"zones": [polygon([NEAR[0], [-100.0, 200.0], NEAR[2]])]}, "zones[0].vertices_latlon[1]",
     ["[-100, 200]"]),
    ({"zones": [polygon([NEAR[0], NEAR[1], [90.0, 30.1]])]}, "zones[0].vertices_latlon[2]",
     ["swapped"]),
    ({"zones": [polygon([[-30.0, -90.0], [-30.1, -90.0], [-30.0, -90.1]])]},
     "zones[0].vertices_latlon[0]", ["km from the target"]),
    ({"geofence": {"vertices_latlon": [[29.0, 89.0], [29.0, 91.0], [90.1, 30.1]]}},
     "geofence.vertices_latlon[2]", ["swapped?"]),
    ({"geofence": {"vertices_latlon": [[29.0, 89.0], [29.0, 91.0], [89.9, 30.2]]}},
     "geofence.vertices_latlon[2]", ["swapped"]),
    ({"geofence": {"vertices_latlon": [[29.0, 89.0], [29.0, 91.0], [31.0, -90.0]]}},
     "geofence.vertices_latlon[2]", ["km from the target"]),
    ({"airspace__target_latlon": [120.0, 30.0]}, "airspace.target_latlon", ["swapped"]),
    ({"airspace__target_latlon": [30.0, 270.0]}, "airspace.target_latlon", ["longitude"]),
]  # fmt: skip

GOOD = [  # inside, or outside the airspace without a swap inside it
    {"zones": [cylinder([30.1, 90.1])]},
    {"zones": [cylinder([31.0, 91.0]), polygon(NEAR)]},
    {"zones": [cylinder([-30.0, 90.0])]},  # 6,700 km away, its swap too
    {"geofence": {"vertices_latlon": [[29.0, 89.0], [29.0, 91.0], [31.0, 90.0]]}},
]


@pytest.mark.parametrize(("changes", "field", "words"), BAD)
def test_coordinates_are_checked_where_written(run_cli, tmp_path, changes, field, words):
    path = write_scene(tmp_path, scene(**({"airspace__target_latlon": TARGET} | changes)))
    before = files(tmp_path)
    one_line(run_cli("scenario", "check", str(path)), field, *words)
    out = tmp_path / "out"
    one_line(run_cli("plan", str(path), "--out", str(out), "--no-figures"), field)
    assert files(tmp_path) == before


@pytest.mark.parametrize("changes", GOOD)
def test_coordinates_in_range_pass(run_cli, tmp_path, changes):
    path = write_scene(tmp_path, scene(**({"airspace__target_latlon": TARGET} | changes)))
    proc = run_cli("scenario", "check", str(path))
    assert proc.returncode == 0, proc.stderr


def test_distances_by_hand():
    """A degree of latitude is 111.19 km; the antipode is half a great circle away."""
    d = distance_km(30.0, 90.0, np.array([31.0, -30.0, 30.0]), np.array([90.0, -90.0, 90.0]))
    np.testing.assert_allclose(d, [111.195, 2 * FARTHEST_KM, 0.0], rtol=1e-5, atol=1e-9)


def test_an_error_while_writing_the_outputs_leaves_no_plan_json(run_cli, tmp_path, monkeypatch):
    """The route.geojson export fails after plan.json was written: plan.json goes too."""
    import vastpath.exports

    def broken(*args, **kwargs):
        raise InputError("route.geojson", "cannot be written")

    monkeypatch.setattr(vastpath.exports, "export_plan", broken)
    path = write_scene(tmp_path, scene(airspace__target_latlon=TARGET))
    out = tmp_path / "out"
    one_line(run_cli("plan", str(path), "--out", str(out), "--no-figures"), "route.geojson")
    assert not (out / "plan.json").exists()
