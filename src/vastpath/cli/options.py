"""Option values given as text, parsed and checked: numbers, ``LAT,LON`` and seed lists; a bad
value is an InputError naming the option."""

from __future__ import annotations

import math

from vastpath.errors import InputError

MAX_SEEDS = 1000
"""Most runs one ``--seeds`` may ask for."""


def parse_number(text: str | None, option: str, what: str = "altitude in m") -> float | None:
    """``text`` (the value of ``option``) as a finite float (the range is checked by the
    export); None stays None."""
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        raise InputError(option, f"must be a number ({what}), got {text!r}") from None
    if not math.isfinite(value):
        raise InputError(option, f"must be a finite {what}, got {text!r}")
    return value


def parse_home_alt(text: str | None) -> float | None:
    """``--home-alt`` as a finite float (the range is checked by the export)."""
    return parse_number(text, "--home-alt")


def parse_latlon(text: str, option: str) -> tuple[float, float]:
    """``"LAT,LON"`` -> (lat, lon) in degrees, checked."""
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError(option, f"{text!r} is not LAT,LON in degrees") from None
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise InputError(option, f"{text!r} is not a (lat, lon) in degrees")
    return lat, lon


def parse_seeds(text: str) -> list[int]:
    """``--seeds``: ``"0-9"``, ``"1,4,7"`` or a mix (``"0-3,10"``) -> distinct seeds in order."""
    seeds: list[int] = []
    for part in text.split(","):
        lo_text, dash, hi_text = part.strip().partition("-")
        try:
            lo = int(lo_text)
            hi = int(hi_text) if dash else lo
        except ValueError:
            raise InputError(
                "--seeds", f"{text!r} is not a range or list of seeds (e.g. 0-9 or 1,4,7)"
            ) from None
        if lo < 0 or hi < lo:
            raise InputError("--seeds", f"{part.strip()!r} is not a range of non-negative seeds")
        if len(seeds) + hi - lo + 1 > MAX_SEEDS:
            raise InputError("--seeds", f"more than {MAX_SEEDS} seeds")
        for seed in range(lo, hi + 1):
            if seed in seeds:
                raise InputError("--seeds", f"seed {seed} is given twice")
            seeds.append(seed)
    return seeds
