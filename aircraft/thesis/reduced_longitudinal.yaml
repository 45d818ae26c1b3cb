# Reduced-order F-16 longitudinal model, thesis §4.2.6, eq. (102)-(107).
name: thesis_reduced_longitudinal
description: >-
  Reduced-order F-16 longitudinal model (thesis ref. [32], the Stevens & Lewis F-16 built on NASA
  TP-1538 data), thesis §4.2.6 eq. (102)-(107), used for the guidance simulations of §5.3. Units
  ft/s and rad (g = 32.17). Open loop unstable; eigenvalues (ERRATA) -1.021 +- 1.963i,
  0.0067 +- 0.270i (unstable phugoid).
comment: >-
  Printed matrices used unchanged. Inputs are taken per radian as the thesis states (ERRATA:
  "units are ft, ft/s, rad"); in Stevens & Lewis the surface inputs of the F-16 model are in
  degrees, and B(4,2) = -0.1386 is of the size of a per-degree pitch derivative, so this reading
  is worth checking against a JSBSim linearisation. States and inputs are named so that to_si()
  of this model plugs into LinearPlant.aircraft (airspeed_mps, alpha_rad, theta_rad, q_radps;
  throttle, elevator).
source: thesis §4.2.6, eq. (102)-(107); airspeed from §5.3.2, rest of the trim assumed (see operating_point)
states: [airspeed_fps, alpha_rad, theta_rad, q_radps]
inputs: [throttle, elevator]
outputs: [airspeed_fps, alpha_rad, theta_rad, q_radps]
cvs: [airspeed_fps, theta_rad]
A:
  - [-0.0172, -3.8858, -32.1696, -1.1096]
  - [-0.0026, -0.7506, 0.00, 0.9278]
  - [0.00, 0.00, 0.00, 1.00]
  - [-0.74e-12, -4.2783, 0.00, -1.2612]
B:
  - [19.722, 0.09849]
  - [-0.0026, -0.0016]
  - [0.00, 0.00]
  - [0.00, -0.1386]
C:
  - [1, 0, 0, 0]
  - [0, 1, 0, 0]
  - [0, 0, 1, 0]
  - [0, 0, 0, 1]
H:
  - [1, 0, 0, 0]
  - [0, 0, 1, 0]
operating_point:
  source: >-
    The thesis quotes only the airspeed for this model ("the operating point is at 152 m/s",
    §5.3.2): 500 ft/s (152.4 m/s) is used. The rest is ASSUMED from Table 5.2 (10000 ft,
    theta0 = alpha0 = 0.064 rad, throttle0 = 0.06, elevator0 = -0.039 rad), because the alpha row
    of A (-0.7506, 0.9278) equals §4.2.2's (-0.751, 0.928), which points to the same flight
    condition; A(1,3) = -g and A(2,3) = 0 say level flight (theta0 = alpha0). Deviations, and so
    every closed-loop result on this model, do not depend on it.
  altitude_ft: 10000.0
  x0: [500.0, 0.064, 0.064, 0.0]
  u0: [0.06, -0.039]
