# Thesis §5.1.2 (Tables 5.4-5.5, Figs. 5.5, 5.7, 5.8): the efficient MPC on the F-16 lateral
# model of §4.2.3 (aircraft/thesis/f16_lateral.yaml, ERRATA sign fix of the beta/r entry), flown
# on the linear plant, with the cascaded heading loop of Fig. 5.5 (controllers/heading.py)
# commanding a 30 deg heading change. Table 5.5: dT = 0.01 s, T = 60 s, N_p1 = 2.00 s (phi),
# N_p2 = 0.15 s (beta), Q = diag(150, 10), R = diag(1, 1), lambda tolerance 1e-6, PQP r = 0.
# Table 5.4: rudder +-0.523 rad, +-2.094 rad/s; aileron +-0.3752 rad, +-1.3962 rad/s.
#
# Heading loop (eq. 114): phi_sp = clip(N * K_p * wrap(psi_ref - psi), +-phi_max) with the
# precompensator N = 7.5 and phi_max = 0.3 rad (17.2 deg) of the text. The thesis prints no K_p;
# K_p = 1, so the loop banks at 0.3 rad for heading errors above 0.04 rad (2.3 deg). How N is read
# is documented in controllers/heading.py.
#
# The thesis's disturbance w = N(-0.05, 0.002) and noise v, and the disturbance observer, are
# in thesis_f16_lateral_disturbance.yaml; this file is the noise-free run. beta is regulated at
# 0, not at the -0.0523 rad (-3 deg) of the text: there the sideslip sits near -3 deg because
# of the mean disturbance. Measured on this model, a -0.0523 setpoint moves nothing: with N_p2 = 0.15 s the
# efficient MPC has almost no steady-state authority over beta (final beta ~ 0 either way).
#
# Units: the model's only ft-based state is v (v_mps after to_si, decoupled, not a CV); phi, psi,
# beta, p, r are in rad and rad/s, so Table 5.5's Q and R apply unchanged.
name: thesis_f16_lateral
description: >-
  Thesis §5.1.2: efficient MPC on the §4.2.3 F-16 lateral model (linear plant), Tables 5.4-5.5,
  with the cascaded heading loop (N = 7.5, phi_max = 0.3 rad) commanding a 30 deg heading step at
  1 s; beta regulated at 0; Hildreth and PQP.
duration_s: 60.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: f16_lateral
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    loop:
      cvs: [phi_rad, beta_rad]
      horizons_s: [2.0, 0.15]
      Q: [150.0, 10.0]
      R: [1.0, 1.0]
      solver: hildreth
      solver_options: {tol: 1.0e-6}
  - name: empc-pqp
    type: empc
    dt_s: 0.01
    loop:
      cvs: [phi_rad, beta_rad]
      horizons_s: [2.0, 0.15]
      Q: [150.0, 10.0]
      R: [1.0, 1.0]
      solver: pqp
      solver_options: {tol: 1.0e-6}
heading_loop:
  # psi_ref as a deviation from the trim heading, rad: +30 deg at 1 s
  psi_setpoints: [[0.0, 0.0], [1.0, 0.5235987755982988]]
  k_p: 1.0
  precompensator: 7.5
  phi_max_rad: 0.3
setpoints:
  beta_rad: [[0.0, 0.0]]
limits:
  # Table 5.4
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.3962}
  rudder: {min: -0.523, max: 0.523, rate_max_per_s: 2.094}
outputs:
  plots: true
  settle_s: 20.0
