# expect: guidance.fillet_radius_m: a 3000 m fillet needs a steady bank of 0.668 rad
# expect: the smallest feasible radius is 4336 m
# a path-following fillet tighter than the bank limit allows at the trim speed
name: bad
duration_s: 60.0
plants: [jsbsim]
aircraft:
  type: f16
  trim: {altitude_m: 3048.0, airspeed_mps: 152.4}
controllers:
  - name: lqr
    type: lqr
    dt_s: 0.02
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      Q: [1.0, 0.0, 100.0, 400.0, 0.01]
      R: [100.0, 900.0]
    lateral:
      cvs: [beta_rad, phi_rad]
      Q: [1000.0, 400.0, 10.0, 10.0, 1.0]
      R: [400.0, 400.0]
guidance:
  law: path_following
  trajectory: waypoints
  waypoints_m: [[8000.0, 0.0, 0.0], [8000.0, 8000.0, 0.0]]
  fillet_radius_m: 3000.0
