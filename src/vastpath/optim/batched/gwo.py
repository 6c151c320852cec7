"""GWO and IGWO (``optimisers/gwo.py``, ``optimisers/igwo.py``) over a batch ``X[runs, n, d]``.

Stream, per run and iteration (uniforms only): GWO ``[r1 (3 x n x d) | r2 (3 x n x d)]``; IGWO
the same, then ``[neighbour picks (n x d) | partner permutation keys (n) | DLH r (n x d)]``.
IGWO's neighbourhood (Eq. 10-11) compares squared distances from one batched matrix product
(``|a|^2 + |b|^2 - 2 a.b``, each wolf its own neighbour), where the single run uses ``cdist``.
"""

from __future__ import annotations

import numpy as np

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


def hunt_batch(x: np.ndarray, leaders: np.ndarray, a: float, r1: np.ndarray, r2: np.ndarray):
    """GWO Eq. 3.3-3.7 per run: ``mean_k (L_k - A_k |C_k L_k - x|)`` for ``x[R, n, d]``,
    ``leaders[R, 3, d]``, ``r1, r2[R, 3, n, d]`` (overwritten: they are scratch), as
    ``(sum_k L_k - sum_k A_k |C_k L_k - x|) / 3``, one leader at a time so that the arrays
    stay the size of the pack."""
    two_lead = 2.0 * leaders  # C L = r2 (2 L)
    acc = np.zeros_like(x)
    for k in range(3):
        dist = np.multiply(r2[:, k], two_lead[:, k, None, :], out=r2[:, k])
        np.abs(np.subtract(dist, x, out=dist), out=dist)
        big_a = np.multiply(r1[:, k], 2.0 * a, out=r1[:, k])  # A = 2 a r1 - a
        np.subtract(big_a, a, out=big_a)
        np.add(acc, np.multiply(big_a, dist, out=big_a), out=acc)
    np.subtract(leaders.sum(axis=1)[:, None, :], acc, out=acc)
    return np.divide(acc, 3.0, out=acc)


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


def halfway_repair_batch(v: np.ndarray, x: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """``igwo.halfway_repair`` in place on the (few) coordinates outside the box, for ``v``,
    ``x`` and full-shape bounds ``lo``, ``hi`` of one shape."""
    for outside, bound in ((v < lo, lo), (v > hi, hi)):
        if outside.any():
            v[outside] = (x[outside] + bound[outside]) / 2.0
    return v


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
    lo = np.broadcast_to(problem.lower, (n_runs, n, d))
    hi = np.broadcast_to(problem.upper, (n_runs, n, d))
    pack = BatchLeaders(leaders, n_runs, d)
    runs = np.arange(n_runs)
    x = draws.population(problem, n)
    fit = evaluate(x)
    for t in range(batch.n_iter):
        a = 2.0 - t * (2.0 / batch.n_iter)
        u = draws.uniform(8 * n * d + n)
        r = u[:, : 6 * n * d].reshape(n_runs, 2, 3, n, d)
        lead = pack.update(x, fit, keep=False)
        x_gwo = halfway_repair_batch(hunt_batch(x, lead, a, r[:, 0], r[:, 1]), x, lo, hi)
        f_gwo = evaluate(x_gwo)
        picks = u[:, 6 * n * d : 7 * n * d].reshape(n_runs, n, d)
        neighbour = pick_neighbours_batch(neighbourhood_batch(x, x_gwo), picks)
        partner = random_permutations(u[:, 7 * n * d : 7 * n * d + n])
        step = u[:, 7 * n * d + n :].reshape(n_runs, n, d)
        flat = (neighbour + (runs * n)[:, None, None]) * d + np.arange(d)
        x_dlh = x + step * (x.ravel()[flat] - row_take(x, partner))
        x_dlh = halfway_repair_batch(x_dlh, x, lo, hi)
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
