# Base shocks from levitation on the two-bearing rigid rotor (studies/systems/rigid-two-
# bearing.yaml): the housing takes shock.yaml's 5 ms half-sine pulse, which acts on every
# mass of the rotor and on both rings. Monte Carlo over direction and level, with and
# without the supervisor (rigid-shock-supervisor.yaml): make figures (mc-rigid-shock.h5).
name: rigid-shock
system: systems/rigid-two-bearing.yaml
integration: {method: auto, t_end: 0.25}
cases:
  - name: shock
    initial: {levitated: true}
    disturbance: {kind: base_shock, shape: half_sine, peak_g: 20, duration: 0.005, direction_deg: 45, start: 0.0}
