# expect: aircraft.trim.altitude_m: must be >= 1 m, got 0
# the envelope said 0 m, which never trims: the airframe's contact points touch the ground (issue 16)
name: lqr_altitude_step
description: >-
  F-16 at 3048 m / 152.4 m/s on JSBSim and on its linearisation. LQR (integral action on
  airspeed) holds airspeed and altitude and steps the altitude by +20 m at 5 s; the lateral
  LQR holds wings level and zero sideslip. 90 s.
duration_s: 90.0
seed: 0
plant_dt_s: 0.01
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 0.0, airspeed_mps: 152.4}
controllers:
  - name: lqr
    type: lqr
    dt_s: 0.02
    longitudinal:
      cvs: [airspeed_mps, alt_m]
      # states: airspeed_mps, alpha_rad, theta_rad, q_radps, alt_m (weights ~ 1/max deviation²)
      Q: [1.0, 0.0, 100.0, 400.0, 0.01]
      # inputs: throttle (0..1), elevator (rad)
      R: [100.0, 900.0]
      # Integral action on airspeed only: the altitude state feedback already tracks the step
      # (steady error ~0.02 m on JSBSim); integrating the 20 m step error overshoots by 2-7 m.
      integral_cvs: [airspeed_mps]
      Q_integral: [0.05]
    lateral:
      cvs: [beta_rad, phi_rad]
      # states: beta_rad, phi_rad, p_radps, r_radps, psi_rad (psi weighted lightly: heading
      # drifts back slowly; a zero weight leaves the heading integrator undetectable)
      Q: [1000.0, 400.0, 10.0, 10.0, 1.0]
      # inputs: aileron (rad), rudder (rad)
      R: [400.0, 400.0]
      integral_cvs: [beta_rad]
      Q_integral: [10.0]
setpoints:
  alt_m: [[0.0, 0.0], [5.0, 20.0]]
outputs:
  plots: true
  settle_s: 20.0
