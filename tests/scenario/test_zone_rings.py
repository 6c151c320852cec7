"""Invalid zone and fence rings are refused where the user wrote them, naming the field and
the place; valid rings of every orientation and shape pass."""

from __future__ import annotations

import pytest

from vastpath import scenario as sc
from vastpath.errors import InputError
from vastpath.replanning.updates import load_update

BOW_TIE = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]  # crosses itself at (1, 1)
INVALID = [
    (BOW_TIE, "self-intersects at (1, 1)"),
    ([[0, 0], [4, 0], [4, 4], [2, -1], [0, 4]], "self-intersects at (2.4, 0)"),  # a spike out
    ([[0, 0], [2, 0], [2, 2], [0, 0], [0, 2], [-2, 2]], "self-intersects at (0, 0)"),  # figure 8
    ([[0, 0], [3, 0], [3, 3], [1.5, 0], [0, 3]], "self-intersects at (1.5, 0)"),  # touches an edge
    ([[0, 0], [1, 0], [2, 0]], "encloses no area"),  # collinear
    ([[0, 0], [1, 1], [0, 0]], "encloses no area"),  # out and back
    ([[0, 0], [4, 0], [4, 4], [0, 4], [4, 2]], "self-intersects"),
    ([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0], [1, 0]], "self-intersects"),  # wound twice over
    ([[5, 5], [6, 6], [6, 5], [5, 6]], "self-intersects at (5.5, 5.5)"),
    ([[0, 0], [10, 0], [10, 10], [0, 10], [10, 10]], "self-intersects"),  # doubles back
]
VALID = [
    [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]],
    [[0.0, 0.0], [0.0, 4.0], [4.0, 4.0], [4.0, 0.0]],  # clockwise
    [[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]],  # concave L
    [[0, 0], [4, 0], [4, 0], [4, 4], [0, 4]],  # a repeated vertex is no problem
]


def base() -> dict:
    return sc.builtin("paper").model_dump(mode="json", exclude_none=True)


def polygon(vertices, key="vertices_km"):
    return {"kind": "polygon", key: vertices}


CYLINDER = {"kind": "cylinder", "center_km": [1.0, 1.0], "radius_m": 100.0}


@pytest.mark.parametrize(("ring", "problem"), INVALID)
def test_an_invalid_zone_ring_names_the_field_and_the_place(ring, problem):
    with pytest.raises(InputError) as err:
        sc.from_dict(base() | {"zones": [CYLINDER, CYLINDER, polygon(ring)]})
    assert err.value.field == "zones[2].vertices_km"
    assert err.value.problem.startswith(problem), err.value.problem


@pytest.mark.parametrize(("ring", "problem"), INVALID)
def test_an_invalid_fence_ring_names_the_field(ring, problem):
    for key in ("vertices_km", "vertices_latlon"):
        with pytest.raises(InputError) as err:
            sc.from_dict(base() | {"geofence": {key: ring}})
        assert err.value.field == f"geofence.{key}"
        assert err.value.problem.startswith(problem), err.value.problem


@pytest.mark.parametrize("ring", VALID)
def test_valid_rings_pass(ring):
    s = sc.from_dict(base() | {"zones": [polygon(ring)], "geofence": {"vertices_km": ring}})
    assert s.zones[0].vertices_km == [tuple(map(float, v)) for v in ring]


def test_a_latlon_zone_ring_is_checked_in_latlon():
    ring = [[47.0, -123.0], [47.2, -122.8], [47.2, -123.0], [47.0, -122.8]]
    with pytest.raises(InputError) as err:
        sc.from_dict(base() | {"zones": [polygon(ring, "vertices_latlon")]})
    assert err.value.field == "zones[0].vertices_latlon"
    assert err.value.problem == "self-intersects at (47.1, -122.9)"


@pytest.mark.parametrize(("ring", "problem"), INVALID[:4])
def test_an_update_fragments_invalid_ring_names_the_file_and_field(tmp_path, ring, problem):
    path = tmp_path / "zones.toml"
    rows = ", ".join(f"[{x}, {y}]" for x, y in ring)
    path.write_text(f'[[zones]]\nkind = "cylinder"\ncenter_km = [0.0, 0.0]\nradius_m = 50.0\n'
                    f'[[zones]]\nkind = "polygon"\nvertices_km = [{rows}]\n')  # fmt: skip
    with pytest.raises(InputError) as err:
        load_update(path, None)
    assert err.value.field == f"{path}: zones.1.vertices_km"
    assert err.value.problem.startswith(problem)
