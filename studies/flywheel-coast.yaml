# A flywheel-like rotor coasting for one hour on its touchdown bearing in a vacuum (issue 28;
# docs/guide/drops.md). Our own design, not a machine's: a 20 kg rotor (the one-station
# description, a point mass) spinning at 3770 rad/s (36,000 rpm) with a polar inertia of
# 0.1 kg m^2 (a 0.2 m steel disk), balanced to 2 um (4e-5 kg m, ISO 1940 G 7.5), dropped at
# full speed onto a 6205-sized ball bearing under gravity when its magnetic bearing fails at
# 10 ms. The inner race spins up under the journal's friction and turns against a drag of
# 3e-6 N m s (0.011 N m, 40 W at full speed: a lightly greased bearing of that size); the
# rotor then rolls at the bottom of the clearance and runs down through the race's drag.
# In a vacuum there is no convection: the bodies radiate (emissivity 0.3), and the housing
# conducts 1 W/K through its mount to the frame at the ambient.
name: flywheel-coast
system:
  rotor: {kind: point, mass: 20.0, speed: 3770.0, spin: free, spin_inertia: 0.1}
  unbalances: [{magnitude: 4.0e-5}]
  magnetic_bearings: [{name: MB}]
  auxiliary_bearings:
    - name: AB
      contact: {friction: 0.1, friction_law: regularized, slip_velocity: 0.05}
      bearing:
        kind: ball
        race_inertia: 1.2e-5
        race_drag: 3.0e-6
        balls: {count: 9, ball_diameter: 7.938e-3, pitch_diameter: 38.5e-3}
      thermal:
        journal: {capacity: 150.0, emissivity: 0.3, area: 0.01}
        inner_race: {capacity: 25.0, emissivity: 0.3, area: 0.002}
        elements: {capacity: 10.0}
        outer_race: {capacity: 30.0, emissivity: 0.3, area: 0.002}
        housing: {capacity: 2000.0, convection: 1.0, emissivity: 0.3, area: 0.1}
        links: {journal_inner_race: 5.0, inner_race_elements: 2.0, elements_outer_race: 2.0,
                outer_race_housing: 8.0}
        temperature_limit: 393.15
  environment: {gravity: 9.81, gravity_direction_deg: -90}
integration: {method: auto, t_end: 3600.0, history_rows: 20000}
metrics: {final_window: 0.2}
cases:
  - name: coast
    description: one hour of coasting in a vacuum after a drop at 36,000 rpm
    initial: {levitated: true}
    events: [{t: 0.01, set: {magnetic_bearings.MB.enabled: false}}]
