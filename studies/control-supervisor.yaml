# The paper's practical procedure (conclusion 3) on the Figure 4 rub: a supervisor detects
# persistent contact (5 revolutions at >= 90 % contact), starts a forward synchronous bearing
# orbit of 0.21 c_r at phase 180 deg from the *estimated* unbalance phase (levitated record
# of 0.1 s, 1 um sensor noise), and stops it after 10 contact-free revolutions.
name: control-supervisor
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.25, save_every: 5}
cases:
  - name: supervised
    initial: {V: 0.3, beta_deg: 135}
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
