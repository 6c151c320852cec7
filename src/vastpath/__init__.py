"""vastpath: two-layer UAV route planning over vast airspace.

Layer 1 chooses a heading corridor on an adaptive ring/sector probability map (IACO);
layer 2 optimises 3D waypoints inside that corridor (AMDBO). The public API is
:func:`load_scenario`, :func:`plan`, :func:`export` and :func:`replan` (see
:mod:`vastpath.api`).
"""

from vastpath.api import export, load_scenario, plan, replan

__all__ = ["__version__", "export", "load_scenario", "plan", "replan"]
__version__ = "0.1.0"
