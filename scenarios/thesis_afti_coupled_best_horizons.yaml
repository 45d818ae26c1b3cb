# thesis_afti_coupled.yaml (thesis §5.1.3, Tables 5.6-5.7) key for key but for the prediction
# horizons. As printed, Table 5.7's horizons (θ 0.15, u 1.15, φ 6.00, β 0.10, r 1.00 s) leave a
# closed-loop pole at |z| = 1.031, so the thesis's Fig. 5.9 ("the closed loop poles are
# stabilized") cannot be that assignment. Of the 120 ways to give the five printed values to the
# five CVs, 49 are stable (tests/test_thesis_status.py). Flown with the tail rates ×20 (the dual
# active set, exact; benchmarks/afti_horizon_orders.py) and held against the thesis's
# description of Figs. 5.10-5.11 — θ and β "little to no overshoot", φ "steady state tracking
# is good however there is a large overshoot", "a large overshoot for r", u "very minimal" — 8
# fit (θ and β overshoot < 5 % on both steps, φ overshoot > 20 % with its steady-state error
# within 10 % of the step). None tracks θ: its steady-state error is ≥ 0.89 of the 0.04 rad step
# in all 49 (the model's steady state for Δθ 0.04 rad at Δu = 0 needs the flaperons at
# −0.373 rad, at their limit, which an efficient MPC without integral action does not reach),
# so "good performance for θ" is not reproduced by any order.
# This file takes θ 0.15, u 1.00, φ 1.15, β 6.00, r 0.10 s: the printed row with its last four
# values rotated by one place (N_p5's 1.00 moved to the front of them), one of the 8 and the only
# one that is a simple rotation of the printed row keeping θ's value. Measured (tail ×20, active
# set): spectral radius 0.99782; overshoot θ 0.3 %, β 1.5 %, φ 34.5 %; steady-state error θ 1.00
# (θ stays at trim), β 0.18, φ 0.001 of the step; |r| ≤ 0.082 rad/s, |Δu| ≤ 0.0005 m/s.
# Nothing in the thesis says which order it used; this is a reading that fits, not a fact.
name: thesis_afti_coupled_best_horizons
description: >-
  Thesis §5.1.3 with Table 5.7's five prediction horizons reassigned to the CVs (θ 0.15, u 1.0,
  φ 1.15, β 6.0, r 0.10 s: the printed u … r rotated by one), one of the 49 stable assignments
  and of the 8 whose flight fits the thesis's description (θ tracks in none); otherwise
  thesis_afti_coupled.yaml.
duration_s: 90.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: afti_f16_coupled
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    loop:
      cvs: [theta_rad, u_mps, phi_rad, beta_rad, r_radps]
      horizons_s: [0.15, 1.0, 1.15, 6.0, 0.10]   # Table 5.7's, u … r rotated by one (header)
      Q: [50.0, 538.1955, 50.0, 50.0, 50.0]
      R: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
      solver: hildreth
      solver_options: {tol: 1.0e-6, max_iter: 200}
  - name: empc-tail-x20
    type: empc
    dt_s: 0.01
    loop:
      cvs: [theta_rad, u_mps, phi_rad, beta_rad, r_radps]
      horizons_s: [0.15, 1.0, 1.15, 6.0, 0.10]   # Table 5.7's, u … r rotated by one (header)
      Q: [50.0, 538.1955, 50.0, 50.0, 50.0]
      R: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
      solver: hildreth
      solver_options: {tol: 1.0e-6, max_iter: 200}
    limits:
      elevator_right: {rate_max_per_s: 20.944}
      elevator_left: {rate_max_per_s: 20.944}
setpoints:
  theta_rad: [[0.0, 0.0], [30.0, 0.04], [60.0, 0.0]]
  beta_rad: [[0.0, 0.0], [30.0, 0.10], [60.0, 0.0]]
  phi_rad: [[0.0, 0.0], [30.0, 0.25], [60.0, 0.0]]
  u_mps: [[0.0, 0.0]]
  r_radps: [[0.0, 0.0]]
limits:
  # Table 5.6 (absolute; trim 0)
  elevator_right: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.0472}
  elevator_left: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.0472}
  flaperon_right: {min: -0.3752, max: 0.3752, rate_max_per_s: 0.9076}
  flaperon_left: {min: -0.3752, max: 0.3752, rate_max_per_s: 0.9076}
  canard: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.8849}
  rudder: {min: -0.3752, max: 0.3752, rate_max_per_s: 2.0944}
outputs:
  plots: true
  settle_s: 20.0
