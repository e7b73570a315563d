# The closed-loop laws of eq. 14 on the Figure 4 disturbance (V = 0.3 m/s, beta = +135 deg),
# each switched on before the first contact (t = 0) and once the rub is established
# (t = 0.05 s), within a 0.15 mm stroke and a 10 kN force limit:
#   (i)   bearing-damping: bearing state feedback adding 15000 N s/m of mount damping
#   (ii)  relative:        z_p = 0.3 (z_r - z_b), the bearing follows the relative motion
#   (iii) anticipation:    move towards z_r + 0.2 ms z_r' once it is beyond 0.4 mm
#   (iv)  force:           yield to the coupling force (pressure), z_p = -F / k_b
name: control-laws
system: paper-table1
integration: {method: rk4, dt: 2.0e-6, t_end: 0.25, save_every: 5}
cases:
  - name: bearing-damping-from-0
    initial: {V: 0.3, beta_deg: 135}
    control: {law: bearing, delta_damping: 15000, start: 0.0}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
  - name: relative-from-0
    initial: {V: 0.3, beta_deg: 135}
    control: {law: relative, gain: 0.3, start: 0.0}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
  - name: anticipation-from-0
    initial: {V: 0.3, beta_deg: 135}
    control: {law: anticipation, gain: 1.0, lookahead: 2.0e-4, trigger_radius: 4.0e-4, start: 0.0}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
  - name: force-from-0
    initial: {V: 0.3, beta_deg: 135}
    control: {law: force, gain: 1.0, start: 0.0}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
  - name: bearing-damping-from-50ms
    initial: {V: 0.3, beta_deg: 135}
    control: {law: bearing, delta_damping: 15000, start: 0.05}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
  - name: relative-from-50ms
    initial: {V: 0.3, beta_deg: 135}
    control: {law: relative, gain: 0.3, start: 0.05}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
  - name: anticipation-from-50ms
    initial: {V: 0.3, beta_deg: 135}
    control: {law: anticipation, gain: 1.0, lookahead: 2.0e-4, trigger_radius: 4.0e-4, start: 0.05}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
  - name: force-from-50ms
    initial: {V: 0.3, beta_deg: 135}
    control: {law: force, gain: 1.0, start: 0.05}
    actuator: {stroke: 1.5e-4, force_limit: 1.0e4}
