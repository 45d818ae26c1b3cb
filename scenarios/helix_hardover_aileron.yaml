# The main job (helix_faults.yaml: both plants, both controllers, the same guidance, estimators
# and limits) with its two LOE steps replaced by an aileron hard-over: at 20 s the aileron's
# actuator runs away at its rate limit (1.38 rad/s) to +0.03 rad (1.7°, 8 % of its 0.3752 rad
# travel) and stays there (`type: hard_over`). Why this size: at this trim the linear lateral
# model needs, in steady straight flight with p = r = 0, 4.1 rad of rudder per rad of aileron
# offset (with β 0.80 and φ 1.96 rad per rad), so +0.03 rad takes 0.12 rad of rudder, 28 % of
# its 0.4363 rad: a runaway the aircraft can survive on the rudder. A hard-over to the limit
# (+0.3752 rad) would need 1.55 rad of rudder, beyond its travel: an unrecoverable roll. The
# controllers do not know of the runaway (the observer bank only estimates a loss of
# effectiveness). A measured baseline for fault-tolerant work, not a pass/fail case; the
# measured results are in docs/scenarios.md (faults section).
# Fault decisions (issue 11): `decisions: {}` on every MPC loop, the CUSUM detection and
# isolation layer with its defaults (docs/fault-diagnosis.md, "Fault decisions"); the
# reconfiguration still acts from the start (reconfigure: always), so the flight is unchanged.
# The lateral loops watch the aileron only (watch: [aileron]): their banks assume the other
# surface delivers its command (others: commanded), so the rudder's window fit carries the
# aileron's loss and a lost flight's departures: it was declared falsely in 5 flights of
# helix_faults_path, helix_path_low and helix_stuck_elevator (docs/fault-diagnosis.md). Every
# loop's window-fit decisions hold while the aircraft is far from its trim (valid_within: θ
# ±0.3 rad, airspeed ±20 m/s, altitude ±1000 m), where the models no longer hold.
name: helix_hardover_aileron
description: >-
  The main job (semi-helix, both plants, efficient and integral-action MPC with observer banks)
  with an aileron hard-over to +0.03 rad at 20 s instead of the LOE steps. 195 s.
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
  - {type: hard_over, t_s: 20.0, surface: aileron, to: 0.03}
limits:
  # Table 5.11 (ERRATA rows); throttle −0.2 … +0.8 about the 0.4564 trim, within 0 … 1
  throttle: {min: 0.2564, max: 1.0, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
