# Six waypoints from the start (issue 14): five 90° turns (right, right, left, left, right) and a
# climb or descent of 400 m on every leg (legs of 8, 14, 14, 14, 14 and 8 km), fault free, at
# the thesis trim (3048 m / 152.4 m/s), the controllers of waypoint.yaml, on the JSBSim F-16 and
# its linearisation. The run ends when the aircraft passes the path's end (end_on_complete);
# 600 s is a bound, not the flight time (Algorithm 2 needs ~490 s).
# Algorithm 2 (pursuit of the next waypoint, the thesis's law) flies it here; the same mission
# under the path-following law is waypoints_climbs_path.yaml. Results: docs/results.md "Guidance:
# Algorithm 2 and path following".
name: waypoints_climbs
description: >-
  Six waypoints, five 90° turns, ±400 m on every leg, under Algorithm 2 guidance on the JSBSim
  F-16 and its linearisation; efficient and integral-action MPC, fault free.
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
  trajectory: waypoints
  waypoints_m:                          # north, east, up from the start, m
    - [8000.0, 0.0, 400.0]
    - [8000.0, 14000.0, 0.0]             # 90° right
    - [-6000.0, 14000.0, 400.0]          # 90° right
    - [-6000.0, 28000.0, 0.0]            # 90° left
    - [8000.0, 28000.0, 400.0]           # 90° left
    - [8000.0, 36000.0, 0.0]             # 90° right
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
