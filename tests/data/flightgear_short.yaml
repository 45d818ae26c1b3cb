name: flightgear_short
description: A 3 s bank (0.5 rad) and pull (+0.05 rad) on both plants, for tests/test_flightgear.py.
duration_s: 3.0
seed: 0
plant_dt_s: 0.01
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 3048.0, airspeed_mps: 152.4}
controllers:
  - name: impc
    type: impc
    dt_s: 0.05
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      n_p: 15
      n_c: 1
      Q: [100.0, 900.0]
      R: [1.0, 1.0]
      integrator_states: false
    lateral:
      cvs: [beta_rad, phi_rad]
      n_p: 10
      n_c: 1
      Q: [150.0, 150.0]
      R: [1.0, 1.0]
      integrator_states: false
setpoints:
  theta_rad: [[0.0, 0.0], [0.5, 0.05]]
  phi_rad: [[0.0, 0.0], [0.5, 0.5]]
outputs:
  plots: false
