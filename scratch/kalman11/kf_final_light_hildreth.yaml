name: kf_final_light_hildreth
description: 'issue 11 item 1 experiment kf_final_light_hildreth: kf={turbulence:
  inertial} kf_lon={state_disturbances: [theta_rad], process_std_per_sqrt_s: {theta_rad:
  0.003, q_radps: 0.012}, disturbance_std_per_sqrt_s: 0.01} kf_lat={state_disturbances:
  [phi_rad], process_std_per_sqrt_s: {phi_rad: 0.003, p_radps: 0.02, r_radps: 0.005,
  beta_rad: 0.02}, disturbance_std_per_sqrt_s: 0.01} solver=hildreth'
duration_s: 195.0
seeds:
- 1
- 2
- 3
plant_dt_s: 0.01
atmosphere:
  turbulence:
    model: milspec
    severity: light
sensors:
  preset: standard
plants:
- jsbsim
aircraft:
  type: f16
  trim:
    altitude_m: 3048.0
    airspeed_mps: 152.4
linear_plant:
  loe_applies_to: absolute
controllers:
- name: empc
  type: empc
  dt_s: 0.01
  longitudinal:
    cvs:
    - airspeed_mps
    - theta_rad
    horizons_s:
    - 3.5
    - 3.5
    Q:
    - 150.0
    - 150.0
    R:
    - 1.0
    - 0.1
    integrator_states: false
    estimator:
      type: observer_bank
      feed: measurement
      loe_signal: absolute
      bins: any
      epsilon:
      - 40.0
      - 40.0
      ma_length: 40
      fft_length: 160
      min_amplitude: 0.001
      others: estimated
      update_every: 10
    reconfiguration: eq58
    reconfigure_inputs:
    - elevator
    solver: hildreth
    state_estimator:
      type: kalman
      turbulence: inertial
      state_disturbances:
      - theta_rad
      process_std_per_sqrt_s:
        theta_rad: 0.003
        q_radps: 0.012
      disturbance_std_per_sqrt_s: 0.01
  lateral:
    cvs:
    - beta_rad
    - phi_rad
    horizons_s:
    - 1.0
    - 1.0
    Q:
    - 150.0
    - 150.0
    R:
    - 1.0
    - 0.1
    integrator_states: false
    estimator:
      type: observer_bank
      feed: measurement
      loe_signal: absolute
      bins: any
      epsilon:
      - 50.0
      - 100.0
      ma_length: 40
      fft_length: 160
      min_amplitude: 0.001
      others: commanded
      update_every: 10
    reconfiguration: eq58
    reconfigure_inputs:
    - aileron
    solver: hildreth
    state_estimator:
      type: kalman
      turbulence: inertial
      state_disturbances:
      - phi_rad
      process_std_per_sqrt_s:
        phi_rad: 0.003
        p_radps: 0.02
        r_radps: 0.005
        beta_rad: 0.02
      disturbance_std_per_sqrt_s: 0.01
- name: impc
  type: impc
  dt_s: 0.05
  longitudinal:
    cvs:
    - airspeed_mps
    - theta_rad
    n_p: 15
    n_c: 1
    Q:
    - 100.0
    - 900.0
    R:
    - 1.0
    - 1.0
    integrator_states: false
    estimator:
      type: observer_bank
      feed: measurement
      loe_signal: absolute
      bins: any
      epsilon:
      - 5.0
      - 2.0
      ma_length: 8
      fft_length: 32
      min_amplitude: 0.001
      others: estimated
      update_every: 2
    solver: hildreth
    state_estimator:
      type: kalman
      turbulence: inertial
      state_disturbances:
      - theta_rad
      process_std_per_sqrt_s:
        theta_rad: 0.003
        q_radps: 0.012
      disturbance_std_per_sqrt_s: 0.01
  lateral:
    cvs:
    - beta_rad
    - phi_rad
    n_p: 10
    n_c: 1
    Q:
    - 150.0
    - 150.0
    R:
    - 1.0
    - 1.0
    integrator_states: false
    estimator:
      type: observer_bank
      feed: measurement
      loe_signal: absolute
      bins: any
      epsilon:
      - 4.0
      - 5.0
      ma_length: 8
      fft_length: 32
      min_amplitude: 0.001
      others: commanded
      update_every: 2
    solver: hildreth
    state_estimator:
      type: kalman
      turbulence: inertial
      state_disturbances:
      - phi_rad
      process_std_per_sqrt_s:
        phi_rad: 0.003
        p_radps: 0.02
        r_radps: 0.005
        beta_rad: 0.02
      disturbance_std_per_sqrt_s: 0.01
guidance:
  trajectory: semi_helix
  radius_m: 8000.0
  turn_angle_rad: 3.839724354387525
  climb_m: 500.0
  dt_s: 0.1
faults:
- t_s: 97.5
  surface: elevator
  loe: -0.5
- t_s: 97.5
  surface: aileron
  loe: -0.5
limits:
  throttle:
    min: 0.2564
    max: 1.0
    rate_max_per_s: 0.8
  elevator:
    min: -0.4363
    max: 0.4363
    rate_max_per_s: 1.04
  aileron:
    min: -0.3752
    max: 0.3752
    rate_max_per_s: 1.38
  rudder:
    min: -0.4363
    max: 0.4363
    rate_max_per_s: 2.08
outputs:
  plots: true
  settle_s: 20.0
