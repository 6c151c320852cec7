"""The layer-2 route cost F (Eq. 20-28) over whole populations, every term inspectable on its own.

``F = w1 F_l + lambda1 w2 F_e + lambda2 w3 F_s + P_f (penetration + pitch + yaw + band +
geofence + coverage) + lambda_h F_h + sum_j w_j T_j``

- ``F_l`` (Eq. 21) is the 3D length divided by the straight start -> target distance ``D``,
  so a straight line scores 1 whatever the scene's size;
- ``F_e`` (Eq. 22-24) is in radians;
- ``F_s`` (Eq. 25) sums ``(S - d_k) / S`` over the cylinders closer than S; a penetration is
  Eq. 25's infinite branch, realised as ``P_f (1 + depth / S)`` per penetrated cylinder;
- the penalties of Eq. 26-28 are ``P_f`` times the violation measures of
  :mod:`vastpath.layer2.constraints`;
- a scenario's polygonal no-fly zones add columns to Eq. 25 like cylinders (each with its own
  margin in place of S), leaving the geofence costs ``P_f`` times the excursion in units
  of S, and flying over ground outside the data ``P_f`` times that length in units of S
  (beyond the paper);
- ``F_h`` (beyond the paper, off by default) is the flight's mean distance from a preferred
  height above ground, in units of 1000 m: ``(1 / D) * integral |AGL(s) - h_pref| / 1000 ds``
  over the route's 3D length; ``lambda_h = w1 * planner.route.preferred_agl_km_per_km``, so one
  km flown 1000 m off the preferred height costs as much as one km of detour at that setting;
- ``T_j`` are added terms (:mod:`vastpath.layer2.terms`, a scenario's
  ``[[planner.route.terms]]``) with their weights ``w_j``, summed after Eq. 20's
  (:class:`~vastpath.layer2.objective.Objective`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vastpath.env.terrain import TerrainGrid
from vastpath.errors import InputError
from vastpath.layer2.constraints import (
    Limits,
    geofence_excursion_km,
    uncovered_km,
)
from vastpath.layer2.encoding import Encoding, full_route
from vastpath.layer2.geometry import (
    norm,
    pitch_changes,
    segment_vectors_km,
    straight_km,
    yaw_angles,
)
from vastpath.layer2.kernels import band_violation, eq20_sums
from vastpath.layer2.objective import Objective, RouteView, Term
from vastpath.layer2.terms import make_term
from vastpath.scenario import RouteSettings

Terms = dict[str, np.ndarray]


@dataclass(frozen=True)
class Weights:
    """Eq. 20 weights w1..w3, scale factors lambda1 (smoothness), lambda2 (safety), penalty P_f."""

    w: tuple[float, float, float]
    scale_smoothness: float
    scale_safety: float
    penalty: float
    # the preferred-height term F_h: its factor lambda_h in F (0: off) and h_pref (m AGL)
    scale_agl: float = 0.0
    preferred_agl_m: float = 0.0

    @classmethod
    def from_settings(cls, settings: RouteSettings, straight_km: float) -> Weights:
        """The weights of a scenario's ``planner.route`` for a start -> target distance D.

        ``F_l`` is the length over D, so one km of detour adds ``w1 / D`` to F; one radian of
        turn adds ``lambda1 w2``. A turn worth ``turn_km_per_rad`` km of detour therefore has
        ``lambda1 = turn_km_per_rad w1 / (w2 D)``, and a unit of F_s worth
        ``clearance_km_per_unit`` km has ``lambda2 = clearance_km_per_unit w1 / (w3 D)``.
        ``scale_smoothness`` / ``scale_safety``, when set, are taken as they are. With
        ``preferred_agl_m`` set, ``F_h`` (km-weighted height error over D, in 1000 m) enters
        with ``lambda_h = preferred_agl_km_per_km w1``: one km flown 1000 m off the preferred
        height costs as much as ``preferred_agl_km_per_km`` km of detour.
        """
        w1, w2, w3 = settings.weights
        lam1, lam2 = settings.scale_smoothness, settings.scale_safety
        if lam1 is None:
            lam1 = settings.turn_km_per_rad * w1 / (w2 * straight_km) if w2 > 0 else 0.0
        if lam2 is None:
            lam2 = settings.clearance_km_per_unit * w1 / (w3 * straight_km) if w3 > 0 else 0.0
        agl = settings.preferred_agl_m
        lam_h = 0.0 if agl is None else settings.preferred_agl_km_per_km * w1
        return cls(tuple(settings.weights), float(lam1), float(lam2), settings.penalty,
                   float(lam_h), 0.0 if agl is None else float(agl))  # fmt: skip

    def km_per_rad(self, straight_km: float) -> float:
        """Km of detour that one radian of turn costs as much as (the readable lambda1)."""
        w1, w2, _ = self.w
        return self.scale_smoothness * w2 * straight_km / w1 if w1 > 0 else float("inf")


def smoothness_cost(
    routes: np.ndarray, yaw_rad: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 24: sum of yaw changes (Eq. 22) and sum of absolute pitch changes (Eq. 23), rad.

    Returns the two sums separately, each ``(n,)``; ``F_e`` is their sum. The paper's
    ``phi_i - phi_{i-1}`` is taken in absolute value, as the reading of the task fixes;
    segments of no length are skipped (:func:`~vastpath.layer2.geometry.pitch_changes`).
    ``yaw_rad`` passes the routes' :func:`~vastpath.layer2.geometry.yaw_angles` if known.
    The array form of the equation: F itself computes it in
    :func:`~vastpath.layer2.kernels.eq20_sums`, which the tests hold equal to this bit for bit.
    """
    yaw_rad = yaw_angles(routes) if yaw_rad is None else yaw_rad
    return yaw_rad.sum(axis=-1), pitch_changes(routes).sum(axis=-1)


def safety_cost(
    clearance_km: np.ndarray, safety_km: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 25 over the cylinders ``clearance_km (n, m)``: ``(F_s, penetration)``, each ``(n,)``;
    ``safety_km`` is S, or each cylinder's own safety distance ``(m,)``.

    ``F_s`` sums ``(S - d_k) / S`` over the cylinders with ``0 < d_k < S`` (1 for a penetrated
    one); ``penetration`` sums ``1 + |d_k| / S`` over the penetrated ones (``d_k <= 0``), the
    measure that the large penalty multiplies, so a deeper penetration costs more. The array
    form, as :func:`smoothness_cost` (F computes it in :func:`~vastpath.layer2.kernels.eq20_sums`).
    """
    d = clearance_km
    inside = d <= 0
    near = np.clip((safety_km - d) / safety_km, 0.0, 1.0)
    f_s = np.where(inside, 1.0, near).sum(axis=-1)
    penetration = np.where(inside, 1.0 - d / safety_km, 0.0).sum(axis=-1)
    return f_s, penetration


def height_cost(
    routes: np.ndarray, terrain: TerrainGrid, preferred_agl_m: float, step_km: float,
    straight_km: float,
) -> np.ndarray:  # fmt: skip
    """``F_h`` of every route ``(n, N, 3)``: ``(1 / D) sum_seg L_seg mean_k |AGL_k - h_pref|``
    / 1000, with AGL taken at the midpoints of ``K`` equal pieces of each segment (``K``: the
    longest horizontal segment over ``step_km``, at most 256), so a height error that is linear
    along a segment and keeps its sign is integrated exactly. Dimensionless, ``(n,)``."""
    routes = np.asarray(routes, dtype=float)
    seg = routes[:, 1:] - routes[:, :-1]
    horizontal = np.hypot(seg[..., 0], seg[..., 1])
    k = int(np.clip(np.ceil(horizontal.max(initial=0.0) / step_km), 1, 256))
    t = (np.arange(k) + 0.5) / k
    pts = routes[:, :-1, None, :] + t[None, None, :, None] * seg[:, :, None, :]
    ground = terrain(pts[..., 0].ravel(), pts[..., 1].ravel()).reshape(pts.shape[:-1])
    error = np.abs(pts[..., 2] - ground - preferred_agl_m).mean(axis=-1) * 1e-3
    length = norm(segment_vectors_km(routes))
    return (length * error).sum(axis=-1) / straight_km


def violation_sum(terms: Terms) -> np.ndarray:
    """The Eq. 25-28 violation measures' sum, the factor of ``P_f`` in F."""
    violation = terms["penetration"] + terms["pitch_excess"] + terms["yaw_excess"]
    return violation + terms["band_violation"] + terms["geofence"] + terms["coverage"]


def total_cost(terms: Terms, weights: Weights) -> np.ndarray:
    """Eq. 20 plus the Eq. 25-28 penalties (and ``lambda_h F_h`` when the preferred-height
    term is on): the total cost ``F`` of every route."""
    w1, w2, w3 = weights.w
    total = (
        w1 * terms["F_l"]
        + weights.scale_smoothness * w2 * terms["F_e"]
        + weights.scale_safety * w3 * terms["F_s"]
        + weights.penalty * violation_sum(terms)
    )
    if weights.scale_agl > 0 and "F_h" in terms:
        total = total + weights.scale_agl * terms["F_h"]
    return total


def _eq20(view: RouteView) -> Terms:
    """Eq. 21-28's terms and their parts (every key but ``F_h`` and ``F``), once per view: the
    sums of Eq. 21-27 compiled (:func:`~vastpath.layer2.kernels.eq20_sums`, equal bit for bit
    to :func:`smoothness_cost`, :func:`safety_cost` and the excess measures)."""
    lim, routes = view.limits, view.routes
    length, yaw, pitch_change, pitch_ex, yaw_ex, f_s, penetration = eq20_sums(
        routes, *view.clearance(), lim.max_pitch_rad, lim.max_yaw_rad
    )
    return {
        "length_km": length,
        "F_l": length / view.straight_km,
        "yaw_sum": yaw,
        "pitch_change_sum": pitch_change,
        "F_e": yaw + pitch_change,
        "F_s": f_s,
        "penetration": penetration,
        "pitch_excess": pitch_ex,
        "yaw_excess": yaw_ex,
        "band_violation": band_violation(
            routes, lim.terrain, lim.band, lim.step_km, view.straight_km
        ),
        "geofence": geofence_excursion_km(routes, lim.geofence) / lim.safety_km,
        "coverage": uncovered_km(routes, lim.coverage) / lim.safety_km,
    }


def eq20_parts(view: RouteView) -> Terms:
    """Eq. 21-28's terms of the routes in ``view`` (computed once per view)."""
    return view.cached("eq20", lambda: _eq20(view))


def paper_terms(weights: Weights) -> tuple[Term, ...]:
    """Eq. 20 as an objective's terms: ``F_l`` (w1), ``F_e`` (lambda1 w2), ``F_s`` (lambda2 w3),
    ``penalty`` (P_f, the Eq. 25-28 violation measures' sum), and ``F_h`` (lambda_h) when on;
    their sum is :func:`total_cost` bit for bit."""
    w1, w2, w3 = weights.w
    terms = (
        Term("F_l", w1, lambda v: eq20_parts(v)["F_l"]),
        Term("F_e", weights.scale_smoothness * w2, lambda v: eq20_parts(v)["F_e"]),
        Term("F_s", weights.scale_safety * w3, lambda v: eq20_parts(v)["F_s"]),
        Term("penalty", weights.penalty, lambda v: violation_sum(eq20_parts(v))),
    )
    if weights.scale_agl > 0:
        agl = weights.preferred_agl_m
        terms += (Term("F_h", weights.scale_agl, lambda v: height_cost(
            v.routes, v.limits.terrain, agl, v.limits.step_km, v.straight_km)),)  # fmt: skip
    return terms


RESERVED = ("length_km", "F_l", "yaw_sum", "pitch_change_sum", "F_e", "F_s", "penetration",
            "pitch_excess", "yaw_excess", "band_violation", "geofence", "coverage", "F_h",
            "penalty", "F")  # fmt: skip
"""The names of Eq. 20's terms and parts, which an added term may not take."""


@dataclass(frozen=True)
class RouteCost:
    """The cost of routes from ``start`` to ``target`` (waypoints ``(x_km, y_km, alt_m)``):
    Eq. 20's terms with ``weights``, then the ``extra`` terms."""

    start: np.ndarray
    target: np.ndarray
    limits: Limits
    weights: Weights
    extra: tuple[Term, ...] = ()

    def __post_init__(self) -> None:
        taken = sorted({t.name for t in self.extra} & set(RESERVED))
        if taken:
            raise InputError("terms", f"names taken by Eq. 20: {', '.join(taken)}")

    @classmethod
    def of(cls, start: np.ndarray, target: np.ndarray, limits: Limits,
           settings: RouteSettings) -> RouteCost:  # fmt: skip
        """The cost a scenario's ``planner.route`` sets: its weights and its added terms."""
        weights = Weights.from_settings(settings, straight_km(start, target))
        extra = tuple(make_term(t.kind, t.weight, t.params, t.name) for t in settings.terms or ())
        return cls(start, target, limits, weights, extra)

    @cached_property
    def straight_km(self) -> float:
        """D: the 3D straight-line distance from start to target, the unit of ``F_l`` (once
        per cost: every call reads it)."""
        return straight_km(self.start, self.target)

    @property
    def objective(self) -> Objective:
        """Eq. 20's terms, then the added ones."""
        return Objective(paper_terms(self.weights) + self.extra)

    def terms(self, routes: np.ndarray) -> Terms:
        """Every term of the cost of ``routes (n, N, 3)`` (start and target included), ``(n,)``:
        Eq. 21-28's parts, ``F_h``, each added term by name, and ``F``."""
        view = RouteView(routes, self.limits, self.straight_km)
        values = self.objective.values(view)
        terms = dict(eq20_parts(view))
        terms["F_h"] = values.get("F_h", np.zeros(len(routes)))
        terms.update({t.name: values[t.name] for t in self.extra})
        terms["F"] = values["F"]
        return terms

    def __call__(self, routes: np.ndarray) -> np.ndarray:
        return self.objective(routes, self.limits, self.straight_km)


@dataclass(frozen=True)
class RouteProblem:
    """A box problem on ``[0, 1]^dim``: decode a population, add start and target, cost it."""

    encoding: Encoding
    cost: RouteCost

    @property
    def dim(self) -> int:
        return self.encoding.dim

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(self.dim), np.ones(self.dim)

    def routes(self, X: np.ndarray) -> np.ndarray:
        """Full routes ``(n, W + 2, 3)`` of a population ``X (n, dim)``."""
        return full_route(self.encoding.decode(X), self.cost.start, self.cost.target)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return self.cost(self.routes(X))
