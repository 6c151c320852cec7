"""Improved Grey Wolf Optimizer (IGWO) of Nadimi-Shahraki, Taghian and Mirjalili (2021, "An
improved grey wolf optimizer for solving engineering problems", Expert Systems with
Applications 166): each wolf builds a GWO candidate and a dimension learning-based hunting
(DLH) candidate from its neighbours, keeps the better, and replaces its position only if that
improves it. Out-of-box coordinates go halfway between the old position and the bound, as in
the reference implementation.

The reference is ``I-GWO.m`` (source codes version 1.0 of the authors, distributed as
``I-GWO.zip``; read here as the copy in repository
arthuranthony2000/earthquake-location-algorithms-initial-version,
``synthetic_data/GWO/IGWO.m``, whose main loop is the authors').

Option ``leaders`` (see ``gwo.py``): ``"reference"`` (default) keeps alpha, beta, delta across
iterations and updates them from the pack one wolf at a time at the start of each iteration, as
``I-GWO.m`` does; ``"top3"`` takes the three best wolves of the current pack (which only
improves).
"""

import numpy as np

from vastpath.optim.optimiser import Run, Steps, register
from vastpath.optim.optimisers.gwo import Leaders, hunt


def halfway_repair(v: np.ndarray, x: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """Coordinates of ``v`` below ``lower`` (above ``upper``) become the midpoint of the old
    position ``x`` and that bound."""
    v = np.where(v < lower, (x + lower) / 2.0, v)
    return np.where(v > upper, (x + upper) / 2.0, v)


def neighbourhood(x: np.ndarray, x_gwo: np.ndarray) -> np.ndarray:
    """IGWO Eq. 10-11: wolf ``j`` neighbours wolf ``i`` when ``|x_i - x_j| <= R_i``, with
    ``R_i = |x_i - x_gwo_i|``; returns the boolean matrix (every wolf neighbours itself)."""
    from scipy.spatial.distance import cdist  # only IGWO needs scipy.spatial (and its linalg)

    radius = np.sqrt(np.einsum("ij,ij->i", x - x_gwo, x - x_gwo))
    return cdist(x, x) <= radius[:, None]


def dlh(x: np.ndarray, neighbour: np.ndarray, partner: np.ndarray, r: np.ndarray) -> np.ndarray:
    """IGWO Eq. 12: ``x_DLH[i, d] = x[i, d] + r[i, d] (x[nbr[i, d], d] - x[partner[i], d])``."""
    cols = np.arange(x.shape[1])
    return x + r * (x[neighbour, cols] - x[partner])


def pick_neighbours(mask: np.ndarray, u: np.ndarray) -> np.ndarray:
    """For each wolf ``i`` and dimension, a neighbour index drawn uniformly from row ``i`` of
    ``mask`` by the uniform numbers ``u[n, d]``."""
    order = np.argsort(~mask, axis=1, kind="stable")
    k = (u * mask.sum(axis=1)[:, None]).astype(np.intp)
    return order[np.arange(mask.shape[0])[:, None], k]


def run_igwo(run: Run, *, leaders: str) -> Steps:
    """IGWO: two evaluation calls per iteration (GWO and DLH candidates), 2 n evaluations."""
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    lower, upper = problem.bounds
    n, d = run.pop_size, problem.dim
    pack = Leaders(leaders, d)
    x = run.initial_population()
    fit = evaluate(x)
    for t in range(run.n_iter):
        a = 2.0 - t * (2.0 / run.n_iter)  # as the reference computes it
        lead = pack.update(x, fit, keep=False)
        x_gwo = halfway_repair(hunt(x, lead, a, *rng.random((2, 3, n, d))), x, lower, upper)
        f_gwo = evaluate(x_gwo)
        neighbour = pick_neighbours(neighbourhood(x, x_gwo), rng.random((n, d)))
        x_dlh = halfway_repair(
            dlh(x, neighbour, rng.permutation(n), rng.random((n, d))), x, lower, upper
        )
        f_dlh = evaluate(x_dlh)
        gwo_wins = f_gwo < f_dlh
        cand = np.where(gwo_wins[:, None], x_gwo, x_dlh)
        cand_f = np.where(gwo_wins, f_gwo, f_dlh)
        better = cand_f < fit
        x = np.where(better[:, None], cand, x)
        fit = np.where(better, cand_f, fit)
        yield


register("igwo", run_igwo, lambda pop_size, **_: 2 * pop_size, leaders="reference")
