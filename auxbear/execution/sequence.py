"""Repeated drop tests (a study's ``sequence``): the cases run in the order written, each
starting with its touchdown bearings at the temperatures where the case before ended, cooled
for ``sequence.cooling`` seconds with the journal apart (``rotors.cooling``). Everything
else about a case is its own, so three drops of one case written three times are three
qualification drops of one bearing.

A case's start and final temperatures are in its metrics (``<bearing>.start_temperature_
<body>``, ``final_temperature_<body>``) and its ``cooling_before`` [s], so the file says
what each drop started from, and ``--resume`` carries them on from a saved case.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from auxbear.errors import StudyError
from auxbear.kernel import station_layout as SL
from auxbear.rotors.thermal import NODES


def check(loaded, cases) -> None:
    """Refuse, in one line, a sequence with nothing to carry."""
    where = f"{loaded.source}: sequence"
    for case in cases:
        st = case.stations
        if st is None or not any(a.thermal for a in st.model.system.auxiliary_bearings):
            raise StudyError(f"{where}: case '{case.name}' has no touchdown bearing with a "
                             "thermal network to carry from one drop to the next; give its "
                             "auxiliary bearings a thermal: block, or drop sequence:")  # fmt: skip
    names = {tuple((a.name, a.thermal is not None)
                   for a in c.stations.model.system.auxiliary_bearings) for c in cases}  # fmt: skip
    if len(names) > 1:
        raise StudyError(f"{where}: the cases' auxiliary bearings or their thermal networks "
                         f"differ ({sorted(names)}); a sequence carries each bearing's "
                         "temperatures to the same bearing, network to network")  # fmt: skip


def final_temperatures(case, metrics: dict) -> np.ndarray:
    """(na, 5) [K]: where ``case`` left each bearing's bodies (nan: no network)."""
    bearings = case.stations.model.system.auxiliary_bearings
    return np.array([[metrics.get(f"{a.name}.final_temperature_{n}", np.nan) for n in NODES]
                     for a in bearings])  # fmt: skip


def carried(case, previous: dict, cooling: float):
    """``case`` starting where the case before ended (``previous``: its metrics), cooled for
    ``cooling`` [s]. Refused if that case did not finish (its temperatures are unknown)."""
    from auxbear.execution.levitated import with_levitated_start
    from auxbear.rotors.cooling import cool

    case = with_levitated_start(case)  # first: the orbit it finds has the case's own start
    model = case.stations.model
    start = final_temperatures(case, previous)
    hot = [a.thermal is not None for a in model.system.auxiliary_bearings]
    if np.isnan(start[hot]).any():
        raise StudyError(f"sequence: the case before '{case.name}' did not run to its end "
                         f"({previous.get('outcome', 'failed')}), so its bearings' "
                         "temperatures are unknown; the sequence stops here")  # fmt: skip
    cooled = cool(model, np.where(np.isnan(start), 0.0, start), cooling)
    y0 = case.y0.copy()
    ot = int(model.offsets()[SL.O_TEMP])
    for b, h in enumerate(hot):
        if h:
            y0[ot + 5 * b : ot + 5 * b + 5] = cooled[b]
    return dataclasses.replace(case, y0=y0)
