# expect: guidance.acceptance_radius_m: 20000 m holds every waypoint from the start (the farthest is 1.063e+04 m away): Algorithm 2 would pass them all at t = 0
# an acceptance sphere wider than the whole reference: the law would finish at t = 0
name: bad
duration_s: 30.0
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 3048.0, airspeed_mps: 152.4}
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
  trajectory: single_waypoint
  acceptance_radius_m: 20000.0
