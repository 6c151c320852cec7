"""Random state: every drawing function takes ``rng`` and turns it into a Generator here."""

import numpy as np

from vastpath.errors import InputError

RngLike = np.random.Generator | int | np.random.SeedSequence | None


def as_generator(rng: RngLike) -> np.random.Generator:
    """Return a ``numpy.random.Generator`` for a seed, a SeedSequence or a Generator."""
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, int | np.integer) and rng < 0:
        raise InputError("seed", f"must be a non-negative integer, got {rng}")
    return np.random.default_rng(rng)


def spawn_seeds(seed: int, n: int) -> list[np.random.SeedSequence]:
    """Independent child seeds for ``n`` runs, from ``SeedSequence(seed).spawn(n)``."""
    return np.random.SeedSequence(seed).spawn(n)
