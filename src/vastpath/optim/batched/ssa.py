"""SSA (``optimisers/ssa.py``, after ``SSA.m``) over a batch of runs ``X[runs, n, d]``.

Stream, per run and iteration: uniforms ``[alarm (1) | producers' r (n_p) | fed scroungers'
signs (n_fed x d) | permutation keys (n) | vigilant K (SD)]``, then normals ``[producers' Q
(n_p) | hungry scroungers' Q (n_hungry) | vigilant beta (SD x d)]``. The vigilant sparrows are
``order[order[perm[:SD]]]`` as in the single run, with ``perm`` the argsort of the keys.
"""

from __future__ import annotations

import numpy as np

from vastpath.optim.batch import (
    BatchRun,
    BatchSteps,
    keep_personal_bests,
    random_permutations,
    register_batched,
    row_put,
    row_take,
    rows_of,
)
from vastpath.optim.optimisers.ssa import (
    follow,
    produce_alarm,
    produce_safe,
    signs,
    starve,
    vigilant_count,
    watch,
)
from vastpath.optim.rounding import round_half_up


def _move(batch: BatchRun, x: np.ndarray, fit: np.ndarray, who: np.ndarray, moved: np.ndarray):
    """Sparrows ``who[r, j]`` of run ``r`` go to ``moved`` clipped to the box, and are evaluated."""
    moved = batch.clip(moved)
    row_put(x, who, moved)
    row_put(fit, who, batch.evaluate(moved))


def run_ssa_batch(batch: BatchRun, *, st: float, pd: float, sd: float) -> BatchSteps:
    """``run_ssa`` on every run of the batch (same options)."""
    problem, evaluate, draws = batch.problem, batch.evaluate, batch.draws
    n, d, t_max, n_runs = batch.pop_size, problem.dim, batch.n_iter, batch.n_runs
    n_prod, n_watch = round_half_up(pd * n), vigilant_count(sd, n)
    ranks = np.arange(1, n + 1)
    hungry = ranks[n_prod:] > n / 2
    n_fed, n_hungry = int((~hungry).sum()), int(hungry.sum())
    x = draws.population(problem, n)
    fit = evaluate(x)
    p_x, p_fit = x.copy(), fit.copy()
    i = fit.argmin(axis=1)
    best_x, best_f = rows_of(x, i).copy(), rows_of(fit, i).copy()
    for _ in range(t_max):
        u = draws.uniform(1 + n_prod + n_fed * d + n + n_watch)
        z = draws.normal(n_prod + n_hungry + n_watch * d)
        order = np.argsort(p_fit, axis=1, kind="stable")
        w = p_fit.argmax(axis=1)
        worst, worst_f = rows_of(x, w).copy(), rows_of(p_fit, w)

        prod = order[:, :n_prod]
        safe = (u[:, 0] < st)[:, None, None]
        p_prod = row_take(p_x, prod)
        moved = np.where(
            safe,
            produce_safe(p_prod, ranks[:n_prod], 1.0 - u[:, 1 : 1 + n_prod], t_max),
            produce_alarm(p_prod, z[:, :n_prod]),
        )
        _move(batch, x, fit, prod, moved)

        local_best = rows_of(x, fit.argmin(axis=1)).copy()
        fed, starving = order[:, n_prod:][:, ~hungry], order[:, n_prod:][:, hungry]
        a = signs(u[:, 1 + n_prod : 1 + n_prod + n_fed * d].reshape(n_runs, n_fed, d))
        q = z[:, n_prod : n_prod + n_hungry]
        scroungers = np.concatenate([fed, starving], axis=1)
        moved = np.concatenate(
            [
                follow(row_take(p_x, fed), local_best[:, None], a),
                starve(row_take(p_x, starving), worst[:, None], ranks[n_prod:][hungry], q),
            ],
            axis=1,
        )
        _move(batch, x, fit, scroungers, moved)

        keys = u[:, 1 + n_prod + n_fed * d : 1 + n_prod + n_fed * d + n]
        vigilant = row_take(order, row_take(order, random_permutations(keys)[:, :n_watch]))
        moved = watch(
            row_take(p_x, vigilant),
            row_take(p_fit, vigilant),
            best_x[:, None],
            best_f[:, None],
            worst[:, None],
            worst_f[:, None],
            z[:, n_prod + n_hungry :].reshape(n_runs, n_watch, d),
            2.0 * u[:, u.shape[1] - n_watch :] - 1.0,
        )
        _move(batch, x, fit, vigilant, moved)

        keep_personal_bests(x, fit, p_x, p_fit, best_x, best_f)
        yield


register_batched("ssa", run_ssa_batch)
