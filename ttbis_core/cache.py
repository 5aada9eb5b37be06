"""Caches bounded in bytes, and the estimate of what a value holds.

Every cache of the package is a :class:`ResultCache`: assembled systems
(:data:`ttbis_core.model.SYSTEMS`), stability limits (``model._STABILITY``), sampled
irregularity profiles (``irregularity._GRIDS``), the studies' passages and each
slider panel's. :func:`ttbis_core.clear_caches` empties them all. This module is at
the bottom of the import graph: it imports nothing of the package.
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable, Mapping

import numpy as np
import pandas as pd
from scipy import sparse


def nbytes(data: object) -> int:
    """Estimated memory (bytes) of computed data: Results, systems, arrays, frames, containers.

    Parameters
    ----------
    data : object
        Anything with an integer ``nbytes`` (a :class:`~ttbis_core.simulate.Result`, a
        :class:`~ttbis_core.model.System`, a NumPy array), a DataFrame or Series
        (``memory_usage``), a SciPy sparse matrix, or a dict, list or tuple of these;
        anything else counts as nothing.

    Returns
    -------
    int
        The sum over what ``data`` holds (an object held twice counts twice).
    """
    if isinstance(data, pd.DataFrame):
        return int(data.memory_usage(index=True, deep=False).sum())
    if isinstance(data, pd.Series):
        return int(data.memory_usage(index=True, deep=False))
    if sparse.issparse(data):
        arrays = ("data", "indices", "indptr", "row", "col")
        return sum(int(getattr(data, a).nbytes) for a in arrays if hasattr(data, a))
    size = getattr(data, "nbytes", None)
    if isinstance(size, (int, np.integer)) and not isinstance(size, bool):
        return int(size)
    if isinstance(data, Mapping):
        return sum(nbytes(v) for v in data.values())
    if isinstance(data, (list, tuple)):
        return sum(nbytes(v) for v in data)
    return 0


_CACHES = weakref.WeakSet()


class ResultCache:
    """Computed data by key, least recently used first out, bounded in bytes.

    Each value's size is estimated by :func:`nbytes` (a Result's frame's
    ``memory_usage``); when the total exceeds ``max_bytes`` the least recently used
    values are dropped. A value larger than the whole bound is returned but not kept.
    Every cache is known to :func:`clear_caches`.

    Parameters
    ----------
    max_bytes : int
        The bound on the estimated bytes held.
    name : str
        What the cache is for, shown by :func:`cache_sizes`.

    Attributes
    ----------
    max_bytes : int
        The bound on the estimated bytes held.
    name : str
        What the cache is for.
    hits, misses : int
        Look-ups answered from the cache, and computed.
    """

    def __init__(self, max_bytes: int, name: str = "results") -> None:
        self.max_bytes = int(max_bytes)
        self.name = name
        self.hits = 0
        self.misses = 0
        self._items = OrderedDict()
        self._bytes = 0
        _CACHES.add(self)

    def __len__(self) -> int:
        """The number of values held."""
        return len(self._items)

    def __contains__(self, key: Hashable) -> bool:
        """Whether a value for ``key`` is held (does not count as a look-up)."""
        return key in self._items

    def __getitem__(self, key: Hashable) -> object:
        """The value held for ``key`` (a look-up that hits; ``KeyError`` if not held)."""
        value = self._items[key][0]
        self.hits += 1
        self._items.move_to_end(key)
        return value

    def __setitem__(self, key: Hashable, value: object) -> None:
        """Keep ``value`` for ``key`` (see :meth:`put`)."""
        self.put(key, value)

    @property
    def nbytes(self) -> int:
        """The estimated bytes held."""
        return self._bytes

    def get(self, key: Hashable, compute: Callable[[], object]) -> object:
        """The value for ``key``: from the cache, else ``compute()``, kept for next time.

        Parameters
        ----------
        key : hashable
            What the value depends on (a scenario: scenarios hash).
        compute : callable
            ``compute() -> value``, called on a miss; an exception passes through and
            nothing is kept.

        Returns
        -------
        object
            The value.
        """
        if key in self._items:
            self.hits += 1
            self._items.move_to_end(key)
            return self._items[key][0]
        self.misses += 1
        value = compute()
        self.put(key, value)
        return value

    def put(self, key: Hashable, value: object) -> None:
        """Keep ``value`` for ``key``, dropping the least recently used values over the bound.

        Parameters
        ----------
        key : hashable
            What the value depends on.
        value : object
            The value; not kept when it alone exceeds the bound.
        """
        self.discard(key)
        size = nbytes(value)
        if size > self.max_bytes:
            return
        self._items[key] = (value, size)
        self._bytes += size
        while self._bytes > self.max_bytes:
            _, (_, dropped) = self._items.popitem(last=False)
            self._bytes -= dropped

    def discard(self, key: Hashable) -> None:
        """Drop the value for ``key``, if held.

        Parameters
        ----------
        key : hashable
            Its key.
        """
        item = self._items.pop(key, None)
        if item is not None:
            self._bytes -= item[1]

    def clear(self) -> None:
        """Drop every value and reset the counters."""
        self._items.clear()
        self._bytes = 0
        self.hits = self.misses = 0


def cache_sizes() -> pd.DataFrame:
    """Every live :class:`ResultCache`: its values, estimated bytes and bound.

    Returns
    -------
    pandas.DataFrame
        One row per cache: ``name``, ``values``, ``bytes``, ``max_bytes``, ``hits``,
        ``misses``.
    """
    rows = [
        {
            "name": c.name,
            "values": len(c),
            "bytes": c.nbytes,
            "max_bytes": c.max_bytes,
            "hits": c.hits,
            "misses": c.misses,
        }
        for c in list(_CACHES)
    ]
    columns = ["name", "values", "bytes", "max_bytes", "hits", "misses"]
    return pd.DataFrame(rows, columns=columns)
