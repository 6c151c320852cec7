"""Real-coded genetic algorithm: binary tournament selection, simulated binary crossover (SBX,
Deb and Agrawal 1995), polynomial mutation (Deb and Goyal 1996) and elitism (the best
``elite`` parents replace the worst children). Children are clipped to the box."""

import numpy as np

from vastpath.optim.optimiser import Run, Steps, register


def tournament(f: np.ndarray, contenders: np.ndarray) -> np.ndarray:
    """Winner (lowest value) of each row of ``contenders`` (indices, shape (m, k))."""
    return contenders[np.arange(contenders.shape[0]), np.argmin(f[contenders], axis=1)]


def sbx(p1: np.ndarray, p2: np.ndarray, u: np.ndarray, eta: float) -> tuple[np.ndarray, np.ndarray]:
    """SBX: spread ``beta`` from uniform ``u``; children ``((1 +- b) p1 + (1 -+ b) p2) / 2``."""
    beta = np.where(
        u <= 0.5, (2.0 * u) ** (1.0 / (eta + 1.0)), (0.5 / (1.0 - u)) ** (1.0 / (eta + 1.0))
    )
    mean, half = (p1 + p2) / 2.0, beta * (p1 - p2) / 2.0
    return mean + half, mean - half


def polynomial_mutation(x: np.ndarray, u: np.ndarray, eta: float, span: np.ndarray) -> np.ndarray:
    """Polynomial mutation of every entry: ``x + delta span``, ``delta`` in (-1, 1) from ``u``."""
    delta = np.where(
        u < 0.5,
        (2.0 * u) ** (1.0 / (eta + 1.0)) - 1.0,
        1.0 - (2.0 * (1.0 - u)) ** (1.0 / (eta + 1.0)),
    )
    return x + delta * span


def run_ga(
    run: Run, *, crossover: float, mutation: float | None, eta_c: float, eta_m: float, elite: int
) -> Steps:
    """Generational GA, one evaluation call per generation. ``mutation`` is the per-gene
    mutation probability, ``1 / d`` when None; ``crossover`` the per-pair SBX probability."""
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    n, d = run.pop_size, problem.dim
    span = problem.upper - problem.lower
    p_mut = 1.0 / d if mutation is None else mutation
    half = (n + 1) // 2
    x = run.initial_population()
    fit = evaluate(x)
    for _ in range(run.n_iter):
        parents = tournament(fit, rng.integers(0, n, (2 * half, 2)))
        p1, p2 = x[parents[:half]], x[parents[half:]]
        c1, c2 = sbx(p1, p2, rng.random((half, d)), eta_c)
        crossed = (rng.random(half) < crossover)[:, None]
        children = np.vstack([np.where(crossed, c1, p1), np.where(crossed, c2, p2)])[:n]
        mutated = polynomial_mutation(children, rng.random((n, d)), eta_m, span)
        children = problem.clip(np.where(rng.random((n, d)) < p_mut, mutated, children))
        child_fit = evaluate(children)
        keep = np.argsort(fit, kind="stable")[:elite]
        drop = np.argsort(child_fit, kind="stable")[n - elite :]
        children[drop], child_fit[drop] = x[keep], fit[keep]
        x, fit = children, child_fit
        yield


register("ga", run_ga, crossover=0.9, mutation=None, eta_c=15.0, eta_m=20.0, elite=2)
