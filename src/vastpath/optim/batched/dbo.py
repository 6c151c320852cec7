"""DBO, DBO1-3 and AMDBO (Eq. 4-10, 29-31) over a batch of runs ``X[runs, n, d]``.

The same update rules as ``algorithms/dbo.py`` (the equations' functions are shared), on every
run at once. Beetles are stored by their base role (initial roles, rotated every
``rotate_every`` iterations: the same in every run), so each group is a slice of the batch; a
run in adaptive variation (Sec. 3.4.2) moves its breeders and foragers by the rollers' rule.

Stream, per run and iteration: uniforms ``[roll-or-dance (1) | rollers (n_r) | breeders
(n_b x 2d: b1, b2) | foragers (n_f x d: C2) | reverse (n_b + n_s) x d]``, then normals
``[foragers' C1 (n_f) | thieves (n_s x d)]``. A roller's uniform ``u`` gives its sign (Eq. 4,
``u > 0.1``) or its angle (Eq. 5, ``floor(180 u) + 1`` degrees); a breeder or forager that rolls
uses its first uniform so.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.algorithms.amdbo import reverse_point, tent_population
from vastpath.optim.algorithms.dbo import (
    BREED,
    BROOD_CLIPS,
    FORAGE,
    ROLL,
    STEAL,
    _storage,
    area_bounds,
    breed,
    dance,
    forage,
    initial_roles,
    steal,
)
from vastpath.optim.batch import BatchRun, BatchSteps, register_batched, rows_of


def _cosine(x: np.ndarray, best: np.ndarray) -> np.ndarray:
    """Eq. 31 per run: mean cosine similarity of the rows of ``x[r]`` to ``best[r]``."""
    norms = np.linalg.norm(x, axis=2) * np.linalg.norm(best, axis=1)[:, None]
    dots = np.einsum("rnd,rd->rn", x, best)
    return np.mean(np.divide(dots, norms, out=np.zeros_like(dots), where=norms > 0), axis=1)


def _roll_or_dance(
    p: np.ndarray,
    prev: np.ndarray,
    worst: np.ndarray,
    u: np.ndarray,
    rolling: np.ndarray,
    k: float,
    b: float,
) -> np.ndarray:
    """Eq. 4 where ``rolling[r]``, else Eq. 5, for beetles ``p[r, m, d]`` with one uniform
    ``u[r, m]`` each."""
    signed_k = np.where(u > 0.1, k, -k)
    rolled = p + b * np.abs(p - worst[:, None]) + signed_k[..., None] * prev
    if rolling.all():
        return rolled
    danced = dance(p, prev, np.floor(u * 180.0) + 1.0)
    return np.where(rolling[:, None, None], rolled, danced)


def run_dbo_batch(
    batch: BatchRun,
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
) -> BatchSteps:
    """``run_dbo`` of ``algorithms/dbo.py`` on every run of the batch (same options)."""
    if brood_clip not in BROOD_CLIPS:
        raise InputError("brood_clip", f"must be one of {BROOD_CLIPS}, got {brood_clip!r}")
    if not 0.0 < alpha < 1.0:
        raise InputError("alpha", f"the Tent break point must lie in (0, 1), got {alpha}")
    if rotate_every < 1 or variation_limit < 1:
        raise InputError("rotate_every", "rotate_every and variation_limit must be >= 1")
    problem, evaluate, draws = batch.problem, batch.evaluate, batch.draws
    lower, upper = problem.bounds
    n, d, n_runs = batch.pop_size, problem.dim, batch.n_runs
    runs = np.arange(n_runs)
    if tent:
        x = np.stack([tent_population(n, lower, upper, alpha, g.random(d)) for g in draws.rngs])
    else:
        x = draws.population(problem, n)
    fit = evaluate(x)
    i = fit.argmin(axis=1)
    best_x, best_f = rows_of(x, i).copy(), rows_of(fit, i).copy()
    roles = initial_roles(n)
    perm, groups = _storage(roles)
    roles = roles[perm]
    x, fit = x[:, perm], fit[:, perm]
    p_x, p_fit, prev_p_x = x.copy(), fit.copy(), x.copy()
    varied_since = np.full(n_runs, -1)  # iteration a run's variation began, -1: none
    previous_diver = _cosine(x, best_x) if adaptive else None
    for t in range(1, batch.n_iter + 1):
        rs, bs, ss, fs = groups
        nr, nb, ns, nf = (g.stop - g.start for g in groups)
        u = draws.uniform(1 + nr + 2 * nb * d + nf * d + ((nb + ns) * d if reverse else 0))
        z = draws.normal(nf + ns * d)
        u_roll = u[:, 1 : 1 + nr]
        u_breed = u[:, 1 + nr : 1 + nr + 2 * nb * d].reshape(n_runs, nb, 2, d)
        u_forage = u[:, 1 + nr + 2 * nb * d :][:, : nf * d].reshape(n_runs, nf, d)
        rolling = u[:, 0] < roll_prob
        varied = varied_since >= 0
        some_varied = bool(varied.any())

        worst = rows_of(x, fit.argmax(axis=1)).copy()
        x[:, rs] = batch.clip(_roll_or_dance(p_x[:, rs], prev_p_x[:, rs], worst, u_roll,
                                             rolling, k, b))  # fmt: skip
        fit[:, rs] = evaluate(x[:, rs])
        if some_varied:  # their breeders and foragers roll too, before the local best is read
            v = runs[varied]
            for sl, uu in ((bs, u_breed[:, :, 0, 0]), (fs, u_forage[:, :, 0])):
                moved = _roll_or_dance(p_x[v, sl], prev_p_x[v, sl], worst[v], uu[v],
                                       rolling[v], k, b)  # fmt: skip
                x[v, sl] = batch.clip(moved)
                fit[v, sl] = evaluate(x[v, sl], v)

        local_best = rows_of(x, fit.argmin(axis=1)).copy()
        centres = np.stack([local_best, best_x])[:, :, None]  # (2, runs, 1, d)
        (spawn_lo, food_lo), (spawn_hi, food_hi) = area_bounds(
            centres, 1.0 - t / batch.n_iter, lower, upper
        )
        plain = runs[~varied]
        bred = breed(local_best[:, None], p_x[:, bs], spawn_lo, spawn_hi, u_breed[:, :, 0],
                     u_breed[:, :, 1], clip=brood_clip)  # fmt: skip
        foraged = forage(p_x[:, fs], food_lo, food_hi, z[:, :nf], u_forage)
        g = z[:, nf:].reshape(n_runs, ns, d)
        x[:, ss] = steal(best_x[:, None], local_best[:, None], p_x[:, ss], g, s)
        if some_varied:
            x[plain, bs], x[plain, fs] = bred[plain], foraged[plain]
        else:
            x[:, bs], x[:, fs] = bred, foraged
        x[:, ss.start :] = batch.clip(x[:, ss.start :])
        tail = slice(bs.start, fs.stop)
        if some_varied:
            fit[plain, tail] = evaluate(x[plain, tail], plain)
            fit[v, ss] = evaluate(x[v, ss], v)
        else:
            fit[:, tail] = evaluate(x[:, tail])
        if reverse:
            rev = slice(bs.start, ss.stop)
            rd = u[:, u.shape[1] - (nb + ns) * d :].reshape(n_runs, nb + ns, d)
            x_rev = batch.clip(reverse_point(x[:, rev], lower, upper, rd))
            f_rev = np.full((n_runs, nb + ns), np.inf)
            f_rev[plain] = evaluate(x_rev[plain], plain)
            if some_varied:
                f_rev[v, nb:] = evaluate(x_rev[v, nb:], v)
            better = f_rev < fit[:, rev]
            x[:, rev] = np.where(better[..., None], x_rev, x[:, rev])
            fit[:, rev] = np.where(better, f_rev, fit[:, rev])

        np.copyto(prev_p_x, p_x)
        np.copyto(p_x, x, where=(fit < p_fit)[..., None])
        np.minimum(p_fit, fit, out=p_fit)
        i = p_fit.argmin(axis=1)
        cand = rows_of(p_fit, i)
        new_best = cand < best_f
        best_f = np.where(new_best, cand, best_f)
        best_x[new_best] = rows_of(p_x, i)[new_best]
        if adaptive:
            diver = _cosine(x, best_x)
            ends = varied & (new_best | (t - varied_since >= variation_limit))
            starts = (
                ~varied & (previous_diver <= similarity_threshold) & (similarity_threshold < diver)
            )
            varied_since = np.where(ends, -1, np.where(starts, t, varied_since))
            previous_diver = diver
            if t % rotate_every == 0:
                perm, groups = _storage((roles + 1) % 4)
                roles = ((roles + 1) % 4)[perm]
                x, fit, p_x, p_fit, prev_p_x = (a[:, perm] for a in (x, fit, p_x, p_fit, prev_p_x))
        yield


for _name, _switches in {
    "dbo": (False, False, False),
    "dbo1": (True, False, False),
    "dbo2": (False, True, False),
    "dbo3": (False, False, True),
    "amdbo": (True, True, True),
}.items():

    def _run(batch: BatchRun, _s: tuple[bool, bool, bool] = _switches, **options: Any):
        return run_dbo_batch(batch, tent=_s[0], reverse=_s[1], adaptive=_s[2], **options)

    register_batched(_name, _run)

__all__ = ["BREED", "FORAGE", "ROLL", "STEAL", "run_dbo_batch"]
