"""Memo of a model's per-run setup (probabilities, tables, provenance), keyed by its arguments.

uM-C and the mean-field model run in microseconds to a few hundred of them, and the Python work
before a run (checking k, reading the calibration, N_ngb, the provenance) took as long as the
mean-field run itself. A :class:`SetupMemo` does that work once per argument set. Arguments are
frozen into the key (:func:`frozen`): a calibration file by path, modification time and size,
so a rewritten file is read again; an array by its bytes; the scenario by identity (the memo
holds it, so its id cannot be reused; an equal copy only misses). Arguments with no frozen form
(a DataFrame) bypass the memo.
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
    At most ``kept`` setups are held; the oldest goes first. ``build`` must be a pure function of
    its arguments (and of the files they name) and its result must not be changed by callers.
    """

    def __init__(self, build: Callable[..., Any], kept: int = 64) -> None:
        self._build = build
        self._kept = kept
        self._memo: dict[tuple, tuple[Any, Any]] = {}

    def __call__(self, scenario: Any, *args: Any, **options: Any) -> Any:
        try:
            key = (id(scenario), frozen(args), frozen(options, paths=True))
            found = self._memo.get(key)
        except TypeError:
            return self._build(scenario, *args, **options)
        if found is not None and found[0] is scenario:
            return found[1]
        made = self._build(scenario, *args, **options)
        if len(self._memo) >= self._kept:
            del self._memo[next(iter(self._memo))]
        self._memo[key] = (scenario, made)
        return made

    def clear(self) -> None:
        """Forget every setup."""
        self._memo.clear()
