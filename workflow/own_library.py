"""Make a workflow run the flockpipe library of its own repository.

Imported by the Snakefile before anything else: the repository's ``src/`` goes first on the
import path of the Snakemake process and, through ``PYTHONPATH``, of every job it starts, so
that a clone runs (and fingerprints) its own code even when ``pip install -e`` points at
another clone.
"""

import os
import sys
from pathlib import Path


def use_own_library(basedir: str):
    """Put ``basedir/src`` first on the import path; return the imported ``flockpipe``.

    Raises RuntimeError when the library is missing there, or when a ``flockpipe`` from
    elsewhere was imported into this process already.
    """
    # resolved: a linked src/ imports (and numba-caches) the files it points at
    library = (Path(basedir) / "src").resolve()
    if not (library / "flockpipe" / "__init__.py").is_file():
        raise RuntimeError(
            f"this workflow runs the flockpipe library at {library}, which is missing"
        )
    sys.path.insert(0, str(library))
    paths = os.environ.get("PYTHONPATH", "").split(os.pathsep)
    if str(library) not in paths:
        os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(library), *paths) if p)
    import flockpipe

    where = Path(flockpipe.__file__).resolve().parent
    if not where.is_relative_to(library.resolve()):
        raise RuntimeError(
            f"the flockpipe imported here is {where}, another checkout's; this workflow runs "
            f"the one at {library} (start snakemake in a fresh process)"
        )
    return flockpipe
