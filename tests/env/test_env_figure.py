"""Fig. 11: the four-panel environment figure is written whole, with the right categories;
the figure modules load matplotlib only to draw, and the environment loads no dask.array."""

import subprocess
import sys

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


def _in_fresh_python(code: str) -> str:
    """Run ``code`` in a fresh interpreter; its last stdout line."""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=300)  # fmt: skip
    return done.stdout.strip().splitlines()[-1]


def test_the_viz_modules_import_matplotlib_only_when_they_draw():
    """`vastpath plan --no-figures` and the experiments' colour tables load no matplotlib."""
    code = (
        "import sys\n"
        "import vastpath.viz.environment, vastpath.viz.headings, vastpath.viz.maps\n"
        "import vastpath.viz.report, vastpath.viz.route\n"
        "before = 'matplotlib' in sys.modules\n"
        "from vastpath.layer1.probmap import ProbabilityMap\n"
        "from vastpath.viz.maps import plot_probability\n"
        "import tempfile, pathlib\n"
        "plot_probability(ProbabilityMap.random(1), pathlib.Path(tempfile.mkdtemp()) / 'p.png')\n"
        "print(before, 'matplotlib' in sys.modules)\n"
    )
    assert _in_fresh_python(code) == "False True"  # drawing does import it: the check can fail


def test_building_the_environment_imports_no_dask_array():
    """The environment is built without xarray's probes of raw arrays for dask.array and pint
    (they import both, about a second at start-up; nothing here is chunked)."""
    code = (
        "import sys\n"
        "from vastpath.env.build import build_dataset\n"
        "from vastpath.scenario import builtin\n"
        "s = builtin('paper')\n"
        "s.environment.resolution_km = 20.0\n"
        "ds = build_dataset(s)\n"
        "print(sorted(m for m in ('dask', 'dask.array', 'pint') if m in sys.modules), len(ds))\n"
    )
    loaded, variables = _in_fresh_python(code).rsplit(" ", 1)
    assert loaded == "[]" and int(variables) >= 4  # the environment was built, without them
