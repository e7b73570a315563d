# Base case for the actuation-phase map behind Figures 7 and 8: the Figure 4 rub
# (V = 0.3 m/s, beta = +135 deg) with a forward synchronous bearing orbit of 0.21 c_r
# ("just over 20 % of the radial clearance"). The paper does not give the phase;
# `auxbear map --axis actuation.phase_deg=... --axis actuation.start=...` maps it.
name: paper-fig7-phase
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: whirl
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 1.05e-4, phase_deg: 0, sign: +1, start: 0.0}
