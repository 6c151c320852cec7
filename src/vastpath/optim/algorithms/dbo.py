"""Dung Beetle Optimizer (DBO, Sec. 2.2, Eq. 4-10) and its AMDBO variants (Sec. 3.4.2, Table 5).

DBO follows the reference implementation of Xue and Shen (2022, "Dung beetle optimizer: a new
meta-heuristic algorithm for global optimization", J. Supercomputing): ball-rolling, breeding,
foraging and stealing beetles in fixed groups, each moving from its personal best, clipped to
the box, with greedy replacement of personal bests. One loop serves all five registered names:

    dbo    no strategy          dbo1  + Tent initialisation (Eq. 29)
    dbo2   + reverse learning (Eq. 30)    dbo3  + adaptive behaviour variation (Eq. 31)
    amdbo  all three

The reference is ``DBO.m`` of Xue and Shen (repository Lancephil/Dung-Beetle-Optimizer, file
``DBO.m``); ``tests/optim/test_dbo.py`` ports it beetle by beetle and requires bit-identical
histories. Arithmetic follows the reference's order of operations.

Departures from the reference:
- Eq. 5 at 90 or 180 degrees leaves the beetle where it is (the reference sets it so, but then
  applies tan(90 deg) ~ 1.6e16 anyway, which throws the beetle onto the box boundary).
- Breeding, foraging and stealing beetles are evaluated in one call: none of their moves reads
  another's new value, so this equals the reference's three calls.
- Group sizes ``round(0.2 n)``, ``round(0.4 n)``, ``round(0.63 n)`` generalise the reference's
  hard-coded 6/12/19 at n = 30.

Option ``brood_clip`` (Eq. 7): ``"reference"`` (default) clips brood balls as ``Bounds`` of the
reference does, first up to ``Lb*``, then down to ``Ub*``: where ``Lb* > Ub*`` (a negative local
best) every such coordinate lands on ``Ub*``. ``"ordered"`` clips to
``[min(Lb*, Ub*), max(Lb*, Ub*)]``, keeping the ball inside the spawning area (docs/notes/optim.md
gives the measured effect). The foraging area of Eq. 8 is unordered in both, as in the reference.
Greedy replacement keeps a personal best on ties (strict ``<``), as the reference.
"""

from functools import partial
from types import SimpleNamespace
from typing import Any

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.algorithm import Run, Steps, register
from vastpath.optim.algorithms.amdbo import (
    AdaptiveRoles,
    cosine_similarity,
    keep_better,
    reverse_point,
    tent_population,
)

ROLL, BREED, FORAGE, STEAL = range(4)

#: values of the ``brood_clip`` option
BROOD_CLIPS = ("reference", "ordered")


def round_half_up(v: float) -> int:
    """MATLAB's ``round`` for positive numbers (Python's rounds half to even)."""
    return int(np.floor(v + 0.5))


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


def _storage(roles: np.ndarray) -> tuple[np.ndarray, tuple[slice, slice, slice, slice]]:
    """The permutation that stores beetles group by group, and the slices of the rollers,
    breeders, thieves and foragers in that order."""
    perm = np.argsort(_STORAGE_RANK[roles], kind="stable")
    counts = np.bincount(roles, minlength=4)
    ends = np.cumsum(counts[[ROLL, BREED, STEAL, FORAGE]])
    starts = np.r_[0, ends[:-1]]
    return perm, tuple(slice(int(a), int(b)) for a, b in zip(starts, ends, strict=True))


def run_dbo(
    run: Run,
    *,
    tent: bool,
    reverse: bool,
    adaptive: bool,
    k: float,
    b: float,
    s: float,
    roll_prob: float,
    brood_clip: str = "reference",
    alpha: float = 0.7,
    rotate_every: int = 50,
    similarity_threshold: float = 0.5,
    variation_limit: int = 10,
) -> Steps:
    """DBO after the reference, with the three AMDBO strategies as switches.

    ``roll_prob`` (0.9) is the chance that the rollers roll (Eq. 4) rather than dance
    (Eq. 5); as in the reference it is drawn once per iteration for all rollers. ``R`` of
    Eq. 6 and 8 is ``1 - t / run.n_iter``. ``brood_clip``: how Eq. 7 clips (see ``breed``).
    ``alpha``: Tent break point (Eq. 29);
    ``rotate_every``, ``similarity_threshold``, ``variation_limit``: see ``AdaptiveRoles``.
    Reverse learning (Eq. 30) is applied to the new positions of breeding and stealing beetles,
    in one extra evaluation call, before greedy replacement.

    Beetles are stored group by group, so every group is a slice of the population arrays;
    when roles change, all per-beetle arrays are permuted together.
    """
    if brood_clip not in BROOD_CLIPS:
        raise InputError("brood_clip", f"must be one of {BROOD_CLIPS}, got {brood_clip!r}")
    if not 0.0 < alpha < 1.0:
        raise InputError("alpha", f"the Tent break point must lie in (0, 1), got {alpha}")
    if rotate_every < 1 or variation_limit < 1:
        raise InputError("rotate_every", "rotate_every and variation_limit must be >= 1")
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    lower, upper = problem.bounds
    n, d = run.pop_size, problem.dim
    if tent and run.init is None:
        x = tent_population(n, lower, upper, alpha, rng.random(d))
    else:
        x = run.initial_population()
    fit = evaluate(x)
    i = fit.argmin()
    best_x, best_f = x[i].copy(), fit[i]
    roles = initial_roles(n)
    schedule = None
    if adaptive:
        schedule = AdaptiveRoles(
            roles,
            rotate_every=rotate_every,
            threshold=similarity_threshold,
            limit=variation_limit,
            explore=ROLL,
            switched=(BREED, FORAGE),
            diver=cosine_similarity(x, best_x),
        )
    perm, groups = _storage(roles)
    x, fit = x[perm], fit[perm]
    p_x, p_fit = x.copy(), fit.copy()
    prev_p_x = p_x.copy()
    if schedule is not None:
        schedule.reorder(perm)
    loop = _Loop(n, d, lower, upper, best_x)
    best_x = loop.best_x  # the global best, updated in place
    v = loop.views(groups, x, fit, p_x, prev_p_x)
    signed_k = np.array([-k, k])
    sub, mul, add, fmax, fmin = np.subtract, np.multiply, np.add, np.fmax, np.fmin
    for t in range(1, run.n_iter + 1):
        nr, nb, nf, ns = v.sizes
        # Eq. 4 / Eq. 5, rollers; worst is a view: read before x[rs] is written
        worst = x[fit.argmax()]
        if rng.random() < roll_prob:
            draws = rng.random(nr + 2 * nb * d)  # the rollers' signs, then b1 and b2 (Eq. 7)
            coef = signed_k.take(draws[:nr] > 0.1)
            moved = roll_into(v.p_r, v.prev_r, worst, b, coef, v.work_r, v.tmp_r)
            b1, b2 = draws[nr:].reshape(2, nb, d)
        else:
            moved = dance(v.p_r, v.prev_r, rng.integers(1, 181, nr), v.work_r)
            b1, b2 = rng.random((2, nb, d))
        fmax(moved, v.lo_r, moved)
        evaluate(fmin(moved, v.hi_r, v.x_r), out=v.fit_r)

        # Eq. 6 and 8 as full rows: C = local best for breeders and thieves, global best for
        # foragers; L, H the area bounds of each row (the thieves' rows are not used)
        c, lo, hi = v.c, v.l, v.h
        c[: nb + ns] = x[fit.argmin()]
        r = 1.0 - t / run.n_iter
        fmin(fmax(mul(c, 1.0 - r, lo), v.lo_bsf, lo), v.hi_bsf, lo)
        fmin(fmax(mul(c, 1.0 + r, hi), v.lo_bsf, hi), v.hi_bsf, hi)
        # Eq. 7, breeders
        breed(v.c_b, v.p_b, v.l_b, v.h_b, b1, b2, brood_clip, v.x_b, v.tmp_b)
        # Eq. 9, foragers
        c1 = rng.standard_normal(nf)
        forage(v.p_f, v.l_f, v.h_f, c1, rng.random((nf, d)), v.x_f, v.tmp_f)
        # Eq. 10, thieves
        g = rng.standard_normal((ns, d))
        ts, xs = v.tmp_s, v.x_s
        np.abs(sub(v.p_s, v.c_s, ts), ts)
        np.abs(sub(v.p_s, v.g_s, xs), xs)
        mul(g, add(ts, xs, xs), xs)
        add(v.g_s, mul(xs, s, xs), xs)
        fmin(fmax(v.x_sf, v.lo_sf, v.x_sf), v.hi_sf, v.x_sf)
        evaluate(v.x_bsf, out=v.fit_bsf)
        if reverse:
            rev = slice(nr, nr + nb + ns)
            rd = rng.random((nb + ns, d))
            x_rev = problem.clip(reverse_point(x[rev], lower, upper, rd))
            x[rev], fit[rev] = keep_better(x[rev], fit[rev], x_rev, evaluate(x_rev))

        np.copyto(prev_p_x, p_x)
        np.copyto(p_x, x, where=np.less(fit, p_fit)[:, None])
        np.minimum(p_fit, fit, out=p_fit)
        i = p_fit.argmin()
        new_best = p_fit[i] < best_f
        if new_best:
            best_f = p_fit[i]
            loop.set_best(p_x[i], v)
        if schedule is not None and schedule.update(t, cosine_similarity(x, best_x), new_best):
            perm, groups = _storage(schedule.effective())
            x, fit, p_x, p_fit, prev_p_x = (
                x[perm],
                fit[perm],
                p_x[perm],
                p_fit[perm],
                prev_p_x[perm],
            )
            schedule.reorder(perm)
            v = loop.views(groups, x, fit, p_x, prev_p_x)
        yield


class _Loop:
    """Buffers of one DBO run: full-shape box bounds, the best in every row, area centres and
    bounds per row, scratch. Same-shape operands avoid numpy's (slower) broadcasting."""

    def __init__(self, n: int, d: int, lower: np.ndarray, upper: np.ndarray, best: np.ndarray):
        self.box_lo, self.box_hi = np.tile(lower, (n, 1)), np.tile(upper, (n, 1))
        self.best_rows = np.tile(best, (n, 1))
        self.best_x = self.best_rows[0]
        self.c, self.l, self.h = np.zeros((n, d)), np.zeros((n, d)), np.zeros((n, d))
        self.work, self.tmp = np.empty((n, d)), np.empty((n, d))

    def set_best(self, row: np.ndarray, v: SimpleNamespace) -> None:
        """The global best becomes ``row`` (in every row of ``best_rows`` and as the foragers'
        centre)."""
        self.best_rows[...] = row
        v.c_f[...] = row

    def views(self, groups, x, fit, p_x, prev_p_x) -> SimpleNamespace:
        """Views of the population arrays and buffers per group (rollers ``_r``, breeders
        ``_b``, thieves ``_s``, foragers ``_f``, and the spans ``_bsf``, ``_sf``)."""
        rs, bs, ss, fs = groups
        bsf, sf = slice(bs.start, fs.stop), slice(ss.start, fs.stop)
        nr, nb, ns, nf = (g.stop - g.start for g in groups)
        o = bs.start  # the area buffers hold rows bs.start: only
        c, lo, hi = self.c[: nb + ns + nf], self.l[: nb + ns + nf], self.h[: nb + ns + nf]
        sl = {
            "b": (bs, slice(bs.start - o, bs.stop - o)),
            "s": (ss, slice(ss.start - o, ss.stop - o)),
            "f": (fs, slice(fs.start - o, fs.stop - o)),
        }
        v = SimpleNamespace(sizes=(nr, nb, nf, ns), c=c, l=lo, h=hi)
        v.p_r, v.prev_r, v.x_r, v.fit_r = p_x[rs], prev_p_x[rs], x[rs], fit[rs]
        v.work_r, v.tmp_r, v.lo_r, v.hi_r = (
            self.work[rs],
            self.tmp[rs],
            self.box_lo[rs],
            self.box_hi[rs],
        )
        for name, (rows, area_rows) in sl.items():
            for key, arr in (("p", p_x), ("x", x), ("tmp", self.tmp), ("g", self.best_rows)):
                setattr(v, f"{key}_{name}", arr[rows])
            for key, arr in (("c", c), ("l", lo), ("h", hi)):
                setattr(v, f"{key}_{name}", arr[area_rows])
        v.lo_bsf, v.hi_bsf = self.box_lo[: nb + ns + nf], self.box_hi[: nb + ns + nf]
        v.x_bsf, v.fit_bsf = x[bsf], fit[bsf]
        v.x_sf, v.lo_sf, v.hi_sf = x[sf], self.box_lo[sf], self.box_hi[sf]
        v.c_f[...] = self.best_x
        return v


def _reverse_evals(pop_size: int, rotating: bool) -> int:
    """Most beetles breeding or stealing in one iteration: roles rotating by one step put
    either the breeders and thieves, or the rollers and foragers, into those two roles."""
    n_roll, n_breed, n_forage, n_steal = group_sizes(pop_size)
    return max(n_breed + n_steal, n_roll + n_forage) if rotating else n_breed + n_steal


def _evals_per_iter(pop_size: int, *, reverse: bool, adaptive: bool, **_: Any) -> int:
    return pop_size + (_reverse_evals(pop_size, adaptive) if reverse else 0)


_DBO_OPTIONS = {"k": 0.1, "b": 0.3, "s": 0.5, "roll_prob": 0.9, "brood_clip": "reference"}
_TENT_OPTIONS = {"alpha": 0.7}
_ADAPTIVE_OPTIONS = {"rotate_every": 50, "similarity_threshold": 0.5, "variation_limit": 10}

for _name, _tent, _reverse, _adaptive in [
    ("dbo", False, False, False),
    ("dbo1", True, False, False),
    ("dbo2", False, True, False),
    ("dbo3", False, False, True),
    ("amdbo", True, True, True),
]:
    _switches = {"tent": _tent, "reverse": _reverse, "adaptive": _adaptive}
    register(
        _name,
        partial(run_dbo, **_switches),
        partial(_evals_per_iter, reverse=_reverse, adaptive=_adaptive),
        **_DBO_OPTIONS,
        **(_TENT_OPTIONS if _tent else {}),
        **(_ADAPTIVE_OPTIONS if _adaptive else {}),
    )
