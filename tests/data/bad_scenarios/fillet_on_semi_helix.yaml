# expect: guidance.fillet_radius_m: belongs to the waypoint trajectories, not semi_helix
# a fillet radius on a helix, which has no corners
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
  trajectory: semi_helix
  fillet_radius_m: 5000.0
