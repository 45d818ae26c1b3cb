# Six waypoints from the start (issue 14): five 90° turns (right, right, left, left, right) and a
# climb or descent of 400 m on every leg (legs of 8, 14, 14, 14, 14 and 8 km), fault free, at
# the thesis trim (3048 m / 152.4 m/s), the controllers of waypoint.yaml, on the JSBSim F-16 and
# its linearisation. The run ends when the aircraft passes the path's end (end_on_complete);
# 600 s is a bound, not the flight time (Algorithm 2 needs ~490 s).
# The path-following law flies it: legs joined by fillets of 6490 m (a steady bank of 0.35 rad at
# the trim speed, 0.15 rad below the 0.5 rad limit; fillet_radius_m: auto's 7657 m, a bank of 60 %
# of the limit, would not fit: a 90° fillet takes its radius of each leg, and the 14 km legs
# hold two), altitude linear between the waypoints' stations (each fillet's midpoint).
# The law's gains are its defaults (the ones helix_faults_path.yaml writes out). Algorithm 2 on
# the same mission: waypoints_climbs.yaml.
name: waypoints_climbs_path
description: >-
  Six waypoints, five 90° turns, ±400 m on every leg, under path-following guidance (fillets of
  the auto radius at the waypoints) on the JSBSim F-16 and its linearisation; efficient and
  integral-action MPC, fault free.
duration_s: 600.0
seed: 0
plant_dt_s: 0.01
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 3048.0, airspeed_mps: 152.4}
linear_plant: {loe_applies_to: absolute}
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      horizons_s: [3.5, 3.5]
      Q: [150.0, 150.0]
      R: [1.0, 0.1]
      integrator_states: false
      estimator: &bank_lon_empc
        type: observer_bank
        feed: measurement
        loe_signal: absolute
        bins: any
        epsilon: [40.0, 40.0]
        ma_length: 40
        fft_length: 160
        min_amplitude: 1.0e-3
        others: estimated
        update_every: 10
      reconfiguration: eq58
      reconfigure_inputs: [elevator]
    lateral:
      cvs: [beta_rad, phi_rad]
      horizons_s: [1.0, 1.0]
      Q: [150.0, 150.0]
      R: [1.0, 0.1]
      integrator_states: false
      estimator: &bank_lat_empc
        <<: *bank_lon_empc
        epsilon: [50.0, 100.0]
        others: commanded
      reconfiguration: eq58
      reconfigure_inputs: [aileron]
  - name: impc
    type: impc
    dt_s: 0.05
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      n_p: 15
      n_c: 1
      Q: [100.0, 900.0]
      R: [1.0, 1.0]
      integrator_states: false
      estimator:
        <<: *bank_lon_empc
        epsilon: [5.0, 2.0]
        ma_length: 8
        fft_length: 32
        update_every: 2
    lateral:
      cvs: [beta_rad, phi_rad]
      n_p: 10
      n_c: 1
      Q: [150.0, 150.0]
      R: [1.0, 1.0]
      integrator_states: false
      estimator:
        <<: *bank_lat_empc
        epsilon: [4.0, 5.0]
        ma_length: 8
        fft_length: 32
        update_every: 2
guidance:
  law: path_following
  trajectory: waypoints
  waypoints_m:                          # north, east, up from the start, m
    - [8000.0, 0.0, 400.0]
    - [8000.0, 14000.0, 0.0]             # 90° right
    - [-6000.0, 14000.0, 400.0]          # 90° right
    - [-6000.0, 28000.0, 0.0]            # 90° left
    - [8000.0, 28000.0, 400.0]           # 90° left
    - [8000.0, 36000.0, 0.0]             # 90° right
  fillet_radius_m: 6490.0              # 152.4^2 / (g tan(0.5 - 0.15)); auto (7657 m) does not fit
  dt_s: 0.1
faults: []
limits:
  # Table 5.11 (ERRATA rows); throttle −0.2 … +0.8 about the 0.4564 trim, within 0 … 1
  throttle: {min: 0.2564, max: 1.0, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
