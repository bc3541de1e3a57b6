"""The app's caches, bounded by the bytes they hold rather than by their number of entries.

``st.cache_data(max_entries=n)`` bounds how many results a cache keeps, not how much
memory: 512 feature matrices of a 10,000-state maze at d = 200 are 8 GB.  A
:func:`bounded` cache counts the bytes of every result it keeps (:func:`nbytes`: the
NumPy and SciPy buffers, the containers and objects that hold them, the cells of a
closure) and evicts the least recently used results until the total is within its own
``max_bytes``; a result larger than that is returned and not kept.  Every cache is
listed in :data:`CACHES`, so the memory all of them can hold is
:func:`total_max_bytes` (README, "Size limits").

Like Streamlit's caches: one store per process shared by every session, keyed by the
arguments (hashable ones: an :class:`~appkit.ui.EnvChoice`, a spec, numbers, strings),
exceptions are not cached (``st.stop`` and ``InputError`` pass through), and with
``copy=True`` (as ``st.cache_data``) each caller gets its own deep copy, with
``copy=False`` (as ``st.cache_resource``) the stored object itself.  Unlike them, a
cached function's Streamlit elements are not replayed on a hit: the wrappers draw only
progress bars that they empty before returning.  Two sessions asking for the same
missing result compute it once: the second waits for the first.
"""

from __future__ import annotations

import copy as copy_module
import functools
import inspect
import sys
import threading
import types
from collections import OrderedDict
from typing import Callable

import numpy as np

#: Bytes of an ndarray object without its buffer.
_ARRAY_HEADER = sys.getsizeof(np.empty(0))
#: Every bounded cache of the app, by name.
CACHES: dict[str, "ByteLRU"] = {}


def nbytes(obj, _seen: set | None = None) -> int:
    """Bytes held by ``obj``: array buffers (a view counts its base once), containers and
    their items, objects' attributes, a closure's cells; shared parts are counted once.

    Modules, classes and a function's globals are not the result's own memory and are
    not followed.
    """
    seen = set() if _seen is None else _seen
    if id(obj) in seen:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        root = obj
        while isinstance(root.base, np.ndarray):
            root = root.base
        return _ARRAY_HEADER + (obj.nbytes if root is obj else nbytes(root, seen))
    if isinstance(obj, (str, bytes, bytearray, int, float, complex, bool, type(None))):
        return sys.getsizeof(obj)
    if isinstance(obj, (types.ModuleType, type)):
        return 0
    if isinstance(obj, dict):
        return sys.getsizeof(obj) + sum(nbytes(k, seen) + nbytes(v, seen) for k, v in obj.items())
    if isinstance(obj, (list, tuple, set, frozenset)):
        return sys.getsizeof(obj) + sum(nbytes(v, seen) for v in obj)
    if isinstance(obj, functools.partial):
        return sys.getsizeof(obj) + nbytes((obj.func, obj.args, obj.keywords), seen)
    if isinstance(obj, types.FunctionType):
        cells = tuple(c.cell_contents for c in obj.__closure__ or () if _filled(c))
        return sys.getsizeof(obj) + nbytes((cells, obj.__defaults__, obj.__kwdefaults__), seen)
    if isinstance(obj, types.MethodType):
        return sys.getsizeof(obj) + nbytes((obj.__self__, obj.__func__), seen)
    if all(hasattr(obj, a) for a in ("L", "U", "perm_r", "perm_c")):  # scipy's SuperLU factor
        return sys.getsizeof(obj) + nbytes((obj.L, obj.U, obj.perm_r, obj.perm_c), seen)
    size = sys.getsizeof(obj)
    if hasattr(obj, "__dict__"):
        size += nbytes(vars(obj), seen)
    for name in getattr(type(obj), "__slots__", ()):
        if hasattr(obj, name):
            size += nbytes(getattr(obj, name), seen)
    return size


def _filled(cell) -> bool:
    try:
        cell.cell_contents
    except ValueError:  # an empty cell (a name assigned after the closure was made)
        return False
    return True


class ByteLRU:
    """A least-recently-used store whose kept results total at most ``max_bytes``."""

    def __init__(self, name: str, max_bytes: int):
        self.name, self.max_bytes = name, int(max_bytes)
        self.bytes = 0
        self._entries: OrderedDict = OrderedDict()   # key -> (value, size)
        self._lock = threading.Lock()
        self._computing: dict = {}                    # key -> the lock its first caller holds

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key) -> bool:
        return key in self._entries

    def get_or_compute(self, key, compute: Callable[[], object]):
        """The kept result of ``key``, or ``compute()`` kept when it fits."""
        while True:
            with self._lock:
                if key in self._entries:
                    self._entries.move_to_end(key)
                    return self._entries[key][0]
                wait = self._computing.get(key)
                if wait is None:
                    mine = self._computing[key] = threading.Lock()
                    mine.acquire()
                    break
            with wait:  # another session computes it: wait, then look again (it may have failed)
                pass
        try:
            value = compute()
            self.put(key, value)
            return value
        finally:
            with self._lock:
                del self._computing[key]
            mine.release()

    def put(self, key, value) -> bool:
        """Keep ``value`` under ``key``, evicting the oldest results; False when it is too large."""
        size = nbytes(value)
        with self._lock:
            if key in self._entries:
                self.bytes -= self._entries.pop(key)[1]
            if size > self.max_bytes:
                return False
            while self.bytes + size > self.max_bytes:
                self.bytes -= self._entries.popitem(last=False)[1][1]
            self._entries[key] = (value, size)
            self.bytes += size
            return True

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()
            self.bytes = 0


def bounded(max_bytes: int, copy: bool = True, name: str | None = None):
    """Decorator: cache ``fn``'s results in a :class:`ByteLRU` of ``max_bytes``.

    The key is the call's arguments bound to ``fn``'s signature with its defaults, so
    ``f(x)`` and ``f(x, view="episodes")`` share an entry when that is the default.  The
    wrapper has ``.cache`` (the store), ``.key(*args, **kwargs)`` and ``.clear()``.
    """
    def decorate(fn):
        signature = inspect.signature(fn)
        store = ByteLRU(name or f"{fn.__module__}.{fn.__qualname__}", max_bytes)
        CACHES[store.name] = store

        def key(*args, **kwargs):
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            return tuple(bound.arguments.items())

        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            value = store.get_or_compute(key(*args, **kwargs), lambda: fn(*args, **kwargs))
            return copy_module.deepcopy(value) if copy else value

        wrapper.cache, wrapper.key, wrapper.clear = store, key, store.clear
        return wrapper

    return decorate


def total_max_bytes() -> int:
    """The most memory every cache of the app together can hold (README, "Size limits")."""
    return sum(c.max_bytes for c in CACHES.values())


MB = 2**20
