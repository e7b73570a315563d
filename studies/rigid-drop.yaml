# Both magnetic bearings of the two-bearing rigid rotor (studies/systems/rigid-two-bearing.yaml)
# fail at 10 ms under gravity: the rotor drops onto both auxiliary bearings at constant
# speed, from its levitated orbit. A lubricated ring (the paper's mu 0.05) and a dry one (mu 0.3).
name: rigid-drop
system: systems/rigid-two-bearing.yaml
parameters:
  environment: {gravity: 9.81, gravity_direction_deg: -90}
integration: {method: rk4, dt: 2.0e-6, t_end: 0.3, save_every: 5}
cases:
  - name: drop-mu0.05
    initial: {levitated: true}
    events:
      - {t: 0.01, set: {magnetic_bearings.A.enabled: false, magnetic_bearings.B.enabled: false}}
  - name: drop-dry-mu0.3
    initial: {levitated: true}
    parameters:
      auxiliary_bearings: {A.contact.friction: 0.3, B.contact.friction: 0.3}
    events:
      - {t: 0.01, set: {magnetic_bearings.A.enabled: false, magnetic_bearings.B.enabled: false}}
