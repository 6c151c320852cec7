"""Reading scenarios: from parsed data, TOML text, a file, or a built-in name."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from vastpath.errors import InputError
from vastpath.scenario.environment import RasterField
from vastpath.scenario.geo import check_latlon
from vastpath.scenario.limits import check_work
from vastpath.scenario.model import Scenario
from vastpath.scenario.renamed import renamed
from vastpath.scenario.validation import raise_validation


def from_dict(data: dict[str, Any]) -> Scenario:
    """Validate a parsed scenario (old field names read as their new ones, :mod:`~vastpath.
    scenario.renamed`); InputError names the first bad field."""
    try:
        scenario = Scenario.model_validate(renamed(data))
    except ValidationError as err:
        raise_validation(err)
        raise  # unreachable
    except RecursionError:
        raise InputError("scenario", "is nested too deeply") from None
    check_work(scenario)
    check_latlon(scenario)
    return scenario


def read_toml(path: str | Path) -> dict[str, Any]:
    """A TOML file (a missions file, an update fragment) as data; InputError names the file
    for an unreadable, invalid or too deeply nested one."""
    p = Path(path)
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(p), f"cannot be read ({err.__class__.__name__})") from None
    except tomllib.TOMLDecodeError as err:
        raise InputError(str(p), f"is not valid TOML ({err})") from None
    except RecursionError:
        raise InputError(str(p), "is nested too deeply") from None


def loads(text: str, source: str = "scenario") -> Scenario:
    """Parse and validate TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(source, f"is not valid TOML ({err})") from None
    except RecursionError:
        raise InputError(source, "is nested too deeply to be a scenario") from None
    return from_dict(data)


def load(path: str | Path) -> Scenario:
    """Read a scenario file; relative raster paths are taken relative to the file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(path), f"cannot be read ({err.__class__.__name__}: {err})") from None
    return _resolve_paths(loads(text, source=str(path)), p.parent)


def _resolve_paths(scenario: Scenario, folder: Path) -> Scenario:
    """Take relative raster paths relative to ``folder``."""
    for name in ("elevation", "visibility", "wind"):
        src = getattr(scenario.environment, name)
        if isinstance(src, RasterField) and not src.path.is_absolute():
            src.path = (folder / src.path).resolve()
    return scenario


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with vastpath."""
    folder = resources.files("vastpath") / "scenarios"
    return sorted(
        f.name.removesuffix(".toml") for f in folder.iterdir() if f.name.endswith(".toml")
    )


def builtin(name: str) -> Scenario:
    """A built-in scenario by name (``paper``, ``m1``, ``m2``)."""
    if name not in builtin_names():
        raise InputError(
            "scenario", f"no built-in scenario {name!r} (known: {', '.join(builtin_names())})"
        )
    folder = resources.files("vastpath") / "scenarios"
    text = (folder / f"{name}.toml").read_text(encoding="utf-8")
    return _resolve_paths(loads(text, source=f"scenario {name}"), Path(str(folder)))


def resolve(name_or_path: str | None) -> Scenario:
    """A built-in name, a TOML path, or None for the default ``paper`` scenario."""
    if name_or_path is None:
        return builtin("paper")
    if name_or_path in builtin_names():
        return builtin(name_or_path)
    return load(name_or_path)
