# The flexible rotor (studies/systems/flexible-shaft.yaml) with a phase lead at its first
# bending mode in both magnetic bearings' controllers, instead of the notch that
# studies/flexible-notch.yaml puts there (which leaves the levitated rotor unstable): the
# paper-rule PID (w_I 2 rad/s, as the system gives) times (s / w_z + 1) / (s / w_p + 1)
# with w_z = 2 pi 32.7 Hz and w_p = 2 pi 65.5 Hz, whose geometric mean is the mode's 46.3 Hz
# at the running speed (auxbear modes) and whose largest lead there is
# asin((2 - 1) / (2 + 1)) = 19.5 deg. Its cases are studies/flexible-shaft.yaml's knocks.
# docs/guide/notch.md gives its modes, sensitivity and knocks beside the PID's.
name: flexible-lead
system: systems/flexible-shaft.yaml
parameters:
  magnetic_bearings:
    A: {controller: {kind: stages, stages: [{kind: pid}, {kind: lead_lag, zero_hz: 32.7, pole_hz: 65.5}]}}
    B: {controller: {kind: stages, stages: [{kind: pid}, {kind: lead_lag, zero_hz: 32.7, pole_hz: 65.5}]}}
integration: {method: rk4, dt: 2.0e-6, t_end: 0.3, save_every: 5}
cases:
  - name: conical
    initial: {V: 0.3, beta_deg: 135, shape: conical}
  - name: cylindrical
    initial: {V: 0.3, beta_deg: 135}
