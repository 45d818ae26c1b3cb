# expect: controllers[0].name: 'lqr\n' is not a usable name
# a controller name ending in a newline would make the file 'linear-lqr\n.csv' (issue 16)
name: lqr_linear_thesis
description: >-
  Thesis §4.2.6 reduced-order longitudinal model on the linear plant. LQR and LQI hold the
  airspeed and track a +0.02 rad pitch step at 5 s (a steady climb at constant speed).
duration_s: 60.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: reduced_longitudinal
controllers:
  - name: "lqr\n"
    type: lqr
    dt_s: 0.05
    loop:
      cvs: [airspeed_mps, theta_rad]
      # states: airspeed_mps, alpha_rad, theta_rad, q_radps
      Q: [1.0, 0.0, 1000.0, 10.0]
      # inputs: throttle (0..1), elevator (rad)
      R: [10.0, 100.0]
  - name: lqi
    type: lqr
    dt_s: 0.05
    loop:
      cvs: [airspeed_mps, theta_rad]
      Q: [1.0, 0.0, 1000.0, 10.0]
      R: [10.0, 100.0]
      integral_cvs: [airspeed_mps, theta_rad]
      Q_integral: [0.1, 100.0]
setpoints:
  airspeed_mps: [[0.0, 0.0]]
  theta_rad: [[0.0, 0.0], [5.0, 0.02]]
outputs:
  plots: true
