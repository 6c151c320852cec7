"""Compile what a ``vastpath`` command loads before the first command needs it.

    python -m vastpath.precompile

Writes the package's bytecode (``__pycache__``; an editable install has none, and a process
that may not write it, ``PYTHONDONTWRITEBYTECODE`` as in many containers, compiles every
module again: about 60 ms of each command), then builds the ahead-of-time extension of
:mod:`vastpath.compiled` beside the sources, so that a plan loads its kernels without numba.
Where that cannot be built (no C compiler, a package folder that is not writable), it says
why in one line on stderr and fills numba's cache instead: it plans the built-in default
scenario (``paper`` with its own seed, as ``vastpath plan`` does) for :data:`ITERATIONS`
layer-2 iterations, writing no output, so every kernel that plan calls is compiled for the
types a plan passes and saved by numba (``cache=True``: ``__pycache__`` beside the sources,
or ``NUMBA_CACHE_DIR``). The editable install and a wheel's build run it
(``build_backend/``); after an install from a wheel without the extension it can be run once
by hand.
"""

from __future__ import annotations

import compileall
import sys

ITERATIONS = 2
"""Layer-2 iterations of the warm-up plan: the kernels' types do not depend on the budget."""


def warm_numba_cache() -> None:
    """Plan ``paper`` briefly, for its compiled kernels (nothing is written but numba's cache)."""
    from vastpath import scenario as sc
    from vastpath.pipeline import plan

    scenario = sc.builtin("paper")
    scenario.planner.route.iterations = ITERATIONS
    plan(scenario)


def main() -> None:
    """Write the bytecode and build the kernels' extension; where the extension fails, warm
    numba's cache instead."""
    from vastpath import compiled

    compileall.compile_dir(compiled.PACKAGE, quiet=1)
    try:
        compiled.build()
    except Exception as error:  # no compiler, no write access: the kernels still compile
        reason = (str(error).strip().splitlines() or [type(error).__name__])[-1]
        print(f"vastpath: kernels not built ahead of time ({reason}); numba compiles them",
              file=sys.stderr)  # fmt: skip
        warm_numba_cache()


if __name__ == "__main__":
    main()
