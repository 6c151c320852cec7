"""A plan.json written by an earlier vastpath still reads, field by field.

``data/plan_v2.json`` is a version-2 file written before ``[planner.path]`` became
``[planner.route]``: the small end-to-end scene (tests/helpers/pipeline_scenes.py) with a
cylinder and a polygonal zone, a geofence and a rally point, planned with seed 5 and replanned
from waypoint 1 after ``data/storm.toml`` (a cylinder zone and ``[scenario.planner.path]``
``iterations = 12``), so it holds every section, a replan's among them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vastpath.planfile import FORMAT_VERSION, constraints, read_plan_file

DATA = Path(__file__).parent / "data"
FIXTURE = DATA / "plan_v2.json"


@pytest.fixture(scope="module")
def data() -> dict:
    return json.loads(FIXTURE.read_text())


def test_the_version_2_fixture_is_a_file_of_the_current_layout(data):
    assert data["format_version"] == 2 == FORMAT_VERSION
    assert data["replan"]["updates"][0]["scenario"] == {"planner": {"path": {"iterations": 12}}}


def test_every_field_of_a_version_2_file_reads_as_written(data):
    document = read_plan_file(FIXTURE)
    read = document.to_json_dict()
    assert list(read) == list(data)  # the same fields, in the layout's order
    for key, value in data.items():
        assert read[key] == value, key
    route = np.array([(w["x_km"], w["y_km"], w["alt_m"]) for w in data["waypoints"]])
    assert document.route().tobytes() == route.tobytes()
    # the typed view agrees with the text: the replan's echo of the update as it was written
    assert document.replan.updates[0].source == "storm.toml"
    assert document.replan.updates[0].scenario == {"planner": {"path": {"iterations": 12}}}
    assert document.heading.sequence == data["heading"]["sequence"]


def test_the_constraints_of_a_version_2_file_rebuild(data):
    rebuilt = constraints(read_plan_file(FIXTURE))
    cylinders = [z for z in data["zones"] if z["kind"] == "cylinder"]
    assert rebuilt.cylinders.radius_km.tolist() == [z["radius_m"] / 1e3 for z in cylinders]
    assert [z["name"] for z in cylinders] == ["tower", "storm"]  # the replan's zone too
    assert rebuilt.prisms.margin_km.tolist() == [1.2345]
    assert rebuilt.geofence is not None
