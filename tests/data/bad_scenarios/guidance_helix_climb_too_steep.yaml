# expect: guidance.climb_m: 500 m over half the helix (40 m of arc) is a climb angle of 1.49 rad, steeper than guidance.delta_theta_limit_rad = 0.1 rad lets Algorithm 2 command; give at most 4.013 m
# a 0.01 rad helix that still climbs the default 500 m: 85° of flight-path angle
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
  turn_angle_rad: 0.01
  step_rad: 0.005
