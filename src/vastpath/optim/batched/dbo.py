"""DBO, DBO1-3 and AMDBO (Eq. 4-10, 29-31) over a batch of runs ``X[runs, n, d]``.

The same update rules as ``optimisers/dbo.py`` (the equations' functions of
``optimisers/dbo_rules.py`` are shared), on every run at once. Beetles are stored by their base
role (initial roles, rotated every ``rotate_every`` iterations: the same in every run), so each
group is a slice of the batch; a run in adaptive variation (Sec. 3.4.2) moves its breeders and
foragers by the rollers' rule.

Stream, per run and iteration: uniforms ``[roll-or-dance (1) | rollers (n_r) | breeders
(n_b x 2d: b1, b2) | foragers (n_f x d: C2) | reverse (n_b + n_s) x d]``, then normals
``[foragers' C1 (n_f) | thieves (n_s x d)]``. A roller's uniform ``u`` gives its sign (Eq. 4,
``u > 0.1``) or its angle (Eq. 5, ``floor(180 u) + 1`` degrees); a breeder or forager that rolls
uses its first uniform so.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np

from vastpath.optim.batch import (
    BatchRun,
    BatchSteps,
    keep_personal_bests,
    register_batched,
    rows_of,
)
from vastpath.optim.optimisers.dbo_rules import (
    VARIANTS,
    DBOOptions,
    dance_slope,
    initial_roles,
    move_by_areas,
    move_rollers,
    spans_of,
    storage,
)
from vastpath.optim.optimisers.strategies import keep_better, reverse_point, tent_population


def _cosine(x: np.ndarray, best: np.ndarray) -> np.ndarray:
    """Eq. 31 per run: mean cosine similarity of the rows of ``x[r]`` to ``best[r]``."""
    norms = np.linalg.norm(x, axis=2) * np.linalg.norm(best, axis=1)[:, None]
    dots = np.einsum("rnd,rd->rn", x, best)
    return np.mean(np.divide(dots, norms, out=np.zeros_like(dots), where=norms > 0), axis=1)


def _roll_coef(u: np.ndarray, rolling: np.ndarray, k: float) -> np.ndarray:
    """``coef`` of ``move_rollers`` from one uniform ``u[r, m]`` per beetle: the sign of Eq. 4
    (``u > 0.1``) times ``k`` where ``rolling[r]``, else the slope of Eq. 5 at ``floor(180 u) +
    1`` degrees."""
    signed_k = np.where(u > 0.1, k, -k)
    if rolling.all():
        return signed_k
    return np.where(rolling[:, None], signed_k, dance_slope(np.floor(u * 180.0) + 1.0))


def _reverse_learning(
    batch: BatchRun,
    x: np.ndarray,
    fit: np.ndarray,
    rev: slice,
    nb: int,
    rd: np.ndarray,
    plain: np.ndarray,
    varied: np.ndarray,
) -> None:
    """Eq. 30 in place on the breeders and thieves ``x[:, rev]`` (``nb`` breeders first) with
    uniforms ``rd``; a run in variation (``varied``) has only its thieves reversed."""
    lower, upper = batch.problem.bounds
    x_rev = batch.clip(reverse_point(x[:, rev], lower, upper, rd))
    f_rev = np.full(x_rev.shape[:2], np.inf)
    f_rev[plain] = batch.evaluate(x_rev[plain], plain)
    if varied.any():
        v = np.flatnonzero(varied)
        f_rev[v, nb:] = batch.evaluate(x_rev[v, nb:], v)
    x[:, rev], fit[:, rev] = keep_better(x[:, rev], fit[:, rev], x_rev, f_rev)


def run_dbo_batch(
    batch: BatchRun,
    **options: Any,
) -> BatchSteps:
    """``run_dbo`` of ``optimisers/dbo.py`` on every run of the batch (same options).

    Longer than 60 lines on purpose: one iteration reads its slices of the stream (module
    docstring) in the order of ``run_dbo``'s steps, and keeping them in one body keeps that
    order visible; the reverse learning and the greedy replacement are helpers.
    """
    o = DBOOptions(**options)
    k, b, s = o.k, o.b, o.s
    problem, evaluate, draws = batch.problem, batch.evaluate, batch.draws
    lower, upper = problem.bounds
    n, d, n_runs = batch.pop_size, problem.dim, batch.n_runs
    runs = np.arange(n_runs)
    if o.tent:
        x = np.stack([tent_population(n, lower, upper, o.alpha, g.random(d)) for g in draws.rngs])
    else:
        x = draws.population(problem, n)
    fit = evaluate(x)
    i = fit.argmin(axis=1)
    best_x, best_f = rows_of(x, i).copy(), rows_of(fit, i).copy()
    roles = initial_roles(n)
    perm, groups = storage(roles)
    roles = roles[perm]
    x, fit = x[:, perm], fit[:, perm]
    p_x, p_fit, prev_p_x = x.copy(), fit.copy(), x.copy()
    varied_since = np.full(n_runs, -1)  # iteration a run's variation began, -1: none
    previous_diver = _cosine(x, best_x) if o.adaptive else None
    for t in range(1, batch.n_iter + 1):
        rs, bs, ss, fs = groups
        nr, nb, ns, nf = (g.stop - g.start for g in groups)
        u = draws.uniform(1 + nr + 2 * nb * d + nf * d + ((nb + ns) * d if o.reverse else 0))
        z = draws.normal(nf + ns * d)
        u_roll = u[:, 1 : 1 + nr]
        u_breed = u[:, 1 + nr : 1 + nr + 2 * nb * d].reshape(n_runs, nb, 2, d)
        u_forage = u[:, 1 + nr + 2 * nb * d :][:, : nf * d].reshape(n_runs, nf, d)
        rolling = u[:, 0] < o.roll_prob
        varied = varied_since >= 0
        plain, some_varied = runs[~varied], bool(varied.any())

        worst = rows_of(x, fit.argmax(axis=1))
        coef = _roll_coef(u_roll, rolling, k)
        move_rollers(p_x, prev_p_x, x, runs, (rs.start, rs.stop), worst, rolling, coef, b,
                     lower, upper)  # fmt: skip
        fit[:, rs] = evaluate(x[:, rs])
        if some_varied:  # their breeders and foragers roll too, before the local best is read
            v = runs[varied]
            for sl, uu in ((bs, u_breed[:, :, 0, 0]), (fs, u_forage[:, :, 0])):
                move_rollers(p_x, prev_p_x, x, v, (sl.start, sl.stop), worst, rolling,
                             _roll_coef(uu, rolling, k), b, lower, upper)  # fmt: skip
                fit[v, sl] = evaluate(x[v, sl], v)

        local_best = rows_of(x, fit.argmin(axis=1))
        move_by_areas(p_x, x, spans_of(groups), local_best, best_x, 1.0 - t / batch.n_iter,
                      lower, upper, u_breed[:, :, 0], u_breed[:, :, 1], z[:, :nf], u_forage,
                      z[:, nf:].reshape(n_runs, ns, d), s, o.brood_clip == "ordered",
                      ~varied)  # fmt: skip
        tail = slice(bs.start, fs.stop)
        if some_varied:
            fit[plain, tail] = evaluate(x[plain, tail], plain)
            fit[v, ss] = evaluate(x[v, ss], v)
        else:
            fit[:, tail] = evaluate(x[:, tail])
        if o.reverse:
            rd = u[:, u.shape[1] - (nb + ns) * d :].reshape(n_runs, nb + ns, d)
            _reverse_learning(batch, x, fit, slice(bs.start, ss.stop), nb, rd, plain, varied)

        np.copyto(prev_p_x, p_x)
        new_best = keep_personal_bests(x, fit, p_x, p_fit, best_x, best_f)
        if o.adaptive:
            diver = _cosine(x, best_x)
            ends = varied & (new_best | (t - varied_since >= o.variation_limit))
            starts = (
                ~varied
                & (previous_diver <= o.similarity_threshold)
                & (o.similarity_threshold < diver)
            )
            varied_since = np.where(ends, -1, np.where(starts, t, varied_since))
            previous_diver = diver
            if t % o.rotate_every == 0:
                perm, groups = storage((roles + 1) % 4)
                roles = ((roles + 1) % 4)[perm]
                x, fit, p_x, p_fit, prev_p_x = (a[:, perm] for a in (x, fit, p_x, p_fit, prev_p_x))
        yield


for _name, _switches in VARIANTS.items():
    register_batched(_name, partial(run_dbo_batch, **_switches))

__all__ = ["run_dbo_batch"]
