"""The update rules of DBO (Sec. 2.2, Eq. 4-10) and how beetles are grouped, shared by the single
run (``dbo.py``) and the batched form (``optim/batched/dbo.py``); the options both check; the
variants DBO, DBO1-3 and AMDBO as switches of the three strategies (``strategies.py``)."""

from dataclasses import dataclass

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.rounding import round_half_up

ROLL, BREED, FORAGE, STEAL = range(4)

#: values of the ``brood_clip`` option
BROOD_CLIPS = ("reference", "ordered")


def group_sizes(n: int) -> tuple[int, int, int, int]:
    """Beetles per behaviour in the reference: ``round(0.2 n)`` roll, breeding up to index
    ``round(0.4 n)``, foraging up to ``round(0.63 n)``, the rest steal (6/6/7/11 at n = 30)."""
    ends = [round_half_up(n * share) for share in (0.2, 0.4, 0.63)]
    return ends[0], ends[1] - ends[0], ends[2] - ends[1], n - ends[2]


def initial_roles(n: int) -> np.ndarray:
    """Role label of each beetle: the groups of ``group_sizes`` in index order."""
    return np.repeat(np.arange(4), group_sizes(n))


def roll(
    x: np.ndarray, x_prev: np.ndarray, worst: np.ndarray, k: float, b: float, sign: np.ndarray
) -> np.ndarray:
    """Eq. 4: ball rolling, ``x + b |x - x_worst| + sign k x_prev`` (``sign`` is +-1 per row)."""
    return roll_into(x, x_prev, worst, b, sign * k, np.empty_like(x), np.empty_like(x))


def roll_into(
    x: np.ndarray,
    x_prev: np.ndarray,
    worst: np.ndarray,
    b: float,
    signed_k: np.ndarray,
    out: np.ndarray,
    tmp: np.ndarray,
) -> np.ndarray:
    """Eq. 4 written into ``out`` (``tmp``: scratch of the same shape; neither may alias an
    input), with ``signed_k = sign k`` per row (``[..., None]`` broadcasts it over ``d``)."""
    np.subtract(x, worst, out=out)
    np.abs(out, out=out)
    np.multiply(out, b, out=out)
    np.add(x, out, out=out)
    np.multiply(signed_k[..., None], x_prev, out=tmp)
    return np.add(out, tmp, out=out)


def dance(
    x: np.ndarray, x_prev: np.ndarray, degrees: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """Eq. 5: dancing, ``x + tan(theta) |x - x_prev|`` with ``theta`` in whole degrees per row
    (``theta = degrees pi / 180`` as the reference computes it); at 90 and 180 degrees the
    beetle stays. ``out`` may not alias an input."""
    slope = np.where(degrees % 90 == 0, 0.0, np.tan(degrees * np.pi / 180.0))
    out = np.abs(np.subtract(x, x_prev, out=out), out=out)
    np.multiply(slope[..., None], out, out=out)
    return np.add(x, out, out=out)


def area_bounds(
    centre: np.ndarray,
    r: float,
    lower: np.ndarray,
    upper: np.ndarray,
    out: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 6 (centre = local best: spawning area) and Eq. 8 (centre = global best: foraging
    area): ``Lb = max(centre (1 - R), lb)``, ``Ub = min(centre (1 + R), ub)``.

    As in the paper and the reference, ``Lb > Ub`` where the centre is negative. ``out``
    (shape ``(2, *centre.shape)``) receives ``Lb`` and ``Ub``.
    """
    if out is None:
        out = np.empty((2, *np.shape(centre)))
    for bound, factor in zip(out, (1.0 - r, 1.0 + r), strict=True):
        np.multiply(centre, factor, out=bound)
        np.maximum(bound, lower, out=bound)
        np.minimum(bound, upper, out=bound)
    return out[0], out[1]


def breed(
    local_best: np.ndarray,
    x: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    b1: np.ndarray,
    b2: np.ndarray,
    clip: str = "reference",
    out: np.ndarray | None = None,
    tmp: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 7: brood balls ``x_lbest + (b1 (x - Lb*) + b2 (x - Ub*))``, clipped to the spawning
    area of Eq. 6 (into ``out``, with scratch ``tmp``; neither may alias an input).

    ``clip="reference"``: raise to ``Lb*``, then lower to ``Ub*`` (``Bounds`` of the reference:
    where ``Lb* > Ub*`` the result is ``Ub*``). ``clip="ordered"``: clip to
    ``[min(Lb*, Ub*), max(Lb*, Ub*)]``.
    """
    tmp = np.multiply(b1, np.subtract(x, lo, out=tmp), out=tmp)
    out = np.multiply(b2, np.subtract(x, hi, out=out), out=out)
    np.add(local_best, np.add(tmp, out, out=out), out=out)
    if clip == "ordered":
        lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    np.maximum(out, lo, out=out)
    return np.minimum(out, hi, out=out)


def forage(
    x: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    c1: np.ndarray,
    c2: np.ndarray,
    out: np.ndarray | None = None,
    tmp: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 9: small beetles foraging, ``x + (C1 (x - Lb**) + C2 (x - Ub**))`` (into ``out``,
    scratch ``tmp``; neither may alias an input).

    ``c1`` is one normal draw per beetle, as in the reference (the paper says a D-vector);
    ``c2`` is uniform per coordinate.
    """
    tmp = np.multiply(c1[..., None], np.subtract(x, lo, out=tmp), out=tmp)
    out = np.multiply(c2, np.subtract(x, hi, out=out), out=out)
    return np.add(x, np.add(tmp, out, out=out), out=out)


def steal(
    global_best: np.ndarray,
    local_best: np.ndarray,
    x: np.ndarray,
    g: np.ndarray,
    s: float,
    out: np.ndarray | None = None,
    tmp: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 10: thieves, ``x_gbest + g (|x - x_lbest| + |x - x_gbest|) S`` with ``g`` normal
    (into ``out``, scratch ``tmp``; neither may alias an input).

    Both distances are absolute, as in the reference (the paper drops the first ``| |``); the
    reference's ``./ 2`` is ``S = 0.5`` (the same bits).
    """
    tmp = np.abs(np.subtract(x, local_best, out=tmp), out=tmp)
    out = np.abs(np.subtract(x, global_best, out=out), out=out)
    np.multiply(g, np.add(tmp, out, out=out), out=out)
    np.multiply(out, s, out=out)
    return np.add(global_best, out, out=out)


#: storage position of each role: rollers, breeders, thieves, foragers (breeders and thieves
#: side by side, so that reverse learning reads one slice)
_STORAGE_RANK = np.array([0, 1, 3, 2])


def storage(roles: np.ndarray) -> tuple[np.ndarray, tuple[slice, slice, slice, slice]]:
    """The permutation that stores beetles group by group, and the slices of the rollers,
    breeders, thieves and foragers in that order."""
    perm = np.argsort(_STORAGE_RANK[roles], kind="stable")
    counts = np.bincount(roles, minlength=4)
    ends = np.cumsum(counts[[ROLL, BREED, STEAL, FORAGE]])
    starts = np.r_[0, ends[:-1]]
    return perm, tuple(slice(int(a), int(b)) for a, b in zip(starts, ends, strict=True))


#: the registered variants (Table 5): name -> switches of the three AMDBO strategies
VARIANTS: dict[str, dict[str, bool]] = {
    "dbo": {"tent": False, "reverse": False, "adaptive": False},
    "dbo1": {"tent": True, "reverse": False, "adaptive": False},
    "dbo2": {"tent": False, "reverse": True, "adaptive": False},
    "dbo3": {"tent": False, "reverse": False, "adaptive": True},
    "amdbo": {"tent": True, "reverse": True, "adaptive": True},
}


@dataclass(frozen=True)
class DBOOptions:
    """The options of DBO and its variants, one set for the single run and the batched one:
    the strategy switches (``tent``, Eq. 29; ``reverse``, Eq. 30; ``adaptive``, Sec. 3.4.2);
    ``k``, ``b`` (Eq. 4), ``s`` (Eq. 10), ``roll_prob`` (roll rather than dance, Eq. 4-5),
    ``brood_clip`` (Eq. 7, see ``breed``), ``alpha`` (Tent break point, Eq. 29), and
    ``rotate_every``, ``similarity_threshold``, ``variation_limit`` (see ``AdaptiveRoles``).
    A value out of range is an InputError."""

    tent: bool
    reverse: bool
    adaptive: bool
    k: float = 0.1
    b: float = 0.3
    s: float = 0.5
    roll_prob: float = 0.9
    brood_clip: str = "reference"
    alpha: float = 0.7
    rotate_every: int = 50
    similarity_threshold: float = 0.5
    variation_limit: int = 10

    def __post_init__(self) -> None:
        if self.brood_clip not in BROOD_CLIPS:
            raise InputError("brood_clip", f"must be one of {BROOD_CLIPS}, got {self.brood_clip!r}")
        if not 0.0 < self.alpha < 1.0:
            raise InputError("alpha", f"the Tent break point must lie in (0, 1), got {self.alpha}")
        if self.rotate_every < 1 or self.variation_limit < 1:
            raise InputError("rotate_every", "rotate_every and variation_limit must be >= 1")
