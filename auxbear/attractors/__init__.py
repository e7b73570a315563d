"""Attractors: periodic orbits, their Floquet stability, continuation, asymptotic classes.

- ``periodic``:      the case as a periodically forced system from a start time on (its
                     stroboscopic map over whole periods, through ``kernel.flow``).
- ``shooting``:      Newton shooting for a fixed point of that map; the monodromy matrix.
- ``floquet``:       multipliers, the trivial ones, stability, growth rate, escape time.
- ``continuation``:  pseudo-arclength continuation of an orbit over a study path.
- ``asymptotic``:    the class a trajectory ends in, from its orbit's stability.
"""
