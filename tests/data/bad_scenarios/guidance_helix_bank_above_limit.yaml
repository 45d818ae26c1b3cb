# expect: guidance.radius_m: 2000 m needs a steady bank of 0.87 rad at the trim airspeed 152.4 m/s, above guidance.phi_limit_rad = 0.5 rad
# expect: the smallest feasible radius is 4336 m (radius_m: auto gives 7657 m
# a 2 km helix at 152.4 m/s needs 0.87 rad of bank; the guidance may command 0.5 rad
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
  radius_m: 2000.0
