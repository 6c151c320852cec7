"""Scenario validation: every bad input gives one line naming the field, through the CLI too."""

import tomllib

import pytest
from tests.helpers.cli import one_line, run_cli

from vastpath import scenario as sc
from vastpath.errors import InputError


def paper_dict() -> dict:
    return tomllib.loads(sc.builtin("paper").to_toml())


def test_builtins_round_trip_through_toml():
    for name in sc.builtin_names():
        s = sc.builtin(name)
        assert sc.loads(s.to_toml()) == s


def test_default_is_paper():
    assert sc.resolve(None).name == "paper"
    assert sc.resolve(None).airspace.start_km == (-674.0, 156.0)


def _mutated(path: tuple, value) -> dict:
    data = paper_dict()
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


BAD = [
    (("airspace",), KeyError, "airspace", "missing"),
    (("environment", "resolution_km"), KeyError, None, None),  # has a default: valid
    (("airspace", "start_km"), [0.0, 0.0], "airspace", "on the target"),
    (("airspace", "start_km"), [900.0, 0.0], "airspace", "outside radius_km"),
    (("airspace", "radius_km"), -5.0, "airspace.radius_km", "greater than 0"),
    (("airspace", "radius_km"), "far", "airspace.radius_km", "valid number"),
    (("airspace", "start_km"), [float("nan"), 1.0], "airspace.start_km[0]", "finite"),
    (("obstacles", "elevation_m"), 20000.0, "obstacles.elevation_m", "less than or equal"),
    (("obstacles", "visibility_km"), -1.0, "obstacles.visibility_km", "greater than or equal"),
    (("uav", "altitude_max_m"), 10.0, "uav", "altitude_max_m"),
    (("decomposition", "sectors"), [8, 12], "decomposition", "double"),
    (("probability", "weights"), [0.5, 0.5, 0.5], "probability", "sum to 1"),
    (("environment", "elevation", "mean"), KeyError, "environment.elevation.mean", "missing"),
    (("environment", "elevation", "colour"), "red", "environment.elevation.colour", "unknown"),
    (("bogus",), 1, "bogus", "unknown field"),
    (("environment", "wind", "seed"), -1, "environment.wind.seed", "greater than or equal"),
]


@pytest.mark.parametrize(("path", "value", "field", "words"), BAD)
def test_invalid_scenarios_name_the_field(path, value, field, words):
    data = _mutated(path, value)
    if field is None:
        sc.from_dict(data)
        return
    with pytest.raises(InputError) as info:
        sc.from_dict(data)
    assert info.value.field == field
    assert words in info.value.problem
    assert "\n" not in str(info.value)


def test_unreadable_and_invalid_toml(tmp_path):
    with pytest.raises(InputError, match="cannot be read"):
        sc.load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("airspace = [", encoding="utf-8")
    with pytest.raises(InputError, match="not valid TOML"):
        sc.load(bad)


def test_relative_raster_paths_resolve_against_the_file(tmp_path):
    data = paper_dict()
    data["environment"]["elevation"] = {"source": "file", "path": "dem.tif"}
    import tomli_w

    f = tmp_path / "s.toml"
    f.write_text(tomli_w.dumps(data), encoding="utf-8")
    assert sc.load(f).environment.elevation.path == tmp_path / "dem.tif"


@pytest.mark.parametrize(("path", "value", "field", "words"), [b for b in BAD if b[2]])
def test_cli_reports_invalid_scenarios_in_one_line_with_exit_2(tmp_path, path, value, field, words):
    import tomli_w

    data = _mutated(path, value)
    f = tmp_path / "s.toml"
    f.write_text(tomli_w.dumps(data), encoding="utf-8")
    proc = run_cli("scenario", "check", str(f))
    one_line(proc, start=f"error: {field}")


def test_cli_show_and_list():
    proc = run_cli("scenario", "show", "m1")
    assert proc.returncode == 0
    assert sc.loads(proc.stdout) == sc.builtin("m1")
    listed = run_cli("scenario", "list")
    assert all(name in listed.stdout for name in sc.builtin_names())
    assert run_cli("scenario", "show", "nope").returncode == 2


def test_defaults_are_the_papers():
    # Sec. 3.2.1 thresholds, Sec. 4.1.1 colony (50 ants, 100 iterations, Q 20; alpha 2, beta 5,
    # rho 0.3 as chosen from Fig. 6), the Eq. 25 safety distance S = 800 m
    o, h, u = sc.ObstacleThresholds(), sc.HeadingSettings(), sc.UAV()
    assert (o.elevation_m, o.visibility_km, o.wind_ms) == (5200.0, 0.8, 25.0)
    assert (h.method, h.ants, h.iterations, h.q) == ("iaco", 50, 100, 20.0)
    assert (h.alpha, h.beta, h.rho) == (2.0, 5.0, 0.3)
    assert u.safety_distance_m == 800.0
    assert sc.RouteSettings().method == "amdbo" and sc.PlannerSettings().passable_corridor
    # Sec. 3.4 and the project's choices where the paper gives none (docs/paper-mapping.md)
    p = sc.RouteSettings()
    assert (p.population, p.iterations, p.weights) == (30, 300, (0.4, 0.3, 0.3))
    assert (u.altitude_min_m, u.altitude_max_m, u.max_pitch_deg, u.max_yaw_deg) == (
        200.0, 3000.0, 30.0, 60.0)  # fmt: skip


def small_dict(**airspace) -> dict:
    """A 20 km scene over flat ground at 300 m (synthetic, constant weather)."""
    flat = {"source": "synthetic", "mean": 300.0, "std": 0.0}
    return {
        "airspace": {"start_km": [-15.0, 0.0], "radius_km": 20.0, **airspace},
        "environment": {"resolution_km": 1.0, "elevation": flat,
                        "visibility": {"source": "synthetic", "mean": 30.0, "std": 0.0},
                        "wind": {"source": "synthetic", "mean": 5.0, "std": 0.0}},
        "decomposition": {"min_ring_km": 5.0, "max_ring_km": 10.0},
    }  # fmt: skip


def test_end_heights_above_ground():
    from vastpath.env.environment import prepare_environment

    env = prepare_environment(sc.from_dict(small_dict(start_agl_m=500.0, target_agl_m=250.0)))
    assert env.start[2] == pytest.approx(800.0) and env.target[2] == pytest.approx(550.0)
    default = prepare_environment(sc.from_dict(small_dict()))
    assert default.start[2] == pytest.approx(300.0 + 200.0)  # terrain + altitude_min_m
    with pytest.raises(InputError) as info:
        prepare_environment(sc.from_dict(small_dict(start_agl_m=50.0)))  # below the band
    assert info.value.field == "airspace.start_agl_m" and "band" in info.value.problem
    with pytest.raises(InputError) as info:
        sc.from_dict(small_dict(start_agl_m=500.0, start_alt_m=900.0))
    assert info.value.field == "airspace" and "not both" in info.value.problem


def test_raster_units_and_preferred_height_fields():
    data = small_dict()
    data["environment"]["elevation"] = {"source": "file", "path": "dem.tif", "units": "ft"}
    data["planner"] = {"route": {"preferred_agl_m": 300.0, "preferred_agl_km_per_km": 2.0}}
    s = sc.loads(sc.from_dict(data).to_toml())
    assert s.environment.elevation.units == "ft"
    assert (s.planner.route.preferred_agl_m, s.planner.route.preferred_agl_km_per_km) == (300, 2)
    assert sc.RouteSettings().preferred_agl_m is None  # off by default
    with pytest.raises(InputError) as info:
        sc.from_dict(data | {"planner": {"route": {"preferred_agl_m": -1.0}}})
    assert info.value.field == "planner.route.preferred_agl_m"


def test_counts_and_work_are_bounded_and_limits_override(monkeypatch):
    """Issue 11: counts bounded in the model, work against limits.max_evaluations."""
    base = sc.builtin("m1").model_dump(mode="json", exclude_none=True)
    path = base["planner"]["route"]
    with pytest.raises(InputError) as info:
        sc.from_dict(base | {"planner": {"route": path | {"population": 10_001}}})
    assert info.value.field == "planner.route.population"
    big = base | {"planner": {"route": path | {"population": 10_000, "iterations": 10_000}}}
    with pytest.raises(InputError, match=r"limits\.max_evaluations"):
        sc.from_dict(big)
    assert sc.from_dict(big | {"limits": {"max_evaluations": 10**8}}).limits.max_evaluations
    monkeypatch.setenv("VASTPATH_MAX_EVALUATIONS", str(10**8))
    assert sc.limit(sc.from_dict(big), "max_evaluations") == 10**8


def test_strict_values_and_known_methods():
    base = sc.builtin("m1").model_dump(mode="json", exclude_none=True)
    for section, key, value in [("route", "iterations", "300"), ("route", "population", 30.0),
                                ("heading", "ants", True), ("heading", "method", "amdbo"),
                                ("route", "method", "iaco")]:  # fmt: skip
        bad = base | {"planner": {section: base["planner"][section] | {key: value}}}
        with pytest.raises(InputError) as info:
            sc.from_dict(bad)
        assert info.value.field == f"planner.{section}.{key}"
    ok = base | {"planner": base["planner"] | {"adapt_corridor": False}}
    ok["airspace"]["radius_km"] = 700  # an int where a float is expected stays accepted
    assert sc.from_dict(ok).airspace.radius_km == 700.0


def test_deep_toml_is_an_input_error():
    with pytest.raises(InputError, match="nested too deeply"):
        sc.loads("a = " + "[" * 5000 + "]" * 5000, source="deep.toml")
