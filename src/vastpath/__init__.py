"""vastpath: two-layer UAV route planning over vast airspace.

Layer 1 chooses a heading corridor on an adaptive ring/sector probability map (IACO);
layer 2 optimises 3D waypoints inside that corridor (AMDBO).
"""

__version__ = "0.1.0"
