"""The Tripod Fall paper's Algorithm 1: policy-gradient learning with an eligibility.

Each trial perturbs the current parameters w with Gaussian noise Z ~ N(0, sigma^2),
runs the push with w + Z and compares g(w + Z) with g(w) from earlier data:

    dw = -eta (g(w + Z) - g(w)) e_N,        e_{k+1} = e_k + Z / sigma^2.

``eligibility``:

- ``"literal"`` (default): exactly as written, e accumulates over all trials;
- ``"per_trial"``: e = Z / sigma^2, the plain likelihood-ratio estimate;
- ``"decay"``: e_{k+1} = lambda e_k + Z / sigma^2.

g(w) "from the previous simulation data": the cost of w itself when known (``prime``,
or a first trial with Z = 0); after that, the new w has no cost of its own, so g(w) is
the cost of the last trial, unless ``reevaluate_every`` re-runs w itself every N trials.
Parameters and sigma are in the learner's normalised units (the caller scales them);
the cost is divided by the first trial's cost, so eta does not depend on the force scale.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from fallbench.core.learner import Learner, LearnerParams


class PGParams(LearnerParams):
    sigma: float = Field(0.3, gt=0, description="exploration noise std (normalised units)")
    eta: float | list[float] = Field(0.5, description="learning rate(s), one per parameter")
    eligibility: Literal["literal", "per_trial", "decay"] = "literal"
    decay: float = Field(0.8, ge=0, le=1, description="lambda of the decaying eligibility")
    max_step: float = Field(1.0, gt=0, description="largest |dw| per trial (normalised)")
    reevaluate_every: int = Field(0, ge=0, description="re-run w every N trials (0: never)")


class PolicyGradient(Learner):
    name = "pg"
    Params = PGParams

    def __init__(self, x0, params=None, seed: int = 0):
        super().__init__(x0, params, seed)
        p = self.params
        self.w = self.x0.copy()
        self.eta = np.broadcast_to(np.asarray(p.eta, float), self.w.shape).copy()
        self.e = np.zeros_like(self.w)
        self.g_w: float | None = None
        self.scale: float | None = None
        self._pending: tuple[np.ndarray, np.ndarray] | None = None
        self.k = 0
        self._best = (self.w.copy(), np.inf)

    def prime(self, cost: float) -> None:
        self.scale = abs(cost) or 1.0
        self.g_w = cost / self.scale
        self._best = (self.w.copy(), float(cost))

    def ask(self) -> np.ndarray:
        p = self.params
        reevaluate = p.reevaluate_every and self.k and self.k % p.reevaluate_every == 0
        if self.g_w is None or reevaluate:
            z = np.zeros_like(self.w)
        else:
            z = self.rng.normal(0.0, p.sigma, size=self.w.shape)
        self._pending = (self.w.copy(), z)
        return self.w + z

    def tell(self, x, cost: float) -> None:
        p = self.params
        w, z = self._pending
        self._pending = None
        self.k += 1
        if cost < self._best[1]:
            self._best = (np.asarray(x, float).copy(), float(cost))
        if self.scale is None:
            self.scale = abs(cost) or 1.0
        g = cost / self.scale
        if not z.any():  # an evaluation of w itself
            self.g_w = g
            return
        if p.eligibility == "literal":
            self.e = self.e + z / p.sigma**2
        elif p.eligibility == "per_trial":
            self.e = z / p.sigma**2
        else:
            self.e = p.decay * self.e + z / p.sigma**2
        dw = -self.eta * (g - self.g_w) * self.e
        norm = np.linalg.norm(dw)
        if norm > p.max_step:
            dw *= p.max_step / norm
        self.w = w + dw
        self.g_w = g  # "g(w) from the previous simulation data": the last trial's cost

    def best(self):
        return self._best[0].copy(), self._best[1]
