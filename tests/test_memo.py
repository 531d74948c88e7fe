"""The setup memo of the microsecond models: keys that follow file and array contents."""

import os

import numpy as np
import pandas as pd
import pytest

from flockpipe.memo import SetupMemo, frozen


def test_frozen_keys_follow_contents(tmp_path):
    path = tmp_path / "table.parquet"
    path.write_bytes(b"one")
    before = frozen({"transitions": str(path)}, paths=True)
    path.write_bytes(b"three")
    os.utime(path, ns=(1, 1))
    assert frozen({"transitions": str(path)}, paths=True) != before
    assert frozen({"transitions": path}, paths=True)[0][1][0] == "file"  # a Path too
    assert frozen("recorded") == "recorded"  # names outside options are not files
    assert frozen({"x": "no/such/file"}, paths=True) == (("x", ("text", "no/such/file")),)
    a = np.array([0.1, 0.2])
    assert frozen(a) == frozen(a.copy()) and frozen(a) != frozen(a[::-1].copy())
    assert frozen([1, [2.0, a]]) == (1, (2.0, frozen(a)))
    with pytest.raises(TypeError):
        frozen(pd.DataFrame({"p": [0.1]}))


def test_setup_memo_builds_once_per_argument_set():
    calls = []

    def build(scenario, n, **options):
        calls.append((scenario, n, options))
        return len(calls)

    memo = SetupMemo(build, kept=2)
    scen, other = ("scenario",), tuple(["scenario"])  # equal, not identical
    assert scen == other and scen is not other
    assert memo(scen, 4, p=[0.1]) == 1
    assert memo(scen, 4, p=[0.1]) == 1
    assert memo(other, 4, p=[0.1]) == 1  # found by value
    assert memo(scen, 4, p=[0.2]) == 2
    assert memo(scen, 5, p=[0.2]) == 3
    assert memo(scen, 4, p=[0.1]) == 4  # the oldest went out (kept = 2)
    table = pd.DataFrame({"p": [0.1]})
    assert memo(scen, 4, transitions=table) == 5  # cannot be frozen: built every time
    assert memo(scen, 4, transitions=table) == 6
    assert memo([1], 4) == 7  # nor can an unhashable scenario
    assert memo([1], 4) == 8
    memo.clear()
    assert memo(scen, 4, p=[0.2]) == 9
