# Thesis §5.1.3 (Tables 5.6-5.7, Figs. 5.9-5.13): the efficient MPC on the AFTI F-16 coupled
# longitudinal/lateral model of §4.2.4 (aircraft/thesis/afti_f16_coupled.yaml), six surfaces,
# flown on the linear plant. Table 5.7: dT = 0.01 s, T = 90 s, horizons 0.15, 1.15, 6.00, 0.10,
# 1.00 s for (theta, u, phi, beta, r), Q = 50 I5, R = I (six inputs; the table prints five 1s),
# lambda tolerance 1e-6. Table 5.6 limits below.
#
# Two controllers:
# * empc: Table 5.6 as printed. The thesis: "the QP became infeasible and a valid solution could
#   not be found". Here every QP is a box (position and rate bounds per input, which always
#   intersect while the previous input is inside its position limits), so it is never truly
#   infeasible; what fails is the dual iteration: H = GᵀQG + R has a condition number of 7.9e6
#   (the left/right surfaces act almost alike), Hildreth stalls at its iteration cap or its
#   multipliers grow enough to be flagged "infeasible suspected", and the step falls back to the
#   nearest admissible input. summary.json counts these (qp.fallbacks, qp.statuses) and the CSV
#   marks them (qp_mode_loop = 2).
# * empc-tail-x20: the horizontal-tail rate limits softened by 20 (1.0472 -> 20.944 rad/s, both
#   the constraint and the actuator), the rest as is: the QP converges at every step.
# The iteration cap is 200 sweeps for both (Table 5.3 reports at most 177 on §5.1.1; the x20 run
# needs at most ~90 here), which also keeps a fallback step at a few ms in CPython.
#
# Closed loop: with Table 5.7 as printed the efficient MPC's A - BKF has an eigenvalue of modulus
# 1.031 at dT = 0.01 s (a real lateral mode at +3.06 1/s; `python -m flightsim stability`), so
# the lateral CVs are not stabilised as the thesis's Fig. 5.9 shows; the constrained runs stay
# bounded only because the surfaces saturate. Reported, not tuned away.
#
# Setpoints ("theta and beta tracking to 0.04 rad and 0.10 rad at 30 s intervals, phi commanded to
# 0.25 rad at 30 s intervals, u and r regulated to 0; setpoint changes at 30 s and 60 s"): theta,
# beta and phi step at 30 s and return to 0 at 60 s.
#
# Units: u is ft/s in the thesis (u_mps here); Q's u weight 50 per (ft/s)^2 is 50 / 0.3048^2 =
# 538.1955 per (m/s)^2. Angles and rates are rad and rad/s; the surfaces' trim is 0.
name: thesis_afti_coupled
description: >-
  Thesis §5.1.3: efficient MPC on the §4.2.4 AFTI F-16 coupled model (six surfaces, linear
  plant), Table 5.7; with the Table 5.6 limits the dual QP fails (fallbacks counted), with the
  horizontal-tail rate limits x20 it converges throughout.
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
      horizons_s: [0.15, 1.15, 6.0, 0.10, 1.0]
      Q: [50.0, 538.1955, 50.0, 50.0, 50.0]
      R: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
      solver: hildreth
      solver_options: {tol: 1.0e-6, max_iter: 200}
  - name: empc-tail-x20
    type: empc
    dt_s: 0.01
    loop:
      cvs: [theta_rad, u_mps, phi_rad, beta_rad, r_radps]
      horizons_s: [0.15, 1.15, 6.0, 0.10, 1.0]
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
