"""Built-in learners: the paper's policy gradient (``pg``) and CMA-ES (``cma``)."""

from __future__ import annotations

import fallbench


@fallbench.hookimpl
def register_learners(register) -> None:
    register("pg", "fallbench_learners.pg:PolicyGradient",
             description="the Tripod Fall paper's Algorithm 1 (policy gradient, eligibility)")
    register("cma", "fallbench_learners.cmaes:CMAES", requires=("cma",),
             install_hint="pip install cma",
             description="CMA-ES from the `cma` package, one trial at a time")
