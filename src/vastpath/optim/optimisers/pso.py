"""Particle swarm optimisation with inertia weight (Shi and Eberhart 1998, "A modified particle
swarm optimizer", IEEE ICEC): the inertia weight falls linearly from ``w_max`` to ``w_min``;
velocities start at 0 and are clamped to ``v_max`` times the box width; positions are
clipped to the box."""

import numpy as np

from vastpath.optim.optimiser import Run, Steps, register


def velocity(
    v: np.ndarray,
    x: np.ndarray,
    p_best: np.ndarray,
    g_best: np.ndarray,
    w: float,
    c1: float,
    c2: float,
    r1: np.ndarray,
    r2: np.ndarray,
) -> np.ndarray:
    """Inertia-weight PSO velocity: ``w v + c1 r1 (p_best - x) + c2 r2 (g_best - x)``."""
    return w * v + c1 * r1 * (p_best - x) + c2 * r2 * (g_best - x)


def run_pso(run: Run, *, w_max: float, w_min: float, c1: float, c2: float, v_max: float) -> Steps:
    """Global-best PSO, one evaluation call per iteration."""
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    n, d = run.pop_size, problem.dim
    limit = v_max * (problem.upper - problem.lower)
    x = run.initial_population()
    v = np.zeros_like(x)
    p_x, p_fit = x.copy(), evaluate(x)
    for t in range(run.n_iter):
        w = w_max - (w_max - w_min) * t / max(run.n_iter - 1, 1)
        g = p_x[p_fit.argmin()]
        v = np.clip(velocity(v, x, p_x, g, w, c1, c2, *rng.random((2, n, d))), -limit, limit)
        x = problem.clip(x + v)
        fit = evaluate(x)
        better = fit < p_fit
        p_x[better], p_fit[better] = x[better], fit[better]
        yield


register("pso", run_pso, w_max=0.9, w_min=0.4, c1=2.0, c2=2.0, v_max=0.2)
