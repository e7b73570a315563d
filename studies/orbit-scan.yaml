# The Figure 4 disturbance's rub and its periodic orbit across the integral gain, the speed,
# the unbalance and the mount damping (one at a time, the rest Table 1):
#   auxbear orbit studies/orbit-scan.yaml --all
name: orbit-scan
description: "Forward synchronous rub orbit of Figure 4 (V = 0.3 m/s, beta = 135 deg) across parameters"
system: paper-table1
integration: {method: auto, dt: 2.0e-5, t_end: 0.4}
cases:
  - name: w_I=2.5
    initial: {V: 0.3, beta_deg: 135}
    parameters: {magnetic_bearing: {w_I: 2.5}}
  - name: w_I=5
    initial: {V: 0.3, beta_deg: 135}
    parameters: {magnetic_bearing: {w_I: 5}}
  - name: w_I=10
    initial: {V: 0.3, beta_deg: 135}
    parameters: {magnetic_bearing: {w_I: 10}}
  - name: w_I=20
    initial: {V: 0.3, beta_deg: 135}
    parameters: {magnetic_bearing: {w_I: 20}}
  - name: w_I=30
    initial: {V: 0.3, beta_deg: 135}
    parameters: {magnetic_bearing: {w_I: 30}}
  - name: w_I=40
    initial: {V: 0.3, beta_deg: 135}
    parameters: {magnetic_bearing: {w_I: 40}}
  - name: speed=700
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {speed: 700}}
  - name: speed=800
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {speed: 800}}
  - name: speed=900
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {speed: 900}}
  - name: speed=1000
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {speed: 1000}}
  - name: speed=1100
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {speed: 1100}}
  - name: eccentricity=5e-05
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {eccentricity: 5e-05}}
  - name: eccentricity=0.0001
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {eccentricity: 0.0001}}
  - name: eccentricity=0.00016
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {eccentricity: 0.00016}}
  - name: eccentricity=0.0002
    initial: {V: 0.3, beta_deg: 135}
    parameters: {rotor: {eccentricity: 0.0002}}
  - name: damping=1000
    initial: {V: 0.3, beta_deg: 135}
    parameters: {mount: {damping: 1000}}
  - name: damping=2500
    initial: {V: 0.3, beta_deg: 135}
    parameters: {mount: {damping: 2500}}
  - name: damping=3000
    initial: {V: 0.3, beta_deg: 135}
    parameters: {mount: {damping: 3000}}
  - name: damping=4000
    initial: {V: 0.3, beta_deg: 135}
    parameters: {mount: {damping: 4000}}
