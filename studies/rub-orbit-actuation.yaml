# The Figure 4 rub's periodic orbit under an open-loop forward synchronous bearing orbit,
# one case per orbit phase: continue each over the amplitude, e.g.
#   auxbear continue studies/rub-orbit-actuation.yaml --case phase=180 --param actuation.amplitude=0:1.5e-4
name: rub-orbit-actuation
description: "Figure 4 rub (V = 0.3 m/s, beta = 135 deg) with a forward synchronous bearing orbit of amplitude 0 from t = 0"
system: paper-table1
integration: {method: auto, dt: 2.0e-5, t_end: 0.2}
cases:
  - name: phase=-180
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -180, sign: +1, start: 0.0}
  - name: phase=-165
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -165, sign: +1, start: 0.0}
  - name: phase=-150
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -150, sign: +1, start: 0.0}
  - name: phase=-135
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -135, sign: +1, start: 0.0}
  - name: phase=-120
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -120, sign: +1, start: 0.0}
  - name: phase=-105
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -105, sign: +1, start: 0.0}
  - name: phase=-90
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -90, sign: +1, start: 0.0}
  - name: phase=-75
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -75, sign: +1, start: 0.0}
  - name: phase=-60
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -60, sign: +1, start: 0.0}
  - name: phase=-45
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -45, sign: +1, start: 0.0}
  - name: phase=-30
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -30, sign: +1, start: 0.0}
  - name: phase=-15
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: -15, sign: +1, start: 0.0}
  - name: phase=0
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 0, sign: +1, start: 0.0}
  - name: phase=15
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 15, sign: +1, start: 0.0}
  - name: phase=30
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 30, sign: +1, start: 0.0}
  - name: phase=45
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 45, sign: +1, start: 0.0}
  - name: phase=60
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 60, sign: +1, start: 0.0}
  - name: phase=75
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 75, sign: +1, start: 0.0}
  - name: phase=90
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 90, sign: +1, start: 0.0}
  - name: phase=105
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 105, sign: +1, start: 0.0}
  - name: phase=120
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 120, sign: +1, start: 0.0}
  - name: phase=135
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 135, sign: +1, start: 0.0}
  - name: phase=150
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 150, sign: +1, start: 0.0}
  - name: phase=165
    initial: {V: 0.3, beta_deg: 135}
    actuation: {kind: circular, amplitude: 0.0, phase_deg: 165, sign: +1, start: 0.0}
