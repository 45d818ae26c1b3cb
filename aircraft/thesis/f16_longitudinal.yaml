# F-16 longitudinal model with first-order actuators, thesis §4.2.2, eq. (86)-(89).
name: thesis_f16_longitudinal
description: >-
  F-16 longitudinal dynamics linearised with Simulink LINMOD from the open-source nonlinear F-16
  (thesis ref. [31]), thesis §4.2.2 eq. (86)-(89), with first-order throttle (1 s) and elevator
  (20.2 rad/s) actuators as states. Trim (Table 5.2): 10000 ft (3048 m), 500 ft/s (152.4 m/s).
  Open loop marginally stable; eigenvalues (ERRATA) -0.892 +- 1.297i, -0.0046 +- 0.0846i,
  +0.0015, -1.0, -20.2.
comment: >-
  Units: h in ft, v in ft/s (A(1,2) = 500 is V_T in ft/s, A(3,2) = -32.2 is g in ft/s^2), angles
  in rad. Corrections to the printed matrices: (1) C(3,3) is printed -7; ERRATA calls it probably
  an extraction artefact of 1, and -7 v has no physical meaning as an output, so C = [I5 0] is
  used (the eigenvalues do not depend on C). Note that Table 5.2 weights the CVs (h, v) with
  Q = diag(1, 49) and 49 = 7^2: a deliberate output scaling by -7 would be equivalent to that
  weight on the physical v, so Q = diag(1, 49) on the physical v reproduces either reading's
  intent up to the sign. (2) H is printed 2x7 but selects outputs Y (p = 5): H is its first five
  columns, rows 1 and 3 of Y (h and v). The elevator derivatives are taken to be per radian as the
  thesis states (Table 4.2).
source: thesis §4.2.2, eq. (86)-(89); operating point Table 5.2
states: [h_ft, theta_rad, v_fps, alpha_rad, q_radps, dt_throttle, de_rad]
inputs: [throttle, elevator]
outputs: [h_ft, theta_rad, v_fps, alpha_rad, q_radps]
cvs: [h_ft, v_fps]
A:
  - [0, 500, 0, -500, 0, 0, 0]
  - [0, 0, 0, 0, 1, 0, 0]
  - [0.0001, -32.2, -0.013, -2.948, -1.028, 0.002, 0.102]
  - [0, 0, -0.0003, -0.751, 0.928, 0, -0.002]
  - [0, 0, 0, -1.837, -1.027, 0, -0.134]
  - [0, 0, 0, 0, 0, -1, 0]
  - [0, 0, 0, 0, 0, 0, -20.2]
B:
  - [0, 0]
  - [0, 0]
  - [0, 0]
  - [0, 0]
  - [0, 0]
  - [1, 0]
  - [0, 20.2]
C:
  - [1, 0, 0, 0, 0, 0, 0]
  - [0, 1, 0, 0, 0, 0, 0]
  - [0, 0, 1, 0, 0, 0, 0]   # printed -7, see comment
  - [0, 0, 0, 1, 0, 0, 0]
  - [0, 0, 0, 0, 1, 0, 0]
H:
  - [1, 0, 0, 0, 0]
  - [0, 0, 1, 0, 0]
operating_point:
  source: >-
    Table 5.2: h0 = 3048 m, v0 = 152.4 m/s, theta0 = alpha0 = 0.064 rad, q0 = 0,
    throttle0 = 0.06, elevator0 = -0.039 rad; the actuator states equal their commands at trim.
  altitude_ft: 10000.0
  x0: [10000.0, 0.064, 500.0, 0.064, 0.0, 0.06, -0.039]
  u0: [0.06, -0.039]
