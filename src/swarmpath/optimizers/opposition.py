"""Lens-imaging opposition-based learning (IPSOBOA's initialisation, docs/model.md §3.7.1).

The opposite of x in ``[lb, ub]`` through a lens of scale factor k is

    x' = (ub + lb) / 2 + (ub + lb) / (2k) - x / k

(k = 1 gives the classic opposite ``lb + ub - x``). The paper writes the factor
as the garbled ``[1 + 1/Tmax]^0.5_10`` and divides by ``n``; the project reads it
as ``k = (1 + (t/T)^0.5)^10`` evaluated at t = 1 (about 1.98 for T = 200).
"""

from __future__ import annotations

import numpy as np


def lens_factor(t: float, T: float) -> float:
    """The lens scale factor ``k = (1 + (t/T)^0.5)^10``."""
    return (1.0 + (t / T) ** 0.5) ** 10


def lens_opposition(X: np.ndarray, lb: np.ndarray, ub: np.ndarray, k: float) -> np.ndarray:
    """Lens-imaging opposites of the rows of X (not clipped)."""
    mid = 0.5 * (ub + lb)
    return (mid + mid / k) - X / k
