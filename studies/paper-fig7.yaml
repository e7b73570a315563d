# Figures 7 and 8 of the paper: the Figure 4 rub (V = 0.3 m/s, beta = +135 deg) with an
# open-loop forward synchronous bearing orbit of 1.05e-4 m = 0.21 c_r ("just over 20 % of
# the radial clearance"), started at t = 0, 0.01 and 0.05 s.
# Phase: the paper says only "appropriately phased". The phase map (make figures:
# results/figures/fig7-phase-map.png) shows recovery for every start delay in a band around
# phi_b = 180 deg (130..-120 deg for starts at 0 and 0.01 s, 150..-140 deg at 0.05 s);
# these figures use its centre, 180 deg: the bearing orbit opposite the unbalance vector.
name: paper-fig7
description: "Open-loop forward synchronous bearing whirl, 0.21 c_r, phase 180 deg"
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: whirl-from-0
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 1.05e-4, phase_deg: 180, sign: +1, start: 0.0}
  - name: whirl-from-10ms
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 1.05e-4, phase_deg: 180, sign: +1, start: 0.01}
  - name: whirl-from-50ms
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 1.05e-4, phase_deg: 180, sign: +1, start: 0.05}
