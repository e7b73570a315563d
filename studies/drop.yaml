# A full-speed drop of Table 1's rotor (API 617 / ISO 14839 drop analysis): gravity on, the
# rotor levitated under its weight (the PID integral carries it), the magnetic bearing fails
# at 10 ms. The rotor then runs down freely (I_p = 5e-3 kg m^2: 4.25 kg as a 97 mm disc) on
# a rolling-element touchdown bearing whose race
# (1.2e-5 kg m^2: 50 g at 15 mm) the contact friction spins up against its drag; friction
# follows the slip through the regularised law.
name: drop
system: paper-table1
integration: {method: auto, t_end: 0.5}
metrics: {final_window: 0.2}  # five revolutions down to 160 rad/s
parameters:
  environment: {gravity: 9.81, gravity_direction_deg: -90}
  rotor: {spin: free, polar_inertia: 5.0e-3, rundown_speed: 900}
  bearing: {race_inertia: 1.2e-5, race_drag: 1.0e-5}
  contact: {friction: 0.1, friction_law: regularized, slip_velocity: 0.05}
cases:
  - name: drop
    initial: {levitated: true}
    events: [{t: 0.01, set: {magnetic_bearing.enabled: false}}]
  - name: drop-dry
    description: the same drop onto a dry ring that does not turn (race fixed), friction 0.3
    initial: {levitated: true}
    parameters: {bearing: {race_inertia: 0.0}, contact: {friction: 0.3}}
    events: [{t: 0.01, set: {magnetic_bearing.enabled: false}}]
