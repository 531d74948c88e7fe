"""Memo of a model's per-run setup (probabilities, tables, provenance), keyed by its arguments.

uM-C and the mean-field model run in microseconds to a few hundred of them, and the Python work
before a run (checking k, reading the calibration, N_ngb, the provenance) took as long as the
mean-field run itself. A :class:`SetupMemo` does that work once per argument set. Arguments are
frozen into the key (:func:`frozen`): a calibration file by path, modification time and size,
so a rewritten file is read again; an array by its bytes; the scenario by identity, then by
value (the memo holds it, so its id cannot be reused). Arguments with no frozen form (a
DataFrame) bypass the memo.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np


def frozen(value: Any, paths: bool = False) -> Any:
    """A hashable stand-in for ``value`` that changes when its content does; TypeError if none.

    With ``paths`` a string or path names a file (key: path, modification time, size); a
    name that does not exist stays a string.
    """
    if not paths:
        try:
            hash(value)  # a hashable value (numbers, names, tuples of them) is its own key
            return value
        except TypeError:
            pass
    elif value is None or type(value) in (int, float, bool):
        return value
    if isinstance(value, str) or hasattr(value, "__fspath__"):
        try:
            st = os.stat(value)
        except OSError:
            return ("text", os.fspath(value))
        return ("file", os.fspath(value), st.st_mtime_ns, st.st_size)
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, (list, tuple)):
        return tuple(frozen(v, paths) for v in value)
    if isinstance(value, dict):  # keyword order is part of the key: another order only misses
        return tuple((k, frozen(v, paths)) for k, v in value.items())
    hash(value)
    return value


class SetupMemo:
    """``memo(scenario, *args, **options)`` = ``build(scenario, *args, **options)``, memoised.

    The strings of ``options`` name files (calibration tables); those of ``args`` are names.
    A scenario is looked up by identity first (no hashing of its many fields), then by value,
    so an equal copy finds the setup too. At most ``kept`` setups are held; the oldest goes
    first. ``build`` must be a pure function of its arguments (and of the files they name) and
    its result must not be changed by callers.
    """

    def __init__(self, build: Callable[..., Any], kept: int = 64) -> None:
        self._build = build
        self._kept = kept
        self._by_id: dict[tuple, tuple[Any, Any]] = {}  # (id, args): (scenario, setup)
        self._by_value: dict[tuple, Any] = {}  # (scenario, args): setup

    def __call__(self, scenario: Any, *args: Any, **options: Any) -> Any:
        try:
            rest = (frozen(args), frozen(options, paths=True))
            found = self._by_id.get((id(scenario), *rest))
            if found is not None and found[0] is scenario:
                return found[1]
            made = self._by_value.get((scenario, *rest))
        except TypeError:  # an argument, or the scenario, has no hashable form
            return self._build(scenario, *args, **options)
        if made is None:
            made = self._build(scenario, *args, **options)
            _put(self._by_value, (scenario, *rest), made, self._kept)
        _put(self._by_id, (id(scenario), *rest), (scenario, made), self._kept)
        return made

    def clear(self) -> None:
        """Forget every setup."""
        self._by_id.clear()
        self._by_value.clear()


def _put(memo: dict, key: tuple, value: Any, kept: int) -> None:
    """memo[key] = value, the oldest entry going first once ``kept`` are held."""
    if key not in memo and len(memo) >= kept:
        del memo[next(iter(memo))]
    memo[key] = value
