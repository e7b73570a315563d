# A flexible steel shaft (30 mm journals, a 25 mm waist) with a central disk on two magnetic
# bearings and two auxiliary bearings. Its first critical speed, a bending mode (the disk
# moves against the shaft's ends), is near 300 rad/s: it runs at 1000 rad/s, above it
# (auxbear modes studies/systems/flexible-shaft.yaml --speed-range 0:2000:41).
rotor:
  kind: shaft
  speed: 1000.0
  material: {density: 7850.0, youngs_modulus: 2.1e11, poisson_ratio: 0.3}
  sections:
    - {length: 0.10, outer_diameter: 0.030, elements: 2}
    - {length: 0.50, outer_diameter: 0.025, elements: 8}
    - {length: 0.10, outer_diameter: 0.030, elements: 2}
  disks:
    - {position: 0.35, mass: 6.0, polar_inertia: 0.0192, diametral_inertia: 0.0096}
  reduction: {modes: 4, modal_damping: 0.005}
unbalances:
  - {position: 0.35, magnitude: 8.5e-4}
# The paper's integral corner (w_I = 10 rad/s) makes each bearing anti-damping below
# sqrt(K_i / K_d) = 317 rad/s, where this rotor's first bending mode lies (46 Hz): the
# levitated rotor would be unstable (auxbear modes shows zeta < 0). A slower integral moves
# that corner to 142 rad/s.
magnetic_bearings:
  - {name: A, position: 0.06, w_I: 2.0}
  - {name: B, position: 0.64, w_I: 2.0}
auxiliary_bearings:
  - {name: A, position: 0.02}
  - {name: B, position: 0.68}
