"""Array layouts shared by the Numba kernel and the Python around it.

This module imports nothing heavy, so the CLI and the study loader can use the layouts
without loading Numba. Every array crossing into the kernel is float64.

State vector ``y`` (10,), SI units::

    0 x_r   1 y_r   2 x_r'  3 y_r'      rotor centre [m], velocity [m/s]
    4 x_b   5 y_b   6 x_b'  7 y_b'      auxiliary bearing centre [m], velocity [m/s]
    8 I_x   9 I_y                       integral of rotor displacement for the PID law [m s]
    10 x_p  11 y_p                      actuator (piezo) displacement of a closed-loop law [m];
                                        open-loop orbits are fed forward exactly, not through it

Parameter vector ``P`` (N_PARAMS,): the constants of the right-hand side, indexed below.
Mount schedule ``mount`` (n, 3): rows ``[t_from, c_b, k_b]`` sorted by ``t_from``; row 0 has
``t_from = -inf`` and holds the initial mount.
Actuation ``act`` (n, 5): rows ``[Re A, Im A, w, t_on, t_off]``, one rotating component
``A exp(i w t)`` of the prescribed bearing orbit, active for ``t_on <= t < t_off``.
Control ``ctrl`` (N_CTRL,): the closed-loop law (eq. 14), the actuator's limits and the
supervisor; the slots marked "runtime" are written by the integrator between steps.
"""

# --- state -------------------------------------------------------------------------------
N_STATE = 12
XR, YR, VXR, VYR, XB, YB, VXB, VYB, IX, IY, XP, YP = range(N_STATE)

# --- parameters ----------------------------------------------------------------------------
(
    P_M_R,  # rotor mass [kg]
    P_UNB,  # unbalance force amplitude m_r e Omega^2 [N]
    P_PHI,  # unbalance phase [rad]
    P_OMEGA,  # rotor speed [rad/s]
    P_M_B,  # auxiliary bearing mass [kg]
    P_C_R,  # auxiliary bearing radial clearance [m]
    P_MU,  # friction coefficient [-]
    P_HZ_K,  # Hertz K = pi E* l_b [N/m]
    P_HZ_C,  # Hertz C = R_r R_b K / R* [N]
    P_DELTA_STAR,  # largest penetration the contact law can invert [m]
    P_C_M,  # magnetic bearing clearance [m]
    P_F_MAX,  # k_m / k_f, saturated magnetic bearing force [N]
    P_K_F,  # k_f [1/(V^2/m^2)]: tanh argument scale
    P_V0,  # bias voltage [V]
    P_KP,  # proportional gain [V/m]
    P_KD,  # derivative gain [V s/m]
    P_KI,  # integral gain [V/(m s)]
    P_R_R,  # rotor radius [m] (surface speed for the friction power)
    P_XSS_RE,  # steady contact-free orbit X exp(i phi) of the linearised rotor [m] ...
    P_XSS_IM,  # ... (auxbear.model.linear), for the early-exit transient bound
    P_EARLY_AFTER,  # early exit may decide from this time on [s]; inf: never
    P_EARLY_RUB,  # a steady-looking rub may stop the run until this time [s]; -inf: never
) = range(22)
N_PARAMS = 22

# --- control --------------------------------------------------------------------------------
LAW_NONE, LAW_BEARING, LAW_RELATIVE, LAW_ANTICIPATION, LAW_FORCE = range(5)
LAW_NAMES = ("none", "bearing", "relative", "anticipation", "force")
(
    C_LAW,  # LAW_* code
    C_G1,  # law gains: bearing: delta_stiffness [N/m]; relative: gain [-];
    C_G2,  #   anticipation: gain [-]; force: gain [-] (C_G1); bearing: delta_damping
    C_G3,  #   [N s/m], relative: rate_gain [s], anticipation: lookahead [s] (C_G2);
    #          anticipation: trigger_radius [m] (C_G3)
    C_TAU,  # actuator time constant [s]
    C_STROKE,  # largest actuator displacement |z_p| [m] (inf: none)
    C_FORCE_LIMIT,  # largest actuator force |k_b z_p + c_b z_p'| [N] (inf: none)
    C_SUP,  # 1: supervisor enabled
    C_SUP_AMP,  # its bearing orbit amplitude [m]
    C_SUP_PHASE,  # its orbit's absolute phase, phi_est + phi_b [rad]
    C_SUP_DETECT_REVS,  # revolutions of contact that count as persistent
    C_SUP_DETECT_FRAC,  # contact fraction a revolution needs to count
    C_SUP_STOP_REVS,  # contact-free revolutions after which the orbit stops
    C_SUP_ON,  # runtime: 1 while the supervisor's orbit runs
    C_LAW_START,  # the closed-loop law acts from this time [s]
) = range(15)
N_CTRL = 15

# Per-step diagnostics the right-hand side writes into ``diag`` (N_DIAG,).
D_STROKE, D_ACT_POWER, D_FRICTION_POWER, D_SATURATED = range(4)
N_DIAG = 4

# --- kernel status codes --------------------------------------------------------------------
STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_CONTACT_LAW_LIMIT = 2
STATUS_STATOR_CONTACT = 3

STATUS_NAMES = {
    STATUS_OK: "ok",
    STATUS_NONFINITE: "nonfinite",
    STATUS_CONTACT_LAW_LIMIT: "contact_law_limit",
    STATUS_STATOR_CONTACT: "stator_contact",
}
STATUS_REASONS = {
    STATUS_OK: "",
    STATUS_NONFINITE: "state became non-finite (numerical blow-up)",
    STATUS_CONTACT_LAW_LIMIT: (
        "penetration exceeded delta*, beyond which the Hertz line-contact law (eq. 7) "
        "has no solution"
    ),
    STATUS_STATOR_CONTACT: "rotor reached the magnetic bearing clearance c_m (stator contact)",
}

# --- per-trajectory accumulators filled by the kernel ---------------------------------------
# Sums over the final window are taken at every step; complex sums are stored as (re, im)
# pairs, starting at the index named. The window spans a whole number of revolutions, so
# the harmonic sums are free of leakage between multiples of Omega.
(
    A_PEAK_FORCE,  # largest contact force seen at any step [N]
    A_PEAK_TIME,  # time of that peak [s]
    A_FIRST_CONTACT,  # first time with contact [s], -1 if none
    A_LAST_CONTACT,  # last time with contact [s], -1 if none
    A_MAX_BEARING,  # largest |z_b| [m]
    A_N_CONTACT_EVENTS,  # number of separate contact intervals
    A_STATUS_TIME,  # time at which a failure status was raised [s], -1 if none
    A_STEPS,  # steps completed
    A_WIN_STEPS,  # steps in the final window
    A_WIN_CONTACT_STEPS,  # steps in contact in the final window
    A_WIN_FORCE_SUM,  # sum of contact force over the final window [N]
    A_WIN_EVENTS,  # contact intervals starting inside the final window
    A_H1_STEPS,  # the same three for the first half of the window
    A_H1_CONTACT_STEPS,
    A_H1_FORCE_SUM,
    A_WIN_REL_ANGMOM,  # sum of Im(conj(r) r'), r = z_r - z_b [m^2/s]: whirl direction
) = range(16)
A_WIN_SYNC = 16  # z_r exp(-i Omega t): synchronous vector (eq. 8) [m]
A_WIN_ANTI = 18  # z_r exp(+i Omega t): backward synchronous [m]
A_WIN_P5 = 20  # z_r exp(-5 i Omega t) [m]  } the rotating-frame orbit's 4 Omega content
A_WIN_M3 = 22  # z_r exp(+3 i Omega t) [m]  }
A_WIN_REL_FWD = 24  # r exp(-i Omega t) [m]
A_WIN_REL_BWD = 26  # r exp(+i Omega t) [m]
A_WIN_FORCE_4X = 28  # f_c exp(-4 i Omega t) [N]
(
    A_ACT_ENERGY,  # integral of |actuator power| [J] (heating scales with it)
    A_ACT_NET_ENERGY,  # integral of actuator power [J]
    A_FRICTION_ENERGY,  # energy dissipated by friction at the contact [J]
    A_STROKE_PEAK,  # largest |z_p| [m]
    A_SAT_STEPS,  # steps with the actuator at its stroke or force limit
    A_SUP_DETECT,  # first time the supervisor found persistent contact [s], -1 if never
    A_SUP_STOP,  # last time it stopped its orbit [s], -1 if never
    A_SUP_STARTS,  # times it started its orbit
    A_WIN_START,  # the final window actually used [s] ...
    A_WIN_END,  # ... (earlier than t_end after an early exit)
    A_EARLY_EXIT,  # time the steady-state detector ended the run early [s], -1 if not
    A_EARLY_REASON,  # EARLY_* code
) = range(30, 42)
A_FINAL_T = 42  # where the run ended [s] (t_end, or the early exit's stop) ...
A_FINAL_STATE = 43  # ... and the state there (N_STATE slots): the orbit check starts from it
N_ACCUM = A_FINAL_STATE + N_STATE
EARLY_NONE, EARLY_RECOVERED, EARLY_RUB = range(3)
EARLY_NAMES = ("", "contact-free and decaying well inside the clearance", "converged periodic rub")
