"""Any-angle search on the passable raster: Lazy Theta* (Nash, Koenig and Tovey, AAAI 2010).

Cells are the graph's nodes, 8-connected; a move, and every shortcut the search takes, is
allowed when :func:`line_of_sight` finds every cell the segment touches open (an exact
supercover traversal: a segment through a cell corner touches the four cells around it, so a
diagonal move needs both side cells open and the graph's components are the 4-connected ones).
Vertices sit at cell centres, except the start's and the target's, which sit at their points.

Lazy Theta* assumes the line of sight from a node's parent to each neighbour and checks it when
the neighbour is expanded; where it fails, the node takes its best expanded neighbour as parent
and goes back into the open list with that cost (rather than being expanded at once), so every
node is expanded with a checked cost in cost order. With the Euclidean heuristic the path is
then never longer than the shortest 8-connected path on the same raster. Compiled by numba
(``cache=True``), one call per search.
"""

from __future__ import annotations

import math

import numpy as np

from vastpath.compiled import kernel

_EPS = 1e-9
_DI = np.array([-1, -1, -1, 0, 0, 1, 1, 1])
_DJ = np.array([-1, 0, 1, -1, 1, -1, 0, 1])


@kernel
def _cell(v: float) -> int:
    """The cell (row or column) a position in cell units lies in."""
    return math.floor(v + 0.5)


@kernel(aot="i8(f8[::1], i8)")
def _node(pos: np.ndarray, nx: int) -> int:
    return _cell(pos[1]) * nx + _cell(pos[0])


@kernel
def _open(is_open: np.ndarray, i: int, j: int) -> bool:
    return 0 <= i < is_open.shape[0] and 0 <= j < is_open.shape[1] and is_open[i, j]


@kernel
def line_of_sight(is_open: np.ndarray, c0: float, r0: float, c1: float, r1: float) -> bool:
    """Whether every cell the segment ``(c0, r0) -> (c1, r1)`` touches is open (positions in
    cell units: column, row; cell ``(i, j)`` spans ``[j - 0.5, j + 0.5] x [i - 0.5, i + 0.5]``);
    a segment through a corner touches the four cells there (supercover)."""
    j, i = _cell(c0), _cell(r0)
    if not (_open(is_open, i, j) and _open(is_open, _cell(r1), _cell(c1))):
        return False
    dc, dr = c1 - c0, r1 - r0
    sj = 1 if dc > 0 else -1
    si = 1 if dr > 0 else -1
    t_dc = abs(1.0 / dc) if dc != 0 else math.inf
    t_dr = abs(1.0 / dr) if dr != 0 else math.inf
    t_c = ((j + 0.5 * sj) - c0) / dc if dc != 0 else math.inf
    t_r = ((i + 0.5 * si) - r0) / dr if dr != 0 else math.inf
    while min(t_c, t_r) < 1.0 - _EPS:  # the next cell boundary lies before the end
        if abs(t_c - t_r) <= _EPS:  # through a corner: the two side cells are touched too
            if not (_open(is_open, i, j + sj) and _open(is_open, i + si, j)):
                return False
            j, i, t_c, t_r = j + sj, i + si, t_c + t_dc, t_r + t_dr
        elif t_c < t_r:
            j, t_c = j + sj, t_c + t_dc
        else:
            i, t_r = i + si, t_r + t_dr
        if not _open(is_open, i, j):
            return False
    return True


@kernel
def _push(keys, nodes, size, key, node):
    if size == len(keys):
        keys2, nodes2 = np.empty(2 * size), np.empty(2 * size, dtype=np.int64)
        for k in range(size):  # element copies: no slice-assignment machinery to compile
            keys2[k], nodes2[k] = keys[k], nodes[k]
        keys, nodes = keys2, nodes2
    k = size
    while k > 0:
        parent = (k - 1) // 2
        if keys[parent] <= key:
            break
        keys[k], nodes[k] = keys[parent], nodes[parent]
        k = parent
    keys[k], nodes[k] = key, node
    return keys, nodes, size + 1


@kernel
def _pop(keys, nodes, size):
    key, node = keys[0], nodes[0]
    size -= 1
    last_key, last_node = keys[size], nodes[size]
    k = 0
    while True:
        child = 2 * k + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] >= last_key:
            break
        keys[k], nodes[k] = keys[child], nodes[child]
        k = child
    if size > 0:
        keys[k], nodes[k] = last_key, last_node
    return key, node, size


@kernel
def _position(node, nx, s_node, s_pos, t_node, t_pos):
    if node == s_node:
        return s_pos[0], s_pos[1]
    if node == t_node:
        return t_pos[0], t_pos[1]
    return float(node % nx), float(node // nx)


@kernel(aot="Tuple((i8[::1], b1, i8))(b1[:, ::1], f8[::1], f8[::1])")
def _lazy_theta(is_open, s_pos, t_pos):
    """Parent of every node, whether the target was reached, and the expansions."""
    ny, nx = is_open.shape
    n = ny * nx
    s_node, t_node = _node(s_pos, nx), _node(t_pos, nx)
    g = np.full(n, math.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    keys, nodes = np.empty(1024), np.empty(1024, dtype=np.int64)
    tc, tr = t_pos[0], t_pos[1]
    g[s_node], parent[s_node] = 0.0, s_node
    # the first entry written out and the size typed int64: literal sizes would compile
    # _push and _pop twice each
    keys[0], nodes[0], size = math.hypot(s_pos[0] - tc, s_pos[1] - tr), s_node, np.int64(1)
    expanded = 0
    while size > 0:
        key, s, size = _pop(keys, nodes, size)
        if closed[s]:
            continue
        sc, sr = _position(s, nx, s_node, s_pos, t_node, t_pos)
        h = math.hypot(sc - tc, sr - tr)
        if abs(key - (g[s] + h)) > _EPS * (1.0 + key):
            continue  # an older entry
        p = parent[s]
        pc, pr = _position(p, nx, s_node, s_pos, t_node, t_pos)
        if p != s and not line_of_sight(is_open, pc, pr, sc, sr):
            best, best_parent = math.inf, -1
            for d in range(8):
                i, j = s // nx + _DI[d], s % nx + _DJ[d]
                if not _open(is_open, i, j) or not closed[i * nx + j]:
                    continue
                nc, nr = _position(i * nx + j, nx, s_node, s_pos, t_node, t_pos)
                cost = g[i * nx + j] + math.hypot(nc - sc, nr - sr)
                if cost < best and line_of_sight(is_open, nc, nr, sc, sr):
                    best, best_parent = cost, i * nx + j
            g[s], parent[s] = best, best_parent
            keys, nodes, size = _push(keys, nodes, size, best + h, s)
            continue
        closed[s] = True
        expanded += 1
        if s == t_node:
            return parent, True, expanded
        p = parent[s]
        pc, pr = _position(p, nx, s_node, s_pos, t_node, t_pos)
        for d in range(8):
            i, j = s // nx + _DI[d], s % nx + _DJ[d]
            if not _open(is_open, i, j) or closed[i * nx + j]:
                continue
            nc, nr = _position(i * nx + j, nx, s_node, s_pos, t_node, t_pos)
            if not line_of_sight(is_open, sc, sr, nc, nr):
                continue
            cost = g[p] + math.hypot(nc - pc, nr - pr)
            if cost < g[i * nx + j]:
                g[i * nx + j], parent[i * nx + j] = cost, p
                h_n = math.hypot(nc - tc, nr - tr)
                keys, nodes, size = _push(keys, nodes, size, cost + h_n, i * nx + j)
    return parent, False, expanded


def any_angle_path(
    is_open: np.ndarray, start: np.ndarray, target: np.ndarray
) -> tuple[np.ndarray | None, int]:
    """The Lazy Theta* path on the raster ``is_open (ny, nx)`` from ``start`` to ``target``
    (positions ``(column, row)`` in cell units, in open cells): its vertices ``(K, 2)``
    (``start`` and ``target`` first and last, cell centres between) and the number of expanded
    nodes; None for the path when the target is not reachable."""
    grid = np.ascontiguousarray(is_open, dtype=np.bool_)
    s, t = np.asarray(start, dtype=float), np.asarray(target, dtype=float)
    nx = grid.shape[1]
    s_node, node = _node(s, nx), _node(t, nx)
    if s_node == node:  # one cell: straight across
        return np.stack([s, t]), 0
    parent, found, expanded = _lazy_theta(grid, s, t)
    if not found:
        return None, int(expanded)
    chain = [node]
    while node != s_node:
        node = int(parent[node])
        chain.append(node)
    cells = np.array(chain[::-1], dtype=np.int64)
    path = np.column_stack([cells % nx, cells // nx]).astype(float)
    path[0], path[-1] = s, t
    return path, int(expanded)
