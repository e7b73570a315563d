# Three drops of Table 1's rotor onto one touchdown bearing, ten minutes apart (issue 28;
# docs/guide/drops.md): the drop-to-rest study's ring case (the one-station description
# under gravity, levitated, its magnetic bearing failing at 10 ms, running down freely on
# the fixed ring until its spin falls to 10 rad/s) written three times. sequence: runs them
# in order; each drop starts with the bearing's five bodies where the drop before left them,
# cooled for 600 s with the journal apart (the rotor re-levitated and brought back to speed
# in the meantime), so the bearing sees what a qualification test's repeated drops give it.
name: drop-sequence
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
sequence: {cooling: 600.0}
cases:
  - name: drop-1
    initial: {levitated: true}
    events: [{t: 0.01, set: {magnetic_bearings.MB.enabled: false}}]
  - name: drop-2
    initial: {levitated: true}
    events: [{t: 0.01, set: {magnetic_bearings.MB.enabled: false}}]
  - name: drop-3
    initial: {levitated: true}
    events: [{t: 0.01, set: {magnetic_bearings.MB.enabled: false}}]
