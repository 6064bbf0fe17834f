"""The learner interface: ask/tell over a controller's parameter vector."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from fallbench.core.params import LearnerParams

__all__ = ["Learner", "LearnerParams"]


class Learner(ABC):
    """Minimise a cost over parameter vectors.

    ``ask()`` proposes the next parameters to try; ``tell(x, cost)`` reports the cost of
    a trial. The learner is seeded, so the same trials give the same proposals.
    """

    name: ClassVar[str] = "?"
    Params: ClassVar[type[LearnerParams]] = LearnerParams

    def __init__(self, x0: np.ndarray, params: LearnerParams | dict | None = None, seed: int = 0):
        if params is None or isinstance(params, dict):
            params = self.Params.model_validate(params or {})
        self.params = params
        self.x0 = np.asarray(x0, dtype=float)
        self.rng = np.random.default_rng(seed)

    def prime(self, cost: float) -> None:
        """The cost of ``x0`` itself, known before the first ``ask()`` (default: ignored)."""
        return None

    @abstractmethod
    def ask(self) -> np.ndarray:
        """Parameters for the next trial."""

    @abstractmethod
    def tell(self, x: np.ndarray, cost: float) -> None:
        """The cost of a trial of ``x``."""

    @abstractmethod
    def best(self) -> tuple[np.ndarray, float]:
        """The best parameters so far and their cost."""

    def done(self) -> bool:
        """Whether the learner has converged (default: never; the caller's budget decides)."""
        return False
