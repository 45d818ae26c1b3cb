# expect: controllers[0].loop.Q_integral: required when integral_cvs is given
# integral action without its weights
name: bad
duration_s: 6.0
plants: [linear]
model: reduced_longitudinal
controllers:
  - name: lqr
    type: lqr
    dt_s: 0.05
    loop:
      cvs: [airspeed_mps, theta_rad]
      Q: [1.0, 0.0, 1000.0, 10.0]
      R: [10.0, 100.0]
      integral_cvs: [theta_rad]
setpoints:
  theta_rad: [[0.0, 0.0], [1.0, 0.02]]
