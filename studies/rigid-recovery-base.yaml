# Base of the open-loop recovery maps of the rigid rotor's tilting rub (the conical case of
# studies/rigid-conical.yaml, a rub at bearing A): a forward synchronous orbit of bearing A
# from 0.05 s, when the rub is established (case one-bearing), or of both bearings (case
# both-bearings). `auxbear map --case ... --axis actuation.phase_deg=...` maps them.
name: rigid-recovery
system: systems/rigid-two-bearing.yaml
integration: {method: rk4, dt: 2.0e-6, t_end: 0.3, save_every: 5}
cases:
  - name: one-bearing
    initial: {V: 0.3, beta_deg: 135, shape: conical}
    actuation: {bearing: A, kind: circular, amplitude: 2.0e-4, phase_deg: 180, start: 0.05}
  - name: both-bearings
    initial: {V: 0.3, beta_deg: 135, shape: conical}
    actuation:
      - {bearing: A, kind: circular, amplitude: 2.0e-4, phase_deg: 180, start: 0.05}
      - {bearing: B, kind: circular, amplitude: 2.0e-4, phase_deg: 180, start: 0.05}
