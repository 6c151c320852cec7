"""Best-so-far curves over runs: the mean curve and its min-max envelope (Figs. 6, 9, 10, 16)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vastpath.runs.campaign import Record


def mean_curve(records: Sequence[Record], by: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean over runs of the best-so-far value, against iterations or evaluations.

    ``by="iterations"`` averages ``history`` index by index; ``by="evals"`` reads each run's
    best-so-far, a step function of ``history_nfev``, on a common grid from the latest first
    entry to the latest last one. Either way a run that stopped early holds its last value.
    """
    if by == "iterations":
        length = max(len(r["history"]) for r in records)
        padded = [np.pad(r["history"], (0, length - len(r["history"])), "edge") for r in records]
        return np.arange(1, length + 1), np.mean(padded, axis=0)
    first = max(r["history_nfev"][0] for r in records)
    last = max(r["history_nfev"][-1] for r in records)
    grid = np.linspace(first, last, 400)
    steps = [
        np.asarray(r["history"])[np.searchsorted(r["history_nfev"], grid, side="right") - 1]
        for r in records
    ]
    return grid, np.mean(steps, axis=0)


def envelope(records: Sequence[Record], x: np.ndarray, by: str) -> tuple[np.ndarray, np.ndarray]:
    """Min and max over runs of the best-so-far value at the points ``x`` of the mean curve."""
    if by == "iterations":
        idx = [np.minimum(x.astype(int) - 1, len(r["history"]) - 1) for r in records]
        values = np.array([np.asarray(r["history"])[i] for r, i in zip(records, idx, strict=True)])
    else:
        values = np.array([
            np.asarray(r["history"])[
                np.clip(np.searchsorted(r["history_nfev"], x, side="right") - 1, 0, None)
            ]
            for r in records
        ])  # fmt: skip
    return values.min(axis=0), values.max(axis=0)
