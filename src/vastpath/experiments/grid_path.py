"""The true optimum of Fig. 1's grid: fewest cells, then fewest turns, start to target.

A shortest path (``scipy.sparse.csgraph.dijkstra``) over states ``8 cell + direction of the
step that entered it``: a step costs ``STEP_WEIGHT`` plus 1 if it changes direction, and
``STEP_WEIGHT`` exceeds any possible number of turns, so the cost orders paths by cells, then
turns (all costs are integers, exact in floating point). Among equal paths the one kept is
fixed: each state's predecessor is its cheapest optimal one, the lowest state number among
equals, and the target is entered by the lowest direction among equals.
"""

from __future__ import annotations

import numpy as np

from vastpath.experiments.grid_world import START, STEPS, TARGET, cells_of, flat, neighbours

STEP_WEIGHT = 2**16
"""Cost of one step: more than the turns of any walk on the grid (fewer than 8 x 400)."""
MOVES = len(STEPS)


def state_edges(grid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(from, to, weight) of every step between states; state ``MOVES x cells`` is the start
    before any step (no direction, so its first step is no turn)."""
    nb = neighbours(grid)
    source = nb.size
    state = np.arange(source)
    targets = nb[state // MOVES]  # (states, moves): the cell each move leads to
    ok = targets >= 0
    k = np.broadcast_to(np.arange(MOVES), targets.shape)
    first = nb[flat(START)]
    starts = first >= 0
    return (
        np.concatenate([np.repeat(state, MOVES)[ok.ravel()], np.full(starts.sum(), source)]),
        np.concatenate([(targets * MOVES + k)[ok], (first * MOVES + np.arange(MOVES))[starts]]),
        np.concatenate([STEP_WEIGHT + (k != (state % MOVES)[:, None])[ok],
                        np.full(starts.sum(), STEP_WEIGHT)]),
    )  # fmt: skip


def predecessors(
    rows: np.ndarray, cols: np.ndarray, weights: np.ndarray, dist: np.ndarray
) -> dict[int, int]:
    """Each reached state's predecessor: among the steps into it on a shortest path, the one
    from the cheapest state, the lowest-numbered among equals."""
    tight = np.isfinite(dist[rows]) & (dist[rows] + weights == dist[cols])
    r, c = rows[tight], cols[tight]
    order = np.lexsort((r, dist[r], c))
    c_sorted, first = np.unique(c[order], return_index=True)
    return dict(zip(c_sorted.tolist(), r[order][first].tolist(), strict=True))


def optimal_path(grid: np.ndarray) -> np.ndarray | None:
    """Fewest cells, then fewest turns, start to target, as ``(n, 2)`` cells; None if the target
    cannot be reached."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    rows, cols, weights = state_edges(grid)
    n = grid.size * MOVES + 1
    dist = dijkstra(csr_matrix((weights, (rows, cols)), shape=(n, n)), indices=n - 1)
    target_states = flat(TARGET) * MOVES + np.arange(MOVES)
    best = int(target_states[np.argmin(dist[target_states])])
    if not np.isfinite(dist[best]):
        return None
    parent = predecessors(rows, cols, weights, dist)
    states = [best]
    while parent[states[-1]] != n - 1:
        states.append(parent[states[-1]])
    return cells_of([flat(START), *(s // MOVES for s in reversed(states))])
