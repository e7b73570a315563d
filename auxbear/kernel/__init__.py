"""The Numba kernels: force laws, right-hand side and integrators.

Rules for every module in this package:

- ``@njit(cache=True)`` throughout, so each process compiles once and later runs load the
  cache; float64 arrays and scalars only, no Python objects, no allocation in hot loops.
  Functions called on every stage that never allocate (``rhs``, ``runge_kutta.rk_stages``)
  add ``_nrt=False``: Numba then does not reference-count their array arguments on each
  call (atomic instructions; RK4 measured 1.4 times faster without them).
- ``fastmath`` is off: the kernels must give the same bits for the same inputs in every
  process (results are identical for any worker count), and the contact law's inversion
  relies on IEEE behaviour near its branch point.
- Kernels never raise: they return a status code (``layout.STATUS_*``) and the Python
  wrapper turns it into a recorded outcome with a reason.

Numba's cache checks only the source file of the function it caches, not the functions and
constants it uses from other modules: after an edit of ``rhs.py`` alone, a cached
``integrate_rk4`` would still run the old right-hand side. So the cache directory is keyed
by a hash of every source file of this package (unless ``NUMBA_CACHE_DIR`` is set), in a
folder ``_cache_root`` chooses: beside the sources where this user may write there, else in
the user's cache folder.

This ``__init__`` imports only the standard library, so ``auxbear.kernel.layout`` stays
cheap to import.
"""

import hashlib
import os
import sys
from pathlib import Path


def _key_numba_cache() -> None:
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for source in sorted(here.glob("*.py")):
        digest.update(source.name.encode() + source.read_bytes())
    cache = _cache_root(here) / f"numba-{digest.hexdigest()[:16]}"
    os.environ["NUMBA_CACHE_DIR"] = str(cache)  # read by numba at import, and by workers
    if "numba" in sys.modules:  # numba already imported: tell its live configuration
        sys.modules["numba"].config.CACHE_DIR = str(cache)


def _cache_root(here: Path) -> Path:
    """Where the compiled kernels go: ``AUXBEAR_CACHE_DIR`` if set; else beside the sources
    (a checkout, or an install this user may write); else, for an install in a read-only
    site-packages, the user's cache folder (``$XDG_CACHE_HOME/auxbear``, or
    ``~/.cache/auxbear``)."""
    if os.environ.get("AUXBEAR_CACHE_DIR"):
        return Path(os.environ["AUXBEAR_CACHE_DIR"])
    beside = here / "__pycache__"
    if os.access(beside if beside.exists() else here, os.W_OK):
        return beside
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "auxbear"


_key_numba_cache()
