"""Contact-mode classification from final-window features ("simulate, featurize, group").

Classes, decided in this order::

    ``diverged``        the kernel stopped with a failure status.
    ``no_contact``      the rotor never touched the auxiliary bearing.
    ``unresolved``      the window cannot tell: under MIN_REVOLUTIONS revolutions long; contact
                        ended inside it (contact in it, none in its last QUIET_TAIL fraction) or
                        resumed inside it (none in its first half); or a rub whose mean force
                        still drifts by more than STEADY_FORCE_DRIFT between its halves. Never a
                        guess.
    ``recovered``       touched, then contact-free through the whole final window.
    ``persistent_rub``  in contact for at least RUB_CONTACT_FRACTION of each half of the window,
                        with a steady mean force; ``whirl`` is ``forward`` or ``backward`` from
                        the sign of the relative orbit's angular momentum (the synchronous and
                        anti-synchronous amplitudes of the relative orbit are reported beside it).
    ``intermittent``    contact in both halves of the window but not a continuous rub: a
                        partial rub.
    ``bouncing``        repeated impacts without sustained contact: intermittent, in contact for
                        under BOUNCE_CONTACT_FRACTION of the window, with at least MIN_BOUNCES
                        separate contacts in it.
    ``backward_whirl``  a sustained backward relative orbit in contact (a dry whirl): a contact
                        interval turned backward BW_TURNS times (``whirl_onset``) and the window
                        is a continuous backward rub; or the run reached the stator after such an
                        onset (it takes precedence over ``diverged`` there: the whirl is what
                        drove the rotor to the stator).
"""

from __future__ import annotations

# transient_rub is given at the asymptotic horizon only (attractors.asymptotic); it comes
# last so that the codes of the others stay those of earlier files.
CLASSES = (
    "no_contact",
    "recovered",
    "persistent_rub",
    "intermittent",
    "unresolved",
    "diverged",
    "transient_rub",
    "backward_whirl",
    "bouncing",
)
CLASS_CODES = {name: code for code, name in enumerate(CLASSES)}
TRAPPED = ("persistent_rub", "intermittent", "backward_whirl", "bouncing")

MIN_REVOLUTIONS = 5  # shortest window that can show a steady synchronous mode
RUB_CONTACT_FRACTION = 0.99  # a rub may lose contact for a step or two at a 4 Omega dip
STEADY_FORCE_DRIFT = 0.2  # relative change of mean force between halves of a steady rub
QUIET_TAIL = 0.25  # a contact-free end of the window this long means contact has just ended
BOUNCE_CONTACT_FRACTION = 0.5  # impacts, not a partial rub: in contact under half the time
MIN_BOUNCES = 3  # separate contacts in the window


def classify(f: dict) -> tuple[str, str, str]:
    """``(class, whirl, reason)`` from the features of ``auxbear.analysis.metrics``.

    ``f`` needs: ``status``, ``touched``, ``window_revolutions``, ``contact_fraction_h1``,
    ``contact_fraction_h2``, ``mean_force_h1``, ``mean_force_h2``, ``rel_angular_momentum``,
    ``quiet_tail_fraction`` (contact-free time at the end of the window over its length).
    """
    onset = f.get("whirl_onset", -1.0)
    if f["status"] != "ok":
        if f["status"] == "stator_contact" and onset >= 0:
            return (
                "backward_whirl",
                "backward",
                f"backward whirl from t = {onset:.4g} s drove the rotor to the stator",
            )
        return "diverged", "", f.get("status_reason", "")
    if not f["touched"]:
        return "no_contact", "", "never touched"
    if f["window_revolutions"] < MIN_REVOLUTIONS:
        return (
            "unresolved",
            "",
            (
                f"final window holds {f['window_revolutions']} revolutions (< {MIN_REVOLUTIONS}); "
                "lengthen metrics.final_window"
            ),
        )
    c1, c2 = f["contact_fraction_h1"], f["contact_fraction_h2"]
    if c1 == 0 and c2 == 0:
        return "recovered", "", "contact-free through the final window"
    if c2 == 0 or f["quiet_tail_fraction"] > QUIET_TAIL:
        return "unresolved", "", "contact ended inside the final window; lengthen t_end"
    if c1 == 0:
        return "unresolved", "", "contact resumed inside the final window; lengthen t_end"
    whirl = "forward" if f["rel_angular_momentum"] > 0 else "backward"
    if min(c1, c2) >= RUB_CONTACT_FRACTION:
        m1, m2 = f["mean_force_h1"], f["mean_force_h2"]
        if abs(m1 - m2) > STEADY_FORCE_DRIFT * max(m1, m2):
            return "unresolved", whirl, "rub force still drifting in the final window"
        if whirl == "backward" and onset >= 0:
            return (
                "backward_whirl",
                whirl,
                f"sustained backward whirl in contact since t = {onset:.4g} s",
            )
        return "persistent_rub", whirl, "continuous contact with a steady mean force"
    if (0.5 * (c1 + c2) < BOUNCE_CONTACT_FRACTION
            and f.get("window_contact_events", 0) >= MIN_BOUNCES):  # fmt: skip
        return "bouncing", whirl, "repeated impacts without sustained contact"
    return "intermittent", whirl, "repeated contact and separation in the final window"
