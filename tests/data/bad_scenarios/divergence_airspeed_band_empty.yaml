# expect: divergence.min_airspeed_mps: must be < max_airspeed_mps = 100 m/s, got 200 m/s
# an airspeed band that every flight leaves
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
setpoints:
  theta_rad: [[0.0, 0.0], [1.0, 0.02]]
divergence: {min_airspeed_mps: 200.0, max_airspeed_mps: 100.0}
