"""Array indices without numba's negative-index wraparound.

numba wraps a negative signed index around (``a[-1]`` is the last element), so every access whose
index LLVM cannot prove non-negative (an index read from an array, a loop that starts at a value
read from memory, an offset plus a count) carries a compare and a select, which also keeps a
loop from being vectorised. An unsigned index skips the test (numba/numba#929). In uM-A's
neighbour loop the signed indices would take about 40 % of the loop's time.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(inline="always")
def ix(i):
    """``i`` as an unsigned array index, for indices known to be >= 0 (a negative one would
    address memory outside the array instead of counting from its end)."""
    return np.uint64(i)
