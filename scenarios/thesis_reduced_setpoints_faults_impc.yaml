# Thesis §5.3.2 Simulation 1 with faults, integral-action MPC (Figs. 5.25-5.28): "a 50% LOE was
# set for δ_e at the halfway point in the simulation (integral action MPC) ... For U_lat, a 50%
# LOE was set for δ_a at the simulation halfway point": elevator and aileron −50 % at 40 s; no
# reconfiguration ("the integral action MPC has a degree of implicit fault tolerant capability").
# The efficient MPC's faults are thesis_reduced_setpoints_faults.yaml.
#
# Plant and controllers: thesis_reduced_helix_faults.yaml's, key for key (the §4.2.6 reduced-order
# longitudinal and lateral models as one linear plant; Table 5.12's efficient MPC (dT 0.01 s,
# 3.5 / 2.2 s horizons) and integral-action MPC (dT 0.05 s, N_p 9 / 10, N_c 1), Q_lon converted
# to m/s, the §5.3 observer gains L, D, the same ε (5-10 × the thesis's), bins any, feed
# measurement; solver hildreth, the thesis's); that file's header gives each value's source and
# every deviation. Table 5.11 limits. No guidance: the setpoints below drive the CVs directly.
#
# Setpoints. §5.3.2 gives no numbers, only that θ stays within its ±0.1 rad constraint, that "the
# setpoint for V_T is changed as a function of θ" and that the speed "only varies between
# 150 - 154 m/s (the operating point is at 152 m/s)"; Figs. 5.23-5.26 are missing from the text.
# Chosen (ASSUMED): Δθ = 0.1 sin(2πt/40 s) rad, ΔV_T = −20 Δθ m/s (Algorithm 2 line 20, which
# gives the stated 150.4-154.4 m/s), Δφ = 0.3 sin(2πt/40 s) rad (inside the ±0.5 rad roll
# limit), β = 0; sampled every 2 s and interpolated linearly (within 1.3e-3 rad of the sine).
# The reduced helix reads the speed gain as −20 ft/s per rad instead: here that gives the same
# picture (the elevator saturates either way; README).
name: thesis_reduced_setpoints_faults_impc
description: >-
  Thesis §5.3.2 Simulation 1 with faults, integral-action MPC: elevator and aileron −50 % at T/2 on the reduced-order models; 80 s of sinusoidal setpoints.
duration_s: 80.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: {longitudinal: reduced_longitudinal, lateral: reduced_lateral}
linear_plant: {loe_applies_to: deviation}
controllers:
- name: impc
  type: impc
  dt_s: 0.05
  longitudinal:
    cvs: [airspeed_mps, theta_rad]
    n_p: 9
    n_c: 1
    Q: [1076.39, 900.0]
    R: [1.0, 1.0]
    solver: hildreth
    estimator:
      type: observer_bank
      feed: measurement
      bins: any
      epsilon: [0.75, 3500.0]
      ma_length: 8
      fft_length: 32
      L:
      - [0.91, -0.033528, -0.3048, -0.019812]
      - [-0.0328084, 0.58, -0.0047, 0.011]
      - [-0.3116798, -0.009, 0.57, 0.033]
      - [-0.0014764, -0.14, 0.0046, 0.57]
      D:
      - [3.2339239, 0.0005, 0.0148, 0.0015]
      - [0.0170604, -0.0002, -0.0004, -0.008]
  lateral:
    cvs: [beta_rad, phi_rad]
    n_p: 10
    n_c: 1
    Q: [150.0, 150.0]
    R: [1.0, 1.0]
    solver: hildreth
    estimator:
      type: observer_bank
      feed: measurement
      bins: any
      epsilon: [750.0, 12000.0]
      ma_length: 8
      fft_length: 32
      L:
      - [0.87, 0.0027, -0.0073, -0.041]
      - [-0.027, 0.89, 0.043, 0.0037]
      - [-1.1, 0.00092, 0.8, 0.045]
      - [0.34, 0.00044, -0.0084, 0.87]
      D:
      - [0.002, -0.0007, -0.0254, -0.0012]
      - [0.0001, 0.0001, 0.0043, -0.0024]
setpoints:
  theta_rad:
    linear:
    - [0.0, 0.0]
    - [2.0, 0.0309]
    - [4.0, 0.0588]
    - [6.0, 0.0809]
    - [8.0, 0.0951]
    - [10.0, 0.1]
    - [12.0, 0.0951]
    - [14.0, 0.0809]
    - [16.0, 0.0588]
    - [18.0, 0.0309]
    - [20.0, 0.0]
    - [22.0, -0.0309]
    - [24.0, -0.0588]
    - [26.0, -0.0809]
    - [28.0, -0.0951]
    - [30.0, -0.1]
    - [32.0, -0.0951]
    - [34.0, -0.0809]
    - [36.0, -0.0588]
    - [38.0, -0.0309]
    - [40.0, 0.0]
    - [42.0, 0.0309]
    - [44.0, 0.0588]
    - [46.0, 0.0809]
    - [48.0, 0.0951]
    - [50.0, 0.1]
    - [52.0, 0.0951]
    - [54.0, 0.0809]
    - [56.0, 0.0588]
    - [58.0, 0.0309]
    - [60.0, 0.0]
    - [62.0, -0.0309]
    - [64.0, -0.0588]
    - [66.0, -0.0809]
    - [68.0, -0.0951]
    - [70.0, -0.1]
    - [72.0, -0.0951]
    - [74.0, -0.0809]
    - [76.0, -0.0588]
    - [78.0, -0.0309]
    - [80.0, 0.0]
  airspeed_mps:
    linear:
    - [0.0, 0.0]
    - [2.0, -0.618]
    - [4.0, -1.1756]
    - [6.0, -1.618]
    - [8.0, -1.9021]
    - [10.0, -2.0]
    - [12.0, -1.9021]
    - [14.0, -1.618]
    - [16.0, -1.1756]
    - [18.0, -0.618]
    - [20.0, 0.0]
    - [22.0, 0.618]
    - [24.0, 1.1756]
    - [26.0, 1.618]
    - [28.0, 1.9021]
    - [30.0, 2.0]
    - [32.0, 1.9021]
    - [34.0, 1.618]
    - [36.0, 1.1756]
    - [38.0, 0.618]
    - [40.0, 0.0]
    - [42.0, -0.618]
    - [44.0, -1.1756]
    - [46.0, -1.618]
    - [48.0, -1.9021]
    - [50.0, -2.0]
    - [52.0, -1.9021]
    - [54.0, -1.618]
    - [56.0, -1.1756]
    - [58.0, -0.618]
    - [60.0, 0.0]
    - [62.0, 0.618]
    - [64.0, 1.1756]
    - [66.0, 1.618]
    - [68.0, 1.9021]
    - [70.0, 2.0]
    - [72.0, 1.9021]
    - [74.0, 1.618]
    - [76.0, 1.1756]
    - [78.0, 0.618]
    - [80.0, 0.0]
  phi_rad:
    linear:
    - [0.0, 0.0]
    - [2.0, 0.0927]
    - [4.0, 0.1763]
    - [6.0, 0.2427]
    - [8.0, 0.2853]
    - [10.0, 0.3]
    - [12.0, 0.2853]
    - [14.0, 0.2427]
    - [16.0, 0.1763]
    - [18.0, 0.0927]
    - [20.0, 0.0]
    - [22.0, -0.0927]
    - [24.0, -0.1763]
    - [26.0, -0.2427]
    - [28.0, -0.2853]
    - [30.0, -0.3]
    - [32.0, -0.2853]
    - [34.0, -0.2427]
    - [36.0, -0.1763]
    - [38.0, -0.0927]
    - [40.0, 0.0]
    - [42.0, 0.0927]
    - [44.0, 0.1763]
    - [46.0, 0.2427]
    - [48.0, 0.2853]
    - [50.0, 0.3]
    - [52.0, 0.2853]
    - [54.0, 0.2427]
    - [56.0, 0.1763]
    - [58.0, 0.0927]
    - [60.0, 0.0]
    - [62.0, -0.0927]
    - [64.0, -0.1763]
    - [66.0, -0.2427]
    - [68.0, -0.2853]
    - [70.0, -0.3]
    - [72.0, -0.2853]
    - [74.0, -0.2427]
    - [76.0, -0.1763]
    - [78.0, -0.0927]
    - [80.0, 0.0]
  beta_rad:
  - [0.0, 0.0]
faults:
- {t_s: 40.0, surface: elevator, loe: -0.5}
- {t_s: 40.0, surface: aileron, loe: -0.5}
limits:
  throttle: {min: -0.14, max: 0.86, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs: {plots: true, settle_s: 10.0}
