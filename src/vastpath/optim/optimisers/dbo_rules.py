"""The update rules of DBO (Sec. 2.2, Eq. 4-10) and how beetles are grouped, shared by the single
run (``dbo.py``) and the batched form (``optim/batched/dbo.py``); the options both check; the
variants DBO, DBO1-3 and AMDBO as switches of the three strategies (``strategies.py``).

Each equation is a scalar function of one coordinate, compiled by numba; two loops apply them
over beetles stored as ``X[runs, n, d]`` (a single run is one run), with the box clip
(``problem.clip_to_box``) fused in: ``move_rollers`` (Eq. 4-5) and ``move_by_areas``
(Eq. 6-10). A DBO iteration of 30 beetles in 30-D is a few microseconds of arithmetic but was
about 30 numpy calls, so one call per group of rules is what makes a single run fast
(``docs/notes/optim.md``). Arithmetic follows the
reference's order of operations (the bits of the earlier numpy form, and of ``DBO.m``).
"""

from dataclasses import dataclass

import numpy as np

from vastpath.compiled import kernel
from vastpath.errors import InputError
from vastpath.optim.problem import clip_to_box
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


@kernel
def roll(x: float, x_prev: float, worst: float, b: float, signed_k: float) -> float:
    """Eq. 4: ball rolling, ``x + b |x - x_worst| + sign k x_prev`` (``signed_k = sign k``)."""
    return x + abs(x - worst) * b + signed_k * x_prev


@kernel
def dance(x: float, x_prev: float, slope: float) -> float:
    """Eq. 5: dancing, ``x + tan(theta) |x - x_prev|`` (``slope = tan(theta)``, see
    ``dance_slope``)."""
    return x + slope * abs(x - x_prev)


def dance_slope(degrees: np.ndarray) -> np.ndarray:
    """``tan(theta)`` of Eq. 5 per dancer, ``theta = degrees pi / 180`` in whole degrees as the
    reference computes it; 0 at 90 and 180 degrees, where the beetle stays."""
    return np.where(degrees % 90 == 0, 0.0, np.tan(degrees * np.pi / 180.0))


@kernel
def area_bound(centre: float, factor: float, lower: float, upper: float) -> float:
    """Eq. 6 (centre = local best: spawning area) and Eq. 8 (centre = global best: foraging
    area), one bound: ``Lb = max(centre (1 - R), lb)`` with ``factor = 1 - R``, ``Ub = min(centre
    (1 + R), ub)`` with ``factor = 1 + R``, both clipped to the box. As in the paper and the
    reference, ``Lb > Ub`` where the centre is negative."""
    return clip_to_box(centre * factor, lower, upper)


@kernel
def breed(
    local_best: float, x: float, lo: float, hi: float, b1: float, b2: float, ordered: bool
) -> float:
    """Eq. 7: a brood ball ``x_lbest + (b1 (x - Lb*) + b2 (x - Ub*))``, clipped to the spawning
    area of Eq. 6.

    Reference clip (``ordered`` false): raise to ``Lb*``, then lower to ``Ub*`` (``Bounds`` of
    the reference: where ``Lb* > Ub*`` the result is ``Ub*``). ``ordered``: clip to
    ``[min(Lb*, Ub*), max(Lb*, Ub*)]``.
    """
    v = local_best + (b1 * (x - lo) + b2 * (x - hi))
    if ordered:
        lo, hi = (lo, hi) if lo <= hi else (hi, lo)
    if v < lo:
        v = lo
    if v > hi:
        v = hi
    return v


@kernel
def forage(x: float, lo: float, hi: float, c1: float, c2: float) -> float:
    """Eq. 9: small beetles foraging, ``x + (C1 (x - Lb**) + C2 (x - Ub**))``.

    ``c1`` is one normal draw per beetle, as in the reference (the paper says a D-vector);
    ``c2`` is uniform per coordinate.
    """
    return x + (c1 * (x - lo) + c2 * (x - hi))


@kernel
def steal(global_best: float, local_best: float, x: float, g: float, s: float) -> float:
    """Eq. 10: thieves, ``x_gbest + g (|x - x_lbest| + |x - x_gbest|) S`` with ``g`` normal.

    Both distances are absolute, as in the reference (the paper drops the first ``| |``); the
    reference's ``./ 2`` is ``S = 0.5`` (the same bits).
    """
    return global_best + g * (abs(x - local_best) + abs(x - global_best)) * s


@kernel(
    aot=(
        "void(f8[:, :, ::1], f8[:, :, ::1], f8[:, :, ::1], i8[::1], UniTuple(i8, 2),"
        " f8[:, ::1], b1[::1], f8[:, ::1], f8, f8[::1], f8[::1])"
    )
)
def move_rollers(
    p_x: np.ndarray,
    prev_p_x: np.ndarray,
    x: np.ndarray,
    runs: np.ndarray,
    rows: tuple[int, int],
    worst: np.ndarray,
    rolling: np.ndarray,
    coef: np.ndarray,
    b: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> None:
    """Eq. 4 (where ``rolling[r]``; ``coef[r, i] = sign k``) or Eq. 5 (``coef[r, i] = tan
    theta``) from the personal bests ``p_x[r, i]`` of beetles ``i`` in ``rows = (start, stop)``
    of the runs ``runs``, clipped to the box, into ``x``; ``worst[r]``: the run's worst
    position (read before any is written)."""
    start, stop = rows
    for r in runs:
        w = worst[r].copy()
        for i in range(start, stop):
            c = coef[r, i - start]
            for j in range(x.shape[2]):
                p = p_x[r, i, j]
                if rolling[r]:
                    v = roll(p, prev_p_x[r, i, j], w[j], b, c)
                else:
                    v = dance(p, prev_p_x[r, i, j], c)
                x[r, i, j] = clip_to_box(v, lower[j], upper[j])


@kernel(
    aot=(
        "void(f8[:, :, ::1], f8[:, :, ::1], i8[:, ::1], f8[:, ::1], f8[:, ::1], f8, f8[::1],"
        " f8[::1], f8[:, :, ::1], f8[:, :, ::1], f8[:, ::1], f8[:, :, ::1], f8[:, :, ::1],"
        " f8, b1, b1[::1])"
    )
)
def move_by_areas(
    p_x: np.ndarray,
    x: np.ndarray,
    spans: np.ndarray,
    local_best: np.ndarray,
    best_x: np.ndarray,
    r: float,
    lower: np.ndarray,
    upper: np.ndarray,
    b1: np.ndarray,
    b2: np.ndarray,
    c1: np.ndarray,
    c2: np.ndarray,
    g: np.ndarray,
    s: float,
    ordered: bool,
    plain: np.ndarray,
) -> None:
    """Eq. 6-10 in every run, into ``x``: the areas of Eq. 6 and 8 (``R = r``) around the
    run's ``local_best`` and ``best_x``; breeders (Eq. 7, draws ``b1``, ``b2``) and foragers
    (Eq. 9, ``c1``, ``c2``) only where ``plain[r]`` (a run in adaptive variation rolled
    them); thieves (Eq. 10, ``g``) always. Foragers and thieves are clipped to the box.
    ``spans[group] = (start, stop)`` for the groups in storage order (``storage``)."""
    d = x.shape[2]
    b0, b_end = spans[1, 0], spans[1, 1]
    s0, s_end = spans[2, 0], spans[2, 1]
    f0, f_end = spans[3, 0], spans[3, 1]
    areas = np.empty((4, d))
    for run in range(x.shape[0]):
        lb, gb = local_best[run].copy(), best_x[run]
        for j in range(d):
            areas[0, j] = area_bound(lb[j], 1.0 - r, lower[j], upper[j])
            areas[1, j] = area_bound(lb[j], 1.0 + r, lower[j], upper[j])
            areas[2, j] = area_bound(gb[j], 1.0 - r, lower[j], upper[j])
            areas[3, j] = area_bound(gb[j], 1.0 + r, lower[j], upper[j])
        if plain[run]:
            for i in range(b0, b_end):
                for j in range(d):
                    x[run, i, j] = breed(
                        lb[j],
                        p_x[run, i, j],
                        areas[0, j],
                        areas[1, j],
                        b1[run, i - b0, j],
                        b2[run, i - b0, j],
                        ordered,
                    )
            for i in range(f0, f_end):
                for j in range(d):
                    v = forage(
                        p_x[run, i, j],
                        areas[2, j],
                        areas[3, j],
                        c1[run, i - f0],
                        c2[run, i - f0, j],
                    )
                    x[run, i, j] = clip_to_box(v, lower[j], upper[j])
        for i in range(s0, s_end):
            for j in range(d):
                v = steal(gb[j], lb[j], p_x[run, i, j], g[run, i - s0, j], s)
                x[run, i, j] = clip_to_box(v, lower[j], upper[j])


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


def spans_of(groups: tuple[slice, ...]) -> np.ndarray:
    """``(start, stop)`` of each group's slice, as ``move_by_areas`` reads them."""
    return np.array([(g.start, g.stop) for g in groups], dtype=np.intp)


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
