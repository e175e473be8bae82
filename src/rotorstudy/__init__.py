"""rotorstudy: nonlinear vibration of whole aeroengines (rotors, bearings, SFDs, casing, rub)."""
from __future__ import annotations

import hashlib
import os
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

# One BLAS thread: the integrator's matrix-vector products are far too small to
# gain from threads, and OpenBLAS's idle threads spin on the core that the
# other job of `snakemake -j2` needs. Effective only if numpy is not yet
# imported; the Snakefile and the benchmark set it for their processes too.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

try:
    __version__ = version("rotorstudy")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"


#: the subpackages that hold the Numba kernels and everything they call
KERNEL_PACKAGES = ("forces", "solver")


def _source_hash(root: Path | None = None) -> str:
    """Hash of the Python sources of :data:`KERNEL_PACKAGES` under ``root`` (default: this
    package): an edit elsewhere (plots, the CLI) does not recompile the kernels."""
    root = Path(__file__).parent if root is None else Path(root)
    h = hashlib.sha256()
    for path in sorted(p for sub in KERNEL_PACKAGES for p in (root / sub).rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _set_numba_cache_dir() -> None:
    """Keep Numba's compiled kernels in a directory named after the source hash.

    Numba invalidates a cached function only when its own file changes, not
    when a kernel it calls in another file does: an edit of
    ``forces/bearing.py`` would leave ``forces/links.py`` and the integrator
    running the old kernel. A cache directory per source version cannot go
    stale. ``NUMBA_CACHE_DIR`` set by the user wins.
    """
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    os.environ["NUMBA_CACHE_DIR"] = str(base / "rotorstudy" / "numba" / _source_hash())
    import sys

    if "numba" in sys.modules:  # already imported: its config was read at import (else it reads the variable)
        from numba.core import config

        config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]


_set_numba_cache_dir()


def lazy_names(package: str, where: dict):
    """``(__getattr__, __dir__)`` for a package whose names ``where`` (name -> submodule) are
    imported on first use (PEP 562): importing one light submodule of it then imports no other."""
    import sys
    from importlib import import_module

    def __getattr__(name):
        if name in where:
            value = getattr(import_module(f".{where[name]}", package), name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(where))

    return __getattr__, __dir__


def kernels_compiled() -> bool:
    """Whether this checkout's Numba kernels are in the cache already (if not, the first run
    compiles them, which takes about a minute). Numba keeps each source folder's kernels in a
    subfolder named after its absolute path (``<folder>_<sha1 of the path>``,
    numba.core.caching), so another checkout of the same version has its own."""
    cache = Path(os.environ.get("NUMBA_CACHE_DIR", ""))
    solver = os.path.abspath(os.path.join(os.path.dirname(__file__), "solver"))  # as Numba names it
    own = cache / f"solver_{hashlib.sha1(solver.encode()).hexdigest()}"
    return own.is_dir() and any(own.glob("generalized_alpha*.nbi"))

