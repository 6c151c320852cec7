"""The any-angle search on bare rasters: line of sight against a brute-force oracle, path
lengths between the straight line and the 8-connected shortest path (scipy's Dijkstra)."""

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from vastpath.finder.search import any_angle_path, line_of_sight


def touched(shape, a, b):
    """Brute force: every cell whose closed square the segment a -> b meets (Liang-Barsky
    clipping against each square)."""
    ny, nx = shape
    jj, ii = np.meshgrid(np.arange(nx), np.arange(ny))
    d = b - a
    lo, hi = np.zeros(shape), np.ones(shape)
    for k, centre in ((0, jj), (1, ii)):
        for bound, sign in ((centre - 0.5, -1), (centre + 0.5, 1)):
            if d[k] == 0:  # parallel: inside the slab or not at all
                outside = sign * (a[k] - bound) > 0
                hi = np.where(outside, -1.0, hi)
                continue
            with np.errstate(over="ignore"):
                t = (bound - a[k]) / d[k]
            entering = sign * d[k] < 0
            lo = np.where(entering, np.maximum(lo, t), lo)
            hi = np.where(~entering, np.minimum(hi, t), hi)
    return lo <= hi + 1e-12


def grids(max_side=24):
    return st.tuples(st.integers(4, max_side), st.integers(4, max_side),
                     st.floats(0.0, 0.45), st.integers(0, 2**32 - 1))  # fmt: skip


@settings(derandomize=True, max_examples=300, deadline=None)
@given(grids(), st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
       st.booleans())  # fmt: skip
def test_line_of_sight_sees_exactly_the_open_supercover(grid, u, centres):
    ny, nx, density, seed = grid
    rng = np.random.default_rng(seed)
    is_open = rng.random((ny, nx)) >= density
    a = np.array([u[0] * (nx - 1), u[1] * (ny - 1)])
    b = np.array([u[2] * (nx - 1), u[3] * (ny - 1)])
    if centres:  # cell centres: the search's own segments, through corners on diagonals
        a, b = np.rint(a), np.rint(b)
    cells = touched((ny, nx), a, b)
    expected = bool(is_open[cells].all())
    got = line_of_sight(is_open, a[0], a[1], b[0], b[1])
    if expected:
        assert got
    elif got:  # only cells touched at the very end (on a boundary) may be left out
        near_end = touched((ny, nx), a + 0.999999 * (b - a), b) | touched(
            (ny, nx), a, a + 1e-6 * (b - a)
        )
        assert is_open[cells & ~near_end].all()


def grid_graph_length(is_open, s, t):
    """8-connected shortest path between cells ``s``, ``t`` (row, col); a diagonal move needs
    its two side cells open (no corner cutting)."""
    ny, nx = is_open.shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    rows, cols, w = [], [], []
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = idx[max(0, -di) : ny - max(0, di), max(0, -dj) : nx - max(0, dj)]
        i, j = np.divmod(a, nx)
        ok = is_open[i, j] & is_open[i + di, j + dj] & is_open[i + di, j] & is_open[i, j + dj]
        rows.append(a[ok])
        cols.append((i + di) * nx + (j + dj))
        cols[-1] = cols[-1][ok]
        w.append(np.full(ok.sum(), np.hypot(di, dj)))
    graph = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(ny * nx, ny * nx))  # fmt: skip
    return dijkstra(graph, directed=False, indices=s[0] * nx + s[1])[t[0] * nx + t[1]]


@settings(derandomize=True, max_examples=150, deadline=None)
@given(grids(30))
def test_path_is_between_the_straight_line_and_the_grid_path(grid):
    ny, nx, density, seed = grid
    rng = np.random.default_rng(seed)
    is_open = rng.random((ny, nx)) >= density
    cells = np.argwhere(is_open)
    if len(cells) < 2:
        return
    s, t = cells[rng.choice(len(cells), 2, replace=False)]
    path, expanded = any_angle_path(is_open, s[::-1].astype(float), t[::-1].astype(float))
    reachable = np.isfinite(grid_graph_length(is_open, s, t))
    assert (path is not None) == reachable
    if path is None:
        return
    length = np.hypot(*np.diff(path, axis=0).T).sum()
    assert length <= grid_graph_length(is_open, s, t) + 1e-9
    assert length >= np.hypot(*(t - s)) - 1e-9
    assert np.array_equal(path[0], s[::-1]) and np.array_equal(path[-1], t[::-1])
    for a, b in itertools.pairwise(path):  # every leg over open cells only
        assert is_open[touched(is_open.shape, a, b)].all()
    assert expanded >= len(path) - 1


def test_a_wall_with_one_gap_is_passed_through_the_gap_and_the_search_is_deterministic():
    is_open = np.ones((21, 21), dtype=bool)
    is_open[:, 10] = False
    is_open[3, 10] = True  # the gap
    runs = [any_angle_path(is_open, np.array([2.0, 18.0]), np.array([18.0, 18.0]))
            for _ in range(2)]  # fmt: skip
    path = runs[0][0]
    assert np.array_equal(path, runs[1][0]) and runs[0][1] == runs[1][1]
    through = [touched(is_open.shape, a, b)[3, 10] for a, b in itertools.pairwise(path)]
    assert sum(through) == 1
    # a one-cell gap is passed straight along its row (a slope would touch the wall)
    k = through.index(True)
    assert path[k][1] == path[k + 1][1] == 3.0


def test_no_way_through_gives_no_path():
    is_open = np.ones((9, 9), dtype=bool)
    is_open[:, 4] = False
    is_open[4, 4] = True
    is_open[3, 3] = is_open[5, 3] = is_open[4, 3] = False  # the gap walled off on one side
    path, _ = any_angle_path(is_open, np.array([0.0, 0.0]), np.array([8.0, 8.0]))
    assert path is None


def test_the_search_compiles_one_heap_push_and_pop():
    # the start's entry is written into the heap directly, its size typed int64: literal sizes
    # would be second specialisations of _push and _pop for numba to compile on a first run.
    # A fresh, uncached copy of the search types its calls again: the count holds on a warm
    # cache too.
    import numba

    from vastpath.compiled import _compilable
    from vastpath.finder import search

    fresh = numba.njit(_compilable(search._lazy_theta.py_func))
    grid = np.ones((6, 9), dtype=bool)
    grid[1:5, 4] = False
    _, found, expanded = fresh(grid, np.array([0.0, 2.0]), np.array([8.0, 2.0]))
    assert found and expanded > 0
    assert len(search._push.jitted.signatures) == 1 and len(search._pop.jitted.signatures) == 1
