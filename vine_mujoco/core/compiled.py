"""Calling compiled (numba) functions on the hot path without their dispatcher.

A numba function called from Python first types every argument to pick its compiled
version: about 2 us for a call with forty arrays (the MuJoCo growth round's), twice that
in an env step, where MuJoCo's step has just emptied the caches. A call site whose
argument types never change can call the compiled version directly through
:class:`EntryPoints`, keyed by whatever fixes those types (a pool stage's model arrays,
for instance). The numbers are the same: it is the same machine code.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class EntryPoints:
    """The compiled entry points of one numba function, one per key.

    ``entry(key, args)`` gives the function compiled for the types of ``args`` (compiling
    or loading it from numba's cache the first time); later calls with the same key get it
    from a dict. The caller guarantees that one key always comes with the same argument
    types: the entry point converts its arguments to the types it was compiled for
    without checking them (floats must be passed as floats, arrays of the same dtype,
    layout and dimensions).

    Args:
        fn: A numba dispatcher (``@njit`` function).

    Example:
        >>> from numba import njit
        >>> import numpy as np
        >>> @njit
        ... def total(a, x):
        ...     return a.sum() + x
        >>> entries = EntryPoints(total)
        >>> call = entries.entry("float arrays", (np.ones(3), 1.0))
        >>> float(call(np.ones(3), 1.0))
        4.0
    """

    def __init__(self, fn: Any) -> None:
        self.fn = fn
        self._by_key: dict[object, Callable] = {}

    def entry(self, key: object, args: tuple) -> Callable:
        """The entry point for ``key`` (typed from ``args`` the first time)."""
        call = self._by_key.get(key)
        if call is None:
            signature = tuple(self.fn.typeof_pyval(a) for a in args)
            call = self._by_key[key] = self.fn.compile(signature)
        return call


__all__ = ["EntryPoints"]
