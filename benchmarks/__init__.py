"""Benchmarks, outside the product package: ``python -m benchmarks`` (``make bench``).
``reference_rhs`` is the plain-numpy right-hand side that scipy's integrators and the tests
use as an independent implementation; ``cyrk_rhs`` the same for CyRK."""
