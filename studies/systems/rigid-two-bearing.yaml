# A rigid rotor of twice the paper's mass on two magnetic and two auxiliary bearings, with
# tilt and gyroscopic coupling. Its unbalance lies in the two bearing planes, 90 deg apart:
# a static part and a couple, so the conical mode is forced as well as the cylindrical one.
# Each magnetic bearing carries half the mass (the lever rule) with the paper's gains rule.
# Modes: auxbear modes studies/systems/rigid-two-bearing.yaml --speed-range 0:2000:41
rotor:
  kind: rigid
  speed: 1000.0
  mass: 8.5                 # [kg]
  polar_inertia: 0.01       # [kg m^2]
  transverse_inertia: 0.12  # about a diameter through the centre of mass [kg m^2]
  center_of_mass: 0.2       # [m] from the left end
unbalances:
  - {position: 0.05, magnitude: 4.25e-4, phase_deg: 0}
  - {position: 0.35, magnitude: 4.25e-4, phase_deg: 90}
magnetic_bearings:
  - {name: A, position: 0.05}
  - {name: B, position: 0.35}
auxiliary_bearings:       # outboard of the magnetic bearings, Table 1 rings and mounts
  - {name: A, position: 0.02}
  - {name: B, position: 0.38}
