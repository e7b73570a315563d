# The paper's recovery procedure (the supervisor: detect persistent contact, then run a
# synchronous orbit opposite the unbalance) on the rigid rotor's tilting rub
# (studies/rigid-conical.yaml, case conical), at every auxiliary bearing: at the paper's
# 0.21 c_r and at 0.4 c_r.
name: rigid-supervised
system: systems/rigid-two-bearing.yaml
integration: {method: rk4, dt: 2.0e-6, t_end: 0.4, save_every: 5}
cases:
  - name: supervisor-0.21cr
    initial: {V: 0.3, beta_deg: 135, shape: conical}
    supervisor: {amplitude: 1.05e-4, phase_deg: 180, unbalance_phase: "true"}
    actuator: {stroke: 3.0e-4, force_limit: 2.0e4}
  - name: supervisor-0.4cr
    initial: {V: 0.3, beta_deg: 135, shape: conical}
    supervisor: {amplitude: 2.0e-4, phase_deg: 180, unbalance_phase: "true"}
    actuator: {stroke: 3.0e-4, force_limit: 2.0e4}
