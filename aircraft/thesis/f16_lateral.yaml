# F-16 lateral-directional model with first-order actuators, thesis §4.2.3, eq. (90)-(93).
name: thesis_f16_lateral
description: >-
  F-16 lateral-directional dynamics linearised with Simulink LINMOD from the open-source nonlinear
  F-16 (thesis ref. [31]), thesis §4.2.3 eq. (90)-(93), with aileron and rudder actuators
  (20.2 rad/s) as states. Same trim as §4.2.2 (Table 5.5: 3048 m, 152.4 m/s). Open loop
  marginally stable; eigenvalues (ERRATA) 0, -0.350 +- 2.870i, -0.0114, -2.568, -0.010, -20.2,
  -20.2.
comment: >-
  ERRATA correction applied: A(4,6), the beta row / r column, is printed +0.99 and is -0.99
  (beta' ~ -r, compare §4.2.6); with +0.99 one pole is +2.16 and none of the printed poles match.
  B is printed with 0^{5x2} on top, which gives 7 rows for 8 states: the zero block is 6x2.
  C = [I6 0 0] (eq. 92). The state v is decoupled (v' = -0.01 v): it is read as the airspeed
  (ft/s, compare §4.2.2's drag term -0.013), so its trim value is 500 ft/s. Table 5.5 prints the
  trim inputs as 0.06, -0.00 rad, apparently copied from Table 5.2's throttle trim; a symmetric
  aircraft in wings-level flight trims at zero aileron and rudder, so u0 = 0.
source: thesis §4.2.3, eq. (90)-(93); operating point Table 5.5
states: [phi_rad, psi_rad, v_fps, beta_rad, p_radps, r_radps, da_rad, dr_rad]
inputs: [aileron, rudder]
outputs: [phi_rad, psi_rad, v_fps, beta_rad, p_radps, r_radps]
cvs: [phi_rad, beta_rad]
A:
  - [0, 0, 0, 0, 1.00, 0.06, 0, 0]
  - [0, 0, 0, 0, 0, 1.00, 0, 0]
  - [0, 0, -0.01, 0, 0, 0, 0, 0]
  - [0.06, 0, 0, -0.24, 0.06, -0.99, 2.0e-3, 0.01]   # ERRATA: printed +0.99 in the r column
  - [0, 0, 0, -25.23, -2.67, 0.58, -0.54, 0.07]
  - [0, 0, 0, 7.01, -0.04, -0.37, -0.03, -0.05]
  - [0, 0, 0, 0, 0, 0, -20.2, 0]
  - [0, 0, 0, 0, 0, 0, 0, -20.2]
B:
  - [0, 0]
  - [0, 0]
  - [0, 0]
  - [0, 0]
  - [0, 0]
  - [0, 0]
  - [20.2, 0]
  - [0, 20.2]
C:
  - [1, 0, 0, 0, 0, 0, 0, 0]
  - [0, 1, 0, 0, 0, 0, 0, 0]
  - [0, 0, 1, 0, 0, 0, 0, 0]
  - [0, 0, 0, 1, 0, 0, 0, 0]
  - [0, 0, 0, 0, 1, 0, 0, 0]
  - [0, 0, 0, 0, 0, 1, 0, 0]
H:
  - [1, 0, 0, 0, 0, 0]
  - [0, 0, 0, 1, 0, 0]
operating_point:
  source: >-
    Table 5.5: 3048 m, 152.4 m/s (500 ft/s), wings level; trim inputs taken as zero (see
    comment).
  altitude_ft: 10000.0
  x0: [0.0, 0.0, 500.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  u0: [0.0, 0.0]
