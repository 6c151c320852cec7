"""Heading-selection probability: Table 1 grades per cell and Eq. 12 per sub-region.

Table 1 splits each factor into four classes by three edges. Crisp grading (the default) gives
a cell its class's grade. The outer classes are strict ("< 600 m", "> 4800 m"), so a value on an
outer edge belongs to the inner class beside it; a value on the middle edge belongs to the class
above it. Fuzzy grading gives each class a triangular membership centred on the class centre
and weights the class grades by it, i.e. interpolates linearly between the centres. The inner
classes are centred between their edges, the two open-ended classes on their finite edge, so
fuzzy and crisp agree beyond the outer edges and at the inner centres.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from vastpath.scenario import Probability

Grading = Literal["crisp", "fuzzy"]


def class_grades(grades: list[float], low_is_good: bool) -> np.ndarray:
    """Table 1 grades ordered by increasing factor value (``grades`` runs best to worst)."""
    g = np.asarray(grades, dtype=float)
    return g if low_is_good else g[::-1]


def crisp_grade(values: np.ndarray, edges: list[float], grades: np.ndarray) -> np.ndarray:
    """Table 1, crisp: the grade of the class holding each value (edges as in the module doc).

    ``grades`` has one entry per class, ordered by increasing value (see :func:`class_grades`).
    """
    e = np.asarray(edges, dtype=float)
    return grades[np.searchsorted(e[:-1], values, side="right") + (values > e[-1])]


def fuzzy_grade(values: np.ndarray, edges: list[float], grades: np.ndarray) -> np.ndarray:
    """Table 1, fuzzy: piecewise-linear membership between the class centres.

    Knots at ``(edges[0], g0), (mid(e0, e1), g1), (mid(e1, e2), g2), (edges[2], g3)``; constant
    beyond the outer knots.
    """
    e = np.asarray(edges, dtype=float)
    knots = np.concatenate([e[:1], 0.5 * (e[:-1] + e[1:]), e[-1:]])
    return np.interp(values, knots, grades)


def grade(
    values: np.ndarray,
    edges: list[float],
    grades: list[float],
    *,
    low_is_good: bool,
    grading: Grading = "crisp",
) -> np.ndarray:
    """Table 1 grade of every cell of one factor, crisp or fuzzy."""
    g = class_grades(grades, low_is_good)
    fn = crisp_grade if grading == "crisp" else fuzzy_grade
    return fn(np.asarray(values, dtype=float), edges, g)


GRADED = ("elevation", "visibility", "wind")
"""The graded factors, in the order of the grades ``(Pe, Pv, Pw)``."""


def factor_grade(kind: str, values: np.ndarray, settings: Probability) -> np.ndarray:
    """Table 1 grade per cell of one of :data:`GRADED`: low terrain, high visibility, low
    wind are good."""
    s = settings
    edges, low_is_good = {
        "elevation": (s.elevation_edges_m, True),
        "visibility": (s.visibility_edges_km, False),
        "wind": (s.wind_edges_ms, True),
    }[kind]
    return grade(values, edges, s.grades, low_is_good=low_is_good, grading=s.grading)


def selection_probability(
    free_fraction: np.ndarray,
    pe: np.ndarray,
    pv: np.ndarray,
    pw: np.ndarray,
    weights: tuple[float, float, float] = (0.4, 0.3, 0.3),
) -> np.ndarray:
    """Eq. 12: ``P = (S' / S) (w_e Pe + w_v Pv + w_w Pw)``, S' read as the free area.

    ``Pe, Pv, Pw`` are the Table 1 grades averaged over the sub-region's free cells.
    """
    we, wv, ww = weights
    pe, pv, pw = (np.asarray(p, dtype=float) for p in (pe, pv, pw))
    return np.asarray(free_fraction, dtype=float) * (we * pe + wv * pv + ww * pw)


def is_blocked(P: np.ndarray, blocked_below: float) -> np.ndarray:
    """A sub-region is blocked when ``P <= blocked_below`` (default 0: fully obstructed)."""
    return np.asarray(P) <= blocked_below
