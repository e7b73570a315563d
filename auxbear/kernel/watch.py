"""What a running trajectory tells whoever watches it, and how it is asked to stop: a small
array ``watch`` (``layout.WATCH`` slots) that the drivers write every ``EVERY`` steps, the run's
time and spin speed, and read, the stop request. The drivers release the GIL
(``nogil=True``), so a Python thread can read it while the kernel runs
(``execution.watch``): the progress of an hour-long drop, and Ctrl-C honoured within one
report's worth of steps, with the work done until then kept.

Reading ``W_STOP`` after the kernel's own stores is a plain load: nothing the loop writes
is known not to alias it, so the compiler keeps the load in the loop.
"""

from numba import njit

from auxbear.kernel.layout import W_SPIN, W_STOP, W_TIME
from auxbear.kernel.systems import spin_speed

EVERY = 2048  # steps between reports: ~1 ms of an adaptive step's work, a 1e-3 share of it


@njit(cache=True, _nrt=False)
def report(watch, system, t, y):
    """The run's time and spin into ``watch``; True where the watcher asks it to stop."""
    watch[W_TIME] = t
    watch[W_SPIN] = spin_speed(system, y)
    return watch[W_STOP] != 0.0
