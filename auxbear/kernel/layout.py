"""Array layouts shared by the Numba kernel and the Python around it.

This module imports nothing heavy, so the CLI and the study loader can use the layouts
without loading Numba. Every array crossing into the kernel is float64.

Each packed array is one specification below, a tuple of ``(name, width, doc)`` slots in
order. ``define_slots`` turns it into module-level integer constants, the offset of each slot
(``P_OMEGA = 3``), and the array's length (``N_PARAMS``), so adding, removing or widening a
slot renumbers the rest and cannot leave a count behind. The constants are plain ints, which
Numba reads as compile-time constants (``L.P_OMEGA`` in a kernel is a literal 3).

- State vector ``y`` (N_STATE,), ``STATE``, SI units.
- Parameter vector ``P`` (N_PARAMS,), ``PARAMS``: the constants of the right-hand side.
- Mount schedule ``mount`` (n, 3): rows ``[t_from, c_b, k_b]`` sorted by ``t_from``; row 0 has
  ``t_from = -inf`` and holds the initial mount.
- Actuation ``act`` (n, 5): rows ``[Re A, Im A, w, t_on, t_off]``, one rotating component
  ``A exp(i w t)`` of the prescribed bearing orbit, active for ``t_on <= t < t_off``.
- Control ``ctrl`` (N_CTRL,), ``CTRL``: the closed-loop law (eq. 14), the actuator's limits
  and the supervisor; the slots marked "runtime" are written by the integrator between steps.
- Diagnostics ``diag`` (N_DIAG,), ``DIAG``: what the right-hand side reports per call.
- Accumulators ``acc`` (N_ACCUM,), ``ACCUM``: per-trajectory results filled by the kernel.
  Complex sums take two slots, (re, im), starting at the offset named.
"""

# --- state -------------------------------------------------------------------------------
STATE = (
    ("XR", 1, "x_r, rotor centre [m]"),
    ("YR", 1, "y_r [m]"),
    ("VXR", 1, "x_r', rotor velocity [m/s]"),
    ("VYR", 1, "y_r' [m/s]"),
    ("XB", 1, "x_b, auxiliary bearing centre [m]"),
    ("YB", 1, "y_b [m]"),
    ("VXB", 1, "x_b', auxiliary bearing velocity [m/s]"),
    ("VYB", 1, "y_b' [m/s]"),
    ("IX", 1, "integral of x_r for the PID law [m s]"),
    ("IY", 1, "integral of y_r [m s]"),
    (
        "XP",
        1,
        "x_p, actuator (piezo) displacement of a closed-loop law [m]; open-loop "
        "orbits are fed forward exactly, not through it",
    ),
    ("YP", 1, "y_p [m]"),
    ("TH", 1, "rotor rotation angle since t = 0 [rad] (spin free or driven; else unused)"),
    ("SPIN", 1, "rotor spin speed [rad/s] (spin free or driven; else Omega, constant)"),
    ("RACE", 1, "touchdown bearing race speed [rad/s] (a race with inertia; else 0)"),
    ("W_FRIC", 1, "work done against contact friction since t = 0 [J]"),
    ("W_DAMP", 1, "work dissipated by the mount damper and the race drag since t = 0 [J]"),
)

# --- parameters ----------------------------------------------------------------------------
PARAMS = (
    ("P_M_R", 1, "rotor mass [kg]"),
    ("P_UNB", 1, "unbalance force amplitude m_r e Omega^2 [N]"),
    ("P_PHI", 1, "unbalance phase [rad]"),
    ("P_OMEGA", 1, "rotor speed [rad/s]"),
    ("P_M_B", 1, "auxiliary bearing mass [kg]"),
    ("P_C_R", 1, "auxiliary bearing radial clearance [m]"),
    ("P_MU", 1, "friction coefficient [-]"),
    ("P_HZ_K", 1, "Hertz K = pi E* l_b [N/m]"),
    ("P_HZ_C", 1, "Hertz C = R_r R_b K / R* [N]"),
    ("P_DELTA_STAR", 1, "largest penetration the contact law can invert [m]"),
    ("P_C_M", 1, "magnetic bearing clearance [m]"),
    ("P_F_MAX", 1, "k_m / k_f, saturated magnetic bearing force [N]"),
    ("P_K_F", 1, "k_f [1/(V^2/m^2)]: tanh argument scale"),
    ("P_V0", 1, "bias voltage [V]"),
    ("P_KP", 1, "proportional gain [V/m]"),
    ("P_KD", 1, "derivative gain [V s/m]"),
    ("P_KI", 1, "integral gain [V/(m s)]"),
    ("P_R_R", 1, "rotor radius [m] (surface speed for the friction power)"),
    (
        "P_XSS_RE",
        1,
        "steady contact-free orbit X exp(i phi) of the linearised rotor [m] "
        "(auxbear.model.linear), for the early-exit transient bound: real part ...",
    ),
    ("P_XSS_IM", 1, "... and imaginary part"),
    ("P_EARLY_AFTER", 1, "early exit may decide from this time on [s]; inf: never"),
    ("P_EARLY_RUB", 1, "a steady-looking rub may stop the run until this time [s]; -inf: never"),
    ("P_SHOCK_AX", 1, "base shock: peak housing acceleration, x [m/s^2] (model.disturbance)"),
    ("P_SHOCK_AY", 1, "... y [m/s^2]"),
    ("P_SHOCK_START", 1, "... pulse start [s]"),
    ("P_SHOCK_DURATION", 1, "... pulse duration [s]; 0: no shock"),
    ("P_GX", 1, "gravity acceleration, x [m/s^2] (environment.gravity)"),
    ("P_GY", 1, "... y [m/s^2]"),
    ("P_SPIN_MODE", 1, "SPIN_* code: constant speed, or spin as a state"),
    ("P_I_P", 1, "rotor polar moment of inertia [kg m^2]"),
    ("P_DRIVE_TORQUE", 1, "drive torque on the rotor (spin driven) [N m]"),
    ("P_ME", 1, "unbalance m_r e [kg m] (spin as a state: m_r e (th'^2 - i th'') exp(i th))"),
    ("P_FRICTION_LAW", 1, "FRICTION_* code"),
    ("P_V_EPS", 1, "slip velocity scale of the regularised friction law [m/s]"),
    ("P_RACE_INERTIA", 1, "touchdown race polar inertia [kg m^2]; 0: the race does not turn"),
    ("P_RACE_DRAG", 1, "race viscous drag torque per speed [N m s]"),
    ("P_R_B", 1, "auxiliary bearing bore radius R_b [m] (the race's contact radius)"),
    ("P_RUNDOWN_SPEED", 1, "spin speed whose first crossing is the run-down time [rad/s]"),
    ("P_UNTIL", 1, "1: the run ends one final window after that crossing (integration.until)"),
    ("P_T_LIMIT", 1, "a thermal network's temperature limit [K]; inf: none"),
)
SPIN_CONSTANT, SPIN_FREE, SPIN_DRIVEN = range(3)
SPIN_NAMES = ("constant", "free", "driven")
FRICTION_PAPER, FRICTION_REGULARISED = range(2)
FRICTION_NAMES = ("paper", "regularized")

# --- mount schedule rows (events) --------------------------------------------------------------
MOUNT = (
    ("M_T_FROM", 1, "the row holds from this time on [s]"),
    ("M_C_B", 1, "mount damping c_b [N s/m]"),
    ("M_K_B", 1, "mount stiffness k_b [N/m]"),
    ("M_MB_ON", 1, "1: the magnetic bearing works; 0: failed (no force, no control)"),
    ("M_F_MAX", 1, "magnetic bearing force capacity k_m / k_f [N]"),
    ("M_K_F", 1, "k_f for that capacity (k_m kept: the same small-signal bearing)"),
)

# --- actuation rows: one rotating component of a prescribed bearing orbit -------------------
ACT = (
    ("ACT_RE", 1, "Re A [m]"),
    ("ACT_IM", 1, "Im A [m]"),
    ("ACT_W", 1, "frequency w [rad/s]"),
    ("ACT_ON", 1, "on from t_on [s]"),
    ("ACT_OFF", 1, "off from t_off [s]"),
)

# --- control --------------------------------------------------------------------------------
LAW_NONE, LAW_BEARING, LAW_RELATIVE, LAW_ANTICIPATION, LAW_FORCE = range(5)
LAW_NAMES = ("none", "bearing", "relative", "anticipation", "force")
CTRL = (
    ("C_LAW", 1, "LAW_* code"),
    (
        "C_G1",
        1,
        "law gain 1: bearing: delta_stiffness [N/m]; relative, anticipation and force: gain [-]",
    ),
    (
        "C_G2",
        1,
        "law gain 2: bearing: delta_damping [N s/m]; relative: rate_gain [s]; "
        "anticipation: lookahead [s]",
    ),
    ("C_G3", 1, "law gain 3: anticipation: trigger_radius [m]"),
    ("C_TAU", 1, "actuator time constant [s]"),
    ("C_STROKE", 1, "largest actuator displacement |z_p| [m] (inf: none)"),
    ("C_FORCE_LIMIT", 1, "largest actuator force |k_b z_p + c_b z_p'| [N] (inf: none)"),
    ("C_SUP", 1, "1: supervisor enabled"),
    ("C_SUP_AMP", 1, "its bearing orbit amplitude [m]"),
    ("C_SUP_PHASE", 1, "its orbit's absolute phase, phi_est + phi_b [rad]"),
    ("C_SUP_DETECT_REVS", 1, "revolutions of contact that count as persistent"),
    ("C_SUP_DETECT_FRAC", 1, "contact fraction a revolution needs to count"),
    ("C_SUP_STOP_REVS", 1, "contact-free revolutions after which the orbit stops"),
    ("C_SUP_ON", 1, "runtime: 1 while the supervisor's orbit runs"),
    ("C_LAW_START", 1, "the closed-loop law acts from this time [s]"),
)

# --- per-call diagnostics the right-hand side writes into ``diag`` ------------------------------
THERMAL_BODIES = 5  # a touchdown bearing's thermal network: journal to housing (kernel.thermal)
DIAG = (
    ("D_STROKE", 1, "|z_p| [m]"),
    ("D_ACT_POWER", 1, "actuator power: the coupling force . z_p' [W]"),
    ("D_FRICTION_POWER", 1, "friction power at the contact, mu f_c |slip speed| [W]"),
    ("D_SATURATED", 1, "1 if the actuator is at its stroke or force limit"),
    ("D_BALL_LOAD", 1, "a ball bearing's largest ball load [N]; 0: a ring (model.ball_bearing)"),
    ("D_TEMP", THERMAL_BODIES, "a thermal network's temperatures [K], journal to housing; 0: none"),
    ("D_CLEARANCE", 1, "the clearance at them [m] (kernel.thermal.clearance)"),
)

# --- kernel status codes --------------------------------------------------------------------
STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_CONTACT_LAW_LIMIT = 2
STATUS_STATOR_CONTACT = 3
STATUS_INTERRUPTED = 4  # asked to stop through its watch array (kernel.watch)

STATUS_NAMES = {
    STATUS_OK: "ok",
    STATUS_NONFINITE: "nonfinite",
    STATUS_CONTACT_LAW_LIMIT: "contact_law_limit",
    STATUS_STATOR_CONTACT: "stator_contact",
    STATUS_INTERRUPTED: "interrupted",
}
STATUS_REASONS = {
    STATUS_OK: "",
    STATUS_NONFINITE: "state became non-finite (numerical blow-up)",
    STATUS_CONTACT_LAW_LIMIT: (
        "penetration exceeded delta*, beyond which the Hertz line-contact law (eq. 7) "
        "has no solution"
    ),
    STATUS_STATOR_CONTACT: "rotor reached the magnetic bearing clearance c_m (stator contact)",
    STATUS_INTERRUPTED: "stopped on request (Ctrl-C or SIGTERM) before its end",
}

# --- per-trajectory accumulators filled by the kernel ---------------------------------------
# Sums over the final window are taken at every step (RK4) or sample (adaptive). The window
# spans a whole number of revolutions, so the harmonic sums are free of leakage between
# multiples of Omega.
MAX_EPISODES = 4  # backward whirl episodes whose times the accumulators keep (all are counted)
ACCUM = (
    ("A_PEAK_FORCE", 1, "largest contact force seen at any step [N]"),
    ("A_PEAK_TIME", 1, "time of that peak [s]"),
    ("A_FIRST_CONTACT", 1, "first time with contact [s], -1 if none"),
    ("A_LAST_CONTACT", 1, "last time with contact [s], -1 if none"),
    ("A_MAX_BEARING", 1, "largest |z_b| [m]"),
    ("A_N_CONTACT_EVENTS", 1, "number of separate contact intervals"),
    ("A_STATUS_TIME", 1, "time at which a failure status was raised [s], -1 if none"),
    ("A_STEPS", 1, "steps completed"),
    ("A_WIN_STEPS", 1, "steps in the final window"),
    ("A_WIN_CONTACT_STEPS", 1, "steps in contact in the final window"),
    ("A_WIN_FORCE_SUM", 1, "sum of contact force over the final window [N]"),
    ("A_WIN_EVENTS", 1, "contact intervals starting inside the final window"),
    ("A_H1_STEPS", 1, "steps in the first half of the window"),
    ("A_H1_CONTACT_STEPS", 1, "... of them in contact"),
    ("A_H1_FORCE_SUM", 1, "... and their sum of contact force [N]"),
    ("A_WIN_REL_ANGMOM", 1, "sum of Im(conj(r) r'), r = z_r - z_b [m^2/s]: whirl direction"),
    ("A_WIN_SYNC", 2, "z_r exp(-i Omega t): synchronous vector (eq. 8) [m]"),
    ("A_WIN_ANTI", 2, "z_r exp(+i Omega t): backward synchronous [m]"),
    (
        "A_WIN_P5",
        2,
        "z_r exp(-5 i Omega t) [m]: with A_WIN_M3, the rotating-frame orbit's 4 Omega content",
    ),
    ("A_WIN_M3", 2, "z_r exp(+3 i Omega t) [m]"),
    ("A_WIN_REL_FWD", 2, "r exp(-i Omega t) [m]"),
    ("A_WIN_REL_BWD", 2, "r exp(+i Omega t) [m]"),
    ("A_WIN_FORCE_4X", 2, "f_c exp(-4 i Omega t) [N]"),
    ("A_ACT_ENERGY", 1, "integral of |actuator power| [J] (heating scales with it)"),
    ("A_ACT_NET_ENERGY", 1, "integral of actuator power [J]"),
    ("A_FRICTION_ENERGY", 1, "energy dissipated by friction at the contact [J]"),
    ("A_STROKE_PEAK", 1, "largest |z_p| [m]"),
    ("A_SAT_STEPS", 1, "steps with the actuator at its stroke or force limit"),
    ("A_SUP_DETECT", 1, "first time the supervisor found persistent contact [s], -1 if never"),
    ("A_SUP_STOP", 1, "last time it stopped its orbit [s], -1 if never"),
    ("A_SUP_STARTS", 1, "times it started its orbit"),
    ("A_WIN_START", 1, "the final window actually used [s] ..."),
    ("A_WIN_END", 1, "... (earlier than t_end after an early exit)"),
    ("A_EARLY_EXIT", 1, "time the steady-state detector ended the run early [s], -1 if not"),
    ("A_EARLY_REASON", 1, "EARLY_* code"),
    ("A_FINAL_T", 1, "where the run ended [s] (t_end, or the early exit's stop) ..."),
    ("A_FINAL_STATE", len(STATE), "... and the state there: the orbit check starts from it"),
    ("A_MAX_ORBIT", 1, "largest |z_r|^2 [m^2]"),
    (
        "A_BW_ANGLE",
        1,
        "backward angle the relative orbit turned in the current contact interval [rad]",
    ),
    ("A_BW_START", 1, "start of the current contact interval [s]"),
    (
        "A_WHIRL_ONSET",
        1,
        "start of the first contact interval that turned BW_TURNS backward [s], -1",
    ),
    ("A_PEAK_WHIRL", 1, "largest backward whirl speed in contact [rad/s]"),
    ("A_RUNDOWN", 1, "first time the spin speed fell to P_RUNDOWN_SPEED [s], -1 if never"),
    ("A_MIN_SPIN", 1, "lowest spin speed [rad/s]"),
    ("A_LAST_BW", 1, "last time in contact and whirling backward [s], -1 if never"),
    ("A_PEAK_BALL", 1, "a ball bearing's largest ball load over the run [N]"),
    ("A_PEAK_BALL_X", 1, "its inner race's displacement then, x [m]"),
    ("A_PEAK_BALL_Y", 1, "... y [m]"),
    (
        "A_PEAK_TEMP",
        THERMAL_BODIES,
        "a thermal network's peak temperatures [K], journal to housing",
    ),
    ("A_HOT_TIME", THERMAL_BODIES, "... each body's time above P_T_LIMIT [s]"),
    ("A_MIN_CLEARANCE", 1, "... the least clearance [m]"),
    ("A_CLOSED_TIME", 1, "... when the clearance first closed [s], -1 if never"),
    ("A_SUP_ON", 1, "1 while the supervisor's orbit runs (its C_SUP_ON): at the end, its state"),
    ("A_EPISODES", 1, "backward whirl episodes: runs of contact that turned BW_TURNS backward"),
    ("A_IN_EPISODE", 1, "1 while one is under way"),
    ("A_RUN_PEAK", 1, "the current run's largest backward whirl speed in contact [rad/s]"),
    (
        "A_EPISODE",
        3 * MAX_EPISODES,
        "the first MAX_EPISODES episodes' start, last backward turn in contact [s] and peak "
        "backward whirl speed [rad/s]",
    ),
)
# --- what a running trajectory tells a watcher (kernel.watch, execution.watch) -------------
WATCH = (
    ("W_TIME", 1, "the run's time [s], at the last report"),
    ("W_SPIN", 1, "the rotor's spin speed then [rad/s]"),
    ("W_STOP", 1, "set to 1 by the watcher: the run stops at its next report"),
)
BW_TURNS = 1.0  # backward turns in one contact interval that make a backward whirl
EARLY_NONE, EARLY_RECOVERED, EARLY_RUB, EARLY_UNTIL = range(4)
EARLY_NAMES = ("", "contact-free and decaying well inside the clearance", "converged periodic rub",
               "the spin reached integration.until")  # fmt: skip


def define_slots(spec, namespace, count):
    """Bind each slot's name in ``spec`` to its offset in ``namespace`` (a module's
    ``globals()``), and ``count`` to the array's length. Returns that length."""
    offset = 0
    for name, width, _ in spec:
        assert name not in namespace and width >= 1, name
        namespace[name] = offset
        offset += width
    namespace[count] = offset
    return offset


LAYOUTS = {
    "N_STATE": STATE,
    "N_PARAMS": PARAMS,
    "N_CTRL": CTRL,
    "N_DIAG": DIAG,
    "N_ACCUM": ACCUM,
    "N_MOUNT": MOUNT,
    "N_ACT": ACT,
    "N_WATCH": WATCH,
}
for _count, _spec in LAYOUTS.items():
    define_slots(_spec, globals(), _count)
del _count, _spec
