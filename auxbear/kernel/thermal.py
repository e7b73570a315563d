"""The touchdown bearings' thermal networks in the multi-station kernel (``rotors.thermal``):
per bearing five temperatures (journal, inner race, elements, outer race, housing) at
``off[O_TEMP] + 5 b``, its constants a row of ``THM`` (``THERMAL`` below), and the
clearance they set."""

from numba import njit

from auxbear.kernel import layout as L
from auxbear.kernel.layout import define_slots

THERMAL = (
    ("TH_ON", 1, "1: the bearing has a network; 0: its temperatures stay where they are"),
    ("TH_AMBIENT", 1, "[K]"),
    ("TH_SHARE", 1, "share of the contact's friction heat into the journal [-]"),
    ("TH_GROWTH_J", 1, "alpha_J R_r [m/K]: the journal's radius grows into the clearance"),
    ("TH_GROWTH_I", 1, "alpha_I R_b [m/K]: the race's bore grows away from it"),
    ("TH_C", 5, "capacities [J/K], journal to housing"),
    (
        "TH_G",
        4,
        "link conductances [W/K]: journal-inner race (in contact only) ... outer race-housing",
    ),
    ("TH_CONV", 5, "convection to the ambient [W/K]"),
    ("TH_RAD", 5, "eps A sigma [W/K^4]"),
)
N_NODES = L.THERMAL_BODIES
define_slots(THERMAL, globals(), "N_THERMAL")


@njit(cache=True, _nrt=False, inline="always")
def clearance(THM, c0, b, y, ot):
    """Bearing ``b``'s radial clearance [m] at its temperatures (``c0`` at the ambient;
    ``ot``: the temperatures' offset, -1 where the case has none)."""
    if ot < 0 or THM[b, TH_ON] == 0.0:  # noqa: F821 (defined by define_slots)
        return c0
    o = ot + N_NODES * b
    amb = THM[b, TH_AMBIENT]  # noqa: F821
    return c0 - THM[b, TH_GROWTH_J] * (y[o] - amb) + THM[b, TH_GROWTH_I] * (y[o + 1] - amb)  # noqa: F821


@njit(cache=True, _nrt=False, inline="always")
def heat_rates(THM, b, y, o, friction_power, drag_power, touching, dydt):
    """The rates of bearing ``b``'s five temperatures at ``y[o:o + 5]`` into ``dydt``: the
    friction power split between journal and inner race, the drag's into the elements,
    conduction along the chain (journal to inner race only while ``touching``), convection
    and radiation to the ambient."""
    if THM[b, TH_ON] == 0.0:  # noqa: F821
        for i in range(N_NODES):
            dydt[o + i] = 0.0
        return
    amb = THM[b, TH_AMBIENT]  # noqa: F821
    amb4 = amb * amb * amb * amb
    share = THM[b, TH_SHARE]  # noqa: F821
    gc, cc = TH_G, TH_C  # noqa: F821
    flow = 0.0  # heat from the body before into this one [W]
    for i in range(N_NODES):
        T = y[o + i]
        q = flow
        if i == 0:
            q += share * friction_power
        elif i == 1:
            q += (1.0 - share) * friction_power
        elif i == 2:
            q += drag_power
        if i < N_NODES - 1:
            g = THM[b, gc + i]
            flow = g * (T - y[o + i + 1]) if (i > 0 or touching) else 0.0
            q -= flow
        T4 = T * T * T * T
        q -= THM[b, TH_CONV + i] * (T - amb) + THM[b, TH_RAD + i] * (T4 - amb4)  # noqa: F821
        dydt[o + i] = q / THM[b, cc + i]


@njit(cache=True)
def cooling_rates(THM, b, T, dTdt):
    """The rates of bearing ``b``'s temperatures ``T`` (5,) into ``dTdt`` with no heat input
    and the journal apart from the race (``rotors.cooling``: between drops)."""
    heat_rates(THM, b, T, 0, 0.0, 0.0, False, dTdt)
