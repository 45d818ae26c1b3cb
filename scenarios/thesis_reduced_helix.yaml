# The fault-free reduced-order helix (thesis §5.3.3, Figs. 5.31-5.32: the helix "in fault free
# conditions" on the §4.2.6 models): thesis_reduced_helix_faults.yaml key for key, without its
# two faults (elevator and aileron −50 % at 97.5 s). That file's header gives every parameter's
# source and the deviations (the −20 ft/s per rad speed gain, ε 5-10 × the thesis's, bins any,
# feed measurement, reconfigure_inputs); eq. 58 stays on and adds U_prev − Û_f ≈ 0 while the
# banks see no fault, so the two files differ only after 97.5 s. Results: README.
name: thesis_reduced_helix
description: >-
  Semi-helix (8 km, 220°, ±500 m) under Algorithm 2 guidance on the thesis's §4.2.6 reduced-order
  longitudinal and lateral models (linear plant); efficient MPC with eq. 58 reconfiguration and
  integral-action MPC with Table 5.12's parameters and the §5.3 observer gains; fault free. 195 s.
duration_s: 195.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: {longitudinal: reduced_longitudinal, lateral: reduced_lateral}
linear_plant: {loe_applies_to: deviation}
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      horizons_s: [3.5, 3.5]
      Q: [1614.58, 150.0]        # thesis diag(150, 150) on (ft/s, rad)
      R: [1.0, 0.1]
      solver: hildreth           # the thesis's (the shipped default is active_set)
      estimator: &bank_lon
        type: observer_bank
        feed: measurement
        bins: any
        epsilon: [5.0, 7500.0]   # 10 × the thesis's (0.5, 750)
        ma_length: 40
        fft_length: 160
        L:                       # thesis L_lon, V_T in m/s
          - [0.91, -0.033528, -0.3048, -0.019812]
          - [-0.0328084, 0.58, -0.0047, 0.011]
          - [-0.3116798, -0.009, 0.57, 0.033]
          - [-0.0014764, -0.14, 0.0046, 0.57]
        D:                       # thesis D_lon, V_T column in 1/(m/s)
          - [3.2339239, 0.0005, 0.0148, 0.0015]
          - [0.0170604, -0.0002, -0.0004, -0.008]
      reconfiguration: eq58
      reconfigure_inputs: [elevator]
    lateral:
      cvs: [beta_rad, phi_rad]
      horizons_s: [2.2, 2.2]
      Q: [150.0, 150.0]
      R: [1.0, 0.1]
      solver: hildreth
      estimator: &bank_lat
        type: observer_bank
        feed: measurement
        bins: any
        epsilon: [2500.0, 20500.0]   # 10 × the thesis's (250, 2050)
        ma_length: 40
        fft_length: 160
        L:                       # thesis L_lat (rad; no conversion)
          - [0.87, 0.0027, -0.0073, -0.041]
          - [-0.027, 0.89, 0.043, 0.0037]
          - [-1.1, 9.2e-4, 0.8, 0.045]
          - [0.34, 4.4e-4, -0.0084, 0.87]
        D:                       # thesis D_lat
          - [0.002, -0.0007, -0.0254, -0.0012]
          - [1.0e-4, 1.0e-4, 0.0043, -0.0024]
      reconfiguration: eq58
      reconfigure_inputs: [aileron]
  - name: impc
    type: impc
    dt_s: 0.05
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      n_p: 9                     # 0.45 s
      n_c: 1
      Q: [1076.39, 900.0]        # thesis diag(100, 900) on (ft/s, rad)
      R: [1.0, 1.0]
      solver: hildreth
      estimator:
        <<: *bank_lon
        epsilon: [0.75, 3500.0]  # 10 × the thesis's (0.075, 350)
        ma_length: 8
        fft_length: 32
    lateral:
      cvs: [beta_rad, phi_rad]
      n_p: 10                    # "10.50, 0.00" read as 10 steps (0.5 s), N_c 1
      n_c: 1
      Q: [150.0, 150.0]
      R: [1.0, 1.0]
      solver: hildreth
      estimator:
        <<: *bank_lat
        epsilon: [750.0, 12000.0]  # 5 × and 10 × the thesis's (150, 1200)
        ma_length: 8
        fft_length: 32
guidance:
  trajectory: semi_helix
  radius_m: 8000.0
  turn_angle_rad: 3.839724354387525   # 220°
  climb_m: 500.0
  dt_s: 0.1
  speed_gain_mps_per_rad: -6.096      # −20 ft/s per rad (deviation 1 above)
faults: []
limits:
  # Table 5.11; throttle −0.2 … +0.8 about the assumed 0.06 trim
  throttle: {min: -0.14, max: 0.86, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
