"""Reading a ``plan.json`` given on the command line: strict JSON (no NaN / Infinity), bounded
size and depth (``vastpath export`` and ``vastpath replan``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vastpath.errors import InputError

MAX_PLAN_BYTES = 64 * 2**20
"""Largest plan.json read (a plan of the largest allowed route is a few MB)."""


def _reject_constant(name: str) -> Any:
    raise ValueError(f"holds {name}, which JSON does not allow")


def read_plan(path: Path) -> dict[str, Any]:
    """The plan.json at ``path`` as a dict: strict JSON (no NaN / Infinity), bounded size."""
    field = str(path)
    try:
        if path.stat().st_size > MAX_PLAN_BYTES:
            raise InputError(field, f"is larger than {MAX_PLAN_BYTES // 2**20} MB, not a plan")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(field, f"cannot be read ({err.__class__.__name__})") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as err:
        raise InputError(field, f"is not valid JSON ({err})") from None
    except ValueError as err:  # NaN / Infinity
        raise InputError(field, str(err)) from None
    except RecursionError:
        raise InputError(field, "is nested too deeply to be a plan") from None
    if not isinstance(data, dict):
        raise InputError(field, "is not a plan (a JSON object)")
    return data
