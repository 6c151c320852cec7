"""Heading-sequence quality J (Eq. 13-14) and the Table 2 metrics, for many sequences at once.

A heading sequence holds one flat sub-region index per ring, from the ring holding the start
inward to the innermost ring. Its course is the polyline start -> centroid of each sub-region ->
target (the origin of the local frame).

theta_course of Eq. 14 (Table 2's HT) is read as the sum of the heading changes at the N turns
of the course (``turn_measure="sum"``, the default). ``"mean"`` divides that sum by N (the mean
heading change per turn), an option kept for comparing with the paper's printed HT values
(docs/notes/layer1-heading.md): the paper gives no formula for theta_course.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import HeadingSettings


def course_points(
    start_km: np.ndarray, centroid_km: np.ndarray, sequences: np.ndarray
) -> np.ndarray:
    """Vertices start -> centroids -> target of every sequence ``(A, N)``: ``(A, N + 2, 2)``."""
    a = len(sequences)
    start = np.broadcast_to(start_km, (a, 1, 2))
    return np.concatenate([start, centroid_km[sequences], np.zeros((a, 1, 2))], axis=1)


def turn_angles(legs_in: np.ndarray, legs_out: np.ndarray) -> np.ndarray:
    """Absolute heading change (rad, in [0, pi]) from each leg ``(..., 2)`` to the next.

    ``|atan2(cross, dot)|`` is the wrapped angle between the two headings; it is 0 when
    either leg has zero length (no heading, so no turn).
    """
    cross = legs_in[..., 0] * legs_out[..., 1] - legs_in[..., 1] * legs_out[..., 0]
    dot = np.sum(legs_in * legs_out, axis=-1)
    return np.abs(np.arctan2(cross, dot))


def length_ratio(length_km: np.ndarray, l_min_km: float) -> np.ndarray:
    """Eq. 14, P_L = (L_max - L_course) / (L_max - L_min), L_max = L_min + 2 pi L_min."""
    l_max = l_min_km + 2 * np.pi * l_min_km
    return (l_max - length_km) / (l_max - l_min_km)


def mean_probability(p_sum: np.ndarray, n: int) -> np.ndarray:
    """Eq. 14, P_cs = CS_course / N: total P of the sequence over its length."""
    return p_sum / n


def tortuosity_ratio(theta_rad: np.ndarray, theta_max_rad: float) -> np.ndarray:
    """Eq. 14, P_theta = (theta_max - theta_course) / theta_max."""
    return (theta_max_rad - theta_rad) / theta_max_rad


def course_quality(
    p_l: np.ndarray, p_cs: np.ndarray, p_theta: np.ndarray, weights: tuple[float, float, float]
) -> np.ndarray:
    """Eq. 13, J = w_L P_L + w_cs P_cs + w_theta P_theta, each term clipped to [0, 1]."""
    w_l, w_cs, w_theta = weights
    return (
        w_l * np.clip(p_l, 0.0, 1.0)
        + w_cs * np.clip(p_cs, 0.0, 1.0)
        + w_theta * np.clip(p_theta, 0.0, 1.0)
    )


TurnMeasure = Literal["sum", "mean"]
TURN_MEASURES: tuple[TurnMeasure, ...] = ("sum", "mean")


@dataclass(frozen=True)
class HeadingObjective:
    """J of Eq. 13 on one probability map, with the weights and theta_max of the settings.

    ``turn_measure`` reads theta_course (HT): the sum of the N heading changes (default) or
    their mean (sum / N); it enters both HT and P_theta of Eq. 14.
    """

    prob_map: ProbabilityMap
    weights: tuple[float, float, float]
    theta_max_rad: float
    turn_measure: TurnMeasure = "sum"
    centroid_km: np.ndarray = field(init=False, repr=False)
    l_min_km: float = field(init=False)
    sequence_length: int = field(init=False)

    def __post_init__(self) -> None:
        # the map's geometry, computed once: planners evaluate thousands of sequences
        object.__setattr__(self, "centroid_km", self.prob_map.centroid_km)
        # L_min of Eq. 14: the straight distance from the start to the target
        object.__setattr__(self, "l_min_km", self.prob_map.start_distance_km)
        # N: one sub-region per ring from the start's ring inward
        object.__setattr__(self, "sequence_length", self.prob_map.start_ring + 1)
        if self.turn_measure not in TURN_MEASURES:
            raise ValueError(
                f"turn_measure must be one of {TURN_MEASURES}, got {self.turn_measure!r}"
            )

    @classmethod
    def from_settings(
        cls, prob_map: ProbabilityMap, settings: HeadingSettings, turn_measure: TurnMeasure = "sum"
    ) -> HeadingObjective:
        return cls(
            prob_map, tuple(settings.objective_weights), settings.theta_max_rad, turn_measure
        )

    @property
    def turn_scale(self) -> float:
        """theta_course per radian of summed heading change: 1 (sum) or 1 / N (mean)."""
        return 1.0 if self.turn_measure == "sum" else 1.0 / self.sequence_length

    def evaluate(self, sequences: np.ndarray) -> dict[str, np.ndarray]:
        """J, its terms and the Table 2 metrics of every sequence ``(A, N)``.

        Returns arrays of length A: ``J``, ``P_L``, ``P_cs``, ``P_theta`` (clipped to [0, 1]),
        ``HL_km`` (course length), ``HT_rad`` (sum of heading changes) and ``HP`` (mean P).
        """
        seqs = np.atleast_2d(np.asarray(sequences, dtype=np.int64))
        legs = np.diff(course_points(self.prob_map.start_km, self.centroid_km, seqs), axis=1)
        hl = np.linalg.norm(legs, axis=-1).sum(axis=1)
        ht = turn_angles(legs[:, :-1], legs[:, 1:]).sum(axis=1) * self.turn_scale
        hp = mean_probability(self.prob_map.P[seqs].sum(axis=1), seqs.shape[1])
        p_l = length_ratio(hl, self.l_min_km)
        p_theta = tortuosity_ratio(ht, self.theta_max_rad)
        return {
            "J": course_quality(p_l, hp, p_theta, self.weights),
            "P_L": np.clip(p_l, 0.0, 1.0),
            "P_cs": np.clip(hp, 0.0, 1.0),
            "P_theta": np.clip(p_theta, 0.0, 1.0),
            "HL_km": hl,
            "HT_rad": ht,
            "HP": hp,
        }

    def __call__(self, sequences: np.ndarray) -> np.ndarray:
        """J of every sequence ``(A, N)``."""
        return self.evaluate(sequences)["J"]

    def affine_coefficients(self) -> tuple[float, float, float, float, float]:
        """J's weighted terms as affine functions of the three additive sums of a course.

        Returns ``(a_L, b_L, b_P, a_theta, b_theta)`` with, before clipping,
        ``w_L P_L = a_L + b_L L_course``, ``w_cs P_cs = b_P CS_course`` and
        ``w_theta P_theta = a_theta + b_theta turns`` (Eq. 13-14), ``turns`` the sum of the heading
        changes (theta_course is ``turn_scale`` times it). L_course, CS_course and the turn sum
        add up over legs, sub-regions and turns, which is what the exact solver needs. The
        coefficients are read off the Eq. 14 functions, so the two cannot drift apart.
        """
        w_l, w_cs, w_theta = self.weights
        zero, one = np.float64(0.0), np.float64(1.0)
        l0 = float(length_ratio(zero, self.l_min_km))
        t0 = float(tortuosity_ratio(zero, self.theta_max_rad))
        return (
            w_l * l0,
            w_l * (float(length_ratio(one, self.l_min_km)) - l0),
            w_cs * float(mean_probability(one, self.sequence_length)),
            w_theta * t0,
            w_theta * (float(tortuosity_ratio(one, self.theta_max_rad)) - t0) * self.turn_scale,
        )
