# Thesis §5.2 (Tables 5.8-5.10, §5.2.1): fault-tolerant MPC on the generic longitudinal model of
# §4.2.5 (aircraft/thesis/generic_longitudinal.yaml), linear plant. Throttle and elevator lose
# effectiveness in three steps (Table 5.8); the observer bank of §3.2 estimates each actuator's
# LOE from the moving-window FFT of eq. 57, the efficient MPC is reconfigured with eq. 58, the
# integral-action MPC relies on its incremental input. Results: docs/results.md.
#
# Setpoints (§5.2.2 gives no numbers for the height): u +25 m/s from 0 s, +20 m/s from 9 s;
# height a ramp climbing 2 m/s to +18 m at 9 s and back down to 0 at 18 s (z_down_m is
# positive down: the model's fifth state integrates z' = -0.011 u + w - 75 theta).
# Table 5.10: IMPC dT 0.05 s, N_p 30, N_c 2, Q = R = I, M_v 8, M_v2 32;
#             EMPC dT 0.01 s, N_p 3.0 s for both CVs, Q = diag(10, 10), R = diag(4, 4),
#             M_v 40, M_v2 160. Table 5.9 limits. §5.2.1 epsilon. One duration for all runs:
#             45 s (the thesis flies the IMPC 20 s).
# Estimator deviations from the thesis's plain bank, each measured necessary for f̂ to settle
# within ±0.05 in 2 s (the prototype's table is summarised in docs/results.md):
#   bins any      the DC bin may carry U's energy (a held setpoint);
#   others estimated   observer i assumes the other actuator delivers its estimate;
#   lag_samples   U delayed per actuator by the bank's low-frequency group delay minus one
#                 sample before the ratio (τ_g − 1 of ObserverBank.effective_input_response:
#                 2.54 / 1.91 samples at 0.05 s, 7.85 / 5.72 at 0.01 s with the DARE's L and D,
#                 1.54 / 1.50 with the thesis's), fractional by linear interpolation;
#   IMPC feed measurement (the IMPC on the bank's x̂ is not stable for every fault).
# Controllers: impc (bank with the L and D computed here: DARE with identity weights, D = (PB)ᵀ);
# empc-noreconf and empc (eq. 58) on the bank with the thesis's own L and D of §5.2.1 (its
# EMPC ε were evidently tuned with them: the computed D is ~10× smaller at dT 0.01 s, which
# slows the adaptation 3.5×); empc-computed-ld, eq. 58 on the computed L and D; empc-tskf, the
# two-stage Kalman filter baseline (TSKF.md) beside the bank, with eq. 58 on its Û_f.
name: thesis_generic_faults
description: >-
  Thesis §5.2: integral-action MPC and efficient MPC with and without eq. 58 reconfiguration on
  the generic longitudinal model (linear plant), observer bank + FFT LOE estimate, Table 5.8
  faults; also the thesis's own L and D, and the two-stage Kalman filter baseline. 45 s.
duration_s: 45.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: generic_longitudinal
controllers:
  - name: impc
    type: impc
    dt_s: 0.05
    loop:
      cvs: [z_down_m, u_mps]
      n_p: 30
      n_c: 2
      Q: [1.0, 1.0]
      R: [1.0, 1.0]
      solver: hildreth           # the thesis's (the shipped default is active_set)
      estimator:
        type: observer_bank
        feed: measurement
        readout: predicted
        epsilon: [1.995, 0.018]
        ma_length: 8
        fft_length: 32
        bins: any
        others: estimated
        lag_samples: [2.54, 1.91]
  - name: empc-noreconf
    type: empc
    dt_s: 0.01
    loop: &empc
      cvs: [z_down_m, u_mps]
      horizons_s: [3.0, 3.0]
      Q: [10.0, 10.0]
      R: [4.0, 4.0]
      solver: hildreth
      estimator: &bank_empc
        type: observer_bank
        feed: estimate
        readout: predicted
        epsilon: [15.995, 0.4]
        ma_length: 40
        fft_length: 160
        bins: any
        others: estimated
        lag_samples: [1.54, 1.50]
        # the thesis's own L and D (§5.2.1)
        L:
          - [0.63, -0.0062, -0.023, -0.27, 0.078]
          - [-0.012, 1.00, 1.80, 0.0068, 0.0012]
          - [-0.00045, 0.064, 0.45, 0.00092, 4.2e-5]
          - [-0.011, 0.0083, 0.026, 0.53, -0.087]
          - [0.078, 0.025, -0.0029, -2.1, 1.20]
        D:
          - [0.2755, -0.0009, -0.0007, 0.014, -0.0031]
          - [0.0279, -2.3998, -3.103, -0.0098, -0.014]
  - name: empc
    type: empc
    dt_s: 0.01
    loop:
      <<: *empc
      reconfiguration: eq58
  - name: empc-computed-ld
    type: empc
    dt_s: 0.01
    loop:
      <<: *empc
      reconfiguration: eq58
      estimator:
        type: observer_bank
        feed: estimate
        readout: predicted
        epsilon: [15.995, 0.4]
        ma_length: 40
        fft_length: 160
        bins: any
        others: estimated
        lag_samples: [7.85, 5.72]
  - name: empc-tskf
    type: empc
    dt_s: 0.01
    loop:
      <<: *empc
      reconfiguration: eq58
      estimator:
        type: tskf
        Q_x: [1.0e-6, 1.0e-6, 1.0e-6, 1.0e-6, 1.0e-6]
        Q_f: [1.0e-2, 1.0e-2]
        R: [1.0e-8, 1.0e-8, 1.0e-8, 1.0e-8, 1.0e-8]
setpoints:
  u_mps: [[0.0, 25.0], [9.0, 20.0]]
  z_down_m: {linear: [[0.0, 0.0], [9.0, -18.0], [18.0, 0.0]]}
faults:
  # Table 5.8
  - {t_s: 1.6, surface: throttle, loe: -0.20}
  - {t_s: 1.6, surface: elevator, loe: -0.45}
  - {t_s: 8.25, surface: throttle, loe: -0.50}
  - {t_s: 8.25, surface: elevator, loe: -0.75}
  - {t_s: 12.25, surface: throttle, loe: -0.65}
  - {t_s: 12.25, surface: elevator, loe: -0.55}
limits:
  # Table 5.9 (the model's inputs are deviations: no trim)
  throttle: {min: -0.2, max: 0.8, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 0.52}
outputs:
  plots: true
  settle_s: 2.0
