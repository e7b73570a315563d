"""auxbear: rotor / auxiliary bearing contact studies for magnetic bearing systems.

The Python interface (``auxbear.api``): ``load_study``, ``run``, ``run_map``,
``run_sample`` and ``open_results``. They are loaded on first use, so ``import auxbear`` (and ``auxbear
--help``) stays instant.
"""

from auxbear.version import __version__

_API = (
    "load_study",
    "run",
    "run_map",
    "run_sample",
    "open_results",
    "Results",
    "MapResults",
    "SampleResults",
    "CaseData",
)
__all__ = ["__version__", *_API]


def __getattr__(name):
    if name in _API:
        from auxbear import api

        return getattr(api, name)
    raise AttributeError(f"module 'auxbear' has no attribute {name!r}")
