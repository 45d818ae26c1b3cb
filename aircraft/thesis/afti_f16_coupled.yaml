# AFTI F-16 coupled longitudinal and lateral model, thesis §4.2.4, eq. (94)-(97).
name: thesis_afti_f16_coupled
description: >-
  AFTI F-16 six-degree-of-freedom linear model (thesis ref. [30]), thesis §4.2.4 eq. (94)-(97):
  longitudinal and lateral states are decoupled in A but coupled through the six surfaces in B.
  Trim (Table 5.7): 6096 m (20000 ft), 308.4 m/s, alpha0 = 0.032 rad. Open loop unstable;
  eigenvalues (ERRATA) -3.223, 0.0047 +- 0.0537i (the thesis prints -0.0047), 0.964,
  -0.391 +- 2.962i, -0.027, -2.697.
comment: >-
  Printed matrices used unchanged. Units: u in ft/s (A(2,1) = -32.183 is g in ft/s^2), angles in
  rad. The trim speed 308.4 m/s is used for u (u = V_T cos(alpha0) differs by 0.05 %).
source: thesis §4.2.4, eq. (94)-(97); operating point Table 5.7
states: [theta_rad, u_fps, alpha_rad, q_radps, phi_rad, beta_rad, p_radps, r_radps]
inputs: [elevator_right, elevator_left, flaperon_right, flaperon_left, canard, rudder]
outputs: [theta_rad, u_fps, alpha_rad, q_radps, phi_rad, beta_rad, p_radps, r_radps]
cvs: [theta_rad, u_fps, phi_rad, beta_rad, r_radps]
A:
  - [0, 0, 0, 1, 0, 0, 0, 0]
  - [-32.183, 0.0121, 38.2906, -30.1376, 0, 0, 0, 0]
  - [-0.00112, -0.00002, -1.4845, 0.9948, 0, 0, 0, 0]
  - [-0.0003, -0.00013, 4.2717, -0.7772, 0, 0, 0, 0]
  - [0, 0, 0, 0, 0, 0, 1, 0]
  - [0, 0, 0, 0, 0.0345, -0.3435, 0.0326, -0.9976]
  - [0, 0, 0, 0, 0, -55.253, -2.8000, 0.1457]
  - [0, 0, 0, 0, 0, 7.237, -0.0232, -0.3625]
B:
  - [0, 0, 0, 0, 0, 0]
  - [1.003, 1.003, 1.1584, 1.1584, 0, 0]
  - [-0.0746, -0.0746, -0.1224, -0.1224, 0, 0]
  - [-12.029, -12.029, -3.2363, -3.2363, 0, 0]
  - [0, 0, 0, 0, 0, 0]
  - [0.0133, -0.0133, -0.0007, 0.0007, 0.0267, 0.0370]
  - [-25.3645, 25.3645, -25.5251, 25.5251, 5.5319, 10.3955]
  - [-2.5686, 2.5686, -0.6250, 0.6250, 5.8925, -5.8089]
C:
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [0, 1, 0, 0, 0, 0, 0, 0]
  - [0, 0, 1, 0, 0, 0, 0, 0]
  - [0, 0, 0, 1, 0, 0, 0, 0]
  - [0, 0, 0, 0, 1, 0, 0, 0]
  - [0, 0, 0, 0, 0, 1, 0, 0]
  - [0, 0, 0, 0, 0, 0, 1, 0]
  - [0, 0, 0, 0, 0, 0, 0, 1]
H:
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [0, 1, 0, 0, 0, 0, 0, 0]
  - [0, 0, 0, 0, 1, 0, 0, 0]
  - [0, 0, 0, 0, 0, 1, 0, 0]
  - [0, 0, 0, 0, 0, 0, 0, 1]
operating_point:
  source: >-
    Table 5.7: 6096 m, 308.4 m/s (1011.8 ft/s), theta0 = 0, q0 = 0, alpha0 = 0.032 rad, all
    surfaces 0.
  altitude_ft: 20000.0
  x0: [0.0, 1011.811023622047, 0.032, 0.0, 0.0, 0.0, 0.0, 0.0]
  u0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
