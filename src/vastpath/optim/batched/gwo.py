"""GWO and IGWO (``optimisers/gwo.py``, ``optimisers/igwo.py``) over a batch ``X[runs, n, d]``.

Stream, per run and iteration (uniforms only): GWO ``[r1 (3 x n x d) | r2 (3 x n x d)]``; IGWO
the same, then ``[neighbour picks (n x d) | partner permutation keys (n) | DLH r (n x d)]``.
IGWO's neighbourhood (Eq. 10-11) compares squared distances from one batched matrix product
(``|a|^2 + |b|^2 - 2 a.b``, each wolf its own neighbour), where the single run uses ``cdist``.
"""

from __future__ import annotations

import numpy as np

from vastpath.compiled import kernel
from vastpath.errors import InputError
from vastpath.optim.batch import (
    BatchRun,
    BatchSteps,
    random_permutations,
    register_batched,
    row_take,
    rows_of,
)
from vastpath.optim.optimisers.gwo import LEADER_RULES
from vastpath.optim.problem import clip_to_box


@kernel
def halfway_repair(v: float, x: float, lower: float, upper: float) -> float:
    """``igwo.halfway_repair`` of one coordinate: below the box, halfway from ``x`` to the lower
    bound; then above it, halfway to the upper bound (as I-GWO.m)."""
    if v < lower:
        v = (x + lower) / 2.0
    if v > upper:
        v = (x + upper) / 2.0
    return v


@kernel
def hunt_into(
    x: np.ndarray,
    leaders: np.ndarray,
    a: float,
    r: np.ndarray,
    halfway: bool,
    lower: np.ndarray,
    upper: np.ndarray,
    out: np.ndarray,
) -> np.ndarray:
    """GWO Eq. 3.3-3.7 per run into ``out``: ``mean_k (L_k - A_k |C_k L_k - x|)`` for
    ``x[R, n, d]``, ``leaders[R, 3, d]``, ``r[R, 2, 3, n, d]`` (``r1`` then ``r2``), as
    ``(sum_k L_k - sum_k A_k |C_k L_k - x|) / 3`` with ``A = 2 a r1 - a``, ``C L = r2 (2 L)``;
    then into the box: the halfway repair (IGWO, ``halfway``) or the clip (GWO)."""
    n_runs, n, d = x.shape
    for run in range(n_runs):
        lead = leaders[run]
        for i in range(n):
            for j in range(d):
                xv = x[run, i, j]
                acc = 0.0
                for k in range(3):
                    dist = abs(r[run, 1, k, i, j] * (2.0 * lead[k, j]) - xv)
                    acc = acc + (r[run, 0, k, i, j] * (2.0 * a) - a) * dist
                v = ((lead[0, j] + lead[1, j]) + lead[2, j] - acc) / 3.0
                if halfway:
                    v = halfway_repair(v, xv, lower[j], upper[j])
                else:
                    v = clip_to_box(v, lower[j], upper[j])
                out[run, i, j] = v
    return out


class BatchLeaders:
    """Alpha, beta and delta of every run (``gwo.Leaders`` per run)."""

    def __init__(self, rule: str, n_runs: int, dim: int) -> None:
        if rule not in LEADER_RULES:
            raise InputError("leaders", f"must be one of {LEADER_RULES}, got {rule!r}")
        self.rule = rule
        self.pos = np.zeros((n_runs, 3, dim))
        self.f = np.full((n_runs, 3), np.inf)

    def update(self, x: np.ndarray, f: np.ndarray, *, keep: bool = True) -> np.ndarray:
        if self.rule == "reference":
            self._sequential(x, f)
        else:
            if keep:
                x, f = np.concatenate([self.pos, x], axis=1), np.concatenate([self.f, f], axis=1)
            top = np.argsort(f, axis=1, kind="stable")[:, :3]
            self.pos, self.f = row_take(x, top).copy(), np.take_along_axis(f, top, 1).copy()
        return self.pos

    def _sequential(self, x: np.ndarray, f: np.ndarray) -> None:
        """``gwo.sequential_leaders`` on every run (running minima along the pack)."""
        inf = np.full_like(f[:, :1], np.inf)
        alpha_before = np.minimum.accumulate(np.concatenate([self.f[:, :1], f[:, :-1]], 1), 1)
        beta_c = np.where(f > alpha_before, f, inf)
        beta_before = np.minimum.accumulate(np.concatenate([self.f[:, 1:2], beta_c[:, :-1]], 1), 1)
        delta_c = np.where(f > beta_before, f, inf)
        for k, cand in enumerate((f, beta_c, delta_c)):
            j = cand.argmin(axis=1)
            value = rows_of(cand, j)
            upd = value < self.f[:, k]
            self.pos[upd, k] = rows_of(x, j)[upd]
            self.f[upd, k] = value[upd]


def run_gwo_batch(batch: BatchRun, *, leaders: str) -> BatchSteps:
    """``run_gwo`` on every run of the batch."""
    problem, evaluate, draws = batch.problem, batch.evaluate, batch.draws
    n, d, n_runs = batch.pop_size, problem.dim, batch.n_runs
    lower, upper = problem.bounds
    pack = BatchLeaders(leaders, n_runs, d)
    x = draws.population(problem, n)
    pack.update(x, evaluate(x), keep=False)
    for t in range(batch.n_iter):
        a = 2.0 - t * (2.0 / batch.n_iter)
        r = draws.uniform(6 * n * d).reshape(n_runs, 2, 3, n, d)
        x = hunt_into(x, pack.pos, a, r, False, lower, upper, np.empty_like(x))
        pack.update(x, evaluate(x))
        yield


def neighbourhood_batch(x: np.ndarray, x_gwo: np.ndarray) -> np.ndarray:
    """IGWO Eq. 10-11 per run: ``mask[r, i, j]`` when ``|x_i - x_j|^2 <= |x_i - x_gwo_i|^2``."""
    radius2 = np.einsum("rnd,rnd->rn", x - x_gwo, x - x_gwo)
    sq = np.einsum("rnd,rnd->rn", x, x)
    dist2 = sq[:, :, None] + sq[:, None, :] - 2.0 * np.matmul(x, x.transpose(0, 2, 1))
    mask = dist2 <= radius2[:, :, None]
    mask[:, np.arange(x.shape[1]), np.arange(x.shape[1])] = True
    return mask


@kernel
def dlh_into(
    x: np.ndarray,
    neighbour: np.ndarray,
    partner: np.ndarray,
    step: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    out: np.ndarray,
) -> np.ndarray:
    """IGWO Eq. 12 per run into ``out``: ``x_i + r (x_neighbour - x_partner)`` per coordinate
    (``neighbour[R, n, d]``, ``partner[R, n]`` wolf indices, ``step[R, n, d]`` uniforms), then
    the halfway repair."""
    n_runs, n, d = x.shape
    for run in range(n_runs):
        for i in range(n):
            q = partner[run, i]
            for j in range(d):
                xv = x[run, i, j]
                v = xv + step[run, i, j] * (x[run, neighbour[run, i, j], j] - x[run, q, j])
                out[run, i, j] = halfway_repair(v, xv, lower[j], upper[j])
    return out


def pick_neighbours_batch(mask: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``igwo.pick_neighbours`` per run: for wolf ``i`` and each dimension, the
    ``floor(u count)``-th neighbour of ``mask[r, i]`` in index order (``u[r, n, d]``)."""
    runs, n, _ = mask.shape
    order = np.argsort(~mask, axis=2, kind="stable").reshape(runs * n, n)
    k = (u.reshape(runs * n, -1) * mask.sum(axis=2).reshape(-1, 1)).astype(np.intp)
    return (order.ravel()[k + (np.arange(runs * n) * n)[:, None]]).reshape(u.shape)


def run_igwo_batch(batch: BatchRun, *, leaders: str) -> BatchSteps:
    """``run_igwo`` on every run of the batch."""
    problem, evaluate, draws = batch.problem, batch.evaluate, batch.draws
    n, d, n_runs = batch.pop_size, problem.dim, batch.n_runs
    lower, upper = problem.bounds
    pack = BatchLeaders(leaders, n_runs, d)
    x = draws.population(problem, n)
    fit = evaluate(x)
    for t in range(batch.n_iter):
        a = 2.0 - t * (2.0 / batch.n_iter)
        u = draws.uniform(8 * n * d + n)
        r = u[:, : 6 * n * d].reshape(n_runs, 2, 3, n, d)
        lead = pack.update(x, fit, keep=False)
        x_gwo = hunt_into(x, lead, a, r, True, lower, upper, np.empty_like(x))
        f_gwo = evaluate(x_gwo)
        picks = u[:, 6 * n * d : 7 * n * d].reshape(n_runs, n, d)
        neighbour = pick_neighbours_batch(neighbourhood_batch(x, x_gwo), picks)
        partner = random_permutations(u[:, 7 * n * d : 7 * n * d + n])
        step = u[:, 7 * n * d + n :].reshape(n_runs, n, d)
        x_dlh = dlh_into(x, neighbour, partner, step, lower, upper, np.empty_like(x))
        f_dlh = evaluate(x_dlh)
        gwo_wins = f_gwo < f_dlh
        cand = np.where(gwo_wins[..., None], x_gwo, x_dlh)
        cand_f = np.where(gwo_wins, f_gwo, f_dlh)
        better = cand_f < fit
        x = np.where(better[..., None], cand, x)
        fit = np.where(better, cand_f, fit)
        yield


register_batched("gwo", run_gwo_batch)
register_batched("igwo", run_igwo_batch)
