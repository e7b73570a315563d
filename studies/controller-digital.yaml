# The zone-A PID of controller-zone-a.yaml (w_n 880 rad/s, zeta 0.5) run digitally: sampled
# at 10 kHz (63 samples a revolution at 1000 rad/s: 10.027 kHz) with one sample of
# computation delay, Figure 4's disturbance. docs/guide/digital.md.
name: controller-digital
system:
  rotor: {kind: point}
  unbalances: [{magnitude: 4.25e-4}]
  magnetic_bearings:
    - {name: MB, w_n: 880.0, zeta: 0.5, digital: {sample_rate: 10000, delay_samples: 1}}
  auxiliary_bearings: [{name: AB}]
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: beta+135
    initial: {V: 0.3, beta_deg: 135}
