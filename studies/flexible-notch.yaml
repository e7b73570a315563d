# The flexible rotor (studies/systems/flexible-shaft.yaml) with a notch at its first bending
# mode in both magnetic bearings' controllers: the paper-rule PID (w_I 2 rad/s, as the system
# gives) times a notch at 46.3 Hz, the mode's frequency at the running speed (auxbear modes
# studies/systems/flexible-shaft.yaml: 46.28 Hz backward, 46.32 Hz forward at 1000 rad/s),
# 10 Hz wide and 20 dB deep. The bearings are what damp that mode (zeta 0.0216 under the PID,
# of which the shaft's modal damping is 0.005), and the notch takes their gain and phase there
# away: the levitated rotor is unstable (auxbear modes: largest real part +95 1/s), so auxbear
# run refuses this study. auxbear modes and auxbear sensitivity read it (make controllers);
# studies/flexible-lead.yaml is the variant that works. docs/guide/notch.md.
name: flexible-notch
system: systems/flexible-shaft.yaml
parameters:
  magnetic_bearings:
    A: {controller: {kind: stages, stages: [{kind: pid}, {kind: notch, frequency_hz: 46.3, width_hz: 10.0, depth_db: 20.0}]}}
    B: {controller: {kind: stages, stages: [{kind: pid}, {kind: notch, frequency_hz: 46.3, width_hz: 10.0, depth_db: 20.0}]}}
integration: {method: rk4, dt: 2.0e-6, t_end: 0.3, save_every: 5}
cases:
  - name: conical
    initial: {V: 0.3, beta_deg: 135, shape: conical}
  - name: cylindrical
    initial: {V: 0.3, beta_deg: 135}
