"""Fig. 11: the four-panel environment figure is written whole, with the right categories."""

import numpy as np

from vastpath.env.factors import factor_masks
from vastpath.env.obstacles import cylinders_from_mask
from vastpath.viz.environment import obstacle_cause_grid, plot_environment


def test_cause_grid_marks_each_factor(planted_env):
    grid = obstacle_cause_grid(planted_env)
    masks = factor_masks(planted_env)
    assert np.array_equal(grid > 0, planted_env["obstacle"].values)
    vis, wind = masks["visibility"], masks["wind"]
    assert np.all(grid[vis] == 2)  # the cylinders' priority: visibility, wind, terrain
    assert np.all(grid[wind & ~vis] == 3)
    assert np.all(grid[masks["elevation"] & ~vis & ~wind] == 1)
    assert set(np.unique(grid)) == {0, 1, 2, 3}


def test_plot_environment_writes_a_png_atomically(paper_env, tmp_path):
    path = plot_environment(
        paper_env, tmp_path / "fig11.png", cylinders=cylinders_from_mask(paper_env)
    )
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 50_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig11.png"]
