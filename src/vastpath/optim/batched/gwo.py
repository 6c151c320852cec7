"""GWO and IGWO (``algorithms/gwo.py``, ``algorithms/igwo.py``) over a batch ``X[runs, n, d]``.

Stream, per run and iteration (uniforms only): GWO ``[r1 (3 x n x d) | r2 (3 x n x d)]``; IGWO
the same, then ``[neighbour picks (n x d) | partner permutation keys (n) | DLH r (n x d)]``.
IGWO's neighbourhood (Eq. 10-11) compares squared distances from one batched matrix product
(``|a|^2 + |b|^2 - 2 a.b``, each wolf its own neighbour), where the single run uses ``cdist``.
"""

from __future__ import annotations

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.algorithms.gwo import LEADER_RULES
from vastpath.optim.algorithms.igwo import halfway_repair
from vastpath.optim.batch import (
    BatchRun,
    BatchSteps,
    random_permutations,
    register_batched,
    row_take,
    rows_of,
)


def hunt_batch(x: np.ndarray, leaders: np.ndarray, a: float, r1: np.ndarray, r2: np.ndarray):
    """GWO Eq. 3.3-3.7 per run: ``x[R, n, d]``, ``leaders[R, 3, d]``, ``r1, r2[R, 3, n, d]``."""
    big_a = 2.0 * a * r1 - a
    big_c = 2.0 * r2
    lead = leaders[:, :, None, :]
    return np.mean(lead - big_a * np.abs(big_c * lead - x[:, None]), axis=1)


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
    pack = BatchLeaders(leaders, n_runs, d)
    x = draws.population(problem, n)
    pack.update(x, evaluate(x), keep=False)
    for t in range(batch.n_iter):
        a = 2.0 - t * (2.0 / batch.n_iter)
        r = draws.uniform(6 * n * d).reshape(n_runs, 2, 3, n, d)
        x = batch.clip(hunt_batch(x, pack.pos, a, r[:, 0], r[:, 1]))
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


def run_igwo_batch(batch: BatchRun, *, leaders: str) -> BatchSteps:
    """``run_igwo`` on every run of the batch."""
    problem, evaluate, draws = batch.problem, batch.evaluate, batch.draws
    lower, upper = problem.bounds
    n, d, n_runs = batch.pop_size, problem.dim, batch.n_runs
    pack = BatchLeaders(leaders, n_runs, d)
    x = draws.population(problem, n)
    fit = evaluate(x)
    for t in range(batch.n_iter):
        a = 2.0 - t * (2.0 / batch.n_iter)
        u = draws.uniform(8 * n * d + n)
        r = u[:, : 6 * n * d].reshape(n_runs, 2, 3, n, d)
        lead = pack.update(x, fit, keep=False)
        x_gwo = halfway_repair(hunt_batch(x, lead, a, r[:, 0], r[:, 1]), x, lower, upper)
        f_gwo = evaluate(x_gwo)
        mask = neighbourhood_batch(x, x_gwo)
        order = np.argsort(~mask, axis=2, kind="stable")
        picks = u[:, 6 * n * d : 7 * n * d].reshape(n_runs, n, d)
        k = (picks * mask.sum(axis=2)[..., None]).astype(np.intp)
        neighbour = np.take_along_axis(order, k, axis=2)
        partner = random_permutations(u[:, 7 * n * d : 7 * n * d + n])
        step = u[:, 7 * n * d + n :].reshape(n_runs, n, d)
        x_dlh = x + step * (np.take_along_axis(x, neighbour, axis=1) - row_take(x, partner))
        x_dlh = halfway_repair(x_dlh, x, lower, upper)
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
