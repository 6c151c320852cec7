"""Old names a scenario file may still use: each read as its new name, with a FutureWarning
naming both; a file that gives both is an error naming the field."""

from __future__ import annotations

import warnings
from typing import Any

from vastpath.errors import InputError

RENAMED: dict[tuple[str, ...], str] = {("planner", "path"): "route"}
"""An old field (its location in the scenario) -> its new name in the same table."""


def renamed(data: dict[str, Any], where: str = "") -> dict[str, Any]:
    """``data`` (a parsed scenario, or scenario overrides) with every old name of
    :data:`RENAMED` read as the new one; the data given is not changed. ``where`` prefixes the
    field names of the warning and the error (``"updates.toml: scenario."``)."""
    out = data
    for (*table, old), new in RENAMED.items():
        parent = out
        for key in table:
            parent = parent.get(key) if isinstance(parent, dict) else None
        if not isinstance(parent, dict) or old not in parent:
            continue
        dotted = ".".join(table)
        if new in parent:
            raise InputError(f"{where}{dotted}.{new}", f"given twice: also as {dotted}.{old} "
                             f"(its old name); keep {dotted}.{new} only")  # fmt: skip
        warnings.warn(f"{where}{dotted}.{old} is the old name of {dotted}.{new}: read as "
                      f"{dotted}.{new}; rename it", FutureWarning, stacklevel=2)  # fmt: skip
        out = _replaced(out, table, {k if k != old else new: v for k, v in parent.items()})
    return out


def _replaced(data: dict[str, Any], table: list[str], value: dict[str, Any]) -> dict[str, Any]:
    """``data`` with the table at ``table`` replaced by ``value`` (copied along the way)."""
    if not table:
        return value
    return data | {table[0]: _replaced(data[table[0]], table[1:], value)}
