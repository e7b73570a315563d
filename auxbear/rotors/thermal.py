"""Heat in a touchdown bearing (``auxiliary_bearings[*].thermal``): a lumped thermal network
of five bodies, their temperatures states of the kernel (``kernel.thermal``), and the
thermal growth of journal and race that changes the clearance.

The bodies, in the order heat flows outwards: the journal sleeve (on the rotor), the inner
race (the ring the journal touches: the paper's ring, or a rolling bearing's inner race),
the rolling elements (or a bushing), the outer race and the housing. Each has a heat
capacity [J/K] and loses heat to the ambient by convection (a conductance [W/K]; none in a
vacuum) and by radiation (emissivity and area: ``eps A sigma (T^4 - T_amb^4)``). Next bodies
are linked by conductances [W/K]; the journal's link to the inner race conducts only while
they touch, and radiation is then the journal's only loss in free flight.

Heat input: the friction power at the contact, ``mu f_c |v_slip|``, split by
``journal_share`` between journal and inner race (a stated rule: half each by default;
the partition between two sliding bodies depends on their thermal properties and the
contact's size, which the point contact does not resolve), and the race's drag power into
the rolling elements. The clearance at the temperatures: ``c = c_0 - alpha_J R_r (T_J -
T_amb) + alpha_I R_b (T_I - T_amb)``: the journal's radius grows into it, the race's bore
away from it (assembled at ambient). A clearance at or below zero has closed: the bearing is
preloaded, outside the point-contact model (its metric says when; the run goes on).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator

_STRICT = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
SIGMA = 5.670374419e-8  # Stefan-Boltzmann [W/(m^2 K^4)]
NODES = ("journal", "inner_race", "elements", "outer_race", "housing")
LINKS = ("journal_inner_race", "inner_race_elements", "elements_outer_race", "outer_race_housing")


class Body(BaseModel):
    """One body of the network."""

    model_config = _STRICT
    capacity: float = Field(gt=0, description="heat capacity m c [J/K]")
    convection: float = Field(0.0, ge=0, description="conductance to the ambient [W/K]; 0: vacuum")
    emissivity: float = Field(0.0, ge=0, le=1, description="[-]")
    area: float = Field(0.0, ge=0, description="radiating area [m^2]")

    @property
    def radiation(self) -> float:
        """``eps A sigma`` [W/K^4]."""
        return self.emissivity * self.area * SIGMA


class Links(BaseModel):
    model_config = _STRICT
    journal_inner_race: float = Field(gt=0, description="[W/K], while in contact")
    inner_race_elements: float = Field(gt=0, description="[W/K]")
    elements_outer_race: float = Field(gt=0, description="[W/K]")
    outer_race_housing: float = Field(gt=0, description="[W/K]")


class Temperatures(BaseModel):
    """Each body's temperature [K]; a body left out starts at the ambient."""

    model_config = _STRICT
    journal: float | None = Field(None, gt=0)
    inner_race: float | None = Field(None, gt=0)
    elements: float | None = Field(None, gt=0)
    outer_race: float | None = Field(None, gt=0)
    housing: float | None = Field(None, gt=0)


class Thermal(BaseModel):
    """A touchdown bearing's thermal network (the module's docstring)."""

    model_config = _STRICT
    ambient: float = Field(293.15, gt=0, description="[K]")
    initial: float | Temperatures | None = Field(
        None, description="the bodies' start [K]: one for all, or per body; default ambient"
    )
    journal: Body
    inner_race: Body
    elements: Body
    outer_race: Body
    housing: Body
    links: Links
    journal_share: float = Field(0.5, ge=0, le=1, description="of the friction heat [-]")
    journal_expansion: float = Field(11.5e-6, ge=0, description="alpha_J [1/K] (steel)")
    race_expansion: float = Field(11.5e-6, ge=0, description="alpha_I [1/K] (steel)")
    temperature_limit: float | None = Field(
        None, gt=0, description="[K]: the metrics give each body's time above it"
    )

    def bodies(self) -> list[Body]:
        return [getattr(self, n) for n in NODES]

    @property
    def start(self) -> tuple[float, ...]:
        """Each body's temperature at the start [K], journal to housing."""
        if self.initial is None or isinstance(self.initial, float | int):
            return (self.ambient if self.initial is None else float(self.initial),) * len(NODES)
        given = (getattr(self.initial, n) for n in NODES)
        return tuple(self.ambient if t is None else t for t in given)

    @model_validator(mode="after")
    def _positive_start(self) -> Thermal:
        if isinstance(self.initial, float | int) and self.initial <= 0:
            raise ValueError(f"initial: {self.initial:g} K is not a temperature; give it in "
                             "kelvin, above 0")  # fmt: skip
        return self
