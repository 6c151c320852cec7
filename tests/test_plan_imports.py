"""The import part of ``vastpath plan`` loads no package that a run may never use, and what it
leaves out is imported where it is used."""

import json
import subprocess
import sys

import pytest

LAZY = ("pyproj", "shapely")
"""pyproj: at the first projection to or from lat/lon (``env.frame``); shapely: for zones or a
geofence (``scenario.zones``, ``env.zones``)."""

_PROBE = """
import json, sys
def loaded():
    return sorted(m for m in sys.modules if m.split(".")[0] in {lazy})
import vastpath.cli, vastpath.pipeline
after_import = loaded()
import numpy as np
from vastpath.env.frame import Frame
from vastpath.env.zones import Prisms
from vastpath.scenario.zones import simple_ring
frame = Frame(48.0, 11.0)
none = Prisms.from_polygons([], [], [], [], [])  # what a plan without zones asks of them
blocked = int(none.cells_within(np.arange(3.0), np.arange(2.0), 0.5).sum())
unused = loaded()
try:
    simple_ring([(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)])
    ring = "accepted"
except ValueError as err:
    ring = str(err)
square = Prisms.from_polygons([np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])],
                              [0.0], [100.0], [0.1], ["z"])
inside = square.contains(np.array([[1.0, 1.0], [3.0, 1.0], [2.0, 1.0]]))[:, 0].tolist()
near = square.cells_within(np.array([1.0, 2.4, 3.0]), np.array([1.0]), 0.5)[0].tolist()
lat, lon = frame.to_latlon(np.array([0.0]), np.array([0.0]))
print(json.dumps({{"after_import": after_import, "blocked": blocked, "unused": unused,
                  "ring": ring, "inside": inside, "near": near,
                  "target": [float(lat[0]), float(lon[0])], "used": sorted(set(loaded()))}}))
"""


@pytest.fixture(scope="module")
def probe() -> dict:
    code = _PROBE.format(lazy=repr(set(LAZY)))
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_the_plan_imports_do_not_load_the_lazy_packages(probe):
    assert probe["after_import"] == []


def test_a_frame_and_no_zones_do_not_load_them_either(probe):
    # The zone mask of layer 1 over a 2 x 3 grid when there is no zone: no cell blocked.
    assert probe["blocked"] == 0
    assert probe["unused"] == []


def test_the_lazy_packages_work_once_used(probe):
    # The bow tie (0,0)-(2,2)-(2,0)-(0,2) crosses itself at its centre (1, 1).
    assert probe["ring"] == "self-intersects at (1, 1)"
    # Inside the square, outside it, and on its boundary (which counts as outside).
    assert probe["inside"] == [True, False, False]
    # Cell centres 1 km inside, 0.4 km and 1 km outside the edge x = 2, within 0.5 km of it.
    assert probe["near"] == [True, True, False]
    # The frame's origin is its target.
    assert probe["target"] == pytest.approx([48.0, 11.0], abs=1e-12)
    assert {m.split(".")[0] for m in probe["used"]} == set(LAZY)
