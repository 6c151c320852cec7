"""One module per optimiser; importing this package registers them all in ``ALGORITHMS``."""

from vastpath.optim.algorithms import amdbo, dbo, ga, gwo, igwo, pso, ssa  # noqa: F401
