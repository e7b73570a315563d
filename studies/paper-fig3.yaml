# Figure 3 of the paper: temporary contact. V = 0.3 m/s, beta = -135 deg, Table 1 data.
name: paper-fig3
description: "Rotor response after contact, beta = -135 deg: one bounce, then contact-free"
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: beta-135
    initial: {V: 0.3, beta_deg: -135}
