# Reduced-order F-16 lateral-directional model, thesis §4.2.6, eq. (108)-(113).
name: thesis_reduced_lateral
description: >-
  Reduced-order F-16 lateral-directional model (thesis ref. [32], the Stevens & Lewis F-16),
  thesis §4.2.6 eq. (108)-(113), used with reduced_longitudinal for the guidance simulations of
  §5.3. Units rad. Eigenvalues (ERRATA) -0.365 +- 3.011i, -2.544, -0.0106 (the thesis prints
  -0.40 +- 2.65i, -2.55, -0.008: close, not exact).
comment: >-
  Printed matrices used unchanged. Inputs are taken per radian as the thesis states (see the note
  in reduced_longitudinal.yaml). States and inputs are named for LinearPlant.aircraft (beta_rad,
  phi_rad, p_radps, r_radps; aileron, rudder). There is no heading state: the linear plant
  integrates psi kinematically.
source: thesis §4.2.6, eq. (108)-(113)
states: [beta_rad, phi_rad, p_radps, r_radps]
inputs: [aileron, rudder]
outputs: [beta_rad, phi_rad, p_radps, r_radps]
cvs: [beta_rad, phi_rad]
A:
  - [-0.2372, 0.0642, 0.0663, -0.992]
  - [0.00, 0.00, 1.00, 0.0662]
  - [-25.533, 0.00, -2.6634, 0.5906]
  - [7.692, 0.00, -0.0395, -0.3851]
B:
  - [0.00022, 0.000593]
  - [0.0, 0.0]
  - [-0.5415, 0.0938]
  - [-0.0241, -0.0489]
C:
  - [1, 0, 0, 0]
  - [0, 1, 0, 0]
  - [0, 0, 1, 0]
  - [0, 0, 0, 1]
H:
  - [1, 0, 0, 0]
  - [0, 1, 0, 0]
operating_point:
  source: >-
    Wings-level straight flight at the reduced_longitudinal condition (500 ft/s, 10000 ft
    assumed): all lateral states and inputs zero at trim.
  altitude_ft: 10000.0
  x0: [0.0, 0.0, 0.0, 0.0]
  u0: [0.0, 0.0]
