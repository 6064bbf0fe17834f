"""CMA-ES (the ``cma`` package) behind fallbench's one-trial-at-a-time ask/tell."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from fallbench.core.learner import Learner, LearnerParams


class CMAParams(LearnerParams):
    sigma0: float = Field(1.0, gt=0, description="initial step size (normalised units)")
    popsize: int = Field(8, ge=2, description="candidates per generation")
    bound: float = Field(4.0, gt=0, description="search box half-width around x0 (normalised)")


class CMAES(Learner):
    name = "cma"
    Params = CMAParams

    def __init__(self, x0, params=None, seed: int = 0):
        super().__init__(x0, params, seed)
        import cma

        p = self.params
        lo, hi = self.x0 - p.bound, self.x0 + p.bound
        opts = {"seed": int(seed) + 1, "popsize": p.popsize, "bounds": [list(lo), list(hi)],
                "verbose": -9, "CMA_diagonal": False}
        # `cma` draws from numpy's global random state (its `seed` option seeds it). Keep a
        # private copy, so learners running side by side in one process (one per push)
        # do not share one stream and stay reproducible whatever the interleaving.
        outside = np.random.get_state()
        self.es = cma.CMAEvolutionStrategy(list(self.x0), p.sigma0, opts)
        self._np_state = np.random.get_state()
        np.random.set_state(outside)
        self._population: list[np.ndarray] = []
        self._costs: dict[int, float] = {}
        self._next = 0
        self._best = (self.x0.copy(), np.inf)

    def prime(self, cost: float) -> None:
        self._best = (self.x0.copy(), float(cost))

    def ask(self) -> np.ndarray:
        if self._next >= len(self._population):
            if self._population:
                raise RuntimeError("tell() every candidate of a generation before asking more")
            self._population = [np.asarray(x, float) for x in self._private(self.es.ask)]
            self._next = 0
        x = self._population[self._next]
        self._next += 1
        return x.copy()

    def tell(self, x, cost: float) -> None:
        x = np.asarray(x, float)
        index = next(i for i, c in enumerate(self._population)
                     if i not in self._costs and np.array_equal(c, x))
        self._costs[index] = float(cost)
        if cost < self._best[1]:
            self._best = (x.copy(), float(cost))
        if len(self._costs) == len(self._population):
            costs = [self._costs[i] for i in range(len(self._population))]
            self._private(self.es.tell, self._population, costs)
            self._population, self._costs, self._next = [], {}, 0

    def _private(self, fn, *args):
        """Call ``fn`` with this learner's own numpy global random state."""
        outside = np.random.get_state()
        np.random.set_state(self._np_state)
        try:
            return fn(*args)
        finally:
            self._np_state = np.random.get_state()
            np.random.set_state(outside)

    def best(self):
        return self._best[0].copy(), self._best[1]
