# expect: guidance.turn_angle_rad: 12.5664 rad is more than one full turn, which the helix generator cannot make
# expect: give at most 2π = 6.283185307179586 rad
# two full turns (4π): validate let up to 4π through and every run then failed at set-up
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
  turn_angle_rad: 12.566370614359172
