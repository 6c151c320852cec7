"""The Python API: load, plan, export; errors name the argument; the README example runs."""

import json
import re
from pathlib import Path

import pytest
from tests.helpers.pipeline_scenes import small_scenario

import vastpath
from vastpath.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def result():
    return vastpath.plan(small_scenario(target_latlon=[30.0, 90.0]), seed=5)


def test_plan_result_has_a_status_and_its_json(result):
    assert result.status in ("safe", "unsafe")
    assert (result.status == "safe") == (result.violations == [])
    data = json.loads(result.to_json())
    assert data["status"] == result.status and data["seed"] == 5
    assert len(data["waypoints"]) == len(result.route)


def test_export_refuses_an_unsafe_plan_unless_allowed(tmp_path, result):
    data = json.loads(result.to_json())
    data["status"], data["violations"] = "unsafe", [{"kind": "pitch", "text": "pitch"}]
    with pytest.raises(InputError, match="not exported"):
        vastpath.export(data, "qgc", tmp_path / "m.plan")
    assert not (tmp_path / "m.plan").exists()
    written = vastpath.export(data, "qgc", tmp_path / "m.plan", allow_violations=True)
    assert "vastpath" in json.loads(written.read_text())


def test_errors_name_the_argument():
    with pytest.raises(InputError) as err:
        vastpath.plan(small_scenario(), method="straight")
    assert err.value.field == "method"
    with pytest.raises(InputError) as err:
        vastpath.plan(small_scenario(), seed=-1)
    assert err.value.field == "seed"
    with pytest.raises(InputError) as err:
        vastpath.load_scenario("no-such-scenario.toml")
    assert "no-such-scenario.toml" in str(err.value)


def test_the_readme_example_runs(tmp_path, monkeypatch):
    readme = (ROOT / "README.md").read_text()
    (code,) = re.findall(r"```python\n(.*?)```", readme, re.DOTALL)
    monkeypatch.chdir(tmp_path)
    names: dict = {}
    exec(compile(code, "README.md", "exec"), names)
    # the export is written exactly when the plan is safe (the example exports only then)
    assert (tmp_path / "route.plan").exists() == (names["result"].status == "safe")


def test_export_errors_name_the_argument_not_the_cli_option(tmp_path, result):
    for kwargs, field in (({"altitude": "sky"}, "altitude"), ({"vehicle": "balloon"}, "vehicle"),
                          ({"home_alt_m": float("nan")}, "home_alt_m"),
                          ({"end": "crash"}, "end")):  # fmt: skip
        with pytest.raises(InputError) as err:
            vastpath.export(result, "qgc", tmp_path / "m.plan", allow_violations=True, **kwargs)
        assert err.value.field == field
    with pytest.raises(InputError) as err:
        vastpath.export(result, "xyz", tmp_path / "m.xyz")
    assert err.value.field == "fmt"


def test_progress_is_true_under_an_evaluation_budget():
    """The layer-2 progress rises to 1 under max_evals, though the search then runs fewer
    iterations than planner.route.iterations (the bar once showed 3 of 25)."""
    scenario = small_scenario()
    seen: list[tuple[float, float]] = []
    pop = scenario.planner.route.population
    vastpath.plan(scenario, seed=1, max_evals=pop * 4, progress=lambda d, f: seen.append((d, f)))
    done = [d for d, _ in seen]
    assert 0 < len(done) < scenario.planner.route.iterations
    assert done[-1] == 1.0 and done == sorted(done) and len(set(done)) == len(done)
    assert [d * len(done) for d in done] == pytest.approx(range(1, len(done) + 1))
