"""The class a trajectory ends in: a rub is an attractor only if its periodic orbit is.

``settle`` takes a trajectory classed by its final window (``outcome_at_t_end``, what the
paper's 0.2 s figures show) and checks a ``persistent_rub`` against its periodic orbit, shot
from the final state:

- orbit found, stable, and the trajectory within ESCAPE_RADIUS of it (its linear
  neighbourhood, where the deviation decays as the multipliers say): ``persistent_rub``,
  an attractor;
- orbit found and unstable: ``transient_rub``, with its growth rate and the escape-time
  estimate. Where the case's horizon is ``asymptotic`` (the default) the trajectory is then
  followed on from t_end (the early exit ends it once it has recovered) until it has gone
  somewhere, at most to ``asymptotic_limit``: ``destination`` and ``rub_end_time`` (its last
  contact) say where and when. Where many cases share the system (``manifold_reuse``) the
  destination comes from the orbit's unstable manifold, and the case leaves the follow-on
  to its caller (``defer_follow_on``: ``follow_on`` in a map's or sample's parent, so that
  each manifold is built once). At horizon ``t_end`` it is not followed;
- no orbit found near the rub: ``unresolved``;
- a supervised rub is checked on the system with each supervisor as it stood at the end
  (no longer deciding: ``rub_check``), and followed on with the supervisors live;
- the system is not periodic (a detuned orbit, a supervisor that would switch):
  the rub cannot be checked and keeps ``persistent_rub`` with that reason
  (``orbit_converged`` false).

Other classes are asymptotic already: a recovery's final window is contact-free and the
levitated orbit is stable (the early exit's recovery rule bounds its decaying transient).

The early exit's rub rule (ten revolutions of steady mean force) is only a candidate: a run
it stopped is accepted only if the orbit check makes the rub an attractor, and otherwise
runs again to t_end without that rule. So the class at the requested horizon never rests
on a steady look alone. ``intermittent`` rubs are not checked (no period-1 orbit).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from auxbear.attractors.floquet import ESCAPE_RADIUS
from auxbear.attractors.orbit_cache import orbit_near
from auxbear.attractors.periodic import (
    bearing_controls,
    periodic_system,
    shifted,
    supervised,
    supervisors_as_at_end,
    switching_supervisor,
)
from auxbear.attractors.shooting import PeriodicOrbit
from auxbear.errors import StudyError
from auxbear.execution.trajectory import run
from auxbear.kernel import layout as L

RUB = "persistent_rub"
# The verdict's map: its multipliers agree with those of the 2 us map (DEFAULT_MAX_DT, what
# ``auxbear orbit`` reports) to about 2e-8 and its mean contact force to about 2e-6 on the
# paper's rubs (tests/test_orbit_cache.py), for 0.6 of the cost.
VERDICT_MAX_DT = 5.0e-6  # [s]
ASYMPTOTIC_METRICS = (  # added to every case's metrics (units in metrics.METRIC_UNITS)
    "outcome_at_t_end",
    "horizon",
    "destination",
    "rub_end_time",
    "orbit_converged",
    "orbit_stable",
    "orbit_max_multiplier",
    "orbit_growth_rate",
    "orbit_mean_contact_force",
    "orbit_distance",
    "escape_time_estimate",
    "destination_found",
)
TEXT_METRICS = (
    "outcome_at_t_end",
    "horizon",
    "destination",
    "orbit_converged",
    "orbit_stable",
    "destination_found",
)


@dataclasses.dataclass(frozen=True)
class OrbitCheck:
    """A rub's periodic orbit against the trajectory that reached it."""

    orbit: PeriodicOrbit | None
    start: np.ndarray | None  # the trajectory's state at orbit.t0
    reason: str  # why there is no orbit, or ""
    resume: object = None  # the case a follow-on goes on as (a supervised one's supervisors
    # as they stood at the end: ``rub_check``); None: the case itself

    def going_on(self, case):
        """The case the trajectory goes on as after ``orbit.t0``."""
        return case if self.resume is None else self.resume

    @property
    def distance(self) -> float:
        """The trajectory's largest deviation from the orbit [state scales]."""
        if self.orbit is None:
            return math.nan
        return float(np.max(np.abs(self.orbit.scaled_deviation(self.start))))

    @property
    def found(self) -> bool:
        return self.orbit is not None and self.orbit.converged

    @property
    def attractor(self) -> bool:
        return self.found and self.orbit.floquet.stable and self.distance < ESCAPE_RADIUS

    def metrics(self) -> dict:
        o = self.orbit
        if not self.found:
            return {"orbit_converged": False}
        fl = o.floquet
        return {
            "orbit_converged": True,
            "orbit_stable": bool(fl.stable),
            "orbit_max_multiplier": fl.max_multiplier,
            "orbit_growth_rate": fl.growth_rate,
            "orbit_mean_contact_force": float(o.mean_contact_force),
            "orbit_distance": self.distance,
            "escape_time_estimate": fl.escape_time(o.scaled_deviation(self.start)),
        }


def orbit_start(case, result, periods: int = 1, max_dt: float = VERDICT_MAX_DT):
    """``(ps, t0, start)``: ``case`` as a periodic system of ``periods`` forcing periods on
    steps of at most ``max_dt``, and the trajectory's state at the first period boundary t0
    after it ended (its last saved row if the kernel did not report the end). A StudyError
    says why there is none."""
    if result.final_t >= 0:
        t, y = result.final_t, result.final_state
    else:
        t, y = float(result.t[-1]), result.state[-1]
    ps = periodic_system(case, periods=periods, max_dt=max_dt, t_from=t)
    t0 = ps.next_boundary(t)
    return ps, t0, ps.advance_to(y, t, t0)


def check_orbit(case, result, periods: int = 1, max_dt: float = VERDICT_MAX_DT) -> OrbitCheck:
    """The orbit (of ``periods`` forcing periods) near where the trajectory ended
    (``orbit_start``): a cached one of the same system within its neighbourhood, or shot
    from there (``orbit_cache``), on a map of steps of at most ``max_dt``."""
    try:
        ps, t0, start = orbit_start(case, result, periods, max_dt)
    except StudyError as e:
        return OrbitCheck(None, None, str(e).split(": ", 1)[-1])
    orbit = orbit_near(case, ps, start, t0)
    reason = "" if orbit.converged else "Newton shooting did not converge near the rub"
    return OrbitCheck(orbit, start, reason)


def rub_check(case, result, periods: int = 1, max_dt: float = VERDICT_MAX_DT) -> OrbitCheck:
    """``check_orbit`` of a rub. A supervised rub's is on the case with each supervisor as it
    stood at the end (``supervisors_as_at_end``), not deciding: an orbit of that system is
    one of the supervised system while no supervisor would switch, that is where each one
    that is on sees contact in its revolutions (it stops only after contact-free ones) and
    each one that is off sees less than its detection fraction. Where the final window says
    one would switch, the rub is no orbit's and cannot be checked. The follow-on goes on with
    the supervisors live, as they stood (``OrbitCheck.resume``)."""
    if not supervised(case):
        return check_orbit(case, result, periods, max_dt)
    on = supervisors_at_end(case, result.metrics)
    keys = [key for key, _ in bearing_controls(case)]
    why = switching_supervisor(case, on, [result.metrics[f"{k}final_contact_fraction"]
                                          for k in keys])  # fmt: skip
    if why:
        return OrbitCheck(None, None, f"in the final window {why}, so the rub is no periodic "
                          "system's")  # fmt: skip
    check = check_orbit(supervisors_as_at_end(case, on, deciding=False), result, periods, max_dt)
    return dataclasses.replace(check, resume=supervisors_as_at_end(case, on))


def supervisors_at_end(case, metrics: dict) -> list[bool]:
    """Whether each auxiliary bearing's supervisor had its orbit on where the run ended."""
    return [bool(metrics[f"{key}supervisor_on_at_end"]) for key, _ in bearing_controls(case)]


def continued(case, y: np.ndarray, t0: float, t_end: float):
    """``case`` from state ``y`` at ``t0`` (a period boundary, past every breakpoint) to
    ``t_end``, as a case starting at t = 0 (``shifted``). Early exit on, the same
    final-window length. A supervised case goes on with its supervisors as the case says
    (``OrbitCheck.going_on``: as they stood at the end); their counts of revolutions start
    again at t0, a revolution boundary."""
    dt = case.dt
    n = max(1, math.ceil((t_end - t0) / dt - 1e-9))
    n_win = min(n, round((case.t_end - case.window_start) / dt))
    return dataclasses.replace(
        shifted(case, t0),
        y0=np.array(y, dtype=np.float64),
        n_steps=n,
        t_end=n * dt,
        save_every=n,
        window_start=(n - n_win) * dt,
        window_mid=(n - n_win + n_win // 2) * dt,
        early_exit=True,
        early_exit_rub=True,
        horizon="t_end",
    )


def follow(case, y: np.ndarray, t0: float) -> tuple[str, float, str]:
    """Where the trajectory through ``y`` at period boundary ``t0`` goes: integrate on
    (the early exit ends a recovery) up to ``asymptotic_limit``. Returns ``(destination,
    time of its last contact after t0 [s] (nan unless recovered), reason or "")``."""
    if case.asymptotic_limit <= t0:
        return (
            "unresolved",
            math.nan,
            (
                f"asymptotic_limit {case.asymptotic_limit:g} s is not past t_end; "
                "raise integration.asymptotic_limit"
            ),
        )
    # the rub exit would stop at once on the unstable orbit's steady look: off
    more = dataclasses.replace(continued(case, y, t0, case.asymptotic_limit), early_exit_rub=False)
    res = settle(more, run(more))
    end = res.metrics["outcome_at_t_end"]
    if end == "recovered":
        return "recovered", res.metrics["last_contact_time"], ""
    if end == RUB:
        if res.metrics["outcome"] == RUB and res.metrics["orbit_stable"] is True:
            return RUB, math.nan, ""  # settle() found it an attractor
        return (
            "unresolved",
            math.nan,
            (f"still rubbing at t = {t0 + more.t_end:g} s; raise integration.asymptotic_limit"),
        )
    if end == "diverged":
        return (
            end,
            math.nan,
            (
                f"left its unstable rub orbit and diverged at t = {t0 + res.metrics['status_time']:.4g} "
                f"s: {res.metrics['status_reason']}"
            ),
        )
    return end, math.nan, ""


def follow_item(item: tuple) -> tuple[str, float, str]:
    """``follow(*item)``: one picklable function for a pool's map."""
    return follow(*item)


def follow_each(items: list) -> list:
    """``follow`` of each ``(case, y, t0)`` in turn, in this process."""
    return [follow(*item) for item in items]


def _destination(check: OrbitCheck, guess, followed) -> dict:
    """The metrics of where an unstable rub goes: from its manifold's ``guess``
    ``(destination, after)``, or else as ``followed`` (``follow``'s result)."""
    t0 = check.orbit.t0
    if guess is not None:
        destination, after = guess
        how = "from the unstable manifold of its orbit"
    else:
        destination, after, why = followed
        how = "by integrating on"
        if why:
            return {"destination": destination, "outcome_reason": why, "destination_found": how}
    return {
        "destination": destination,
        "rub_end_time": t0 + after if destination == "recovered" else math.nan,
        "destination_found": how,
    }


def follow_on(pairs: list, follow_all=follow_each) -> None:
    """Complete the ``(case, result)`` pairs whose unstable rub was left to the caller
    (``case.defer_follow_on``; ``result.follow_on`` holds its check), in place: the
    manifold of each orbit built once (``manifold.build_all``), its predictions, and the
    rest integrated on. ``follow_all`` maps a list of ``(case, y, t0)`` to their
    ``follow`` results in order (a map's parent spreads them over its workers)."""
    from auxbear.attractors import manifold

    checks = [result.follow_on for _, result in pairs]
    reusing = [k for k, (case, _) in enumerate(pairs) if case.manifold_reuse]
    near = [k for k in reusing if manifold.applies(checks[k])]
    going = [check.going_on(case) for (case, _), check in zip(pairs, checks, strict=True)]
    manifold.build_all([(going[k], checks[k].orbit) for k in near], follow_all)
    guesses = [None] * len(pairs)
    for k in near:
        guesses[k] = manifold.predict(going[k], checks[k], follow_all)
    rest = [k for k, g in enumerate(guesses) if g is None]
    ends = follow_all([(going[k], checks[k].start, checks[k].orbit.t0) for k in rest])
    followed = dict(zip(rest, ends, strict=True))
    for k, (_, result) in enumerate(pairs):
        result.metrics.update(_destination(checks[k], guesses[k], followed.get(k)))
        result.follow_on = None


def _follow(case, check: OrbitCheck, result) -> None:
    """Where an unstable rub goes (``follow_on``), or left to the caller in
    ``result.follow_on`` where the case says so (``defer_follow_on``: a map's parent)."""
    result.follow_on = check
    if not case.defer_follow_on:
        follow_on([(case, result)])


def _approach(case, check: OrbitCheck, result) -> None:
    """A rub near a stable orbit but not yet within its neighbourhood at t_end: integrated on
    from the orbit's start, for as long again as the run (the early exit ends it once it
    looks steady), at most to ``asymptotic_limit``, and classed where it is then: a
    persistent rub if it reached the orbit, else unresolved. In place on ``result``."""
    m = result.metrics
    t0 = check.orbit.t0
    end = min(case.asymptotic_limit, t0 + case.t_end)
    if end > t0:
        more = continued(check.going_on(case), check.start, t0, end)
        res = settle(more, run(more))
        if res.metrics["outcome"] == RUB and res.metrics.get("orbit_stable") is True:
            mu = check.orbit.floquet.max_multiplier
            m["outcome_reason"] = (f"continuous contact, reaching its stable periodic orbit by "
                                   f"t = {t0 + more.t_end:.4g} s (max |mu| = {mu:.4f})")  # fmt: skip
            m["destination"] = RUB
            m["destination_found"] = "by integrating on"
            return
    m["outcome"] = "unresolved"
    m["outcome_reason"] = (
        f"the rub is {check.distance:.2g} state scales from its stable orbit at t_end and "
        f"not within reach by t = {end:.4g} s; lengthen t_end or asymptotic_limit"
    )


def settle(case, result):
    """``result`` with its class at the case's horizon (module docstring); in place.
    ``case`` is the case as it ran (started: ``execution.simulate.with_levitated_start``)."""

    m = result.metrics
    m.setdefault("outcome_at_t_end", m["outcome"])
    for key in ASYMPTOTIC_METRICS:
        m.setdefault(key, "" if key in TEXT_METRICS else math.nan)
    m["horizon"] = case.horizon
    from auxbear.study.resolve import speeds_fixed

    described = case.system if case.stations is None else case.stations.model.system
    if not speeds_fixed(described):  # a rotor or race whose speed changes has no periodic
        return result  # orbit to check: the class is that of the final window (t_end)
    rub_exit = m["early_exit_reason"] == L.EARLY_NAMES[L.EARLY_RUB]
    is_rub = m["outcome_at_t_end"] == RUB
    if case.horizon == "asymptotic" and not is_rub:
        m["destination"] = m["outcome"]  # every other class is where it ends (docstring)
    if not is_rub and not rub_exit:
        return result
    check = rub_check(case, result) if is_rub else None
    if rub_exit and not (check is not None and check.attractor):
        # the steady look was not enough: run to t_end without the rub exit
        again = dataclasses.replace(case, early_exit_rub=False)
        return settle(again, run(again))
    m.update(check.metrics())
    if check.attractor:
        mu = check.orbit.floquet.max_multiplier
        m["outcome_reason"] = f"continuous contact on a stable periodic orbit (max |mu| = {mu:.4f})"
        m["destination"] = RUB
    elif check.orbit is None:  # not a periodic system (a supervisor, say): cannot check
        m["outcome_reason"] = f"continuous contact; its orbit cannot be checked: {check.reason}"
    elif not check.found:
        m["outcome"] = "unresolved"
        m["outcome_reason"] = f"no periodic orbit found near the rub: {check.reason}"
    elif check.orbit.floquet.stable and case.horizon == "asymptotic":
        _approach(case, check, result)  # stable, the trajectory not yet near it: follow on
    elif check.orbit.floquet.stable:
        m["outcome"] = "unresolved"
        m["outcome_reason"] = (
            f"the rub is {check.distance:.2g} state scales from its stable orbit; lengthen t_end"
        )
    else:
        m["outcome"] = "transient_rub"
        mu = check.orbit.floquet.max_multiplier
        m["outcome_reason"] = (
            f"continuous contact on an unstable periodic orbit (max |mu| = {mu:.4f})"
        )
        if case.horizon == "asymptotic":
            _follow(case, check, result)
    return result
