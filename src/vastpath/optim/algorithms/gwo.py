"""Grey Wolf Optimizer (GWO) of Mirjalili, Mirjalili and Lewis (2014, "Grey Wolf Optimizer",
Advances in Engineering Software 69): wolves move to the mean of three positions set by the
alpha, beta and delta wolves (the three best solutions found so far); ``a`` falls linearly from
2 to 0. Positions are clipped to the box."""

import numpy as np

from vastpath.optim.algorithm import Run, Steps, register


def hunt(x: np.ndarray, leaders: np.ndarray, a: float, r1: np.ndarray, r2: np.ndarray):
    """GWO Eq. 3.3-3.7: ``mean_k (L_k - A_k |C_k L_k - x|)`` over the three leaders ``L_k``,
    with ``A = 2 a r1 - a`` and ``C = 2 r2``; ``r1``, ``r2`` have shape (3, n, d)."""
    big_a = 2.0 * a * r1 - a
    big_c = 2.0 * r2
    lead = leaders[:, None, :]
    return np.mean(lead - big_a * np.abs(big_c * lead - x[None]), axis=0)


def three_best(x: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Alpha, beta and delta: the three lowest values (stable order) and their positions."""
    top = np.argsort(f, kind="stable")[:3]
    return x[top].copy(), f[top].copy()


def run_gwo(run: Run) -> Steps:
    """GWO; leaders are the three best among the previous leaders and the new positions."""
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    n, d = run.pop_size, problem.dim
    x = run.initial_population()
    leaders, leader_f = three_best(x, evaluate(x))
    for t in range(run.n_iter):
        a = 2.0 - 2.0 * t / run.n_iter
        x = problem.clip(hunt(x, leaders, a, *rng.random((2, 3, n, d))))
        f = evaluate(x)
        leaders, leader_f = three_best(np.vstack([leaders, x]), np.concatenate([leader_f, f]))
        yield


register("gwo", run_gwo)
