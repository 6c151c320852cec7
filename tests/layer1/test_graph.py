"""Eq. 11 connectivity on hand-worked cases (the paper's 1-based indices converted by hand)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vastpath.layer1.graph import next_sectors, successor_table


def test_same_count_gives_left_same_right():
    # 32 -> 32, paper's j = 6 (1-based): j - 1, j, j + 1 = 5, 6, 7 -> 0-based 4, 5, 6
    assert next_sectors(5, 32, 32) == [4, 5, 6]


def test_same_count_wraps_at_first_and_last_sector():
    assert next_sectors(0, 32, 32) == [0, 1, 31]
    assert next_sectors(31, 32, 32) == [0, 30, 31]


def test_halving_count_uses_ceil_half():
    # 16 -> 8, paper's j = 6: ceil(6/2) = 3 -> 2, 3, 4 (1-based) -> 1, 2, 3
    assert next_sectors(5, 16, 8) == [1, 2, 3]
    # paper's j = 5: ceil(5/2) = 3 as well
    assert next_sectors(4, 16, 8) == [1, 2, 3]


def test_halving_count_wraps_at_first_and_last_sector():
    # paper's j = 1 and 2: ceil = 1 -> 0, 1, 2 (1-based, 0 is sector 8) -> 7, 0, 1
    assert next_sectors(0, 16, 8) == [0, 1, 7]
    assert next_sectors(1, 16, 8) == [0, 1, 7]
    # paper's j = 16: ceil = 8 -> 7, 8, 9 (9 is sector 1) -> 6, 7, 0
    assert next_sectors(15, 16, 8) == [0, 6, 7]


def test_tiny_rings_drop_duplicate_successors():
    assert next_sectors(0, 2, 2) == [0, 1]
    assert next_sectors(1, 2, 1) == [0]


def test_other_count_ratios_are_rejected():
    with pytest.raises(ValueError, match=r"Eq\. 11"):
        next_sectors(0, 32, 8)


def test_successor_table_shape_padding_and_flat_indices():
    table = successor_table(np.array([4, 8, 8]))
    assert table.shape == (20, 3)
    assert np.all(table[:4] == -1)  # the innermost ring leads to the target
    # ring 1 (flat 4..11) halves onto ring 0 (flat 0..3): sector 0 -> 3, 0, 1
    assert table[4].tolist() == [0, 1, 3]
    assert table[11].tolist() == [0, 2, 3]  # sector 7: p = 3 -> 2, 3, 0
    # ring 2 (flat 12..19) keeps 8 sectors onto ring 1 (offset 4): sector 0 -> 7, 0, 1
    assert table[12].tolist() == [4, 5, 11]
    assert table[19].tolist() == [4, 10, 11]


def test_successor_table_pads_short_rows():
    table = successor_table(np.array([1, 2]))
    assert table.tolist() == [[-1, -1, -1], [0, -1, -1], [0, -1, -1]]


@given(st.lists(st.sampled_from([1, 2]), min_size=1, max_size=5), st.integers(2, 8))
def test_successors_lie_in_the_next_ring_and_cover_it(factors, base):
    sectors = np.cumprod([base, *factors])  # each ring keeps or doubles the count
    table = successor_table(sectors)
    offsets = np.concatenate([[0], np.cumsum(sectors)])
    for r in range(1, len(sectors)):
        rows = table[offsets[r] : offsets[r + 1]]
        succ = rows[rows >= 0]
        assert np.all((succ >= offsets[r - 1]) & (succ < offsets[r]))
        assert set(succ.tolist()) == set(range(offsets[r - 1], offsets[r]))
