"""Support for workflow scripts: log redirection, thread count, code fingerprints.

Scripts in ``workflow/scripts`` stay thin: they read ``snakemake.*`` and call these helpers and
the library; nothing here reads Snakemake objects itself.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import sys
from collections.abc import Iterator
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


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


def code_fingerprint(*modules: str) -> str:
    """SHA-256 (16 hex) of the named source files of the package, e.g. ``"models/absolute.py"``.

    Rules pass it as a param, so Snakemake's params rerun trigger reruns a job when the code it
    depends on changes (Snakemake itself does not watch installed packages).
    """
    h = hashlib.sha256()
    for mod in sorted(modules):
        path = PACKAGE_DIR / mod
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for f in files:
            h.update(str(f.relative_to(PACKAGE_DIR)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


# Options that let each model run without calibration artifacts (only to compile its kernels).
WARM_OPTIONS: dict[str, dict] = {
    "mmc-recorded": {"p": [0.1, 0.1, 0.1, 0.1]},
    "mmc-geometric": {"p": [0.1, 0.1, 0.1, 0.1]},
    "meanfield": {"p": [0.1, 0.1, 0.1, 0.1]},
}
# Models whose kernels need an artifact even to compile; they compile in their first job.
NOT_WARMED = ("mmr-gmm",)


def warm_kernels(names: list[str]) -> None:
    """Compile the numba kernels of the named models once, filling the shared on-disk cache."""
    from flockpipe.registry import model_function
    from flockpipe.scenario import Scenario

    scen = Scenario().with_(n_steps=2)
    for name in names:
        if name in NOT_WARMED:
            continue
        model_function(name)(scen, 4, 1, 0, record_traj=False, **WARM_OPTIONS.get(name, {}))
        print(f"warm: {name}", file=sys.stderr)
