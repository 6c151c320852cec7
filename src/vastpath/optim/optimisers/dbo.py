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

from vastpath.optim.batch import keep_personal_bests
from vastpath.optim.optimiser import Run, Steps, register
from vastpath.optim.optimisers.dbo_rules import (
    BREED,
    FORAGE,
    ROLL,
    VARIANTS,
    DBOOptions,
    dance_slope,
    group_sizes,
    initial_roles,
    move_by_areas,
    move_rollers,
    spans_of,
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

    Beetles are stored group by group as one run of ``X[runs, n, d]`` (the compiled rules'
    shape), so every group is a slice; when roles change, all per-beetle arrays are permuted
    together.

    Longer than 60 lines on purpose: the body follows ``DBO.m`` statement by statement (draws
    in the reference's order, tested bit-identical), so splitting it would hide that order.
    """
    o = DBOOptions(**options)
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    lower, upper = problem.bounds
    n, d = run.pop_size, problem.dim
    if o.tent and run.init is None:
        x = tent_population(n, lower, upper, o.alpha, rng.random(d))
    else:
        x = run.initial_population()
    fit = evaluate(x)
    i = fit.argmin()
    best_x, best_f = x[i : i + 1].copy(), fit[i : i + 1].copy()  # the run's best, as (1, d), (1,)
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
            diver=cosine_similarity(x, best_x[0]),
        )
    perm, groups = storage(roles)
    x, fit = x[perm][None], fit[perm][None]  # one run of X[runs, n, d]
    p_x, p_fit, prev_p_x = x.copy(), fit.copy(), x.copy()
    if schedule is not None:
        schedule.reorder(perm)
    v = _views(groups, x, fit)
    the_run, always, never = np.zeros(1, dtype=np.intp), np.ones(1, bool), np.zeros(1, bool)
    signed_k = np.array([-o.k, o.k])
    ordered = o.brood_clip == "ordered"
    for t in range(1, run.n_iter + 1):
        nr, nb, nf, ns = v.sizes
        # Eq. 4 / Eq. 5, rollers; the worst is read before any roller is written
        worst = x[:, fit[0].argmax()]
        if rng.random() < o.roll_prob:
            draws = rng.random(nr + 2 * nb * d)  # the rollers' signs, then b1 and b2 (Eq. 7)
            rolling, coef = always, signed_k.take(draws[:nr] > 0.1)[None]
            b1, b2 = draws[nr:].reshape(2, 1, nb, d)
        else:
            rolling, coef = never, dance_slope(rng.integers(1, 181, nr))[None]
            b1, b2 = rng.random((2, 1, nb, d))
        move_rollers(p_x, prev_p_x, x, the_run, v.rollers, worst, rolling, coef, o.b, lower, upper)
        evaluate(v.x_r, out=v.fit_r)
        # Eq. 6-10: breeders and thieves around the local best, foragers the global best
        local_best = x[:, fit[0].argmin()]
        c1, c2 = rng.standard_normal((1, nf)), rng.random((1, nf, d))
        g = rng.standard_normal((1, ns, d))
        move_by_areas(p_x, x, v.spans, local_best, best_x, 1.0 - t / run.n_iter, lower, upper,
                      b1, b2, c1, c2, g, o.s, ordered, always)  # fmt: skip
        evaluate(v.x_bsf, out=v.fit_bsf)
        if o.reverse:
            rev, x2, f2 = slice(nr, nr + nb + ns), x[0], fit[0]
            rd = rng.random((nb + ns, d))
            x_rev = problem.clip(reverse_point(x2[rev], lower, upper, rd))
            x2[rev], f2[rev] = keep_better(x2[rev], f2[rev], x_rev, evaluate(x_rev))

        np.copyto(prev_p_x, p_x)
        new_best = keep_personal_bests(x, fit, p_x, p_fit, best_x, best_f)[0]
        if schedule is not None and schedule.update(
            t, cosine_similarity(x[0], best_x[0]), new_best
        ):
            perm, groups = storage(schedule.effective())
            x, fit, p_x, p_fit, prev_p_x = (a[:, perm] for a in (x, fit, p_x, p_fit, prev_p_x))
            schedule.reorder(perm)
            v = _views(groups, x, fit)
        yield


def _views(groups: tuple[slice, ...], x: np.ndarray, fit: np.ndarray) -> SimpleNamespace:
    """The groups' sizes (rollers, breeders, foragers, thieves), their spans for the compiled
    rules, and the rows evaluated together: rollers ``x_r``, ``fit_r``, then breeders,
    thieves and foragers ``x_bsf``, ``fit_bsf`` (views of the one run)."""
    rs, bs, _, fs = groups
    bsf = slice(bs.start, fs.stop)
    nr, nb, ns, nf = (g.stop - g.start for g in groups)
    return SimpleNamespace(
        sizes=(nr, nb, nf, ns),
        rollers=(rs.start, rs.stop),
        spans=spans_of(groups),
        x_r=x[0, rs],
        fit_r=fit[0, rs],
        x_bsf=x[0, bsf],
        fit_bsf=fit[0, bsf],
    )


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
