"""The Dung Beetle Optimizer loop (DBO, Sec. 2.2) for DBO and its AMDBO variants (Sec. 3.4.2).

DBO follows the reference implementation of Xue and Shen (2022, "Dung beetle optimizer: a new
meta-heuristic algorithm for global optimization", J. Supercomputing): ball-rolling, breeding,
foraging and stealing beetles in fixed groups, each moving from its personal best, clipped to
the box, with greedy replacement of personal bests. The update rules (Eq. 4-10) are in
``dbo_rules.py``. One loop serves all five names (``dbo`` is registered here, the others in
``amdbo.py``):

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

from dataclasses import MISSING, fields
from functools import partial
from types import SimpleNamespace
from typing import Any

import numpy as np

from vastpath.optim.optimiser import Run, Steps, register
from vastpath.optim.optimisers.dbo_rules import (
    BREED,
    FORAGE,
    ROLL,
    VARIANTS,
    DBOOptions,
    breed,
    dance,
    forage,
    group_sizes,
    initial_roles,
    roll_into,
    storage,
)
from vastpath.optim.optimisers.strategies import (
    AdaptiveRoles,
    cosine_similarity,
    keep_better,
    reverse_point,
    tent_population,
)


def run_dbo(
    run: Run,
    **options: Any,
) -> Steps:
    """DBO after the reference, with the three AMDBO strategies as switches (``options``: the
    fields of ``DBOOptions``).

    ``roll_prob`` (0.9) is the chance that the rollers roll (Eq. 4) rather than dance
    (Eq. 5); as in the reference it is drawn once per iteration for all rollers. ``R`` of
    Eq. 6 and 8 is ``1 - t / run.n_iter``. Reverse learning (Eq. 30) is applied to the new
    positions of breeding and stealing beetles, in one extra evaluation call, before greedy
    replacement.

    Beetles are stored group by group, so every group is a slice of the population arrays;
    when roles change, all per-beetle arrays are permuted together.

    Longer than 60 lines on purpose: the body follows ``DBO.m`` statement by statement (draws
    in the reference's order, tested bit-identical), so splitting it would hide that order.
    """
    o = DBOOptions(**options)
    k, b, s = o.k, o.b, o.s
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    lower, upper = problem.bounds
    n, d = run.pop_size, problem.dim
    if o.tent and run.init is None:
        x = tent_population(n, lower, upper, o.alpha, rng.random(d))
    else:
        x = run.initial_population()
    fit = evaluate(x)
    i = fit.argmin()
    best_x, best_f = x[i].copy(), fit[i]
    roles = initial_roles(n)
    schedule = None
    if o.adaptive:
        schedule = AdaptiveRoles(
            roles,
            rotate_every=o.rotate_every,
            threshold=o.similarity_threshold,
            limit=o.variation_limit,
            explore=ROLL,
            switched=(BREED, FORAGE),
            diver=cosine_similarity(x, best_x),
        )
    perm, groups = storage(roles)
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
        if rng.random() < o.roll_prob:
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
        breed(v.c_b, v.p_b, v.l_b, v.h_b, b1, b2, o.brood_clip, v.x_b, v.tmp_b)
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
        if o.reverse:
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
            perm, groups = storage(schedule.effective())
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


_DEFAULTS = {f.name: f.default for f in fields(DBOOptions) if f.default is not MISSING}
"""Every option's default (``DBOOptions``): DBO's, then Tent's, then the adaptive roles'."""
_TENT_ONLY = ("alpha",)
_ADAPTIVE_ONLY = ("rotate_every", "similarity_threshold", "variation_limit")


def register_variant(name: str) -> None:
    """Register ``run_dbo`` as the variant ``name`` of ``VARIANTS`` with its options."""
    switches = VARIANTS[name]
    register(
        name,
        partial(run_dbo, **switches),
        partial(_evals_per_iter, reverse=switches["reverse"], adaptive=switches["adaptive"]),
        **{
            name: value
            for name, value in _DEFAULTS.items()
            if (switches["tent"] or name not in _TENT_ONLY)
            and (switches["adaptive"] or name not in _ADAPTIVE_ONLY)
        },
    )


register_variant("dbo")
