# The paper's recovery procedure against base shocks: the shock of shock.yaml, and the
# supervisor of control-supervisor.yaml (5 revolutions of >= 90 % contact start a forward
# synchronous bearing orbit of 0.21 c_r at 180 deg from the estimated unbalance phase; 10
# contact-free revolutions stop it). Its success probability over random shocks:
# make figures (mc-shock-supervisor.h5).
name: shock-supervisor
system: paper-table1
integration: {method: auto, t_end: 0.25}
cases:
  - name: supervised
    initial: {levitated: true}
    disturbance: {kind: base_shock, shape: half_sine, peak_g: 20, duration: 0.005, direction_deg: 45, start: 0.0}
    supervisor:
      amplitude: 1.05e-4
      phase_deg: 180
      detect_revolutions: 5
      detect_fraction: 0.9
      stop_revolutions: 10
      unbalance_phase: estimated
      sensor_noise: 1.0e-6
      estimation_time: 0.1
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
