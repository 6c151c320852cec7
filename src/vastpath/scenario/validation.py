"""One formatter for validation errors: the first error as an InputError naming the field."""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from vastpath.errors import InputError
from vastpath.scenario.base import ModelT


def _field_name(loc: tuple[Any, ...], root: str) -> str:
    parts = [str(p) for p in loc if not (isinstance(p, str) and p in ("synthetic", "file"))]
    name = ""
    for p in parts:
        name += f"[{p}]" if p.isdigit() else (f".{p}" if name else p)
    return name or root


def first_error(err: ValidationError, root: str = "scenario") -> InputError:
    """The first validation error as an InputError naming the dotted field (``root`` when
    the error is the whole document's): ``plan.heading.sequence[3]``, ``zones[0].radius_m``."""
    first = err.errors()[0]
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] == "missing":
        msg = "required field is missing"
    elif first["type"] == "extra_forbidden":
        msg = "unknown field"
    loc = first["loc"] if root == "scenario" else (root, *first["loc"])
    return InputError(_field_name(loc, root), msg)


def raise_validation(err: ValidationError) -> None:
    """A scenario's first validation error as an InputError naming the dotted field."""
    raise first_error(err) from None


def validated(model: type[ModelT], data: Any, source: str, default: str) -> ModelT:
    """``model`` validated from ``data`` (a file's TOML: missions, an update fragment);
    InputError names ``source: field`` (``default`` when the error has no field)."""
    try:
        return model.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(x) for x in first["loc"]) or default
        msg = "unknown field" if first["type"] == "extra_forbidden" else first["msg"]
        raise InputError(f"{source}: {where}", msg.removeprefix("Value error, ")) from None
