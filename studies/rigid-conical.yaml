# The two-bearing rigid rotor (studies/systems/rigid-two-bearing.yaml) knocked into its
# auxiliary bearings by eq. 15's disturbance applied as a tilt (conical: bearing A at -c_r
# moving at V exp(i beta), B mirrored through their midpoint) or as a translation.
name: rigid-conical
system: systems/rigid-two-bearing.yaml
integration: {method: rk4, dt: 2.0e-6, t_end: 0.3, save_every: 5}
cases:
  - name: conical
    initial: {V: 0.3, beta_deg: 135, shape: conical}
  - name: cylindrical
    initial: {V: 0.3, beta_deg: 135}
