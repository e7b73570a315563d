# Table 1's rotor dropped at full speed and followed to rest (issue 28; docs/guide/drops.md):
# the one-station description under gravity, levitated, its magnetic bearing failing at
# 10 ms; the rotor then runs down freely (I_p 5e-3 kg m^2) on its touchdown bearing until
# its spin falls to 10 rad/s (integration.until; t_end is the limit), with a lumped thermal
# network in the bearing (the bodies' capacities of a 30 mm bearing in a steel housing that
# convects 2 W/K to the air). Two bearings: the paper's ring, which does not turn, and a
# 6205-sized ball bearing whose inner race the friction spins up against its drag.
name: drop-to-rest
system:
  rotor: {kind: point, spin: free, spin_inertia: 5.0e-3}
  unbalances: [{magnitude: 4.25e-4}]
  magnetic_bearings: [{name: MB}]
  auxiliary_bearings:
    - name: AB
      contact: {friction: 0.1, friction_law: regularized, slip_velocity: 0.05}
      thermal:
        journal: {capacity: 40.0, emissivity: 0.3, area: 0.004}
        inner_race: {capacity: 25.0}
        elements: {capacity: 10.0}
        outer_race: {capacity: 30.0}
        housing: {capacity: 900.0, convection: 2.0}
        links: {journal_inner_race: 5.0, inner_race_elements: 2.0, elements_outer_race: 2.0,
                outer_race_housing: 8.0}
        temperature_limit: 353.15
  environment: {gravity: 9.81, gravity_direction_deg: -90}
integration: {method: auto, t_end: 400.0, until: {spin_speed: 10.0}, history_rows: 20000}
metrics: {final_window: 0.2}
cases:
  - name: ring
    description: the paper's ring, fixed (it does not turn)
    initial: {levitated: true}
    events: [{t: 0.01, set: {magnetic_bearings.MB.enabled: false}}]
  - name: ball
    description: a 6205-sized ball bearing (9 balls of 7.938 mm on a 38.5 mm pitch), its inner race turning against a drag of 1e-4 N m s
    parameters:
      auxiliary_bearings:
        AB:
          bearing:
            kind: ball
            race_inertia: 1.2e-5
            race_drag: 1.0e-4
            balls: {count: 9, ball_diameter: 7.938e-3, pitch_diameter: 38.5e-3}
    initial: {levitated: true}
    events: [{t: 0.01, set: {magnetic_bearings.MB.enabled: false}}]
