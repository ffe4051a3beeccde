"""Swarm-intelligence optimizers behind one contract (docs/model.md §3).

    >>> import numpy as np
    >>> from swarmpath.optimizers import get_optimizer
    >>> opt = get_optimizer("ipsoboa", population=30, iterations=200)
    >>> res = opt.minimize(lambda X: ((X - 3.0) ** 2).sum(axis=1), lb=[-5] * 10, ub=[10] * 10,
    ...                    rng=np.random.default_rng(0))
    >>> res.curve.shape
    (201,)

``REGISTRY`` maps each name to its class: the paper's six in its comparison order, then SPSO.
"""

from __future__ import annotations

from swarmpath.optimizers.base import CostFunction, OptimizeResult, Optimizer
from swarmpath.optimizers.boa import BOA
from swarmpath.optimizers.hpsba import HPSBA
from swarmpath.optimizers.hpsoboa import HPSOBOA
from swarmpath.optimizers.iboa import IBOA
from swarmpath.optimizers.ipsoboa import IPSOBOA
from swarmpath.optimizers.pso import PSO
from swarmpath.optimizers.spso import SPSO

__all__ = [
    "Optimizer",
    "OptimizeResult",
    "CostFunction",
    "REGISTRY",
    "get_optimizer",
    "available",
    "PSO",
    "BOA",
    "IBOA",
    "HPSOBOA",
    "HPSBA",
    "IPSOBOA",
    "SPSO",
    "PAPER_ALGORITHMS",
]

REGISTRY: dict[str, type[Optimizer]] = {
    cls.name: cls for cls in (PSO, BOA, IBOA, HPSOBOA, HPSBA, IPSOBOA, SPSO)
}

PAPER_ALGORITHMS = ("pso", "boa", "iboa", "hpsoboa", "hpsba", "ipsoboa")
"""The paper's six, in its comparison order (a campaign's default); ``spso`` is SPSO's own
swarm (Phung & Ha 2021, docs/model.md §6), with its own defaults (population 500)."""


def available() -> list[str]:
    """The registered algorithm names, in registry order."""
    return list(REGISTRY)


def get_optimizer(name: str, **kwargs) -> Optimizer:
    """Build the optimizer registered as ``name`` with the given settings."""
    try:
        cls = REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown algorithm {name!r}; choose from {', '.join(REGISTRY)}"
        ) from None
    return cls(**kwargs)
