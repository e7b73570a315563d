# The paper's rotor as the one-station description under a PID in ISO 14839-3 zone A:
# the paper's gain rule at twice its stiffness (w_n 880 rad/s) and damping ratio 0.5
# (auxbear sensitivity: peak 1.99 at 139 Hz). Figure 4's disturbance recovers after one
# contact, and its beta x V map has no rub (make figures). docs/guide/sensitivity.md.
name: controller-zone-a
system:
  rotor: {kind: point}
  unbalances: [{magnitude: 4.25e-4}]
  magnetic_bearings: [{name: MB, w_n: 880.0, zeta: 0.5}]
  auxiliary_bearings: [{name: AB}]
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: beta+135
    initial: {V: 0.3, beta_deg: 135}
