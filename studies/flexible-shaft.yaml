# A flexible rotor above its first bending critical (studies/systems/flexible-shaft.yaml)
# knocked into both auxiliary bearings, with and without open-loop bearing orbits.
name: flexible-shaft
system: systems/flexible-shaft.yaml
integration: {method: rk4, dt: 2.0e-6, t_end: 0.3, save_every: 5}
cases:
  - name: conical
    initial: {V: 0.3, beta_deg: 135, shape: conical}
  - name: cylindrical
    initial: {V: 0.3, beta_deg: 135}
