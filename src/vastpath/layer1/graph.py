"""Sub-region graph: Eq. 11 connectivity between adjacent rings.

Moves go one ring inward at a time (the paper's ring i to ring i + 1 counts from the outside;
vastpath numbers rings from the inside, so a move goes from ring r to ring r - 1).
"""

import numpy as np


def next_sectors(j: int, n_outer: int, n_inner: int) -> list[int]:
    """Eq. 11: sectors of the inner ring reachable from sector ``j`` (0-based) of the outer ring.

    Same count: ``j - 1, j, j + 1``; halving count: ``p - 1, p, p + 1`` with ``p = j // 2``
    (the paper's 1-based ``ceil(j / 2)``); all indices cyclic, duplicates removed (rings of
    one or two sectors).
    """
    if n_outer == n_inner:
        p = j
    elif n_outer == 2 * n_inner:
        p = j // 2
    else:
        raise ValueError(f"Eq. 11 needs equal or halving sector counts, got {n_outer} -> {n_inner}")
    return sorted({(p - 1) % n_inner, p % n_inner, (p + 1) % n_inner})


def successor_table(sectors: np.ndarray) -> np.ndarray:
    """Flat indices of the Eq. 11 successors of every sub-region, shape ``(K, 3)``.

    Row ``k`` lists the sub-regions of the next ring inward that ``k`` connects to, padded
    with -1; rows of the innermost ring (which leads to the target) are all -1.
    """
    sectors = np.asarray(sectors, dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sectors)])
    table = np.full((int(offsets[-1]), 3), -1, dtype=np.int64)
    for r in range(1, len(sectors)):
        for j in range(int(sectors[r])):
            succ = next_sectors(j, int(sectors[r]), int(sectors[r - 1]))
            table[offsets[r] + j, : len(succ)] = offsets[r - 1] + np.asarray(succ)
    return table
