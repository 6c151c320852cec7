"""Random state: every drawing function takes ``rng`` and turns it into a Generator here."""

import numpy as np

from vastpath.errors import InputError

RngLike = np.random.Generator | int | np.random.SeedSequence | None


def as_generator(rng: RngLike) -> np.random.Generator:
    """Return a ``numpy.random.Generator`` for a seed, a SeedSequence or a Generator.

    A SeedSequence is copied first, so that spawning from the generator never advances the
    caller's sequence: the same SeedSequence always gives the same generator and children.
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, np.random.SeedSequence):
        rng = np.random.SeedSequence(rng.entropy, spawn_key=rng.spawn_key, pool_size=rng.pool_size)
    if isinstance(rng, int | np.integer) and rng < 0:
        raise InputError("seed", f"must be a non-negative integer, got {rng}")
    return np.random.default_rng(rng)


def spawn_seeds(seed: int, n: int) -> list[np.random.SeedSequence]:
    """Independent child seeds for ``n`` runs, from ``SeedSequence(seed).spawn(n)``."""
    return np.random.SeedSequence(seed).spawn(n)
