"""The three AMDBO strategies of Sec. 3.4.2 that DBO lacks: Tent-chaos initialisation (Eq. 29),
random reverse learning (Eq. 30) and adaptive behaviour variation with the population
similarity of Eq. 31. The DBO loop in ``dbo.py`` switches each of them on or off; ``amdbo.py``
registers the variants that use them."""

import numpy as np


def tent_map(z: np.ndarray, alpha: float) -> np.ndarray:
    """Eq. 29: one step of the Tent map on (0, 1) with break point ``alpha``."""
    return np.where(z <= alpha, z / alpha, (1.0 - z) / (1.0 - alpha))


def tent_population(
    n: int, lower: np.ndarray, upper: np.ndarray, alpha: float, z0: np.ndarray
) -> np.ndarray:
    """``n`` points: the Tent chain ``z0, T(z0), T(T(z0)), ...`` (Eq. 29) mapped to the box.

    Each coordinate runs its own chain from its entry of ``z0`` in (0, 1). ``alpha = 0.5``
    collapses to 0 in floating point within about 50 steps, hence the default 0.7.
    """
    z = np.empty((n, z0.size))
    z[0] = z0
    for i in range(1, n):
        z[i] = tent_map(z[i - 1], alpha)
    return lower + z * (upper - lower)


def reverse_point(x: np.ndarray, lower: np.ndarray, upper: np.ndarray, rd: np.ndarray):
    """Eq. 30, first line: the random reverse solution ``lb + ub - rd * x``.

    It can leave the box when ``lb + ub != 0``; the caller clips it.
    """
    return lower + upper - rd * x


def keep_better(x: np.ndarray, f: np.ndarray, x_rev: np.ndarray, f_rev: np.ndarray):
    """Eq. 30, second line: each row keeps the reverse solution only where it is strictly better
    (rows along the last axis but one: one run ``(n, d)`` or a batch ``(runs, n, d)``)."""
    better = f_rev < f
    return np.where(better[..., None], x_rev, x), np.where(better, f_rev, f)


def cosine_similarity(x: np.ndarray, best: np.ndarray) -> float:
    """Eq. 31: ``Diver``, the mean cosine similarity of the rows of ``x`` to ``best``.

    A zero vector has no direction: its term counts as 0.
    """
    norms = np.linalg.norm(x, axis=1) * np.linalg.norm(best)
    dots = x @ best
    return float(np.mean(np.divide(dots, norms, out=np.zeros_like(dots), where=norms > 0)))


class AdaptiveRoles:
    """Adaptive behaviour variation (Sec. 3.4.2, strategy 3) over integer role labels 0..3.

    1. Every ``rotate_every`` iterations each beetle moves on to the next behaviour,
       ``role -> (role + 1) mod 4`` (so the group sizes rotate with the roles).
    2. When the similarity Diver (Eq. 31) crosses ``threshold`` upwards (the population has
       just become similar to the best), beetles whose role is in ``switched`` take the role
       ``explore`` until an iteration finds a new global best or ``limit`` iterations pass.
    """

    def __init__(
        self,
        roles: np.ndarray,
        *,
        rotate_every: int,
        threshold: float,
        limit: int,
        explore: int,
        switched: tuple[int, ...],
        diver: float,
    ) -> None:
        self.roles = roles.copy()
        self.rotate_every = rotate_every
        self.threshold = threshold
        self.limit = limit
        self.explore = explore
        self.switched = np.array(switched)
        self.previous_diver = diver
        self.varied_since: int | None = None

    def reorder(self, perm: np.ndarray) -> None:
        """Follow the beetles when the caller permutes its population arrays."""
        self.roles = self.roles[perm]

    def effective(self) -> np.ndarray:
        """The role each beetle plays in the next iteration."""
        if self.varied_since is None:
            return self.roles
        return np.where(np.isin(self.roles, self.switched), self.explore, self.roles)

    def update(self, t: int, diver: float, new_best: bool) -> bool:
        """Advance after iteration ``t``; return whether any effective role changed."""
        changed = False
        if t % self.rotate_every == 0:
            self.roles = (self.roles + 1) % 4
            changed = True
        if self.varied_since is not None:
            if new_best or t - self.varied_since >= self.limit:
                self.varied_since = None
                changed = True
        elif self.previous_diver <= self.threshold < diver:
            self.varied_since = t
            changed = True
        self.previous_diver = diver
        return changed
