# expect: guidance.step_rad: 0.5 rad is more than the whole turn_angle_rad = 0.2 rad; give at most 0.2 rad
# waypoint spacing wider than the whole turn (the generator refused it at set-up)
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
  trajectory: semi_helix
  turn_angle_rad: 0.2
  step_rad: 0.5
