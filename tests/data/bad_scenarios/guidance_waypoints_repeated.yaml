# expect: guidance.waypoints_m[1]: repeats guidance.waypoints_m[0] ([5000, 0, 100] m): a leg of zero length
# a waypoint written twice in a row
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
  trajectory: waypoints
  waypoints_m: [[5000.0, 0.0, 100.0], [5000.0, 0.0, 100.0], [9000.0, 3000.0, 0.0]]
