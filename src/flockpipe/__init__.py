"""flockpipe: multi-level modelling of robot flocks (Baumann & Martinoli, 2023), in Snakemake."""

import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"


def _numba_cache_dir() -> str:
    """A numba cache directory keyed by a hash of every source file of the package.

    Numba invalidates a cached kernel only when the file that defines it changes, not when a
    jitted function it calls (the controller, the sensor, the RNG) changes; keying the whole
    cache by the package's sources makes any code change recompile everything instead of
    silently reusing a stale kernel.
    """
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(here.rglob("*.py")):
        h.update(str(f.relative_to(here)).encode())
        h.update(f.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "flockpipe" / "numba"
    return str(base / h.hexdigest()[:16])


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
    import sys

    if "numba" in sys.modules:  # numba read its config already: make it see the new directory
        from numba.core import config as _numba_config

        _numba_config.reload_config()
