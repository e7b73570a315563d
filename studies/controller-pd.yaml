# The paper's rotor as the one-station description under its PD gains without the integral
# (a 16 kHz first-order low-pass makes the derivative proper): Figure 4's disturbance.
# Its rub is a stable orbit (auxbear orbit: max |mu| 0.593), an attractor, where under the
# PID it is unstable (1.0125) and ends. docs/guide/sensitivity.md.
name: controller-pd
system:
  rotor: {kind: point}
  unbalances: [{magnitude: 4.25e-4}]
  magnetic_bearings:
    - name: MB
      controller:   # (K_d s + K_p) / (1e-5 s + 1) [V/m], Table 1's K_d and K_p
        kind: transfer_function
        numerator: [1.5518672199170125, 16380.912863070538]
        denominator: [1.0e-5, 1.0]
  auxiliary_bearings: [{name: AB}]
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: beta+135
    initial: {V: 0.3, beta_deg: 135}
