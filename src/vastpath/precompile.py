"""Fill numba's cache with the kernels a default ``vastpath plan`` compiles.

    python -m vastpath.precompile

Plans the built-in default scenario (``paper`` with its own seed, as ``vastpath plan`` does)
for :data:`ITERATIONS` layer-2 iterations and writes no output: every compiled kernel that plan
calls (the layer-2 cost, the optimiser's rules, the finder's search) is compiled for the types
a plan passes and saved by numba (``cache=True``: ``__pycache__`` beside the sources, or
``NUMBA_CACHE_DIR``), so a following plan loads it instead. The editable install runs it
(``build_backend/``); after a non-editable install it can be run once by hand.
"""

from __future__ import annotations

ITERATIONS = 2
"""Layer-2 iterations of the warm-up plan: the kernels' types do not depend on the budget."""


def main() -> None:
    """Plan ``paper`` briefly, for its compiled kernels (nothing is written but numba's cache)."""
    from vastpath import scenario as sc
    from vastpath.pipeline import plan

    scenario = sc.builtin("paper")
    scenario.planner.route.iterations = ITERATIONS
    plan(scenario)


if __name__ == "__main__":
    main()
