"""The Numba kernels: force laws, right-hand side and integrators.

Rules for every module in this package:

- ``@njit(cache=True)`` throughout, so each process compiles once and later runs load the
  cache; float64 arrays and scalars only, no Python objects, no allocation in hot loops.
- ``fastmath`` is off: the kernels must give the same bits for the same inputs in every
  process (results are identical for any worker count), and the contact law's inversion
  relies on IEEE behaviour near its branch point.
- Kernels never raise: they return a status code (``layout.STATUS_*``) and the Python
  wrapper turns it into a recorded outcome with a reason.

This ``__init__`` imports nothing, so ``auxbear.kernel.layout`` stays cheap to import.
"""
