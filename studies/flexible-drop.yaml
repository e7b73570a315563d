# A drop of the flexible rotor (studies/systems/flexible-shaft.yaml) at full speed: both
# magnetic bearings fail at 10 ms under gravity, from the levitated orbit, and the rotor
# runs down on its auxiliary bearings with its spin a state (the shaft's and disk's polar
# inertia), each race turning under its friction (regularised law) against its drag.
name: flexible-drop
system: systems/flexible-shaft.yaml
parameters:
  rotor: {spin: free}
  environment: {gravity: 9.81}
  auxiliary_bearings:
    A: {contact: {friction: 0.1, friction_law: regularized, slip_velocity: 0.05}, bearing: {race_inertia: 2.0e-5, race_drag: 1.0e-5}}
    B: {contact: {friction: 0.1, friction_law: regularized, slip_velocity: 0.05}, bearing: {race_inertia: 2.0e-5, race_drag: 1.0e-5}}
integration: {method: auto, t_end: 0.5, save_every: 50}
cases:
  - name: drop
    initial: {levitated: true}
    events:
      - {t: 0.01, set: {magnetic_bearings.A.enabled: false, magnetic_bearings.B.enabled: false}}
