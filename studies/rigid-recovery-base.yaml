# Base of the open-loop recovery maps of the rigid rotor's tilting rub (the conical case of
# studies/rigid-conical.yaml, a rub at bearing A): a forward synchronous orbit of bearing A
# from 0.05 s, when the rub is established (case one-bearing), or of both bearings (case
# both-bearings). `auxbear map --case ... --axis actuation.phase_deg=...` maps them.
name: rigid-recovery
system: systems/rigid-two-bearing.yaml
# Classed at t_end: every cell is a system of its own (its orbit's phase and amplitude), so
# at the asymptotic horizon each unstable rub would build a manifold of its own, each of its
# samples followed for up to 30 s. The rub these maps start from is transient at the
# asymptotic horizon and goes on as an intermittent rub (README: Rotor systems).
integration: {method: rk4, dt: 2.0e-6, t_end: 0.3, save_every: 5, horizon: t_end}
cases:
  - name: one-bearing
    initial: {V: 0.3, beta_deg: 135, shape: conical}
    actuation: {bearing: A, kind: circular, amplitude: 2.0e-4, phase_deg: 180, start: 0.05}
  - name: both-bearings
    initial: {V: 0.3, beta_deg: 135, shape: conical}
    actuation:
      - {bearing: A, kind: circular, amplitude: 2.0e-4, phase_deg: 180, start: 0.05}
      - {bearing: B, kind: circular, amplitude: 2.0e-4, phase_deg: 180, start: 0.05}
