"""Sparrow Search Algorithm (SSA) of Xue and Shen (2020, "A novel swarm intelligence
optimization approach: sparrow search algorithm", Systems Science & Control Engineering 8(1)),
after their reference code ``SSA.m`` (the copy read is in repository reinshift/ADOS, ``SSA.m``,
whose update loop is the authors'; only its initialisation is replaced there): producers
(PD = 20 %, alarm value ST = 0.8), scroungers, and SD vigilant sparrows chosen at random;
greedy replacement of personal bests.

Option ``sd``, the vigilant sparrows: an ``int`` is a count, a ``float`` in (0, 1) a share of
the population. The default, 20, is ``SSA.m``'s fixed count (``b = sortIndex(c(1:20))``, two
thirds of a population of 30, a fifth of the paper's 100); ``sd=0.1`` gives the 10 % share the
code used before. A count above the population is capped at it (``SSA.m`` would fail).

``SSA.m`` picks the vigilant sparrows as ``sortIndex(b(j))`` with ``b = sortIndex(c(1:SD))``,
``c`` a random permutation: a double look-up, but every use (position, personal best, fitness)
goes through the same index, so each vigilant sparrow is compared with its own fitness. The
implementation takes the same sparrows, ``order[order[perm[:SD]]]``.
"""

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.optimiser import Run, Steps, register
from vastpath.optim.rounding import round_half_up


def produce_safe(x: np.ndarray, rank: np.ndarray, r: np.ndarray, t_max: int) -> np.ndarray:
    """SSA Eq. 3 (R2 < ST): producer of fitness rank ``i`` moves to ``x exp(-i / (r t_max))``."""
    return x * np.exp(-rank / (r * t_max))[..., None]


def produce_alarm(x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """SSA Eq. 3 (R2 >= ST): producers flee, ``x + Q L`` with ``Q`` one normal draw per row."""
    return x + q[..., None]


def starve(x: np.ndarray, worst: np.ndarray, rank: np.ndarray, q: np.ndarray) -> np.ndarray:
    """SSA Eq. 4 (rank ``i > n/2``): hungry scroungers fly off, ``Q exp((x_worst - x) / i^2)``."""
    return q[..., None] * np.exp((worst - x) / (rank**2)[:, None])


def follow(x: np.ndarray, local_best: np.ndarray, a: np.ndarray) -> np.ndarray:
    """SSA Eq. 4 (rank ``i <= n/2``): ``x_P + |x - x_P| A+ L`` with ``A`` in {-1, 1}^d.

    ``A+ = A^T (A A^T)^-1 = A (1 / d)``, so every coordinate moves by the same scalar
    ``sum_j |x_j - x_Pj| (A_j / d)``, as in the reference.
    """
    shift = np.sum(np.abs(x - local_best) * (a * (1.0 / x.shape[-1])), axis=-1)
    return local_best + shift[..., None]


def signs(u: np.ndarray) -> np.ndarray:
    """``A = floor(2 u) 2 - 1`` of the reference: -1 for ``u < 0.5``, else 1."""
    return np.floor(u * 2.0) * 2.0 - 1.0


def vigilant_count(sd: float, n: int) -> int:
    """Number of vigilant sparrows: ``sd`` itself if an int (at most ``n``), else
    ``round(sd n)`` for a share ``sd`` in (0, 1)."""
    if isinstance(sd, bool) or not isinstance(sd, int | float):
        raise InputError("sd", f"give a count (int) or a share (float in (0, 1)), got {sd!r}")
    if isinstance(sd, int):
        if sd < 1:
            raise InputError("sd", f"a count of vigilant sparrows must be >= 1, got {sd}")
        return min(sd, n)
    if not 0.0 < sd < 1.0:
        raise InputError("sd", f"a share of vigilant sparrows must lie in (0, 1), got {sd}")
    return round_half_up(sd * n)


def watch(
    x: np.ndarray,
    f: np.ndarray,
    best: np.ndarray,
    best_f: float,
    worst: np.ndarray,
    worst_f: float,
    beta: np.ndarray,
    k: np.ndarray,
) -> np.ndarray:
    """SSA Eq. 5: vigilant sparrows at the edge (``f > f_best``) move to
    ``x_best + beta |x - x_best|``; those at the centre to
    ``x + K |x - x_worst| / (f - f_worst + 1e-50)``."""
    edge = best + beta * np.abs(x - best)
    centre = x + k[..., None] * np.abs(x - worst) / (f - worst_f + 1e-50)[..., None]
    return np.where((f > best_f)[..., None], edge, centre)


def run_ssa(run: Run, *, st: float, pd: float, sd: float) -> Steps:
    """SSA after the reference; one evaluation call per group (producers, scroungers,
    vigilant), ``pop_size + vigilant_count(sd, pop_size)`` evaluations per iteration."""
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    n, d, t_max = run.pop_size, problem.dim, run.n_iter
    n_prod, n_watch = round_half_up(pd * n), vigilant_count(sd, n)
    x = run.initial_population()
    fit = evaluate(x)
    p_x, p_fit = x.copy(), fit.copy()
    i = fit.argmin()
    best_x, best_f = x[i].copy(), fit[i]
    ranks = np.arange(1, n + 1)
    for _ in range(t_max):
        order = np.argsort(p_fit, kind="stable")
        w = p_fit.argmax()
        worst, worst_f = x[w].copy(), p_fit[w]

        prod = order[:n_prod]
        if rng.random() < st:
            moved = produce_safe(p_x[prod], ranks[:n_prod], 1.0 - rng.random(n_prod), t_max)
        else:
            moved = produce_alarm(p_x[prod], rng.standard_normal(n_prod))
        x[prod] = problem.clip(moved)
        fit[prod] = evaluate(x[prod])

        local_best = x[fit.argmin()].copy()
        scroungers = order[n_prod:]  # the fed first, then the hungry (rank > n / 2)
        hungry = ranks[n_prod:] > n / 2
        fed, starving = scroungers[~hungry], scroungers[hungry]
        moved = np.concatenate(
            [
                follow(p_x[fed], local_best, signs(rng.random((fed.size, d)))),
                starve(
                    p_x[starving], worst, ranks[n_prod:][hungry], rng.standard_normal(starving.size)
                ),
            ]
        )
        x[scroungers] = problem.clip(moved)
        fit[scroungers] = evaluate(x[scroungers])

        vigilant = order[order[rng.permutation(n)[:n_watch]]]  # sortIndex(b(j)) of SSA.m
        moved = watch(
            p_x[vigilant],
            p_fit[vigilant],
            best_x,
            best_f,
            worst,
            worst_f,
            rng.standard_normal((n_watch, d)),
            2.0 * rng.random(n_watch) - 1.0,
        )
        x[vigilant] = problem.clip(moved)
        fit[vigilant] = evaluate(x[vigilant])

        improved = fit < p_fit
        p_x[improved], p_fit[improved] = x[improved], fit[improved]
        i = p_fit.argmin()
        if p_fit[i] < best_f:
            best_x, best_f = p_x[i].copy(), p_fit[i]
        yield


def _evals_per_iter(pop_size: int, *, sd: float, **_: float) -> int:
    return pop_size + vigilant_count(sd, pop_size)


register("ssa", run_ssa, _evals_per_iter, st=0.8, pd=0.2, sd=20)
