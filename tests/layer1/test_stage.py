"""The layer-1 stage's surface for a replan (:mod:`vastpath.layer1.stage`): a recorded
sequence's plan, the headings from the UAV's ring, the map repaired where cells changed."""

import dataclasses

import numpy as np
import pytest
from tests.helpers.finder_scenes import box, flat_env

from vastpath.env.ends import blocked_ends
from vastpath.layer1.stage import (
    cell_labels,
    corridor_of,
    find_corridor,
    headings_from_ring,
    map_of,
    repaired_map,
)


@pytest.fixture(scope="module")
def planned():
    env = flat_env()
    return env, find_corridor(env, np.random.default_rng(0))


def test_a_recorded_sequence_gives_back_its_plan(planned):
    env, cp = planned
    again = corridor_of(env, map_of(env, cp.adaptation), cp.heading.sequence, passable=True)
    assert np.array_equal(again.heading.sequence, cp.heading.sequence)
    assert again.heading.J == pytest.approx(cp.heading.J, rel=1e-12)
    assert np.array_equal(again.corridor.bounds, cp.corridor.bounds)
    assert map_of(env, "finer rings").edges_km[1] == pytest.approx(cp.prob_map.edges_km[1] / 2)


def test_the_ring_keeps_a_passing_sequence_or_plans_the_optimum(planned):
    env, cp = planned
    seq = cp.heading.sequence
    kept = headings_from_ring(env, cp.prob_map, seq, np.random.default_rng(1))
    assert kept.adaptation == "kept" and np.array_equal(kept.heading.sequence, seq)
    exact = headings_from_ring(env, cp.prob_map, seq, np.random.default_rng(1), keep=False)
    assert exact.adaptation == "replanned (exact)" and exact.passable
    assert exact.heading.J >= cp.heading.J - 1e-12  # the exact planner maximises J (Eq. 13)
    # a blocked sub-region of the sequence is not kept, and the new sequence avoids it
    blocked = cp.prob_map.blocked.copy()
    blocked[seq[1]] = True
    closed = dataclasses.replace(cp.prob_map, blocked=blocked)
    again = headings_from_ring(env, closed, seq, np.random.default_rng(1))
    assert again.adaptation == "replanned (exact)" and seq[1] not in again.heading.sequence


def test_the_map_is_recomputed_only_where_cells_changed(planned):
    env, cp = planned
    old = cp.prob_map
    labels = cell_labels(env, old)
    changed = np.zeros(labels.shape, dtype=bool)
    same, none = repaired_map(env, old, changed, old.start_km, labels)
    assert len(none) == 0 and np.array_equal(same.P, old.P)
    # a fog bank over one sub-region's cells: that sub-region, and only it, loses probability
    k = int(cp.heading.sequence[1])
    fog = env.dataset.copy()
    fog["visibility"] = fog["visibility"].where(labels != k, 0.2)
    foggy = dataclasses.replace(env, dataset=fog)
    new, idx = repaired_map(foggy, old, labels == k, old.start_km, labels)
    assert list(idx) == [k] and new.P[k] < old.P[k]
    others = np.arange(len(old.P)) != k
    assert np.array_equal(new.P[others], old.P[others])


def test_the_ring_keeps_no_sequence_through_a_zone(planned):
    # a zone across the last sub-region of the sequence, short of the target (its cells 2 km
    # or more from it, by their bounding box): the kept sequence would cross it, so the ring
    # plans again and, as a first plan with that zone on the same rings does, finds no
    # corridor that passes (the start's sub-region borders this one alone); a first plan
    # that may adapt the rings finds one on finer rings
    env, cp = planned
    seq = cp.heading.sequence
    k = int(seq[-1])
    x, y = env.dataset["x"].values, env.dataset["y"].values
    cells = (cell_labels(env, cp.prob_map) == k) & (np.hypot(x[None, :], y[:, None]) >= 2.0)
    ys, xs = np.nonzero(cells)
    zone = box("across k", x[xs].min() - 0.5, x[xs].max() + 0.5, y[ys].min() - 0.5,
               y[ys].max() + 0.5)  # fmt: skip
    zoned = flat_env(zones=[zone])
    assert np.hypot(*zoned.target[:2]) == 0.0 and blocked_ends(zoned) is None
    again = headings_from_ring(zoned, cp.prob_map, seq, np.random.default_rng(1))
    assert again.adaptation == "replanned (exact)"
    same_rings = flat_env(zones=[zone], planner={"adapt_corridor": False})
    first = find_corridor(same_rings, np.random.default_rng(0))
    assert again.passable is first.passable is False
    adapted = find_corridor(zoned, np.random.default_rng(0))
    assert adapted.passable and adapted.adaptation != "kept"
