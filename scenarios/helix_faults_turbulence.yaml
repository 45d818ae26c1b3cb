# The main job in a realistic world (issue 10): the same aircraft, controllers, guidance and faults
# as helix_faults.yaml (see its notes), flown with a fighter's air-data + inertial sensors
# (sensors: preset standard, docs/sensors.md), MIL-F-8785C light turbulence (docs/scenarios.md,
# atmosphere) and three seeds. The controllers are the ones tuned for the noise-free world: this
# scenario is the measured baseline the estimation issue starts from (README, results).
name: helix_faults_turbulence
description: >-
  The main job (helix_faults) with the standard sensor suite, light turbulence and three seeds:
  semi-helix under Algorithm 2 guidance on the JSBSim F-16 and its linearisation, efficient and
  integral-action MPC with observer banks, elevator and aileron lose 50 % at 97.5 s. 195 s.
duration_s: 195.0
seeds: [1, 2, 3]
plant_dt_s: 0.01
atmosphere:
  turbulence: {model: milspec, severity: light}
sensors: {preset: standard}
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
      state_estimator: &kf_lon
        type: kalman
        turbulence: inertial
        state_disturbances: [theta_rad]
        process_std_per_sqrt_s: {theta_rad: 0.003, q_radps: 0.012}
        disturbance_std_per_sqrt_s: 0.01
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
      reconfiguration: eq58_loe
      reconfigure_inputs: [elevator]
    lateral:
      cvs: [beta_rad, phi_rad]
      horizons_s: [1.0, 1.0]
      Q: [150.0, 150.0]
      R: [100.0, 10.0]
      integrator_states: false
      state_estimator: &kf_lat
        type: kalman
        turbulence: inertial
        state_disturbances: [phi_rad]
        process_std_per_sqrt_s: {phi_rad: 0.003, p_radps: 0.02, r_radps: 0.005, beta_rad: 0.02}
        disturbance_std_per_sqrt_s: 0.01
      estimator: &bank_lat_empc
        <<: *bank_lon_empc
        epsilon: [50.0, 100.0]
        others: commanded
      reconfiguration: eq58_loe
      reconfigure_inputs: [aileron]
  - name: impc
    type: impc
    dt_s: 0.05
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      n_p: 15
      n_c: 1
      Q: [100.0, 900.0]
      R: [30000.0, 30000.0]
      integrator_states: false
      state_estimator: *kf_lon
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
      R: [1000.0, 1000.0]
      integrator_states: false
      state_estimator: *kf_lat
      estimator:
        <<: *bank_lat_empc
        epsilon: [4.0, 5.0]
        ma_length: 8
        fft_length: 32
        update_every: 2
guidance:
  trajectory: semi_helix
  radius_m: 8000.0
  turn_angle_rad: 3.839724354387525   # 220°
  climb_m: 500.0
  dt_s: 0.1
faults:
  - {t_s: 97.5, surface: elevator, loe: -0.5}
  - {t_s: 97.5, surface: aileron, loe: -0.5}
limits:
  # Table 5.11 (ERRATA rows); throttle −0.2 … +0.8 about the 0.4564 trim, within 0 … 1
  throttle: {min: 0.2564, max: 1.0, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
