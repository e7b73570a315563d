"""The touchdown bearings' thermal networks between two drops: the rotor levitated, the
journal apart from the race, no heat input; each body cools by conduction along the chain,
convection and radiation (``kernel.thermal.heat_rates``, the kernel's own rates).

Integrated with scipy's LSODA (the network is stiff where a small body sits beside a large
one) at rtol 1e-10; tested against the closed form ``T_amb + expm(M t)(T0 - T_amb)`` of a
network without radiation (``tests/test_drop_sequence.py``).
"""

from __future__ import annotations

import numpy as np

RTOL, ATOL = 1e-10, 1e-9  # [-], [K]


def cool(model, temperatures: np.ndarray, duration: float) -> np.ndarray:
    """Every bearing's five temperatures (na, 5) [K] after ``duration`` [s] apart from
    contact, from ``temperatures`` (na, 5); a bearing without a network keeps its row."""
    from scipy.integrate import solve_ivp

    from auxbear.kernel.thermal import cooling_rates
    from auxbear.rotors.model import thermal_rows

    THM = thermal_rows(model)
    out = np.array(temperatures, dtype=float)
    if duration <= 0.0:
        return out
    for b, a in enumerate(model.system.auxiliary_bearings):
        if a.thermal is None:
            continue

        def rates(_t, T, b=b):
            dT = np.empty(5)
            cooling_rates(THM, b, np.ascontiguousarray(T), dT)
            return dT

        sol = solve_ivp(rates, (0.0, duration), out[b], method="LSODA", rtol=RTOL, atol=ATOL)
        if not sol.success:  # pragma: no cover (LSODA on five smooth equations)
            raise RuntimeError(f"cooling of bearing {a.name}: {sol.message}")
        out[b] = sol.y[:, -1]
    return out
