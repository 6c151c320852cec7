"""Grey Wolf Optimizer (GWO) of Mirjalili, Mirjalili and Lewis (2014, "Grey Wolf Optimizer",
Advances in Engineering Software 69): wolves move to the mean of three positions set by the
alpha, beta and delta wolves; ``a`` falls linearly from 2 to 0. Positions are clipped to the box.

The reference is ``GWO.m`` (source codes version 1.0 of the authors; read here as the copy in
repository AFei19911012/MatlabSamples, ``OptimizationAlgorithm/GWO/GWO.m``).

Option ``leaders``:
- ``"reference"`` (default): as ``GWO.m``, the leaders are kept across iterations and updated one
  wolf at a time in index order: a wolf better than alpha replaces alpha (the old alpha is not
  demoted to beta), one between alpha and beta replaces beta, one between beta and delta
  replaces delta (``sequential_leaders``). They start at the origin with value +inf, so a leader
  no wolf has filled yet pulls towards the origin.
- ``"top3"``: alpha, beta, delta are the three best distinct solutions found so far (the best
  three of the previous leaders and the new positions).

Iterations: ``GWO.m``'s pass ``l`` evaluates the positions, updates the leaders and moves with
``a = 2 - 2 l / Max_iter``. Here the initial population is evaluated first and iteration ``t``
moves with ``a = 2 - 2 t / n_iter``, then evaluates: the same sequence, plus one evaluation of
the last move, which ``GWO.m`` discards.
"""

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.optimiser import Run, Steps, register

#: values of the ``leaders`` option
LEADER_RULES = ("reference", "top3")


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


def sequential_leaders(
    x: np.ndarray, f: np.ndarray, leaders: np.ndarray, leader_f: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``GWO.m``'s leader update over the wolves ``0, 1, ..., n-1`` in turn, without a loop.

    Wolf ``j`` (value ``f_j``) replaces alpha if ``f_j < alpha``; else beta if
    ``alpha < f_j < beta``; else delta if ``beta < f_j < delta``, where alpha and beta are their
    values when wolf ``j`` comes. So wolf ``j`` can become beta only if ``f_j`` exceeds the
    running minimum before it, and delta only if ``f_j`` exceeds the running beta before it;
    each leader ends at its first candidate of least value (strict ``<``: ties keep the earlier
    one). Returns the new leader positions (3, d) and values (3,).
    """
    alpha_before = np.minimum.accumulate(np.concatenate([leader_f[:1], f[:-1]]))
    beta_candidates = np.where(f > alpha_before, f, np.inf)
    beta_before = np.minimum.accumulate(np.concatenate([leader_f[1:2], beta_candidates[:-1]]))
    delta_candidates = np.where(f > beta_before, f, np.inf)
    new_pos, new_f = leaders.copy(), leader_f.copy()
    for k, candidates in enumerate((f, beta_candidates, delta_candidates)):
        j = int(np.argmin(candidates))
        if candidates[j] < new_f[k]:
            new_pos[k], new_f[k] = x[j], candidates[j]
    return new_pos, new_f


class Leaders:
    """Alpha, beta and delta under one of ``LEADER_RULES``, updated from evaluated wolves."""

    def __init__(self, rule: str, dim: int) -> None:
        if rule not in LEADER_RULES:
            raise InputError("leaders", f"must be one of {LEADER_RULES}, got {rule!r}")
        self.rule = rule
        self.pos = np.zeros((3, dim))
        self.f = np.full(3, np.inf)

    def update(self, x: np.ndarray, f: np.ndarray, *, keep: bool = True) -> np.ndarray:
        """Take the wolves ``x`` with values ``f`` into account; return the leader positions.

        ``keep=False`` (``"top3"`` only) ranks ``x`` alone, not the previous leaders too."""
        if self.rule == "reference":
            self.pos, self.f = sequential_leaders(x, f, self.pos, self.f)
        elif keep:
            self.pos, self.f = three_best(np.vstack([self.pos, x]), np.concatenate([self.f, f]))
        else:
            self.pos, self.f = three_best(x, f)
        return self.pos


def run_gwo(run: Run, *, leaders: str) -> Steps:
    """GWO with the leader rule ``leaders`` (see the module docstring)."""
    problem, evaluate, rng = run.problem, run.evaluate, run.rng
    n, d = run.pop_size, problem.dim
    pack = Leaders(leaders, d)
    x = run.initial_population()
    pack.update(x, evaluate(x), keep=False)
    for t in range(run.n_iter):
        a = 2.0 - t * (2.0 / run.n_iter)  # as the reference computes it
        x = problem.clip(hunt(x, pack.pos, a, *rng.random((2, 3, n, d))))
        pack.update(x, evaluate(x))
        yield


register("gwo", run_gwo, leaders="reference")
