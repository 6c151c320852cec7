"""What every optimiser shares: the run context it receives, its registry entry, the registry."""

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.problem import Problem, uniform_population
from vastpath.optim.termination import Evaluator
from vastpath.registry import Registry


@dataclass(frozen=True)
class Run:
    """One run's fixed inputs: the problem, the counting evaluator, population size, number of
    iterations, random generator and optional initial population."""

    problem: Problem
    evaluate: Evaluator
    pop_size: int
    n_iter: int
    rng: np.random.Generator
    init: np.ndarray | None = None

    def initial_population(self) -> np.ndarray:
        """The given initial population, or one drawn uniformly in the box."""
        if self.init is not None:
            return self.init.copy()
        return uniform_population(self.problem, self.pop_size, self.rng)


Steps = Iterator[None]


@dataclass(frozen=True)
class Optimiser:
    """A registered optimiser.

    ``run(run, **options)`` is a generator: it evaluates the initial population, then yields
    once after each of ``run.n_iter`` iterations. ``evals_per_iter(pop_size, **options)`` is
    the most evaluations one iteration can cost. ``options`` holds the defaults.
    """

    name: str
    run: Callable[..., Steps]
    evals_per_iter: Callable[..., int]
    options: Mapping[str, Any]

    def with_defaults(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """The defaults updated by ``options``; an unknown option is an InputError."""
        unknown = sorted(set(options) - set(self.options))
        if unknown:
            known = ", ".join(sorted(self.options)) or "none"
            raise InputError(self.name, f"unknown option(s) {unknown} (known: {known})")
        return {**self.options, **options}


OPTIMISERS: Registry[Optimiser] = Registry("optimiser")


def register(
    name: str,
    run: Callable[..., Steps],
    evals_per_iter: Callable[..., int] | None = None,
    **options: Any,
) -> Optimiser:
    """File an optimiser under ``name``; by default one iteration costs ``pop_size`` evaluations."""
    optimiser = Optimiser(name, run, evals_per_iter or per_population, options)
    return OPTIMISERS.register(name)(optimiser)


def per_population(pop_size: int, **_: Any) -> int:
    """One evaluation per individual and iteration."""
    return pop_size
