# Thesis §5.1.2 with its disturbance and noise (Figs. 5.6-5.7): the efficient MPC of
# thesis_f16_lateral.yaml (Tables 5.4-5.5, heading loop N = 7.5, phi_max = 0.3 rad, psi +30 deg
# at 1 s), flown without and with the disturbance observer of §2.6 (eq. 40-49).
#
# The disturbance. The thesis gives w = N(-0.05, 0.002) "the same for all states" and prints
# K_x (8x6) and K_w (6x6) gains; its figures are missing. Read literally (-0.05 added to all six
# measured states every 0.01 s sample) no actuator could reject it: -5 rad/s^2 on p against the
# aileron's 0.2 rad/s^2. The printed gains give a stable observer only with B_d = [I6; 0] and
# C_d = I6 (rho 0.817 per sample, "settling ~0.1 s"; tests/test_thesis_disturbance.py), and
# Fig. 5.6 shows two of the six estimates. Here w is a constant-mean noisy *rate* on two states,
# mean -0.05 per second and per-sample std sqrt(0.002) = 0.0447: a rolling moment on p_radps
# (rad/s^2; rejectable: it takes about 0.09 rad of aileron) and an axial force on v_mps (m/s^2;
# v is decoupled and has no actuator, so it only shows the estimate). v = N(0, 5e-5) is white
# measurement noise of std sqrt(5e-5) = 0.00707 on the six measured states.
#
# The observer is the loop's state_estimator: the steady-state Kalman filter of eq. 42-48 with
# the two rate disturbances as states (B_d = Gamma(dT) e_i, ZOH), Q from the noise above (the
# rate noise's per-sample std sqrt(dT) as process_std_per_sqrt_s), R from the sensor noise. offset_free
# applies eq. 49: the setpoint moves by the disturbance estimate's predicted effect on each CV
# at its horizon (ERRATA (49); flightsim/scenario/state_estimator.py law_gains).
#   empc      the thesis's efficient MPC on the raw measurement, no observer (the offset)
#   empc-kf   the same MPC behind a Kalman filter without disturbance states (noise only)
#   empc-dob  the disturbance observer with the eq. 49 correction (the thesis's Fig. 5.7)
# beta is regulated at 0 as in thesis_f16_lateral.yaml (see its header).
name: thesis_f16_lateral_disturbance
description: >-
  Thesis §5.1.2 with disturbance and noise: efficient MPC on the §4.2.3 F-16 lateral model
  (linear plant), heading step of 30 deg at 1 s, a -0.05 rad/s^2 noisy rolling-moment
  disturbance and sensor noise; without an observer, with a plain Kalman filter, and with the
  disturbance observer and the eq. 49 setpoint correction.
duration_s: 60.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: f16_lateral
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    loop: &mpc
      cvs: [phi_rad, beta_rad]
      horizons_s: [2.0, 0.15]
      Q: [150.0, 10.0]
      R: [1.0, 1.0]
      solver: hildreth
      solver_options: {tol: 1.0e-6}
  - name: empc-kf
    type: empc
    dt_s: 0.01
    loop:
      <<: *mpc
      state_estimator: &kf
        type: kalman
        disturbance: none
        process_std_per_sqrt_s: {p_radps: 0.00447, v_mps: 0.00447}
  - name: empc-dob
    type: empc
    dt_s: 0.01
    loop:
      <<: *mpc
      state_estimator: &dob
        <<: *kf
        state_disturbances: [p_radps, v_mps]
        state_disturbance_std_per_sqrt_s: 0.05
        offset_free: true
  - name: empc-dob-target
    type: empc
    dt_s: 0.01
    loop:
      <<: *mpc
      state_estimator:
        <<: *dob
        input_target: true
heading_loop:
  psi_setpoints: [[0.0, 0.0], [1.0, 0.5235987755982988]]
  k_p: 1.0
  precompensator: 7.5
  phi_max_rad: 0.3
setpoints:
  beta_rad: [[0.0, 0.0]]
disturbances:
  - {state: p_radps, value: -0.05, std: 0.0447}
  - {state: v_mps, value: -0.05, std: 0.0447}
noise:
  measurement_std: {phi_rad: 0.00707, psi_rad: 0.00707, v_mps: 0.00707, beta_rad: 0.00707,
                    p_radps: 0.00707, r_radps: 0.00707}
limits:
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.3962}
  rudder: {min: -0.523, max: 0.523, rate_max_per_s: 2.094}
outputs:
  plots: true
  settle_s: 20.0
