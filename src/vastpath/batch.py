"""Many missions: plan every mission of a ``missions.toml`` through :mod:`vastpath.runs`.

A missions file names a default scenario and lists missions, each a start (and optionally its
own scenario, target, method or seed)::

    scenario = "paper"        # built-in name or TOML path (relative to this file)
    method = "two-layer"
    seed = 0                  # base seed; a mission without ``seed`` gets one from its key;
                              # "same": every mission gets its scenario's planner.seed, the
                              # seed ``vastpath plan`` uses (a mission may say so too)

    [[mission]]
    name = "north"
    start_km = [-600.0, 120.0]

Missions whose scenarios differ only in the start share one environment: it is built once in
the calling process and written to ``OUT/environments/<key>.nc``; a worker reads each file
once (per process) and sets the mission's start on it. (An unset ``airspace.radius_km`` is the
start distance, so missions share an environment only when the scenario fixes the radius;
forecast-mode scenarios read the weather at the start's ring times, so each has its own.)
Every finished mission is stored in ``OUT/results.sqlite`` at once (resumable: a rerun
plans only the missions not stored yet; two processes on one ``OUT`` share the missions,
each claiming a mission before planning it); the summary writes ``OUT/summary.csv`` and
``OUT/missions/<name>/plan.json`` for every mission.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import json
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import xarray as xr
from pydantic import Field, model_validator

from vastpath import scenario as sc
from vastpath.atomic import finite_json, json_text, write_text
from vastpath.errors import InputError, PlanInfeasible
from vastpath.runs.campaign import Campaign, Record, Settings
from vastpath.runs.executors import Executor
from vastpath.runs.runner import run_campaign
from vastpath.runs.store import ResultStore

NAMESPACE = "plan-batch"
NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
START_FIELDS = ("start_km", "start_latlon", "start_alt_m")
SUMMARY_COLUMNS = ("mission", "status", "method", "seed", "L_km", "H_m", "T", "Df_km", "cost",
                   "violations", "seconds", "status_reason")  # fmt: skip


# --------------------------------------------------------------------------- the file


class MissionModel(sc.Strict):
    """One ``[[mission]]``: a name and a start, optionally its own scenario, target, method,
    seed and start altitude."""

    name: str | None = None
    scenario: str | None = None
    start_km: sc.Point2 | None = None
    start_latlon: sc.Point2 | None = None
    start_alt_m: sc.Finite | None = None
    target_latlon: sc.Point2 | None = None
    method: str | None = None
    seed: sc.Seed | Literal["same"] | None = None

    @model_validator(mode="after")
    def _check(self) -> MissionModel:
        if self.name is not None and not NAME.match(self.name):
            raise ValueError(f"name {self.name!r}: letters, digits, '_', '-', '.' (at most 64)")
        if self.start_km is not None and self.start_latlon is not None:
            raise ValueError("give start_km or start_latlon, not both")
        return self


class MissionsModel(sc.Strict):
    """A missions file."""

    scenario: str = "paper"
    method: str = "two-layer"
    seed: sc.Seed | Literal["same"] = 0
    mission: Annotated[list[MissionModel], Field(min_length=1)]


@dataclass(frozen=True)
class Mission:
    """A resolved mission: its full scenario (as JSON), method, seed (None: derived from the
    file's ``base_seed`` and its key), environment key and the digest that keys its stored
    run (what it computes)."""

    name: str
    scenario_json: str
    method: str
    seed: int | None
    env_key: str
    digest: str
    base_seed: int = 0


@dataclass(frozen=True)
class MissionSpec:
    """The run spec the runner stores: name and digest (a changed mission is a new run)."""

    mission: str
    digest: str


def _hash(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def env_key(scenario: sc.Scenario) -> str:
    """Key of the environment a scenario needs: its airspace without the start, environment,
    obstacles (and, in forecast mode, the start, the forecast and the cruise speed; when the
    radius is unset, the start too, as the radius is the start distance)."""
    data = scenario.model_dump(mode="json", exclude_none=True)
    key = {k: data.get(k) for k in ("airspace", "environment", "obstacles", "forecast")}
    key["cruise_speed_ms"] = data["uav"].get("cruise_speed_ms")
    if scenario.forecast is None and scenario.airspace.radius_km is not None:
        key["airspace"] = {k: v for k, v in data["airspace"].items() if k not in START_FIELDS}
    return _hash(json.dumps(key, sort_keys=True))


def start_km(scenario: sc.Scenario) -> np.ndarray:
    """The scenario's start in the local frame (km)."""
    from vastpath.env.frame import Frame

    air = scenario.airspace
    if air.start_km is not None:
        return np.asarray(air.start_km, dtype=float)
    x, y = Frame(*air.target_latlon).from_latlon(
        np.asarray(air.start_latlon[0]), np.asarray(air.start_latlon[1])
    )
    return np.array([float(x), float(y)])


def load_missions(path: str | Path) -> list[Mission]:
    """Read and check a missions file; InputError names the file and the bad field."""
    from vastpath.pipeline import METHODS

    p = Path(path)
    model = sc.validated(MissionsModel, sc.read_toml(p), str(p), "missions")
    cache: dict[str, sc.Scenario] = {}

    def base(name: str, field: str) -> sc.Scenario:
        if name not in cache:
            local = p.parent / name
            try:
                cache[name] = sc.load(local) if local.suffix == ".toml" else sc.resolve(name)
            except InputError as err:
                raise InputError(f"{p}: {field}", str(err)) from None
        return cache[name]

    default = base(model.scenario, "scenario")
    missions, names = [], set()
    for i, m in enumerate(model.mission):
        field = f"mission.{i}"
        name = m.name or f"mission-{i:03d}"
        if name in names:
            raise InputError(f"{p}: {field}.name", f"{name!r} is used twice")
        names.add(name)
        method = m.method or model.method
        if method not in METHODS:
            raise InputError(f"{p}: {field}.method", f"unknown planner {method!r}")
        s = default if m.scenario is None else base(m.scenario, f"{field}.scenario")
        d = s.model_dump(mode="json", exclude_none=True)
        air = d["airspace"]
        if m.start_km is not None or m.start_latlon is not None:
            for f in START_FIELDS:
                air.pop(f, None)
        for f in (*START_FIELDS, "target_latlon"):
            if getattr(m, f) is not None:
                air[f] = list(getattr(m, f)) if f != "start_alt_m" else m.start_alt_m
        d["name"] = f"{d.get('name', 'scenario')}/{name}"
        try:
            ms = sc.from_dict(d)
        except InputError as err:
            raise InputError(f"{p}: {field}", str(err)) from None
        text = json.dumps(ms.model_dump(mode="json", exclude_none=True), sort_keys=True)
        seed = m.seed
        if seed is None and model.seed == "same":
            seed = "same"
        if seed == "same":
            seed = ms.planner.seed
        base_seed = 0 if model.seed == "same" else model.seed
        digest = _hash(json.dumps([text, method, seed, base_seed]))
        missions.append(Mission(name, text, method, seed, env_key(ms), digest, base_seed))
    return missions


# --------------------------------------------------------------------------- one mission


@functools.lru_cache(maxsize=4)
def _shared_dataset(path: str) -> xr.Dataset:
    """One environment file, read once per process."""
    from vastpath.env.build import read_environment

    return read_environment(path)


def mission_dataset(scenario: sc.Scenario, env_file: str | None) -> xr.Dataset | None:
    """The shared environment with this mission's start set, or None to build it here."""
    if env_file is None:
        return None
    ds = _shared_dataset(env_file)
    start = start_km(scenario)
    if np.hypot(*start) > float(ds.attrs["radius_km"]):
        raise InputError("airspace.start_km", "lies outside the shared environment's radius")
    out = ds.copy(deep=False)
    out.attrs = dict(ds.attrs, start_x_km=float(start[0]), start_y_km=float(start[1]))
    return out


def build_dataset(scenario: sc.Scenario) -> xr.Dataset:
    """The environment of a scenario: forecast-aware when it has ``[forecast]``."""
    if scenario.forecast is not None:
        from vastpath.env.forecast import forecast_dataset

        return forecast_dataset(scenario)
    from vastpath.env.build import build_dataset

    return build_dataset(scenario)


def plan_mission(mission: Mission, env_file: str | None, seed: int) -> Record:
    """Plan one mission: its record with the whole ``plan.json``."""
    from vastpath.pipeline import plan, prepare_environment
    from vastpath.planfile import infeasible_document

    scenario = sc.from_dict(json.loads(mission.scenario_json))
    run_seed = mission.seed if mission.seed is not None else seed
    t0 = time.perf_counter()
    try:
        ds = mission_dataset(scenario, env_file)
        if ds is None:
            ds = build_dataset(scenario)
        env = prepare_environment(scenario, ds)
        result = plan(scenario, mission.method, rng=run_seed, environment=env)
        data = result.to_json_dict()
    except PlanInfeasible as err:
        data = infeasible_document(scenario, mission.method, run_seed, err.reason).to_json_dict()
    except InputError as err:
        invalid = infeasible_document(scenario, mission.method, run_seed, str(err), "invalid")
        data = invalid.to_json_dict()
    seconds = time.perf_counter() - t0
    return finite_json({"mission": mission.name, "plan": data, "seconds": seconds})


@dataclass(frozen=True)
class BatchContext:
    """What every worker needs (picklable): the missions by digest and the environment files."""

    missions: dict[str, Mission]
    env_files: dict[str, str]


def execute_mission(
    context: BatchContext, spec: MissionSpec, settings: Settings, seed: np.random.SeedSequence
) -> Record:
    """The runner's ``execute``: one mission, seeded from its run seed unless it has its own."""
    mission = context.missions[spec.digest]
    run_seed = int(seed.generate_state(1)[0])
    return plan_mission(mission, context.env_files.get(mission.env_key), run_seed)


# --------------------------------------------------------------------------- summary


def summary_row(record: Record) -> dict[str, Any]:
    """One row of ``summary.csv``, from the record's ``plan.json`` (read as one)."""
    from vastpath.planfile import plan_file_of
    from vastpath.planfile.model import Metrics

    plan = plan_file_of(record["plan"], f"mission {record['mission']}")
    m = plan.metrics or Metrics()
    return {
        "mission": record["mission"],
        "status": plan.status,
        "method": plan.method,
        "seed": plan.seed,
        "L_km": m.L_km,
        "H_m": m.H_m,
        "T": m.T,
        "Df_km": m.Df_km,
        "cost": m.cost,
        "violations": len(plan.violations or []),
        "seconds": round(float(record["seconds"]), 3),
        "status_reason": plan.status_reason,
    }


def summarize(
    missions: Sequence[Mission], settings: Settings, results: Sequence[tuple[Any, Record]],
    out: Path,
) -> list[Path]:  # fmt: skip
    """The runner's ``summarize``: every ``plan.json`` and ``summary.csv``."""
    written = []
    for _spec, record in results:
        path = out / "missions" / record["mission"] / "plan.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        written.append(write_text(path, json_text(record["plan"])))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for _spec, record in results:
        writer.writerow(summary_row(record))
    return [write_text(out / "summary.csv", buf.getvalue()), *written]


# --------------------------------------------------------------------------- the batch


@dataclass(frozen=True)
class BatchReport:
    """What a batch did: the rows of the summary, the files written, the missions this process
    planned now (the others were stored already, or planned by another process sharing the
    folder) and the environments built."""

    rows: list[dict[str, Any]]
    written: list[Path]
    planned: int
    environments_built: int
    seconds: float


def run_batch(
    missions: list[Mission],
    out: str | Path,
    executor: Executor | None = None,
    base_seed: int | None = None,
    progress: bool = False,
) -> BatchReport:
    """Plan every mission not stored in ``out`` yet, then write the summary and plans.

    ``base_seed`` (default: the missions file's ``seed``) seeds the missions without their
    own. Processes running the same missions into one ``out`` share them, each mission
    planned by one (:mod:`vastpath.runs.claims`)."""
    from vastpath.env.build import write_environment
    from vastpath.runs.campaign import run_key
    from vastpath.runs.executors import SerialExecutor

    t0 = time.perf_counter()
    out = Path(out)
    if base_seed is None:
        base_seed = missions[0].base_seed
    settings = Settings(runs=len(missions), iters=1, seed=base_seed)
    specs = [MissionSpec(m.name, m.digest) for m in missions]
    with ResultStore(out, NAMESPACE, settings) as store:
        done = store.done_keys()
    pending = [m for m, s in zip(missions, specs, strict=True) if run_key(s) not in done]
    groups: dict[str, list[Mission]] = {}
    for m in pending:
        groups.setdefault(m.env_key, []).append(m)
    env_files: dict[str, str] = {}
    for key, members in groups.items():
        if len(members) < 2:
            continue  # a lone mission builds its environment in the worker
        path = out / "environments" / f"{key}.nc"
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            write_environment(build_dataset(sc.from_dict(json.loads(members[0].scenario_json))),
                              path)  # fmt: skip
        env_files[key] = str(path.resolve())
    context = BatchContext({m.digest: m for m in missions}, env_files)
    campaign = Campaign(
        name=NAMESPACE,
        description="plan every mission of a missions file",
        runs=lambda _settings: specs,
        execute=functools.partial(execute_mission, context),
        summarize=functools.partial(summarize, missions),
    )
    planned: list[str] = []
    written = run_campaign(campaign, settings, out, executor or SerialExecutor(), progress,
                           share=True, on_stored=planned.append)  # fmt: skip
    with ResultStore(out, NAMESPACE, settings) as store:
        records = store.records([run_key(s) for s in specs])
    return BatchReport([summary_row(r) for r in records], written, len(planned),
                       len(env_files), time.perf_counter() - t0)  # fmt: skip
