# Figure 6 of the paper: bearing damping raised from 2500 to 17500 N s/m
# (a) at t = 0, before the first contact; (b) at t = 0.05 s, once the rub is established.
name: paper-fig6
description: "Active change of mount damping, beta = +135 deg"
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: damped-at-0
    initial: {V: 0.3, beta_deg: 135}
    events:
      - {t: 0.0, set: {mount.damping: 17500}}
  - name: damped-at-50ms
    initial: {V: 0.3, beta_deg: 135}
    events:
      - {t: 0.05, set: {mount.damping: 17500}}
