"""Run manifest: ``manifest.json`` in an output folder says which run wrote which files.

Written last, atomically, by a command that finished (``vastpath map`` today; ``vastpath plan``
should call :func:`write_manifest` too). It records the vastpath version, the command, the
seed, the scenario's name and SHA-256 (of its canonical JSON), and every file written with
its size and SHA-256. Stale outputs: a file the previous manifest in the folder listed that
this run did not write again is removed (it belonged to an older run); a file in the folder
that no manifest listed (written by a version without manifests, or by hand) is kept and
named under ``unlisted``, so nothing in the folder passes for this run's output unmarked.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vastpath.atomic import remove_orphan_temporaries, write_json

if TYPE_CHECKING:
    from vastpath.scenario import Scenario

MANIFEST = "manifest.json"
VERSION = 1


def scenario_hash(scenario: Scenario) -> str:
    """SHA-256 of the scenario's canonical JSON (sorted keys, compact)."""
    text = json.dumps(scenario.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _file_hash(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_manifest(out: Path) -> dict[str, Any] | None:
    """The manifest in ``out``, or None when there is none or it is not one (never raises)."""
    try:
        data = json.loads((out / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("files"), list) else None


def _listed_names(manifest: dict[str, Any] | None) -> list[str]:
    """Plain file names (no folder part) the manifest lists; anything else is ignored."""
    names = []
    for entry in (manifest or {}).get("files", []):
        name = entry.get("name") if isinstance(entry, dict) else None
        if isinstance(name, str) and name and Path(name).name == name and name not in (".", ".."):
            names.append(name)
    return names


def write_manifest(
    out: Path,
    *,
    command: str,
    scenario: Scenario,
    seed: int | None,
    files: Iterable[Path],
) -> Path:
    """Remove the previous run's stale outputs from ``out`` (and the temporaries of a killed
    run, :func:`~vastpath.atomic.remove_orphan_temporaries`) and write ``out/manifest.json``
    for ``files`` (paths inside ``out`` that this run wrote). Returns the manifest's path."""
    from vastpath import __version__

    remove_orphan_temporaries(out)
    written = [Path(p) for p in files]
    names = {p.name for p in written}
    removed = []
    for name in _listed_names(read_manifest(out)):
        stale = out / name
        if name not in names and name != MANIFEST and stale.is_file() and not stale.is_symlink():
            stale.unlink(missing_ok=True)
            removed.append(name)
    unlisted = sorted(
        p.name for p in out.iterdir()
        if p.name not in names and p.name != MANIFEST and not p.name.startswith(".")
    )  # fmt: skip
    data = {
        "manifest_version": VERSION,
        "vastpath": __version__,
        "command": command,
        "seed": seed,
        "scenario": scenario.name,
        "scenario_sha256": scenario_hash(scenario),
        "files": [
            {"name": p.name, "bytes": p.stat().st_size, "sha256": _file_hash(p)} for p in written
        ],
        "removed_stale": sorted(removed),
        "unlisted": unlisted,
    }
    return write_json(out / MANIFEST, data)
