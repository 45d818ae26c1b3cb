# expect: guidance.fillet_radius_m: the fillets of radius 7657 m do not fit on the leg from waypoint 1 to 2 (5000 m, needs 15314 m)
# two 90° turns 5 km apart: the auto fillets (6.49 km at 152.4 m/s) need 13 km of that leg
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
  waypoints_m: [[8000.0, 0.0, 0.0], [8000.0, 5000.0, 0.0], [0.0, 5000.0, 0.0]]
