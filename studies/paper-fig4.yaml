# Figures 4 and 5 of the paper: persistent contact. V = 0.3 m/s, beta = +135 deg, Table 1 data.
name: paper-fig4
description: "Rotor response after contact, beta = +135 deg: forward synchronous rub"
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: beta+135
    initial: {V: 0.3, beta_deg: 135}
