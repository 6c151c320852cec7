"""The import part of ``vastpath plan`` loads no package the default plan does not use, and
what it leaves out is imported where it is used."""

import json
import subprocess
import sys

import pytest

LAZY = ("shapely",)
"""Imported only by scenarios with zones or a geofence (``scenario.zones``, ``env.zones``)."""

_PROBE = """
import json, sys
import vastpath.cli, vastpath.pipeline
loaded = sorted(m for m in sys.modules if m.split(".")[0] in {lazy})
import numpy as np
from vastpath.env.zones import Prisms
from vastpath.scenario.zones import simple_ring
none = Prisms.from_polygons([], [], [], [], [])  # what a plan without zones asks of them
blocked = int(none.cells_within(np.arange(3.0), np.arange(2.0), 0.5).sum())
loaded_by_no_zones = sorted(m for m in sys.modules if m.split(".")[0] in {lazy})
try:
    simple_ring([(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)])
    ring = "accepted"
except ValueError as err:
    ring = str(err)
square = Prisms.from_polygons([np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])],
                              [0.0], [100.0], [0.1], ["z"])
inside = square.contains(np.array([[1.0, 1.0], [3.0, 1.0], [2.0, 1.0]]))[:, 0].tolist()
near = square.cells_within(np.array([1.0, 2.4, 3.0]), np.array([1.0]), 0.5)[0].tolist()
after = sorted(m for m in sys.modules if m in {lazy})
print(json.dumps({{"loaded": loaded, "blocked": blocked, "loaded_by_no_zones": loaded_by_no_zones,
                  "ring": ring, "inside": inside, "near": near, "after": after}}))
"""


@pytest.fixture(scope="module")
def probe() -> dict:
    code = _PROBE.format(lazy=repr(set(LAZY)))
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_the_plan_imports_do_not_load_the_lazy_packages(probe):
    assert probe["loaded"] == []


def test_a_plan_without_zones_does_not_load_them_either(probe):
    # The zone mask of layer 1 over a 2 x 3 grid when there is no zone: no cell blocked.
    assert probe["blocked"] == 0
    assert probe["loaded_by_no_zones"] == []


def test_the_zone_geometry_still_works_once_used(probe):
    # The bow tie (0,0)-(2,2)-(2,0)-(0,2) crosses itself at its centre (1, 1).
    assert probe["ring"] == "self-intersects at (1, 1)"
    # Inside the square, outside it, and on its boundary (which counts as outside).
    assert probe["inside"] == [True, False, False]
    # Cell centres 1 km inside, 0.4 km and 1 km outside the edge x = 2, within 0.5 km of it.
    assert probe["near"] == [True, True, False]
    assert probe["after"] == list(LAZY)
