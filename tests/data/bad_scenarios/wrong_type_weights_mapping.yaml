# expect: controllers[0].loop.Q: expected a list, got a mapping
# weights by name instead of a list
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
      Q: {airspeed_mps: 1.0, theta_rad: 1000.0}
      R: [10.0, 100.0]
setpoints:
  theta_rad: [[0.0, 0.0], [1.0, 0.02]]
