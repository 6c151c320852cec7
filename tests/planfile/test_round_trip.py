"""plan.json as a model: every field survives model -> JSON -> model, and the constraint set
written from an environment rebuilds the environment's zones bit for bit."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.atomic import json_text
from vastpath.env.obstacles import Cylinders
from vastpath.env.zones import Geofence, Prisms
from vastpath.planfile import PlanFile, constraints, plan_file_of
from vastpath.planfile import model as m
from vastpath.planfile.zones import ZONE, NoFlyRecord, ZoneRecord, constraint_records

finite = st.floats(allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-6, max_value=1e7, allow_nan=False)
number = st.none() | finite
count = st.integers(0, 2**63 - 1)
index = st.integers(0, m.MAX_INDEX)
text = st.text(st.characters(exclude_categories=("Cs",)), max_size=8)
point2 = st.tuples(finite, finite)
point3 = st.tuples(finite, finite, finite)


def star(centre: tuple[float, float], scale: float, radii: list[float], turn: float) -> list:
    """A simple polygon: vertices at equal angles (from ``turn``) and positive radii."""
    angles = turn + 2 * np.pi * np.arange(len(radii)) / len(radii)
    x, y = scale * np.asarray(radii) * [np.cos(angles), np.sin(angles)]
    return [(centre[0] + a, centre[1] + b) for a, b in zip(x, y, strict=True)]


# a valid ring (plan files refuse self-intersecting ones) of arbitrary floats
ring = st.builds(star, st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)),
                 st.floats(1e-3, 1e4), st.lists(st.floats(0.2, 1.0), min_size=3, max_size=5),
                 st.floats(0, 2 * np.pi))  # fmt: skip
named = st.dictionaries(text, number, max_size=3)


def short(elements: st.SearchStrategy, min_size: int = 0) -> st.SearchStrategy:
    return st.lists(elements, min_size=min_size, max_size=3)


# one strategy per field of every model: the tests below check none is left out
WAYPOINT = {"x_km": finite, "y_km": finite, "alt_m": finite, "ground_m": number,
            "agl_m": number, "lat": st.floats(-90, 90), "lon": finite}  # fmt: skip
METRICS = {"L_km": number, "H_m": number, "T": number, "Df_km": number, "cost": number,
           "T_unit": st.just("rad")}  # fmt: skip
VIOLATION = {"kind": text, "segment": count, "value": number, "limit": number, "unit": text,
             "detail": text, "text": text}  # fmt: skip
HISTORY = {"best_cost": short(number), "evaluations": short(count), "iterations": count,
           "nfev": count, "best_f": number}  # fmt: skip
HEADING = {"method": text, "sequence": short(index, 1), "J": number, "terms": named,
           "evaluations": count, "impassable": short(index), "passable": st.none() | st.booleans(),
           "adaptation": text}  # fmt: skip
SUBREGION = {"index": index, "ring": index, "sector": index, "r_inner_km": finite,
             "r_outer_km": finite, "phi0_rad": finite, "phi1_rad": finite, "P": finite,
             "centroid_km": point2}  # fmt: skip
NO_FLY_ZONE = {"center_km": point2, "radius_km": positive, "top_m": number, "name": text}
UPDATE_ZONE = {"kind": st.just("cylinder"), "center_km": point2, "radius_m": positive,
               "name": text}
UPDATE = {"source": text, "fields": short(text),
          "zones": short(st.fixed_dictionaries(UPDATE_ZONE)),
          "no_fly": short(st.fixed_dictionaries(NO_FLY_ZONE)),
          "scenario": st.dictionaries(text, st.none() | st.integers() | text,
                                      max_size=2)}  # fmt: skip
REPLAN = {"flown_waypoints": count, "position": point3,
          "updates": short(st.fixed_dictionaries(UPDATE)),
          "changed_subregions": short(index), "layer1": text, "layer2": text,
          "old_remaining_sequence": short(index), "new_sequence": short(index),
          "remaining_cost_terms": named}  # fmt: skip
SLAB = {"name": text, "floor_m": number, "ceiling_m": number,
        "margin_m": st.none() | st.floats(0, 1e6)}  # fmt: skip
CYLINDER = SLAB | {"kind": st.just("cylinder"), "center_km": point2, "radius_m": positive}
POLYGON = SLAB | {"kind": st.just("polygon"), "vertices_km": ring}
REFINE = {"on": st.booleans(), "changed": st.booleans(), "route_from": text}
FLIGHT_LEG = {k: number for k in ("ground_speed_ms", "air_speed_ms", "heading_deg", "wind_u_ms",
                                   "wind_v_ms", "time_s", "energy_wh")}  # fmt: skip
FLIGHT_TOTAL = {"time_s": number, "energy_wh": number, "reserve_wh": number}
FLIGHT = {"profile": st.sampled_from(["fixed-wing", "multirotor"]), "cruise_air_speed_ms": finite,
          "legs": short(st.fixed_dictionaries(FLIGHT_LEG)),
          "total": st.fixed_dictionaries(FLIGHT_TOTAL)}  # fmt: skip
VEHICLE = {"cruise_speed_ms": st.none() | positive}
RALLY = {"x_km": finite, "y_km": finite, "lat": st.none() | st.floats(-90, 90),
         "lon": st.none() | finite, "alt_m": number}  # fmt: skip
PLAN = {
    "format_version": st.just(2), "status": st.sampled_from(["safe", "unsafe"]),
    "status_reason": text, "scenario": text, "terrain": st.sampled_from(["synthetic", "raster"]),
    "method": text, "optimiser": text, "seed": st.none() | count, "frame": text,
    "waypoints": short(st.fixed_dictionaries(WAYPOINT), 2), "decision_waypoints": count,
    "searched_route": short(point3), "metrics": st.fixed_dictionaries(METRICS),
    "cost_terms": named, "violations": short(st.fixed_dictionaries(VIOLATION)),
    "searched_route_violations": st.dictionaries(text, count, max_size=3), "timings_s": named,
    "history": st.fixed_dictionaries(HISTORY),
    "zones": short(st.fixed_dictionaries(CYLINDER) | st.fixed_dictionaries(POLYGON)),
    "geofence_km": ring,
    "refine": st.fixed_dictionaries(REFINE),
    "vehicle": st.fixed_dictionaries(VEHICLE),
    "rally": short(st.fixed_dictionaries(RALLY)),
    "heading": st.fixed_dictionaries(HEADING),
    "corridor": st.fixed_dictionaries({"start_km": point2,
                                       "subregions": short(st.fixed_dictionaries(SUBREGION))}),
    "replan": st.fixed_dictionaries(REPLAN),
    "flight": st.fixed_dictionaries(FLIGHT),
}  # fmt: skip


def test_the_strategies_cover_every_field_of_every_model():
    pairs = [(WAYPOINT, m.Waypoint), (METRICS, m.Metrics), (VIOLATION, m.ViolationRecord),
             (HISTORY, m.History), (HEADING, m.Heading), (SUBREGION, m.Subregion),
             (NO_FLY_ZONE, NoFlyRecord), (UPDATE, m.UpdateRecord), (REPLAN, m.Replan),
             (REFINE, m.Refine), (FLIGHT_LEG, m.FlightLeg), (FLIGHT_TOTAL, m.FlightTotal),
             (FLIGHT, m.FlightRecord),
             (VEHICLE, m.VehicleRecord), (RALLY, m.RallyRecord),
             (CYLINDER | POLYGON, ZoneRecord), (PLAN, PlanFile)]  # fmt: skip
    for strategies, model in pairs:
        assert set(strategies) == set(model.model_fields), model.__name__


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.fixed_dictionaries(PLAN))
def test_model_to_json_to_model_is_the_identity(data):
    plan = plan_file_of(data)
    text = json_text(plan.to_json_dict())
    again = plan_file_of(json.loads(text))
    assert again == plan
    assert again.to_json_dict() == plan.to_json_dict()
    assert json.loads(text) == json.loads(json.dumps(data))  # every field, as given


def assert_same_cylinders(a: Cylinders, b: Cylinders) -> None:
    for f in ("xy_km", "radius_km", "top_m", "cause", "bottom_m", "margin_km", "name"):
        x, y = getattr(a, f), getattr(b, f)
        if x.dtype.kind == "f":
            assert x.tobytes() == y.tobytes(), f  # bit for bit (NaN margins included)
        else:
            assert np.array_equal(x, y), f


def assert_same_prisms(a: Prisms, b: Prisms) -> None:
    for f in ("edges", "owner", "bottom_m", "top_m", "margin_km"):
        assert getattr(a, f).tobytes() == getattr(b, f).tobytes(), f
    assert a.name.tolist() == b.name.tolist()


slab = st.tuples(st.none() | st.floats(-500, 9000), st.none() | st.floats(0, 2e4),
                 st.none() | st.floats(0, 5e4))  # fmt: skip


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    cylinders=short(st.tuples(point2, positive, slab, text)),
    polygons=short(st.tuples(ring, slab, text)),
    fence=st.none() | ring,
)
def test_written_constraints_rebuild_exactly(cylinders, polygons, fence):
    """Zones in the scenario's metres, as the environment builds them (metres / 1000):
    written, read back through JSON and rebuilt, every float the same."""

    def value(v, default, per=1.0):
        return default if v is None else v / per

    env_cyl = Cylinders(
        np.array([c for c, *_ in cylinders], float).reshape(-1, 2),
        np.array([r / 1e3 for _, r, _, _ in cylinders], float),
        np.array([value(s[1], np.inf) for _, _, s, _ in cylinders], float),
        [ZONE] * len(cylinders),
        np.array([value(s[0], -np.inf) for _, _, s, _ in cylinders]),
        np.array([value(s[2], np.nan, 1e3) for _, _, s, _ in cylinders]),
        [n for *_, n in cylinders],
    )  # fmt: skip
    prisms = Prisms.from_polygons(
        [np.array(v, float) for v, _, _ in polygons],
        [value(s[0], -np.inf) for _, s, _ in polygons],
        [value(s[1], np.inf) for _, s, _ in polygons],
        [value(s[2], np.nan, 1e3) for _, s, _ in polygons],
        [n for *_, n in polygons],
    )
    geofence = None if fence is None else Geofence.from_vertices(np.array(fence, float))
    env = SimpleNamespace(cylinders=env_cyl, prisms=prisms, geofence=geofence)
    data = {"waypoints": []} | constraint_records(env)
    rebuilt = constraints(plan_file_of(json.loads(json_text(data))))
    assert_same_cylinders(rebuilt.cylinders, env_cyl)
    assert_same_prisms(rebuilt.prisms, prisms)
    if fence is None:
        assert rebuilt.geofence is None
    else:
        assert_same_prisms(rebuilt.geofence.prism, geofence.prism)
