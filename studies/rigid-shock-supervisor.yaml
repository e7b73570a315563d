# The shocks of rigid-shock.yaml against the paper's recovery procedure at both bearings:
# rigid-supervised.yaml's supervisor at 0.4 c_r (2e-4 m; the paper's 0.21 c_r does not
# free this rotor's rub), its orbit opposite the true unbalance phase (the estimator is
# the point rotor's), 5 revolutions of >= 90 % contact to start, 10 free ones to stop.
name: rigid-shock-supervisor
system: systems/rigid-two-bearing.yaml
integration: {method: auto, t_end: 0.25}
cases:
  - name: supervised
    initial: {levitated: true}
    disturbance: {kind: base_shock, shape: half_sine, peak_g: 20, duration: 0.005, direction_deg: 45, start: 0.0}
    supervisor:
      amplitude: 2.0e-4
      phase_deg: 180
      detect_revolutions: 5
      detect_fraction: 0.9
      stop_revolutions: 10
      unbalance_phase: "true"
    actuator: {stroke: 3.0e-4, force_limit: 2.0e4}
