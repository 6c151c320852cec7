"""One module per optimiser; importing this package registers them all in ``OPTIMISERS``."""

from vastpath.optim.optimisers import amdbo, dbo, ga, gwo, igwo, pso, ssa  # noqa: F401
