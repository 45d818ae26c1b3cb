# Single waypoint with faults (thesis §5.3.3, Fig. 5.31 "Single Waypoint - Tracking in the
# presence of faults", Figs. 5.32 and 5.36): waypoint.yaml with a 50 % loss of effectiveness on
# the elevator and on the aileron at T/2 = 27 s ("a 50% LOE was applied to δe, δa at the halfway
# point"), on the nonlinear JSBSim F-16 and on its linearisation, efficient MPC with eq. 58
# reconfiguration and integral-action MPC, each with an observer bank.
#
# Duration: 54 s, Table 5.12's E-MPC "Simulation 2, straight line" time (the I-MPC's is 50 s);
# one duration for both controllers, so their runs are compared over the same flight. The
# waypoint (guidance/trajectories.py's default, written out below) is 10.63 km away: at
# 152.4 m/s the aircraft covers about 8.2 km in 54 s, so it is still ~2.5 km short of the
# waypoint when the run ends, as intended — no waypoint is passed, the guidance never reaches
# its "finished" wings-level command, and the path error is the distance to the start→waypoint
# segment throughout. (The thesis does not give its waypoint's coordinates; it says only that
# ψ₀ = 0 and that the aircraft "has to also turn around 20 degrees while moving forward in X".)
# capture_s is the default 20 s: the first 20 s of the turn onto the line of sight are left out
# of the path- and altitude-error statistics, as for the helix. Algorithm 2 is a pure pursuit of
# the waypoint, not a line follower: the bank is K_xy times the heading error, so the heading
# closes on the line of sight with a time constant V/(g K_xy) ≈ 13.5 s, and the aircraft drifts
# up to ~520-545 m west of the start→waypoint segment (at ~26 s), closing to ~300 m by 54 s as
# it homes on the waypoint (thesis: "the aircraft deviates largely in the Y plane before
# getting closer to the target"). The path error (distance to that segment) is this offset,
# about 460-480 m RMS, not a tracking error of the inner loops.
#
# Controllers, estimators, reconfiguration and limits: helix_faults.yaml's, key for key (the
# same anchors), so that the waypoint and helix files differ only by the trajectory and the
# duration. Their deviations from Table 5.12 apply here unchanged:
# - empc: dT 0.01 s, horizons 3.5 s (V_T, θ) and 1.0 s (β, φ) instead of the thesis's 2.2 s
#   lateral horizon (unstable on this lateral model: spectral radius 1.0005); Q diag(150, 150),
#   R diag(1, 0.1) on both loops; eq. 58 reconfiguration on the elevator and the aileron;
# - impc: dT 0.05 s, N_c 1; longitudinal N_p 15 (0.75 s) instead of 9 (0.45 s), which diverges
#   on JSBSim near 40 s on the helix; lateral "10.50, 0.00" read as N_p 10 (0.5 s), N_c 1;
# - observer banks with L and D from the DARE (identity weights), measured ε, M_v/M_v2 40/160
#   (empc, 0.01 s) and 8/32 (impc, 0.05 s) as Table 5.12, loe_signal absolute, bins any, feed
#   measurement, linear_plant.loe_applies_to absolute (the JSBSim LOE scales the whole
#   deflection; the linear plant is run the same way).
# Trim 3048 m / 152.4 m/s (Table 5.2); Table 5.11 limits with the ERRATA rows.
# The faults are written to the JSBSim effectiveness properties at 27 s (on the linear plant,
# the absolute deflection is scaled, as there); outputs.settle_s 20 s, so fault_estimate_error
# counts from 47 s, 7 s before the end.
# Fault decisions (issue 11): `decisions: {}` on every MPC loop, the CUSUM detection and
# isolation layer with its defaults (docs/fault-diagnosis.md, "Fault decisions"); the
# reconfiguration still acts from the start (reconfigure: always), so the flight is unchanged.
# The lateral loops watch the aileron only (watch: [aileron]): their banks assume the other
# surface delivers its command (others: commanded), so the rudder's window fit carries the
# aileron's loss and a lost flight's departures: it was declared falsely in 5 flights of
# helix_faults_path, helix_path_low and helix_stuck_elevator (docs/fault-diagnosis.md). Every
# loop's window-fit decisions hold while the aircraft is far from its trim (valid_within: θ
# ±0.3 rad, airspeed ±20 m/s, altitude ±1000 m), where the models no longer hold.
name: waypoint_faults
description: >-
  Single waypoint (10 km N, 3.6 km E, +300 m; Figs. 5.31, 5.32, 5.36) under Algorithm 2 guidance
  on the JSBSim F-16 and on its linearisation; efficient MPC with eq. 58 reconfiguration and
  integral-action MPC, each with an observer bank; elevator and aileron lose 50 % effectiveness
  at T/2 = 27 s. 54 s.
duration_s: 54.0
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
  trajectory: single_waypoint
  offset_m: [10000.0, 3600.0, 300.0]   # the default, written out: bearing 19.8°, 10.63 km, 300 m up
  dt_s: 0.1
faults:
  - {t_s: 27.0, surface: elevator, loe: -0.5}
  - {t_s: 27.0, surface: aileron, loe: -0.5}
limits:
  # Table 5.11 (ERRATA rows); throttle −0.2 … +0.8 about the 0.4564 trim, within 0 … 1
  throttle: {min: 0.2564, max: 1.0, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
