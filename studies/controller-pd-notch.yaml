# The paper's rotor as the one-station description under a PD plus a notch, with the paper
# PID's stiffness and damping (Table 1's K_p and K_d, no integral) and the same 16 kHz
# first-order low-pass as studies/controller-pd.yaml: Figure 4's disturbance.
#
# The notch sits at the rub's strongest line at the sensors, 3 Omega (3 x 1000 rad/s =
# 477.5 Hz), 40 Hz wide and 20 dB deep, so that the controller does not chase it. The paper's
# 4 Omega harmonic of Figure 4's rub (which it puts down to the bearing's four pole pairs) is
# seen in the rotating frame; the sensors, which do not turn, see it at Omega -+ 4 Omega: a
# backward 3 Omega line and a forward 5 Omega one (7 and 2 um under controller-pd, and
# nothing at 4 Omega). The point rotor has no bending mode to notch. A synchronous notch
# (1X, 159 Hz) against unbalance or sensor runout is out for this loop, which has almost no
# phase to spare at its 70 Hz mode: 20 Hz wide and 20 dB deep it leaves the levitated rotor
# unstable (auxbear check refuses it: poles 24.8 +- 436j 1/s), and 10 Hz wide it is stable
# with a sensitivity peak of 156 (auxbear sensitivity). docs/guide/notch.md gives this
# design's sensitivity, the rub's multipliers and its beta x V basin.
name: controller-pd-notch
system:
  rotor: {kind: point}
  unbalances: [{magnitude: 4.25e-4}]
  magnetic_bearings:
    - name: MB
      # (K_d s + K_p) (s^2 + 2 d z w s + w^2) / ((1e-5 s + 1) (s^2 + 2 z w s + w^2)) [V/m]:
      # w = 2 pi 477.46 Hz (3 Omega), z = 40 / (2 x 477.46), d = 10^(-20 / 20) = 0.1
      controller:
        kind: transfer_function
        numerator: [1.5518672199170125, 16419.915540330043, 14378502.223330848, 147428215767.63486]
        denominator: [1.0e-5, 1.002513274122872, 341.32741228718345, 9000000.0]
  auxiliary_bearings: [{name: AB}]
integration: {method: rk4, dt: 2.0e-6, t_end: 0.2, save_every: 5}
cases:
  - name: beta+135
    initial: {V: 0.3, beta_deg: 135}
