"""Batched forms of the optimisers (``vastpath.optim.batch``); importing this package files
them in ``BATCHED``."""

from vastpath.optim.batched import dbo, gwo, ssa  # noqa: F401
