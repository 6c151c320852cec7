"""A resolution-complete route finder: an any-angle search over the passable raster of an
environment, checked by the exact checks (:func:`find_route`)."""

from vastpath.finder.raster import passable_cells
from vastpath.finder.route import FoundRoute, find_route

__all__ = ["FoundRoute", "find_route", "passable_cells"]
