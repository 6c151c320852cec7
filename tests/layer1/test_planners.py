"""Heading planners: planted optimum, exact = brute force, blocked maps, seeds, Eq. 3, 17-19."""

import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vastpath.errors import InputError
from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners import PLANNERS, HeadingResult, plan_headings
from vastpath.layer1.planners.aco import evaporate_and_deposit
from vastpath.layer1.planners.ants import Walk, pool, walk_ants
from vastpath.layer1.planners.dstar_lite import edge_costs
from vastpath.layer1.planners.ga import decode
from vastpath.layer1.planners.iaco import (
    PD_FLOOR,
    IACOPlanner,
    deposit,
    distance_term,
    feedback_update,
    iaco_heuristic,
)
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import HeadingSettings, builtin, from_dict

METHODS = ["iaco", "aco", "ga", "dstar", "exact"]


def brute_force(m: ProbabilityMap, s: HeadingSettings) -> tuple[np.ndarray, np.ndarray]:
    """Every feasible sequence and its J."""
    succ = successor_table(m.sectors)
    seqs = [[m.start_subregion]] if not m.blocked[m.start_subregion] else []
    for _ in range(m.start_ring):
        seqs = [[*q, int(v)] for q in seqs for v in succ[q[-1]] if v >= 0 and not m.blocked[v]]
    arr = np.asarray(seqs, dtype=np.int64).reshape(len(seqs), m.start_ring + 1)
    return arr, HeadingObjective.from_settings(m, s)(arr) if len(arr) else np.empty(0)


def assert_valid(m: ProbabilityMap, res: HeadingResult) -> None:
    succ = successor_table(m.sectors)
    seq = res.sequence
    assert len(seq) == m.start_ring + 1 and seq[0] == m.start_subregion
    assert m.ring_of[seq[-1]] == 0 and not m.blocked[seq].any()
    assert all(b in succ[a] for a, b in itertools.pairwise(seq))


def planted_map() -> tuple[ProbabilityMap, np.ndarray]:
    """Paper-sized map: P = 0.25 everywhere but 0.95 on the straight radial corridor."""
    m = ProbabilityMap.random(0, blocked_fraction=0.0)
    radii = (np.asarray(m.edges_km[:-1]) + np.asarray(m.edges_km[1:])) / 2
    corridor = m.locate(m.start_km[None, :] * (radii[::-1] / m.start_distance_km)[:, None])
    corridor[0] = m.start_subregion
    P = np.full(m.n_subregions, 0.25)
    P[corridor] = 0.95
    blocked = np.zeros(m.n_subregions, bool)
    blocked[m.ring_of == 3] = True
    blocked[corridor] = False
    P[blocked] = 0.0
    return ProbabilityMap(m.edges_km, m.sectors, P, blocked, m.start_km), corridor


@pytest.mark.parametrize("method", METHODS)
def test_each_planner_finds_the_planted_corridor(method):
    m, corridor = planted_map()
    res = plan_headings(m, HeadingSettings(method=method), 1)
    np.testing.assert_array_equal(res.sequence, corridor)
    assert res.method == method
    assert res.J == pytest.approx(HeadingObjective.from_settings(m, HeadingSettings())(corridor)[0])


def test_iaco_with_mean_pooling_finds_the_planted_corridor_reproducibly():
    m, corridor = planted_map()
    s = HeadingSettings(pooling="mean")
    a, b = plan_headings(m, s, 3), plan_headings(m, s, 3)
    np.testing.assert_array_equal(a.sequence, corridor)
    np.testing.assert_array_equal(a.history, b.history)


def test_pooling_sums_or_averages_the_ants_on_each_sub_region():
    paths = np.array([[0, 2, 3], [0, 1, -1], [0, 2, 4]])
    amounts = np.array([1.0, 2.0, 4.0])
    np.testing.assert_allclose(pool(paths, amounts, 6, "sum"), [7, 2, 5, 1, 4, 0])
    np.testing.assert_allclose(pool(paths, amounts, 6, "mean"), [7 / 3, 2, 2.5, 1, 4, 0])


def test_planted_corridor_is_the_brute_force_optimum():
    m, corridor = planted_map()
    seqs, J = brute_force(m, HeadingSettings())
    np.testing.assert_array_equal(seqs[np.argmax(J)], corridor)


@st.composite
def small_maps(draw):
    n_rings = draw(st.integers(1, 4))
    sectors = [draw(st.sampled_from([1, 2, 3, 4, 6, 8]))]
    for _ in range(n_rings - 1):
        sectors.append(sectors[-1] * draw(st.sampled_from([1, 2])))
    widths = draw(st.lists(st.floats(20, 200), min_size=n_rings, max_size=n_rings))
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    n = sum(sectors)
    P = np.asarray(draw(st.lists(st.floats(0.01, 1.0), min_size=n, max_size=n)))
    blocked = np.asarray(draw(st.lists(st.booleans(), min_size=n, max_size=n)))
    blocked &= np.asarray(draw(st.lists(st.booleans(), min_size=n, max_size=n)))  # ~25%
    P[blocked] = 0.0
    angle = draw(st.floats(0, 2 * np.pi))
    dist = edges[-1] * draw(st.floats(0.3, 0.999))  # at 1.0, cos and sin can round past R
    start = dist * np.array([np.cos(angle), np.sin(angle)])
    w = np.asarray(draw(st.lists(st.floats(0.01, 1.0), min_size=3, max_size=3)))
    s = HeadingSettings(
        method="exact",
        objective_weights=tuple(w / w.sum()),
        theta_max_rad=draw(st.floats(0.05, 2 * np.pi)),
    )
    return ProbabilityMap(edges, np.asarray(sectors), P, blocked, start), s


@settings(max_examples=150, deadline=None, derandomize=True)
@given(small_maps())
def test_exact_equals_brute_force(case):
    m, s = case
    seqs, J = brute_force(m, s)
    if len(seqs) == 0:  # no feasible sequence: the planner says so, in one line on the map
        with pytest.raises(InputError) as err:
            plan_headings(m, s)
        assert err.value.field == "map" and "\n" not in str(err.value)
    else:
        res = plan_headings(m, s)
        assert_valid(m, res)
        assert res.J == pytest.approx(J.max(), abs=1e-12)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(small_maps(), st.sampled_from(["iaco", "aco", "ga", "dstar"]), st.integers(0, 2**32))
def test_heuristics_return_valid_sequences_no_better_than_exact(case, method, seed):
    m, s = case
    assume(len(brute_force(m, s)[0]) > 0)
    s = s.model_copy(update={"method": method, "ants": 10, "iterations": 10})
    res = plan_headings(m, s, seed)
    assert_valid(m, res)
    assert res.J <= plan_headings(m, s.model_copy(update={"method": "exact"})).J + 1e-12
    assert len(res.history) == (1 if method == "dstar" else 10)
    assert np.all(np.diff(res.history[~np.isnan(res.history)]) >= 0)


@pytest.mark.parametrize("method", METHODS)
def test_fully_blocked_ring_names_the_ring(method):
    m = ProbabilityMap.random(2)
    blocked = m.blocked | (m.ring_of == 2)
    bad = ProbabilityMap(m.edges_km, m.sectors, np.where(blocked, 0, m.P), blocked, m.start_km)
    with pytest.raises(InputError) as err:
        plan_headings(bad, HeadingSettings(method=method), 0)
    assert err.value.field == "map"
    assert err.value.problem.startswith("ring 2 (200-310 km): every sub-region reachable")


def test_blocked_cone_names_the_ring_even_when_the_ring_has_free_sub_regions():
    m = ProbabilityMap.random(4, blocked_fraction=0.0)
    succ = successor_table(m.sectors)
    cone = succ[succ[m.start_subregion]].ravel()  # ring start_ring - 2 reachable sub-regions
    blocked = np.zeros(m.n_subregions, bool)
    blocked[cone[cone >= 0]] = True
    bad = ProbabilityMap(m.edges_km, m.sectors, np.where(blocked, 0, m.P), blocked, m.start_km)
    with pytest.raises(InputError, match=r"ring 3 \(310-460 km\)"):
        plan_headings(bad, HeadingSettings(method="iaco"), 0)


@pytest.mark.parametrize("method", METHODS)
def test_seeded_runs_are_reproducible(method):
    m = ProbabilityMap.random(5)
    s = HeadingSettings(method=method, iterations=20)
    a, b = plan_headings(m, s, 7), plan_headings(m, s, np.random.default_rng(7))
    np.testing.assert_array_equal(a.sequence, b.sequence)
    np.testing.assert_array_equal(a.history, b.history)
    assert a.J == b.J and a.evaluations == b.evaluations


def test_unknown_method_is_an_input_error():
    assert set(METHODS) <= set(PLANNERS.names())
    # the settings refuse the name when they are made ...
    with pytest.raises(ValidationError, match=r"unknown method 'astar' \(known: aco, dstar"):
        HeadingSettings(method="astar")
    # ... so a scenario that names it fails to load, with one line naming the field
    d = builtin("paper").model_dump(mode="json", exclude_none=True)
    d["planner"]["heading"]["method"] = "astar"
    with pytest.raises(InputError) as err:
        from_dict(d)
    assert str(err.value) == (
        "planner.heading.method: unknown method 'astar' (known: aco, dstar, exact, ga, iaco)"
    )


def test_ant_moves_follow_eq3_probabilities():
    m = ProbabilityMap.random(6, blocked_fraction=0.0)
    succ = successor_table(m.sectors)
    weights = np.random.default_rng(0).uniform(0.1, 2.0, m.n_subregions)
    blocked = np.zeros(m.n_subregions, bool)
    cand = succ[m.start_subregion]
    blocked[cand[0]] = True  # outside the allow set
    walk = walk_ants(weights, succ, blocked, m.start_subregion, 1, 40000, np.random.default_rng(1))
    freq = np.array([(walk.sequences[:, 1] == c).mean() for c in cand])
    expected = np.where(blocked[cand], 0, weights[cand]) / weights[cand[1:]].sum()
    np.testing.assert_allclose(freq, expected, atol=0.01)


def test_dead_end_ants_stop_and_are_flagged():
    m = ProbabilityMap.random(7, blocked_fraction=0.0)
    succ = successor_table(m.sectors)
    first = succ[m.start_subregion]
    blocked = np.zeros(m.n_subregions, bool)
    blocked[succ[first[0]]] = True  # first[0] is a dead end; first[1:] are not
    walk = walk_ants(
        np.ones(m.n_subregions),
        succ,
        blocked,
        m.start_subregion,
        m.start_ring,
        3000,
        np.random.default_rng(2),
    )
    dead = ~walk.complete
    assert 0.25 < dead.mean() < 0.42
    assert np.all(walk.sequences[dead, 1] == first[0]) and np.all(walk.sequences[dead, 2:] == -1)
    assert np.all(walk.last[dead] == first[0])
    assert np.all(walk.sequences[~dead] >= 0) and not blocked[walk.sequences[~dead]].any()


def test_distance_term_by_hand():
    np.testing.assert_allclose(
        distance_term(np.array([0.0, 350.0, 700.0, 800.0]), 700.0, 1.0),
        [700 / 701, 350 / 701, PD_FLOOR, PD_FLOOR],
    )


def test_iaco_feedback_by_hand():
    np.testing.assert_allclose(
        deposit(np.array([0.5, 0.8]), 0.8, 20.0), [20 * 0.5**0.625, 16.0], rtol=1e-12
    )
    tau = np.array([1.0, 2.0, 0.01])
    out = feedback_update(tau, np.array([10.0, 0.0, 0.0]), np.array([0.0, 0.5, 1.0]), 0.3, 1e-3)
    np.testing.assert_allclose(out, [0.7 + 3.0, 1.4 - 0.15, 1e-3])
    np.testing.assert_allclose(
        evaporate_and_deposit(tau, np.array([1.0, 0.0, 2.0]), 0.3), [1.7, 1.4, 2.007]
    )


def test_ga_decode_repairs_moves_into_blocked_or_dead_end_sub_regions():
    m = ProbabilityMap.random(8, blocked_fraction=0.0)
    succ = successor_table(m.sectors)
    viable = np.ones(m.n_subregions, bool)
    first = succ[m.start_subregion]
    viable[first[1]] = False
    genes = np.zeros((3, m.start_ring), dtype=np.int64)
    genes[:, 0] = [0, 1, 2]
    seqs = decode(genes, succ, viable, m.start_subregion)
    np.testing.assert_array_equal(seqs[:, 1], [first[0], first[2], first[2]])


def test_dstar_lite_path_cost_equals_dijkstra():
    for seed in range(5):
        m = ProbabilityMap.random(seed, blocked_fraction=0.3)
        try:
            res = plan_headings(m, HeadingSettings(method="dstar"))
        except InputError:
            continue
        succ = edge_costs(m)
        rows = [u for u, e in enumerate(succ) for _ in e]
        cols = [v for e in succ for v in e]
        vals = [c for e in succ for c in e.values()]
        k = m.n_subregions
        graph = csr_matrix((vals, (rows, cols)), shape=(k + 1, k + 1))
        best = dijkstra(graph, indices=m.start_subregion)[k]
        path = [*res.sequence.tolist(), k]
        cost = sum(succ[u][v] for u, v in itertools.pairwise(path))
        assert cost == pytest.approx(best, rel=1e-12)


def test_iaco_heuristic_eq15_by_hand():
    eta = iaco_heuristic(np.array([0.5, 0.2]), np.array([0.4, 0.9]), (0.3, 0.7))
    assert np.allclose(eta, [0.3 * 0.5 + 0.7 * 0.4, 0.3 * 0.2 + 0.7 * 0.9])


@pytest.mark.parametrize("pooling", ["sum", "mean"])
def test_iaco_update_applies_eq17_to_19_per_sub_region(pooling):
    pm = ProbabilityMap(np.array([0.0, 50.0, 100.0]), np.array([4, 4]), np.full(8, 0.5),
                        np.zeros(8, dtype=bool), np.array([90.0, 5.0]))  # fmt: skip
    heading = HeadingSettings(pooling=pooling)  # rho 0.3, Q 20, tau_min 1e-3
    objective = HeadingObjective.from_settings(pm, heading)
    # ants 0 and 1 reach the target through (4, 0) and (4, 1); ant 2 dead-ends in 5; ant 3 in 4
    walk = Walk(np.array([[4, 0], [4, 1], [5, -1], [4, -1]]), np.array([True, True, False, False]),
                np.array([0, 1, 5, 4]))  # fmt: skip
    J = np.array([0.6, 0.3, 0.0, 0.0])
    tau = np.ones(8)
    got = IACOPlanner(heading).update(tau, walk, J, objective)
    d0, d1 = 20 * 0.6 ** (0.6 / 0.6), 20 * 0.3 ** (0.3 / 0.6)  # Eq. 18
    p_d = distance_term(np.linalg.norm(pm.centroid_km, axis=1), pm.start_distance_km, 1.0)
    mean = pooling == "mean"
    gain = np.zeros(8)
    gain[[4, 0, 1]] = [(d0 + d1) / (2 if mean else 1), d0, d1]
    loss = np.zeros(8)
    loss[5] = p_d[5]
    loss[4] = p_d[4]  # ant 3 only: the dead end of ant 3 is sub-region 4
    want = np.maximum(0.7 * tau + 0.3 * gain - 0.3 * loss, 1e-3)
    assert np.allclose(got, want)
