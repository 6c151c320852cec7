"""Time peer libraries on F1 (sphere); run by benchmarks/optim_speed.py in the peers' own venv.

Usage: python time_peers.py DIM POP ITERS RUNS  ->  prints one JSON object
{"mealpy GWO": [[wall_seconds, cpu_seconds], ...], ...} with one pair per run.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import json
import sys
import time

import numpy as np


def timed(run, *args, **kwargs):
    """(wall, CPU) seconds of ``run(*args, **kwargs)``."""
    wall, cpu = time.perf_counter(), time.process_time()
    run(*args, **kwargs)
    return time.perf_counter() - wall, time.process_time() - cpu


def sphere(x):
    return float(np.sum(x**2))


def mealpy_runs(cls, dim, pop, iters, runs):
    from mealpy import FloatVar

    times = []
    for seed in range(runs):
        problem = {
            "obj_func": sphere,
            "bounds": FloatVar(lb=[-100.0] * dim, ub=[100.0] * dim),
            "minmax": "min",
            "log_to": None,
        }
        model = cls(epoch=iters, pop_size=pop)
        times.append(timed(model.solve, problem, seed=seed))
    return times


def niapy_runs(cls, dim, pop, iters, runs):
    from niapy.problems import Sphere
    from niapy.task import Task

    times = []
    for seed in range(runs):
        task = Task(problem=Sphere(dimension=dim, lower=-100.0, upper=100.0), max_iters=iters)
        algorithm = cls(population_size=pop, seed=seed)
        times.append(timed(algorithm.run, task))
    return times


def main():
    dim, pop, iters, runs = map(int, sys.argv[1:5])
    from mealpy.swarm_based.GWO import OriginalGWO
    from mealpy.swarm_based.PSO import OriginalPSO
    from mealpy.swarm_based.SSA import OriginalSSA
    from niapy.algorithms.basic import GreyWolfOptimizer, ParticleSwarmAlgorithm

    out = {
        "mealpy GWO": mealpy_runs(OriginalGWO, dim, pop, iters, runs),
        "mealpy SSA": mealpy_runs(OriginalSSA, dim, pop, iters, runs),
        "mealpy PSO": mealpy_runs(OriginalPSO, dim, pop, iters, runs),
        "niapy GWO": niapy_runs(GreyWolfOptimizer, dim, pop, iters, runs),
        "niapy PSO": niapy_runs(ParticleSwarmAlgorithm, dim, pop, iters, runs),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
