"""Processes and output folders after a signal: the live processes of a session, what is
left of them after a grace time, and what in an output folder is not whole."""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

GRACE_S = 5.0
"""How long the session's other processes may outlive the command."""


def session_pids(sid: int) -> list[int]:
    """Live processes of session ``sid`` (Linux ``/proc``), zombies excluded."""
    pids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2 :].split()  # after "pid (comm) "
        if fields[0] != "Z" and int(fields[3]) == sid:
            pids.append(int(stat.parent.name))
    return pids


def leftovers(sid: int, grace_s: float = GRACE_S) -> list[int]:
    """The processes of session ``sid`` still alive after ``grace_s``."""
    end = time.monotonic() + grace_s
    while (alive := session_pids(sid)) and time.monotonic() < end:
        time.sleep(0.05)
    return alive


def half_written(out: Path, temporaries: bool = True) -> list[str]:
    """What in ``out`` is not whole: temporaries (unless not ``temporaries``: a SIGKILL leaves
    its writers' hidden temporaries, which the next run removes), JSON that does not parse,
    files that the manifest names but that are missing or differ from its checksum."""
    bad = [p.name for p in out.rglob(".*")] if temporaries else []
    for p in out.rglob("*.json"):
        try:
            json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            bad.append(p.name)
    manifest = out / "manifest.json"
    if manifest.is_file() and manifest.name not in bad:
        for f in json.loads(manifest.read_text(encoding="utf-8"))["files"]:
            p = out / f["name"]
            if not p.is_file() or hashlib.sha256(p.read_bytes()).hexdigest() != f["sha256"]:
                bad.append(f"{f['name']} (not as the manifest says)")
    return bad
