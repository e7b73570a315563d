# Base case for a beta x V map at 1450 rad/s, above the rub orbit's Neimark-Sacker point
# (1383 rad/s), where the forward synchronous rub is stable:
#   auxbear map --base studies/speed-1450-map-base.yaml --beta-range -180:175:72 \
#               --v-range 0.5:3:11 --early-exit -o map-1450.h5
name: speed-1450
description: "Table 1 at 1450 rad/s, eq. 15 disturbances"
system: paper-table1
parameters: {rotor: {speed: 1450}}
integration: {method: auto, dt: 2.0e-5, t_end: 0.2}
cases:
  - name: map
    initial: {V: 0.3, beta_deg: 135}
