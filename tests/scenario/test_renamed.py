"""Old field names at the file boundary: ``[planner.path]`` (before ``[planner.route]``) is read
as ``[planner.route]`` with a FutureWarning naming both, in a scenario file and in an update
fragment's ``[scenario]`` table; a file that gives both is an error naming the field."""

from __future__ import annotations

import copy
import warnings

import pytest
from hypothesis import given
from hypothesis import strategies as st
from tests.helpers.cli import one_line
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.errors import InputError
from vastpath.pipeline import plan
from vastpath.replanning import apply_updates, load_update

OLD_NAME = "planner.path is the old name of planner.route"


@pytest.fixture(scope="module")
def texts() -> tuple[str, str]:
    """A small scenario's TOML as written now and as written before the rename."""
    new = small_scenario().to_toml()
    assert new.count("[planner.route]") == 1 and "[planner.path]" not in new
    return new, new.replace("[planner.route]", "[planner.path]")


def test_an_old_scenario_loads_with_the_warning_and_plans_the_same_route(texts):
    new, old = texts
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the new spelling warns of nothing
        current = sc.loads(new)
    with pytest.warns(FutureWarning, match=OLD_NAME):
        renamed = sc.loads(old)
    assert renamed == current
    assert renamed.planner.route.iterations == 15  # the small scene's, not the default 300
    a, b = plan(current, rng=3), plan(renamed, rng=3)
    assert a.status == b.status
    assert a.route.tobytes() == b.route.tobytes()


def test_both_names_is_an_error_naming_the_field(texts):
    new, _ = texts
    both = new + "\n[planner.path]\niterations = 20\n"
    with pytest.raises(InputError) as info:
        sc.loads(both)
    assert info.value.field == "planner.route"
    assert "planner.path" in info.value.problem


def test_an_update_fragment_may_still_say_path(tmp_path):
    env = plan(small_scenario(), rng=0).env
    old = tmp_path / "old.toml"
    old.write_text("[scenario.planner.path]\niterations = 12\n")
    with pytest.warns(FutureWarning, match=f"{old}: scenario.{OLD_NAME}"):
        update = load_update(old, env)
    assert update.scenario == {"planner": {"route": {"iterations": 12}}}
    updated, _ = apply_updates(env, [update])
    assert updated.scenario.planner.route.iterations == 12
    both = tmp_path / "both.toml"
    both.write_text("[scenario.planner.path]\niterations = 12\n[scenario.planner.route]\n")
    with pytest.raises(InputError) as info:
        load_update(both, env)
    assert info.value.field == f"{both}: scenario.planner.route"


table = st.dictionaries(st.sampled_from(["iterations", "population", "method"]),
                        st.integers(1, 9), max_size=3)  # fmt: skip
planner = st.fixed_dictionaries({}, optional={"seed": st.integers(0, 9), "heading": table})


@given(planner, table, st.sampled_from(["path", "route", None]))
def test_renaming_moves_only_the_old_key_and_never_changes_the_input(rest, route, key):
    data = {"name": "x", "planner": rest | ({} if key is None else {key: route})}
    given_data = copy.deepcopy(data)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = sc.renamed(data)
    assert data == given_data
    assert len(caught) == (key == "path")
    expected = {"name": "x", "planner": rest | ({} if key is None else {"route": route})}
    assert out == expected
    assert list(out["planner"]) == [k if k != "path" else "route" for k in data["planner"]]


@pytest.mark.parametrize("data", [[], {"planner": []}, {"planner": {"path": 3}}])
def test_data_of_the_wrong_shape_is_left_to_the_model(data):
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        out = sc.renamed(data)
        with pytest.raises(InputError) as info:
            sc.from_dict(data)
    assert out == (data if data != {"planner": {"path": 3}} else {"planner": {"route": 3}})
    assert info.value.field.startswith(("scenario", "planner", "airspace"))


def test_every_renamed_field_names_a_table_of_the_model():
    for (*table, old), new in sc.RENAMED.items():
        model = sc.Scenario
        for key in table:
            model = model.model_fields[key].annotation
        assert new in model.model_fields and old not in model.model_fields


def test_the_command_line_reads_an_old_file_with_one_warning_line(run_cli, texts, tmp_path):
    new, old = texts
    path = tmp_path / "old.toml"
    path.write_text(old)
    one_line(run_cli("scenario", "check", str(path)), OLD_NAME, code=0, start="warning: ")
    path.write_text(new + "\n[planner.path]\niterations = 20\n")
    one_line(run_cli("scenario", "check", str(path)), "planner.path", start="error: planner.route")
