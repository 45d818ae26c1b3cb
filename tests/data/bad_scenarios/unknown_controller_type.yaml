# expect: controllers[0].type: 'pid': expected one of empc, impc, lqr
# a controller type that does not exist
name: bad
duration_s: 6.0
plants: [linear]
model: reduced_longitudinal
controllers:
  - name: lqr
    type: pid
    dt_s: 0.05
    loop:
      cvs: [airspeed_mps, theta_rad]
      Q: [1.0, 0.0, 1000.0, 10.0]
      R: [10.0, 100.0]
setpoints:
  theta_rad: [[0.0, 0.0], [1.0, 0.02]]
