# The main job (issue 5): the efficient and the integral-action MPC, each with an observer bank
# estimating every actuator's loss of effectiveness, fly Algorithm 2's semi-helix (thesis §5.3.3,
# Fig. 5.33: 8 km radius, 220° right turn, +500 m to halfway and back down) on the nonlinear
# JSBSim F-16 and on its linearisation, while the elevator and the aileron lose half their
# effectiveness at T/2 = 97.5 s. Trim 3048 m / 152.4 m/s (Table 5.2). Results: docs/results.md.
#
# Controllers (Table 5.12, with the deviations measured necessary on this F-16):
# - empc: dT 0.01 s, Q diag(150, 150), R diag(1, 0.1) on both loops; horizons 3.5 s (V_T, θ)
#   and 1.0 s (β, φ): the thesis's 2.2 s lateral horizon is unstable on this lateral model
#   (spectral radius 1.0005). Reconfiguration eq. 58 on elevator and aileron (adding the rudder
#   spoils the aileron estimate; the throttle changes nothing measurable).
# - impc: dT 0.05 s, N_c 1; N_p 15 (0.75 s) longitudinal: the thesis's 9 (0.45 s) diverges on
#   JSBSim near 40 s; lateral "10.50, 0.00" read as N_p 10 steps (0.5 s), N_c 1.
# Estimators: observer bank, all states measured, L and D from the DARE with identity weights,
# filter lengths 0.4 s / 1.6 s (M_v, M_v2 = 40, 160 at 0.01 s; 8, 32 at 0.05 s). The thesis's
# ε (0.5/750, 250/2050) make the adaptation unstable with this D; these ε were measured.
# The LOE on JSBSim scales the absolute deflection (trim part included): loe_signal absolute and
# bins any (the elevator's trim deflection is its dominant DC bin), and the linear plant is run
# the same way (linear_plant.loe_applies_to: absolute) so the two plants see the same fault. The
# longitudinal bank assumes the other actuator delivers its estimate (others: estimated: the
# engine's spool lag would otherwise land in the elevator's Û_f); the lateral one its command.
# The laws see the measured state (feed: measurement); the bank only diagnoses.
# docs/fault-diagnosis.md explains the choices; the measurements are in docs/results.md.
# Fault decisions (issue 11): `decisions: {}` on every MPC loop, the CUSUM detection and
# isolation layer with its defaults (docs/fault-diagnosis.md, "Fault decisions"); the
# reconfiguration still acts from the start (reconfigure: always), so the flight is unchanged.
# The lateral loops watch the aileron only (watch: [aileron]): their banks assume the other
# surface delivers its command (others: commanded), so the rudder's window fit carries the
# aileron's loss and a lost flight's departures: it was declared falsely in 5 flights of
# helix_faults_path, helix_path_low and helix_stuck_elevator (docs/fault-diagnosis.md). Every
# loop's window-fit decisions hold while the aircraft is far from its trim (valid_within: θ
# ±0.3 rad, airspeed ±20 m/s, altitude ±1000 m), where the models no longer hold.
name: helix_faults
description: >-
  Semi-helix (8 km, 220°, ±500 m) under Algorithm 2 guidance on the JSBSim F-16 and on its
  linearisation; efficient MPC with eq. 58 reconfiguration and integral-action MPC, each with an
  observer bank; elevator and aileron lose 50 % effectiveness at 97.5 s. 195 s.
duration_s: 195.0
seed: 0
plant_dt_s: 0.01
plants: [jsbsim, linear]
aircraft:
  type: f16
  trim: {altitude_m: 3048.0, airspeed_mps: 152.4}
linear_plant: {loe_applies_to: absolute}
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    longitudinal:
      decisions:   # valid_within: docs/fault-diagnosis.md
        valid_within: &envelope {theta_rad: 0.3, airspeed_mps: 20.0, alt_m: 1000.0}
      cvs: [airspeed_mps, theta_rad]
      horizons_s: [3.5, 3.5]
      Q: [150.0, 150.0]
      R: [1.0, 0.1]
      integrator_states: false
      estimator: &bank_lon_empc
        type: observer_bank
        feed: measurement
        loe_signal: absolute
        bins: any
        epsilon: [40.0, 40.0]
        ma_length: 40
        fft_length: 160
        min_amplitude: 1.0e-3
        others: estimated
        update_every: 10
      reconfiguration: eq58
      reconfigure_inputs: [elevator]
    lateral:
      decisions: {watch: [aileron], valid_within: *envelope}
      cvs: [beta_rad, phi_rad]
      horizons_s: [1.0, 1.0]
      Q: [150.0, 150.0]
      R: [1.0, 0.1]
      integrator_states: false
      estimator: &bank_lat_empc
        <<: *bank_lon_empc
        epsilon: [50.0, 100.0]
        others: commanded
      reconfiguration: eq58
      reconfigure_inputs: [aileron]
  - name: impc
    type: impc
    dt_s: 0.05
    longitudinal:
      decisions: {valid_within: *envelope}
      cvs: [airspeed_mps, theta_rad]
      n_p: 15
      n_c: 1
      Q: [100.0, 900.0]
      R: [1.0, 1.0]
      integrator_states: false
      estimator:
        <<: *bank_lon_empc
        epsilon: [5.0, 2.0]
        ma_length: 8
        fft_length: 32
        update_every: 2
    lateral:
      decisions: {watch: [aileron], valid_within: *envelope}
      cvs: [beta_rad, phi_rad]
      n_p: 10
      n_c: 1
      Q: [150.0, 150.0]
      R: [1.0, 1.0]
      integrator_states: false
      estimator:
        <<: *bank_lat_empc
        epsilon: [4.0, 5.0]
        ma_length: 8
        fft_length: 32
        update_every: 2
guidance:
  trajectory: semi_helix
  radius_m: 8000.0
  turn_angle_rad: 3.839724354387525   # 220°
  climb_m: 500.0
  dt_s: 0.1
faults:
  - {t_s: 97.5, surface: elevator, loe: -0.5}
  - {t_s: 97.5, surface: aileron, loe: -0.5}
limits:
  # Table 5.11 (ERRATA rows); throttle −0.2 … +0.8 about the 0.4564 trim, within 0 … 1
  throttle: {min: 0.2564, max: 1.0, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
