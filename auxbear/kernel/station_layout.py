"""Array layouts of the multi-station kernel (``station_rhs``, run by ``rk4.rk4_run`` and
``adaptive.adaptive_run``): rotors with
several magnetic and auxiliary bearings (``auxbear.rotors``).

Like ``layout``, each table is one specification of named slots turned into offsets by
``layout.define_slots``; the state's blocks have widths that depend on the case, so the
state's offsets are computed per case (``state_offsets``) into the integer array ``off``
whose slots are ``OFFSETS``. Nothing here imports Numba.

State ``y``, in blocks: rotor coordinates q (n), their rates (n), per auxiliary bearing
``(x_b, y_b, x_b', y_b')``, per magnetic bearing the sensor's ``(int x, int y)``, per
auxiliary bearing its closed-loop actuator state ``(x_p, y_p)``, the work against friction
and the work dissipated in the mounts and races [J]; then, only where the case has them,
the rotation angle and spin speed (a spin state: ``rotor.spin`` free or driven) and each
auxiliary bearing's race speed (a race with inertia at any bearing), each magnetic
bearing's amplifier outputs ``(x, y)`` [V] (an amplifier with a bandwidth at any bearing),
and each auxiliary bearing's five temperatures [K] (a thermal network at any bearing:
``kernel.thermal``). Their offsets are -1 where the case has none.

Each auxiliary bearing's actuator takes the point kernel's arrays (``layout``): its
prescribed orbit's rows ``act[b]`` (``(rows, 5)``, padded with rows never on) and its
control row ``ctrl[b]`` (``layout.CTRL``: law, limits, supervisor).
"""

from auxbear.kernel.layout import define_slots

OFFSETS = (
    ("O_N", 1, "n, number of rotor coordinates"),
    ("O_NA", 1, "auxiliary bearings"),
    ("O_NM", 1, "magnetic bearings"),
    ("O_Q", 1, "offset of q in y"),
    ("O_V", 1, "... of q'"),
    ("O_B", 1, "... of the first auxiliary bearing's (x_b, y_b, x_b', y_b')"),
    ("O_I", 1, "... of the first magnetic bearing's controller states (x axis, then y; -1: none)"),
    ("O_P", 1, "... of the first auxiliary bearing's closed-loop actuator state (x_p, y_p)"),
    ("O_WF", 1, "... of the friction work [J]"),
    ("O_WD", 1, "... of the mount damping and race drag work [J]"),
    ("O_TH", 1, "... of the rotation angle [rad], then the spin speed [rad/s]; -1: none"),
    ("O_RACE", 1, "... of the first auxiliary bearing's race speed [rad/s]; -1: none"),
    ("O_SIZE", 1, "length of y"),
    ("O_NC", 1, "controller states per axis of every magnetic bearing (rotors.controller)"),
    ("O_AMP", 1, "... of the first magnetic bearing's amplifier outputs (x, y) [V]; -1: none"),
    ("O_TEMP", 1, "... of the first auxiliary bearing's five temperatures [K]; -1: none"),
)
BEARING_STATE = 4  # x_b, y_b, x_b', y_b'
ACTUATOR_STATE = 2  # x_p, y_p of a closed-loop law (layout.XP, YP)

AUX = (  # one row per auxiliary bearing; its mount is its schedule's (MNT)
    ("AX_M_B", 1, "ring mass [kg]"),
    ("AX_C_R", 1, "radial clearance [m]"),
    ("AX_MU", 1, "friction coefficient [-]"),
    ("AX_HZ_K", 1, "Hertz K [N/m]"),
    ("AX_HZ_C", 1, "Hertz C [N]"),
    ("AX_DELTA_STAR", 1, "contact law limit [m]"),
    ("AX_R_R", 1, "journal radius [m]"),
    ("AX_R_B", 1, "bore radius R_b [m] (the race's contact radius)"),
    ("AX_FRICTION_LAW", 1, "layout.FRICTION_* code"),
    ("AX_V_EPS", 1, "slip velocity scale of the regularised law [m/s]"),
    ("AX_RACE_INERTIA", 1, "race polar inertia [kg m^2]; 0: the race does not turn"),
    ("AX_RACE_DRAG", 1, "race viscous drag torque per speed [N m s]"),
    ("AX_BALLS", 1, "a ball bearing's ball count Z (model.ball_bearing); 0: the paper's ring"),
    ("AX_BALL_K", 1, "K_n of one ball between both races [N/m^1.5]"),
    ("AX_BALL_GAP", 1, "half the diametral internal clearance P_d / 2 [m]"),
)
SPIN = (  # the rotor's spin (a state where SP_MODE is not layout.SPIN_CONSTANT)
    ("SP_MODE", 1, "layout.SPIN_* code"),
    ("SP_I_P", 1, "the whole rotor's polar inertia [kg m^2]"),
    ("SP_DRIVE", 1, "drive torque [N m] (spin driven)"),
)
MAG = (  # one row per magnetic bearing
    ("MG_C_M", 1, "clearance [m]"),
    ("MG_F_MAX", 1, "k_m / k_f [N], nominal (the kernel reads the schedule MBS)"),
    ("MG_K_F", 1, "k_f, nominal (likewise)"),
    ("MG_V0", 1, "bias voltage [V]"),
    ("MG_KP", 1, "[V/m]"),
    ("MG_KD", 1, "[V s/m]"),
    ("MG_KI", 1, "[V/(m s)]"),
    ("MG_V_LIMIT", 1, "the largest |V_c| the amplifier gives [V]; inf: none"),
    ("MG_SAMPLE_PERIOD", 1, "a digital controller's sample period [s]; 0: continuous"),
    ("MG_AMP_RATE", 1, "the amplifier's bandwidth [rad/s]; 0: none (its output is the command)"),
    ("MG_SLEW", 1, "the amplifier output's largest rate [V/s]; inf: none"),
    ("MG_XKP", 1, "cross-axis gain: V_x += XKP z_y + XKD z_y', V_y += XSIGN (XKP z_x + ...)"),
    ("MG_XKD", 1, "[V s/m]"),
    ("MG_XSIGN", 1, "-1: skew, 1: symmetric (a digital controller's map reads it too)"),
)

SHOCK = (  # the case's base shock (model.disturbance.BaseShock); duration 0: none
    ("SH_AX", 1, "peak housing acceleration, x [m/s^2]"),
    ("SH_AY", 1, "... y [m/s^2]"),
    ("SH_START", 1, "pulse start [s]"),
    ("SH_DURATION", 1, "pulse duration [s]; 0: no shock"),
)

INJECTION = (  # one row per tone added to a magnetic bearing's control voltage (eq. 3's V_c):
    # the signal a commissioning engineer injects at the controller output
    ("IN_BEARING", 1, "the magnetic bearing's index"),
    ("IN_AXIS", 1, "0: x, 1: y"),
    ("IN_AMPLITUDE", 1, "[V]"),
    ("IN_FREQUENCY", 1, "[rad/s]"),
    ("IN_PHASE", 1, "[rad]: the tone is amplitude sin(frequency t + phase)"),
)

for _count, _spec in {"N_OFFSETS": OFFSETS, "N_AUX": AUX, "N_MAG": MAG, "N_SHOCK": SHOCK,
                      "N_SPIN": SPIN, "N_INJECTION": INJECTION}.items():  # fmt: skip
    define_slots(_spec, globals(), _count)
del _count, _spec


def state_blocks(n: int, n_aux: int, n_mag: int, spin: bool = False, races: bool = False,
                 n_ctrl: int = 1, amplifiers: bool = False, thermal: bool = False):  # fmt: skip
    """``(name, width)`` of the state's blocks, in order; the spin, race and amplifier blocks
    only where the case has them (width 0 otherwise). ``n_ctrl`` states per axis of each
    magnetic bearing's controller (the PID's integral: 1)."""
    return (
        ("q", n),
        ("q_rate", n),
        ("bearings", BEARING_STATE * n_aux),
        ("controllers", 2 * n_ctrl * n_mag),
        ("actuators", ACTUATOR_STATE * n_aux),
        ("friction_work", 1),
        ("damper_work", 1),
        ("spin", 2 if spin else 0),
        ("races", n_aux if races else 0),
        ("amplifiers", 2 * n_mag if amplifiers else 0),
        ("temperatures", 5 * n_aux if thermal else 0),
    )


def state_offsets(n: int, n_aux: int, n_mag: int, spin: bool = False,
                  races: bool = False, n_ctrl: int = 1, amplifiers: bool = False,
                  thermal: bool = False) -> list[int]:  # fmt: skip
    """The ``OFFSETS`` slots of a case (an int array for the kernel)."""
    starts, at = [], 0
    for _, width in state_blocks(n, n_aux, n_mag, spin, races, n_ctrl, amplifiers, thermal):
        starts.append(at if width else -1)
        at += width
    out = [0] * N_OFFSETS  # noqa: F821 (defined by define_slots)
    out[O_N], out[O_NA], out[O_NM] = n, n_aux, n_mag  # noqa: F821
    blocks = ("O_Q", "O_V", "O_B", "O_I", "O_P", "O_WF", "O_WD", "O_TH", "O_RACE", "O_AMP",
              "O_TEMP")  # fmt: skip
    for name, start in zip(blocks, starts, strict=True):  # in state_blocks' order
        out[globals()[name]] = start
    out[O_SIZE] = at  # noqa: F821
    out[O_NC] = n_ctrl  # noqa: F821
    return out


def controller_offset(off, bearing: int, axis: int) -> int:
    """Where magnetic bearing ``bearing``'s controller states on ``axis`` (0: x, 1: y) start
    in the state."""
    return int(off[O_I]) + (2 * bearing + axis) * int(off[O_NC])  # noqa: F821
