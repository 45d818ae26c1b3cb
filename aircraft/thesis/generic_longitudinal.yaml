# Generic fixed-wing longitudinal model, thesis §4.2.5, eq. (98)-(101).
name: thesis_generic_longitudinal
description: >-
  Generic fixed-wing longitudinal model (thesis ref. [10]), thesis §4.2.5 eq. (98)-(101), used
  for the fault-tolerant simulations of §5.2. SI units. Open loop marginally stable; eigenvalues
  (ERRATA) -2.480 +- 3.317i, -0.0115 +- 0.1585i, -0.0007.
comment: >-
  Printed matrices used unchanged; B's printed 0^{2x2} block is rows 4-5. States are body-axis
  u, w (positive down), q, theta and the vertical position: row 5 reads
  z' = -0.011 u + w - 75 theta, the kinematics of a position positive DOWN
  (z' = -u sin(theta0) + w cos(theta0) - U0 theta), so the thesis's "h" is named z_down_m here
  (a height would carry the opposite signs). H picks z_down and u. The thesis quotes no trim; the
  matrix implies U0 ~ 75 m/s, W0 ~ 0.80 m/s, theta0 ~ 0.011 rad, so no operating point is given
  (x0 = 0, u0 = 0: signals are deviations).
source: thesis §4.2.5, eq. (98)-(101)
states: [u_mps, w_mps, q_radps, theta_rad, z_down_m]
inputs: [throttle, elevator]
outputs: [u_mps, w_mps, q_radps, theta_rad, z_down_m]
cvs: [z_down_m, u_mps]
A:
  - [-0.026, 0.074, -0.804, -9.809, 0.000]
  - [-0.242, -2.017, 73.297, -0.105, -0.001]
  - [0.003, -0.153, -2.941, 0.000, 0.000]
  - [0.000, 0.000, 1.000, 0.000, 0.000]
  - [-0.011, 1.000, 0.000, -75.000, 0.000]
B:
  - [4.594, 0.000]
  - [-0.0004, -13.735]
  - [0.0002, -24.410]
  - [0, 0]
  - [0, 0]
C:
  - [1, 0, 0, 0, 0]
  - [0, 1, 0, 0, 0]
  - [0, 0, 1, 0, 0]
  - [0, 0, 0, 1, 0]
  - [0, 0, 0, 0, 1]
H:
  - [0, 0, 0, 0, 1]
  - [1, 0, 0, 0, 0]
