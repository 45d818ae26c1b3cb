# expect: guidance.radius_m: 8000 m needs a steady bank of 0.472 rad at the trim airspeed 200 m/s, above guidance.phi_limit_rad = 0.4 rad
# expect: the smallest feasible radius is 9648 m
# the shipped 8 km helix at 7620 m and 200 m/s with a 0.4 rad bank limit: the limit is the
# guidance's, the speed the trim's
name: bad
duration_s: 30.0
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 7620.0, airspeed_mps: 200.0}
controllers:
  - name: lqr
    type: lqr
    dt_s: 0.02
    longitudinal:
      Q: [1.0, 0.0, 100.0, 400.0, 0.01]
      R: [100.0, 900.0]
    lateral:
      Q: [1000.0, 400.0, 10.0, 10.0, 1.0]
      R: [400.0, 400.0]
guidance:
  trajectory: semi_helix
  radius_m: 8000.0
  phi_limit_rad: 0.4
