# The main job's semi-helix, controllers, estimators and faults at another trim (1800 m / 130 m/s,
# near the low, slow end of 1500-9000 m and 120-220 m/s) under the path-following law (issue 14).
# radius_m: auto: the smallest whole-metre radius whose steady bank at the trim speed,
# atan(V^2/(g R)), is 60 % of the 0.5 rad bank limit (guidance.trajectories.auto_turn_radius_m):
# 130^2/(g tan 0.3) = 5572 m. 220 deg at that radius is 21.4 km, 165 s at 130 m/s; the run ends
# when the aircraft passes the path's end (end_on_complete, the default), within duration_s.
# The faults strike at half the path's time, 82.3 s. Results: docs/results.md "Guidance: Algorithm 2 and path
# following".
# The lateral loops' fault decisions watch the aileron only (watch: [aileron]): their banks
# assume the other surface delivers its command (others: commanded), so the rudder's window fit
# carries the aileron's loss — it was declared falsely in 5 flights of helix_faults_path,
# helix_path_low and helix_stuck_elevator (docs/fault-diagnosis.md). Every loop's window-fit
# decisions hold while the aircraft is far from its trim (valid_within: θ ±0.3 rad, airspeed
# ±20 m/s, altitude ±1000 m), where the models no longer hold.
name: helix_path_low
description: >-
  Semi-helix (220°, ±500 m, radius auto: 5572 m for a 0.3 rad steady bank) under path-following
  guidance at 1800 m / 130 m/s on the JSBSim F-16 and its linearisation; the main job's
  controllers and faults (elevator and aileron -50 % at 82.3 s).
duration_s: 175.0
seed: 0
plant_dt_s: 0.01
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 1800.0, airspeed_mps: 130.0}
linear_plant: {loe_applies_to: absolute}
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    longitudinal:
      decisions:   # valid_within: docs/fault-diagnosis.md
        valid_within: &envelope {theta_rad: 0.3, airspeed_mps: 20.0, alt_m: 1000.0}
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
      decisions: {watch: [aileron], valid_within: *envelope}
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
      decisions: {valid_within: *envelope}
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
      decisions: {watch: [aileron], valid_within: *envelope}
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
  law: path_following                 # docs/scenarios.md, "Path following"
  trajectory: semi_helix
  radius_m: auto                      # 5572 m at 130 m/s
  turn_angle_rad: 3.839724354387525   # 220°
  climb_m: 500.0
  dt_s: 0.1
  # the law's defaults, written out (guidance/path_following.py explains each)
  course_gain_rad_per_rad: 2.0        # k_chi: bank per rad of course error
  approach_angle_rad: 1.0             # chi_inf: course relative to the path far from it
  cross_track_gain_per_m: 1.0e-3      # k_e: the vector field's slope near the path
  cross_track_integral_gain_rad_per_m_s: 4.0e-5
  bank_preview_s: 1.0                 # curvature fed forward 1 s ahead
  climb_preview_s: 2.0                # climb gradient fed forward 2 s ahead
  flight_path_gain_rad_per_rad: 2.0   # k_gamma: extra pitch per rad of flight-path error
  altitude_time_constant_s: 5.0
  altitude_integral_gain_rad_per_m_s: 5.0e-5
  gamma_limit_rad: 0.15
  delta_theta_limit_rad: 0.2
faults:
  - {t_s: 82.3, surface: elevator, loe: -0.5}
  - {t_s: 82.3, surface: aileron, loe: -0.5}
limits:
  # Table 5.11 (ERRATA rows); throttle −0.2 … +0.8 about the 0.4564 trim, within 0 … 1
  throttle: {min: 0.2564, max: 1.0, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
