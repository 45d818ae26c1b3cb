# expect: guidance.radius_m: auto gives 764751 m at the trim airspeed 300 m/s and guidance.phi_limit_rad = 0.02 rad, above the 100000 m a turn may have
# radius_m: auto with a bank limit so small that the turn would be 765 km wide
name: bad
duration_s: 30.0
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 3048.0, airspeed_mps: 300.0}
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
  radius_m: auto
  phi_limit_rad: 0.02
