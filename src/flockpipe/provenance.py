"""What produced an artifact: the library code a job runs, the code version, the parameters.

Three questions, each answered here once:

- Which library modules does a workflow script run? :func:`module_closure` follows its
  ``flockpipe`` imports (top-level and inside functions) transitively, and
  :func:`code_fingerprint` hashes their sources. The workflow passes that hash as a rule
  ``params`` value, so editing a module reruns exactly the jobs whose scripts import it.
  Modules that the model loader imports by name (``"flockpipe.models.absolute:simulate"``)
  are named by the caller through ``lazy``.
- Which code wrote a file? :func:`code_version`: package version, git commit (and whether the
  work tree had uncommitted changes), the fingerprint of the whole package; and
  :func:`library_versions`: Python's and those of the libraries that can change a number.
- Do two artifacts agree? :func:`check_params` compares the resolved parameters recorded in a
  source artifact with those of the job that consumes it, and names both files on a mismatch.
  :func:`check_versions` compares the library versions it records with the consumer's own and
  warns, without refusing, where they differ.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.metadata
import logging
import platform
import subprocess
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from flockpipe import __version__

PACKAGE = "flockpipe"
PACKAGE_DIR = Path(__file__).resolve().parent

# Scenario parameters that may differ between a calibration and the job that uses it: each run
# set chooses its own trajectory, k, length, transient and seed, and the motor calibration sets
# motor_gain and the aggregated sensor sigmas (its file is a DAG input of both sides).
PER_RUN_PARAMS = frozenset(
    {
        "trajectory.kind",
        "ks",
        "n_steps",
        "k_start",
        "motor_gain",
        "sensing.range_noise",
        "sensing.bearing_noise",
    }
)


# Distributions whose version can change a number: MuJoCo's contact solver (sub-uM), numpy's and
# SciPy's random streams and optimisers (every model, Gamma's fit, the tests), numba's code
# generation (every kernel), scikit-learn's k-means and Gaussian mixtures (uM-R), pandas and
# pyarrow (every table), Snakemake (which jobs run, with what parameters).
LIBRARIES = ("mujoco", "numpy", "numba", "scipy", "scikit-learn", "pandas", "pyarrow", "snakemake")

# The metadata key under which an artifact records {"python": ..., library: version or None}.
VERSIONS_KEY = "versions"


class ProvenanceError(ValueError):
    """An input artifact was produced with parameters that contradict its consumer's."""


# --- code ------------------------------------------------------------------------------------


def _module_file(name: str, package_dir: Path) -> Path | None:
    """The source file of module ``name`` (``flockpipe.x.y``) under ``package_dir``, or None."""
    parts = name.split(".")
    if parts[0] != PACKAGE:
        return None
    base = package_dir.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _module_name(path: Path, package_dir: Path) -> str:
    rel = path.relative_to(package_dir).with_suffix("")
    parts = [PACKAGE, *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_names(source: str, current: str | None, is_package: bool) -> set[str]:
    """Module names a source imports anywhere (functions included), relative ones resolved."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                if current is None:
                    continue
                anchor = current.split(".")
                anchor = anchor[: len(anchor) - node.level + (1 if is_package else 0)]
                base = ".".join([*anchor, base] if base else anchor)
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def _closure(starts: list[tuple[str | None, Path]], package_dir: Path) -> set[Path]:
    """Library files reached from ``starts`` ((module name or None for a script, file))."""
    seen: set[Path] = set()
    todo = list(starts)
    while todo:
        current, path = todo.pop()
        if current is not None:
            if path in seen:
                continue
            seen.add(path)
        is_package = path.name == "__init__.py"
        for name in _imported_names(path.read_text(), current, is_package):
            parts = name.split(".")
            for i in range(1, len(parts) + 1):
                found = _module_file(".".join(parts[:i]), package_dir)
                if found is not None and found not in seen:
                    todo.append((_module_name(found, package_dir), found))
    return seen


def module_closure(
    script: str | Path, lazy: Iterable[str] = (), package_dir: Path = PACKAGE_DIR
) -> list[Path]:
    """Every ``flockpipe`` source file that running ``script`` imports, transitively.

    Importing ``flockpipe.a.b`` runs ``flockpipe/__init__.py`` and ``flockpipe/a/__init__.py``
    too, so those count. ``lazy`` names modules (``"flockpipe.models.absolute"``) that the
    model loader (:mod:`flockpipe.models.loader`) imports by name at run time: they count
    when the script reaches the loader. Returns the files sorted.
    """
    seen = _closure([(None, Path(script))], package_dir)
    if package_dir / "models" / "loader.py" in seen:
        starts = [(n, f) for n in sorted(set(lazy)) if (f := _module_file(n, package_dir))]
        seen |= _closure(starts, package_dir)
    return sorted(seen)


def fingerprint_files(files: Iterable[Path], package_dir: Path = PACKAGE_DIR) -> str:
    """SHA-256 (16 hex) of the files' paths relative to ``package_dir`` and their contents."""
    h = hashlib.sha256()
    for f in sorted(files):
        h.update(str(f.relative_to(package_dir)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def code_fingerprint(
    script: str | Path, lazy: Iterable[str] = (), package_dir: Path = PACKAGE_DIR
) -> str:
    """Fingerprint of the library code that ``script`` runs (:func:`module_closure`)."""
    return _fingerprint(str(script), tuple(sorted(lazy)), package_dir)


@functools.lru_cache(maxsize=256)
def _fingerprint(script: str, lazy: tuple[str, ...], package_dir: Path) -> str:
    return fingerprint_files(module_closure(script, lazy, package_dir), package_dir)


@functools.lru_cache(maxsize=1)
def code_version() -> dict[str, Any]:
    """The code that is running: package version, git commit and dirty flag where the package
    lies in a git work tree (None otherwise), fingerprint of every package source file."""
    commit, dirty = None, None
    try:
        git = ["git", "-C", str(PACKAGE_DIR)]
        out = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True)
        if out.returncode == 0:
            commit = out.stdout.strip()
            status = subprocess.run(
                [*git, "status", "--porcelain", "--untracked-files=no", "--", "."],
                capture_output=True,
                text=True,
            )
            dirty = bool(status.stdout.strip()) if status.returncode == 0 else None
    except OSError:  # no git on this machine
        pass
    return {
        "flockpipe_version": __version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "code_fingerprint": fingerprint_files(PACKAGE_DIR.rglob("*.py")),
    }


@functools.lru_cache(maxsize=1)
def library_versions() -> dict[str, str | None]:
    """``{"python": "3.11.7", "mujoco": ..., "numpy": ..., ...}``: the running Python and the
    installed version of each of :data:`LIBRARIES` (from ``importlib.metadata``; None for one
    that is not installed)."""
    versions: dict[str, str | None] = {"python": platform.python_version()}
    for name in LIBRARIES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def version_label(version: str | None) -> str:
    """A recorded version as a reader sees it: ``"not installed"`` for None."""
    return "not installed" if version is None else str(version)


def version_differences(
    a: Mapping[str, str | None], b: Mapping[str, str | None]
) -> list[tuple[str, str | None, str | None]]:
    """``(name, version in a, version in b)`` for every name that both record, with different
    versions, in the order of ``a``. A name only one side records is unknown on the other and
    is not a difference."""
    return [(name, a[name], b[name]) for name in a if name in b and a[name] != b[name]]


def check_versions(
    source_meta: Mapping[str, Any], source: str | Path, log: logging.Logger | None = None
) -> list[tuple[str, str | None, str | None]]:
    """Warn where ``source`` was made with other versions than this process runs; never refuse.

    Writes one warning line on ``log`` (the ``flockpipe`` logger, which a job's log receives:
    :func:`flockpipe.jobs.job`) naming the file and, for each library (or Python) that moved,
    both versions. A source that records no versions (written before they were recorded) is
    read as it is, with one info line saying that its versions are unknown. Returns the
    differences, ``(name, recorded, running)``.
    """
    log = log or logging.getLogger(PACKAGE)
    recorded = source_meta.get(VERSIONS_KEY)
    if recorded is None:
        log.info(
            "%s: records no library versions, so they cannot be compared with this job's", source
        )
        return []
    diffs = version_differences(recorded, library_versions())
    if diffs:
        moved = ", ".join(
            f"{name} {version_label(then)} (this job: {version_label(now)})"
            for name, then, now in diffs
        )
        log.warning("%s was made with %s; its numbers may differ from a rerun here", source, moved)
    return diffs


# --- parameters --------------------------------------------------------------------------------


def shared_params(metas: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """The recorded ``params`` on which every one of ``metas`` agrees (a calibration table built
    from several runs records these: e.g. D and eps, not the trajectory)."""
    common: dict[str, Any] | None = None
    for meta in metas:
        params = dict(meta.get("params") or {})
        if common is None:
            common = params
        else:
            common = {k: v for k, v in common.items() if k in params and params[k] == v}
    return common or {}


def check_params(
    source_meta: Mapping[str, Any],
    source: str | Path,
    own: Mapping[str, Any],
    consumer: str | Path,
    ignore: Iterable[str] = PER_RUN_PARAMS,
) -> None:
    """Refuse a source artifact whose recorded ``params`` contradict ``own`` (the consumer's).

    Every key both sides have is compared, except ``ignore``. A source that records no params
    (written before they were recorded) is refused too: its parameters are unknown.
    """
    recorded = source_meta.get("params")
    if recorded is None:
        raise ProvenanceError(
            f"{source}: records no parameters, so {consumer} cannot check that it was made "
            "with its own; regenerate it"
        )
    skip = set(ignore)
    for key in sorted(set(recorded) & set(own) - skip):
        if not _same(recorded[key], own[key]):
            raise ProvenanceError(
                f"{source} was made with {key} = {recorded[key]!r}, but {consumer} uses "
                f"{key} = {own[key]!r}; regenerate {source} or use matching parameters"
            )


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b
