# expect: limits.elevator.rate_max_per_s: 1e-08 per s moves the surface by at most 5e-10 per step of controllers[0].dt_s = 0.05 s; it must exceed 1e-09
# a rate limit that cannot move the elevator in one controller step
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
  elevator: {rate_max_per_s: 1.0e-8}
