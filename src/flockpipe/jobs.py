"""Support for workflow scripts: log redirection and thread count.

Scripts in ``workflow/scripts`` stay thin: they read ``snakemake.*`` and call these helpers and
the library; nothing here reads Snakemake objects itself.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def job(log_path: str | None, threads: int = 1) -> Iterator[logging.Logger]:
    """Send stdout, stderr and logging to ``log_path`` and pin numba to ``threads`` threads."""
    log = logging.getLogger("flockpipe")
    if log_path is None:
        yield log
        return
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w") as fh, contextlib.redirect_stdout(fh), contextlib.redirect_stderr(fh):
        handler = logging.StreamHandler(fh)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
        try:
            import numba

            numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
            yield log
        except BaseException:
            import traceback

            traceback.print_exc(file=fh)
            raise
        finally:
            log.removeHandler(handler)
