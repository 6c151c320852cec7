"""plan-batch: resumes after a kill, shares one environment, checks its input, exits 3."""

from __future__ import annotations

import csv
import json
import re
import sqlite3
from pathlib import Path

import pytest
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import batch
from vastpath.errors import InputError
from vastpath.pipeline import plan
from vastpath.runs.executors import SerialExecutor

MISSIONS = """scenario = "small.toml"
seed = 3

[[mission]]
name = "west"
start_km = [-90.0, 20.0]

[[mission]]
name = "south"
start_km = [-30.0, -85.0]

[[mission]]
name = "east"
start_km = [70.0, 40.0]
"""


@pytest.fixture
def missions_file(tmp_path: Path) -> Path:
    (tmp_path / "small.toml").write_text(small_scenario().to_toml())
    path = tmp_path / "missions.toml"
    path.write_text(MISSIONS)
    return path


class KilledAfterOne(SerialExecutor):
    """Runs one mission, then dies as a killed run would (nothing after it is stored)."""

    def map_unordered(self, fn, items):
        yield fn(items[0])
        raise KeyboardInterrupt


def stored(out: Path) -> dict[str, float]:
    with sqlite3.connect(out / "results.sqlite") as db:
        return dict(db.execute("SELECT key, finished_at FROM runs").fetchall())


def test_plan_batch_resumes_after_a_kill(missions_file, tmp_path, monkeypatch) -> None:
    missions = batch.load_missions(missions_file)
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        batch.run_batch(missions, out, KilledAfterOne(), base_seed=3)
    first = stored(out)
    assert len(first) == 1
    calls: list[str] = []
    real = batch.plan_mission

    def counting(mission, env_file, seed):
        calls.append(mission.name)
        return real(mission, env_file, seed)

    monkeypatch.setattr(batch, "plan_mission", counting)
    report = batch.run_batch(missions, out, SerialExecutor(), base_seed=3)
    assert report.planned == 2 and len(calls) == 2
    done_first = next(iter(first))
    assert all(f"mission={name}/" not in done_first for name in calls)  # not recomputed
    after = stored(out)
    assert len(after) == 3 and after[done_first] == first[done_first]
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert [r["mission"] for r in rows] == ["west", "south", "east"]
    for name in ("west", "south", "east"):
        data = json.loads((out / "missions" / name / "plan.json").read_text())
        assert data["status"] in ("safe", "unsafe") and len(data["waypoints"]) >= 2
    calls.clear()
    again = batch.run_batch(missions, out, SerialExecutor(), base_seed=3)
    assert again.planned == 0 and calls == []
    assert [r["cost"] for r in again.rows] == [r["cost"] for r in report.rows]


def test_shared_environment_gives_the_plan_of_a_lone_run(missions_file, tmp_path) -> None:
    missions = batch.load_missions(missions_file)
    assert len({m.env_key for m in missions}) == 1  # one environment for all three
    report = batch.run_batch(missions, tmp_path / "out", SerialExecutor(), base_seed=3)
    assert report.environments_built == 1
    assert len(list((tmp_path / "out" / "environments").iterdir())) == 1
    row = report.rows[1]
    alone = plan(small_scenario(start_km=[-30.0, -85.0]), rng=int(row["seed"]))
    assert alone.terms["F"] == pytest.approx(row["cost"], rel=1e-12)


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ('[[mission]]\nname = "a"\nstart_km = [1, 2]\nspeed = 3\n', "mission.0.speed"),
        ('[[mission]]\nname = "a"\n[[mission]]\nname = "a"\n', "mission.1.name"),
        ('[[mission]]\nname = "../x"\n', "mission.0"),
        ('[[mission]]\nmethod = "fast"\n', "mission.0.method"),
        ('scenario = "nowhere"\n[[mission]]\n', "scenario"),
        ("seed = 1\n", "mission"),
    ],
)
def test_bad_missions_name_the_field(tmp_path, text, field) -> None:
    path = tmp_path / "m.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        batch.load_missions(path)
    assert err.value.field == f"{path}: {field}"


def test_cli_exits_3_when_a_mission_is_not_safe(missions_file, tmp_path, run_cli) -> None:
    text = MISSIONS.split("[[mission]]")[0] + '[[mission]]\nname = "w"\nstart_km = [-90.0, 20.0]\n'
    text += 'method = "direct-dbo"\n'
    missions_file.write_text(text)
    proc = run_cli("plan-batch", str(missions_file), "--out", "o", cwd=tmp_path)
    data = json.loads((tmp_path / "o" / "missions" / "w" / "plan.json").read_text())
    assert proc.returncode == (0 if data["status"] == "safe" else 3), proc.stderr
    assert any("mission" in line and "seed" in line for line in proc.stdout.splitlines())
    assert re.search(rf"│ w +│ \w+ +│ +{data['seed']} │", proc.stdout)  # each mission's seed
    bad = run_cli("plan-batch", "nope.toml", "--executor", "ray", cwd=tmp_path)
    assert bad.returncode == 2 and "executor" in bad.stderr


def test_seed_same_gives_every_mission_the_seed_of_plan(missions_file, tmp_path) -> None:
    planner_seed = small_scenario().planner.seed
    text = MISSIONS.replace("seed = 3\n", 'seed = "same"\n')
    text += '\n[[mission]]\nname = "own"\nstart_km = [10.0, 90.0]\nseed = 11\n'
    missions_file.write_text(text)
    seeds = {m.name: m.seed for m in batch.load_missions(missions_file)}
    assert seeds == {"west": planner_seed, "south": planner_seed, "east": planner_seed, "own": 11}
    by_mission = MISSIONS + '\n[[mission]]\nname = "like-plan"\nstart_km = [10.0, 90.0]\n'
    missions_file.write_text(by_mission + 'seed = "same"\n')
    seeds = {m.name: m.seed for m in batch.load_missions(missions_file)}
    assert seeds["like-plan"] == planner_seed and seeds["west"] is None  # derived from seed 3
    missions_file.write_text(MISSIONS.replace("seed = 3\n", 'seed = "other"\n'))
    with pytest.raises(InputError, match="seed"):
        batch.load_missions(missions_file)


def test_the_plan_of_seed_same_is_the_plan_of_plan(missions_file, tmp_path) -> None:
    missions_file.write_text(MISSIONS.replace("seed = 3\n", 'seed = "same"\n').split(
        '[[mission]]\nname = "south"')[0])  # fmt: skip
    report = batch.run_batch(batch.load_missions(missions_file), tmp_path / "out")
    (row,) = report.rows
    alone = plan(small_scenario(start_km=[-90.0, 20.0]))  # plan's default seed
    assert int(row["seed"]) == small_scenario().planner.seed
    assert alone.terms["F"] == pytest.approx(row["cost"], rel=1e-12)


class Seen(SerialExecutor):
    """Records the runner's tasks and computes none of them."""

    def __init__(self) -> None:
        super().__init__()
        self.tasks: list = []

    def map_unordered(self, fn, items):
        self.tasks.extend(items)
        raise KeyboardInterrupt


def test_the_files_base_seed_seeds_the_missions(missions_file, tmp_path) -> None:
    missions = batch.load_missions(missions_file)
    assert {m.base_seed for m in missions} == {3}
    seen = Seen()
    with pytest.raises(KeyboardInterrupt):
        batch.run_batch(missions, tmp_path / "out", seen)
    assert seen.tasks and all(settings.seed == 3 for _, settings, _ in seen.tasks)
