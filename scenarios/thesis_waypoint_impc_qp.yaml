# Thesis Appendix B.4, Fig. B.1: the QP iterations of Hildreth's method (HQP) and of PQP, step by
# step, for the integral-action MPC "without faults present" on "the single waypoint trajectory
# simulation described in 5.3.3". §5.3.3 flies the §4.2.6 reduced-order models, so this file is
# thesis_reduced_helix_faults.yaml's plant and impc (Table 5.12, the §5.3 observer gains, the same
# deviations, key for key) on waypoint.yaml's single waypoint (10 km N, 3.6 km E, +300 m, ψ₀ = 0:
# a ~20° turn), fault free, for Table 5.12's I-MPC straight-line time of 50 s.
#
# Fig. B.1 is made by qp-check, which flies this file recording every QP the MPC loops solved
# and re-solves each with Hildreth and PQP from a cold start (λ = 0; PQP's positive start) and
# warm started from the previous QP's λ (the controller's WarmQP):
#     python -m flightsim qp-check scenarios/thesis_waypoint_impc_qp.yaml --iterations FIG.png
# (the iteration table is printed under the usual report; the README has the numbers). Steps
# whose unconstrained optimum met the constraints solved no QP (0 iterations, Algorithm 1 line
# 11) and are not plotted.
#
# The controller solves with Hildreth, the thesis's solver (the shipped default is active_set);
# the banks run (feed: measurement, so they do not change the law's QPs) as on the helix.
name: thesis_waypoint_impc_qp
description: >-
  Fig. B.1: the integral-action MPC (Table 5.12) on the §4.2.6 reduced-order models flying the
  single waypoint (10 km N, 3.6 km E, +300 m) under Algorithm 2, fault free, 50 s; qp-check
  --iterations plots Hildreth's and PQP's iterations per QP, cold and warm started.
duration_s: 50.0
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
      n_p: 9                     # 0.45 s
      n_c: 1
      Q: [1076.39, 900.0]        # thesis diag(100, 900) on (ft/s, rad)
      R: [1.0, 1.0]
      solver: hildreth
      estimator:
        type: observer_bank
        feed: measurement
        bins: any
        epsilon: [0.75, 3500.0]  # 10 × the thesis's (0.075, 350), as the reduced helix
        ma_length: 8
        fft_length: 32
        L:                       # thesis L_lon, V_T in m/s
          - [0.91, -0.033528, -0.3048, -0.019812]
          - [-0.0328084, 0.58, -0.0047, 0.011]
          - [-0.3116798, -0.009, 0.57, 0.033]
          - [-0.0014764, -0.14, 0.0046, 0.57]
        D:                       # thesis D_lon, V_T column in 1/(m/s)
          - [3.2339239, 0.0005, 0.0148, 0.0015]
          - [0.0170604, -0.0002, -0.0004, -0.008]
    lateral:
      cvs: [beta_rad, phi_rad]
      n_p: 10                    # "10.50, 0.00" read as 10 steps (0.5 s), N_c 1
      n_c: 1
      Q: [150.0, 150.0]
      R: [1.0, 1.0]
      solver: hildreth
      estimator:
        type: observer_bank
        feed: measurement
        bins: any
        epsilon: [750.0, 12000.0]  # 5 × and 10 × the thesis's (150, 1200), as the reduced helix
        ma_length: 8
        fft_length: 32
        L:                       # thesis L_lat
          - [0.87, 0.0027, -0.0073, -0.041]
          - [-0.027, 0.89, 0.043, 0.0037]
          - [-1.1, 9.2e-4, 0.8, 0.045]
          - [0.34, 4.4e-4, -0.0084, 0.87]
        D:                       # thesis D_lat
          - [0.002, -0.0007, -0.0254, -0.0012]
          - [1.0e-4, 1.0e-4, 0.0043, -0.0024]
guidance:
  trajectory: single_waypoint
  offset_m: [10000.0, 3600.0, 300.0]
  dt_s: 0.1
  speed_gain_mps_per_rad: -6.096      # −20 ft/s per rad (thesis_reduced_helix_faults.yaml, deviation 1)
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
