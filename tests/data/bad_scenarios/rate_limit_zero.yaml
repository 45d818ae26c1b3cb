# expect: limits.elevator.rate_max_per_s: must be > 0, got 0
# a rate limit of 0 (use a loss of effectiveness of -1 for a stuck surface)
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
limits:
  elevator: {rate_max_per_s: 0.0}
