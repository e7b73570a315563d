# A base shock from levitation: the housing takes a 5 ms half-sine pulse (a naval or
# seismic shock specification's shape) while the rotor runs on its steady unbalance orbit.
# 20 g along +45 deg equals eq. 15's V = 0.62 m/s at beta = -135 deg as a velocity change
# (model.disturbance), but the rotor starts from its orbit, not touching the bearing.
# Monte Carlo over direction, level and unbalance phase: make figures (mc-shock.h5).
name: shock
system: paper-table1
integration: {method: auto, t_end: 0.25, early_exit: true}
cases:
  - name: shock
    initial: {levitated: true}
    disturbance: {kind: base_shock, shape: half_sine, peak_g: 20, duration: 0.005, direction_deg: 45, start: 0.0}
