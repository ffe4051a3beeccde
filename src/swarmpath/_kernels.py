"""The compiled kernels (``swarmpath._ckernel``, C, built at install), loaded on first use.

``load()`` is the extension module, or None where it was not built (no C compiler at
install time); callers then use their numpy code, which computes the same formulas.
"""

from __future__ import annotations

_MODULE = None  # the extension once imported; False when it is missing


def load():
    """The ``swarmpath._ckernel`` module, or None when it was not built."""
    global _MODULE
    if _MODULE is None:
        try:
            from swarmpath import _ckernel
        except ImportError:
            _MODULE = False
        else:
            _MODULE = _ckernel
    return _MODULE or None


def available() -> bool:
    """Whether the compiled kernels can be used."""
    return load() is not None
