# The main job in a realistic world (issues 10 and 11): the aircraft, guidance and faults of
# helix_faults.yaml (see its notes), flown with a fighter's air-data + inertial sensors (sensors:
# preset standard, docs/sensors.md), MIL-F-8785C light turbulence (docs/scenarios.md,
# atmosphere) and seeds 1–3 (benchmarks/seed_study.py flies 20). What differs from the
# noise-free main job, and why (issue 11; JSBSim, active-set QP, measured with
# benchmarks/rate_chatter.py: "over rate" = share of controller steps whose unconstrained
# optimum moves faster than the rate limit, "at limit" = share whose applied increment is at it):
#
# 1. A Kalman filter in every MPC loop (state_estimator, docs/estimation.md): fed the raw
#    measurement, all 12 runs of seeds 1–3 diverge (efficient MPC at 6.2–17.8 s,
#    integral-action MPC at 2.7–5.0 s). turbulence: inertial (air_relative hands the gusts to
#    the laws); a θ / φ rate disturbance and per-state process noise for the decoupled models'
#    neglected turn coupling (θ̇ = q cos φ − r sin φ), chosen from a 30 s flight's innovations;
#    disturbance random walk 0.01/√s (0.001 and 0.03 let the integral-action MPC diverge after
#    the fault in moderate turbulence).
# 2. Efficient MPC, reconfiguration eq58_loe (u_unc − f̂·u_prev) instead of eq58
#    (u_unc + u_prev − Û_f): eq58 adds the observer's per-step Û_f, which the sensor noise
#    reaches, straight to the command. With the filter and eq58 (seeds 1–3) the elevator is over
#    rate on 64–65 % of the steps, the aileron on 24 % (at limit 24 %, its increments reversing
#    sign on 51 % of the steps with an RMS of 0.67 rate-limit steps), and the throttle is at its
#    limit on 75–76 % (the QP trading it against the rate-limited elevator; its unconstrained
#    optimum over rate on 42–47 %). Raising R did not help: throttle ×10 … ×10⁴ and elevator
#    ×10 … ×10⁷ (60 s, seed 1) left the elevator over rate on 67 % while the path RMS grew from
#    94 m to 182–257 m; the same 30 s flight without the observer bank: 0 %. With eq58_loe
#    (f̂ is averaged over the bank's window and updated every 10 steps), seed 1: elevator and
#    throttle 0 % at limit, aileron 4 %, rudder 1 %.
# 3. Efficient MPC lateral R diag(1, 0.1) → diag(100, 10) (aileron, rudder; H = GᵀQG + R has
#    diagonal 799 and 16, so the thesis's R hardly acts): aileron at limit 4 → 3 %, its
#    increment RMS 0.30 → 0.27 rate-limit steps, rudder 1 → 0 %; path RMS unchanged (89 m, seed
#    1). diag(1000, 100): aileron 1 % but path RMS 95 m. The longitudinal R, Q and horizons are
#    kept (3.5 s / 1.0 s as in helix_faults; the thesis's 2.2 s lateral horizon is unstable).
# 4. Integral-action MPC R (on ΔU) diag(1, 1) → diag(3e4, 3e4) longitudinal (throttle,
#    elevator; H's diagonal is 9.3e3 and 2.0e4) and diag(1e3, 1e3) lateral (aileron, rudder;
#    237 and 20): the filtered noise still reached ΔU through the thesis's gains — over rate
#    throttle 67–69 %, elevator 17–20 %, aileron 37–42 %, rudder 50–52 % (at limit 60–62, 23–26,
#    30–33, 47–49 %; aileron and rudder increments reversing sign on 31–36 %). Tried on seed 1:
#    R 10 / 100 in both loops leave the throttle over rate on 67–68 %; diag(1e5, 1e4) with
#    lateral diag(3e3, 1e3) loses the path (RMS 878 m); with longitudinal diag(3e4, 1e4),
#    n_p 20 raises the throttle's share from 1 to 7 % and lateral n_p 15 the aileron's sign
#    reversals from 12 to 34 %. N_p 15 / 10, N_c 1 and Q are kept.
#
# After 2–4 (seeds 1–3; JSBSim / linear plant): efficient MPC over rate ≤ 5 % on every surface
# (at limit: throttle, elevator, rudder 0 %, aileron 3 %; sign reversals 0.33–0.50 of the steps,
# but of increments with an RMS of 0.02–0.27 rate-limit steps: the filtered noise, not a limit
# cycle); integral-action MPC ≤ 3 % over rate, ≤ 2 % at limit, aileron / rudder reversals
# 12–17 %. Path RMS 89–90 / 83–86 m, altitude error max 32–36 / 19–25 m (efficient MPC); 86–90 /
# 83–86 m and 17–31 / 25–37 m (integral-action MPC); 0 fallbacks, 0 violations.
# Over 20 seeds (python benchmarks/seed_study.py scenarios/helix_faults_turbulence.yaml
# --seeds 20 --plants jsbsim): both controllers complete 20 / 20; efficient MPC path RMS
# 88–92 m (median 90), altitude error max 22–43 m (33); integral-action MPC 85–90 m (87),
# 14–34 m (21); 0 fallbacks in 20,680 and 10,766 solves, 0 violations, 0 clips; over rate
# ≤ 5 % (efficient, throttle) and ≤ 3 % (integral-action, throttle) on every surface and seed.
# A constraint is active (QP solved) on 1.6–4.4 % of the efficient MPC's loop steps and
# 5.2–8.4 % of the integral-action MPC's (seeds 1–3 before the retune: 51–53 % and 68–70 %).
# The bank's own f̂ (before 5–6; the declared fault's estimate of 5 is in band): f̂ in ±0.1 of −0.5 from 5 s
# after the fault 0 / 20; largest |f̂ − f| after settling, elevator 0.23–0.36 (efficient) and
# 0.31–0.57 (integral-action), aileron 0.92–1.0 and 0.31–0.84, rudder 0.99–1.0.
# Seeds 1–10 only (machine time; seed_study.py --replace faults=[] and --replace
# 'atmosphere={turbulence: {model: milspec, severity: moderate}}', seeds 1–5 and 6–10): without
# faults 10 / 10 each, path RMS 88–92 / 88–90 m, altitude error max 22–42 / 14–29 m (efficient
# / integral-action); moderate turbulence 10 / 10 each, 88–94 / 87–92 m, 21–54 / 20–57 m, over
# rate ≤ 11 % (efficient MPC's throttle, its applied throttle never at the limit) and ≤ 8 %; 0
# fallbacks, 0 violations in both. Without faults every surface's f̂ still leaves ±0.05 on
# every run (the banks are items 3–4's).
# 5. Fault decisions on every MPC loop (docs/fault-diagnosis.md, "The shipped noisy main job's
#    decisions"; chosen with benchmarks/decision_sweep.py over 20 seeds): calibrate_s 60 (each
#    surface's healthy noise RMS(1 − ĝ) measured over 10–70 s, a surface it cannot judge flagged
#    too_noisy: the rudder); watch: [elevator] on the longitudinal loops — the throttle's fit
#    misreads the engine's spool lag (healthy RMS(1 − ĝ) 0.15–0.44, 1.6 s means up to 0.8) and
#    false-declares at every min_loss tried; min_loss 0.2 → 0.5 — in turbulence a healthy
#    elevator reads a loss of 0.21–0.32 for 4 s where the helix turns from climb to descent
#    (efficient MPC, seed 20), which δ 0.2 and 0.3 declare. The flights do not depend on the
#    decisions (reconfigure: always). loe_fault_<surface> is the declared fault's estimate
#    (mean f̂ since the change, 0 before a declaration).
# 6. Efficient MPC: an aileron dither, 0.08 rad at 0.625 Hz (one cycle per 1.6 s bank window):
#    its aileron moves 0.7° RMS here, its window fit's residual is 0.2–0.9 and the aileron was
#    declared within 3 s in 0–4 of 20 seeds without a dither; with 0.02 rad in 10 of 20,
#    0.04 rad in 18 (both faults in 17), 0.06 rad in 19 (18), 0.08 rad in 20 (19). Cost, 20-seed
#    medians (0.04 / 0.08 rad): φ error RMS 0.041 / 0.048 rad, roll rate RMS 0.070 / 0.117
#    rad/s (the wings rock); path RMS (median 90 m) and rate-limit shares unchanged. Take 0.04
#    for ride quality over detection delay.
# 7. decisions.position_monitor on every loop: the surfaces' measured positions (sensors
#    preset standard: 0.1°) against their commands (controllers/fdd/actuator_monitor.py) declare
#    stuck and hard-over surfaces; the window fit alone typed them right in 0–12 of 20 seeds.
#    It changes no flight (own random stream) and declared nothing on the loss-of-effectiveness
#    flights.
# After 5–7, over 20 seeds (seed_study.py, JSBSim): both faults declared `loe` within 3 s in
#    19 / 20 seeds by the efficient MPC (seed 12's elevator at 3.3 s; delays 1.3–3.3 s) and
#    20 / 20 by the integral-action MPC (0.9–2.9 s); the declared fault's estimate within ±0.1
#    of −0.5 from 5 s after the fault in 19 / 20 (efficient: seed 11's elevator at 0.106) and
#    20 / 20; 0 false declarations in 160 surface-flights with the faults and 0 in 160 without;
#    path RMS 88–92 m (efficient, median 90) and 85–89 m (87), altitude error max 23–43 m and
#    14–34 m. A stuck elevator or an aileron hard-over: docs/results.md.
name: helix_faults_turbulence
description: >-
  The main job (helix_faults) with the standard sensor suite, light turbulence and three seeds:
  semi-helix under Algorithm 2 guidance on the JSBSim F-16 and its linearisation, efficient and
  integral-action MPC fed a Kalman filter's estimate and retuned for noise, with observer banks;
  elevator and aileron lose 50 % at 97.5 s. 195 s.
duration_s: 195.0
seeds: [1, 2, 3]
plant_dt_s: 0.01
atmosphere:
  turbulence: {model: milspec, severity: light}
sensors: {preset: standard}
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
      decisions: &dec_lon {calibrate_s: 60, min_loss: 0.5, watch: [elevator],
                             position_monitor: true}   # items 5 and 7 below
      cvs: [airspeed_mps, theta_rad]
      horizons_s: [3.5, 3.5]
      Q: [150.0, 150.0]
      R: [1.0, 0.1]
      integrator_states: false
      state_estimator: &kf_lon
        type: kalman
        turbulence: inertial
        state_disturbances: [theta_rad]
        process_std_per_sqrt_s: {theta_rad: 0.003, q_radps: 0.012}
        disturbance_std_per_sqrt_s: 0.01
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
      reconfiguration: eq58_loe
      reconfigure_inputs: [elevator]
    lateral:
      decisions: &dec_lat {calibrate_s: 60, min_loss: 0.5, position_monitor: true}
      cvs: [beta_rad, phi_rad]
      horizons_s: [1.0, 1.0]
      Q: [150.0, 150.0]
      R: [100.0, 10.0]
      integrator_states: false
      state_estimator: &kf_lat
        type: kalman
        turbulence: inertial
        state_disturbances: [phi_rad]
        process_std_per_sqrt_s: {phi_rad: 0.003, p_radps: 0.02, r_radps: 0.005, beta_rad: 0.02}
        disturbance_std_per_sqrt_s: 0.01
      estimator: &bank_lat_empc
        <<: *bank_lon_empc
        epsilon: [50.0, 100.0]
        others: commanded
      excitation: [{input: aileron, amplitude: 0.08, frequency_hz: 0.625}]   # item 6 below
      reconfiguration: eq58_loe
      reconfigure_inputs: [aileron]
  - name: impc
    type: impc
    dt_s: 0.05
    longitudinal:
      decisions: *dec_lon
      cvs: [airspeed_mps, theta_rad]
      n_p: 15
      n_c: 1
      Q: [100.0, 900.0]
      R: [30000.0, 30000.0]
      integrator_states: false
      state_estimator: *kf_lon
      estimator:
        <<: *bank_lon_empc
        epsilon: [5.0, 2.0]
        ma_length: 8
        fft_length: 32
        update_every: 2
    lateral:
      decisions: *dec_lat
      cvs: [beta_rad, phi_rad]
      n_p: 10
      n_c: 1
      Q: [150.0, 150.0]
      R: [1000.0, 1000.0]
      integrator_states: false
      state_estimator: *kf_lat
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
