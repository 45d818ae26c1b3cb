# The semi-helix of helix_faults.yaml flown on the thesis's own models (thesis §5.3.3, Figs.
# 5.33-5.35, parameters of §5.3/Table 5.12): the §4.2.6 reduced-order longitudinal (V_T α θ q;
# δt δe) and lateral (β φ p r; δa δr) models side by side as one linear aircraft plant (no JSBSim),
# the efficient MPC with eq. 58 reconfiguration and the integral-action MPC, each with an observer
# bank, 8 km radius, 220° right turn, +500 m to halfway and back down, 50 % LOE on the elevator
# and the aileron at T/2 = 97.5 s. 195 s (Table 5.12, E-MPC helical; the I-MPC's 190 s is not
# used, so that both fly the same flight).
#
# Plant. model: {longitudinal: reduced_longitudinal, lateral: reduced_lateral}, converted to SI
# by flightsim.plants.library.to_si (airspeed_fps -> airspeed_mps; the rest is rad). The models have
# no alt_m or psi_rad state: LinearPlant.aircraft integrates north/east/alt from V_T, γ = θ − α
# and ψ (ψ' = r / cos θ, wings-level Euler kinematics), from the file's 10000 ft (3048 m) trim
# altitude and ψ₀ = 0 — Algorithm 2 line 10 "get positions from OP, X_lon, X_lat". The LOE is
# the thesis's own B (I + diag f) on the deviation (linear_plant.loe_applies_to: deviation, the
# default; helix_faults.yaml uses "absolute" to match JSBSim, which this file does not fly).
# Trim (reduced_longitudinal.yaml): 500 ft/s, θ₀ = α₀ = 0.064 rad, δt₀ = 0.06, δe₀ = −0.039 rad,
# all ASSUMED from Table 5.2 except the speed; deviations do not depend on it.
#
# Thesis parameters kept (Table 5.12, the §5.3 observer gains):
# - empc: dT 0.01 s; horizons 3.5 s (V_T, θ) and 2.2 s (β, φ) — stable on this lateral model
#   (closed-loop |z| 0.99647; `python -m flightsim stability` on this file), unlike on the JSBSim
#   F-16's; R diag(1, 0.1) on both loops; Q_lat diag(150, 150); Q_lon diag(150, 150) per
#   (ft/s)², rad² = diag(1614.58, 150) per (m/s)², rad² here (× 1/0.3048², docs/scenarios.md).
# - impc: dT 0.05 s; longitudinal N_p 0.45 s = 9 steps, N_c 1; lateral "10.50, 0.00" read as
#   N_p 10 steps (0.5 s), N_c 1 (ERRATA: ambiguous; as helix_faults.yaml); R diag(1, 1);
#   Q_lat diag(150, 150); Q_lon diag(100, 900) per (ft/s)², rad² = diag(1076.39, 900) here.
# - M_v, M_v2 = 40, 160 (empc) and 8, 32 (impc) samples.
# - L_lon, D_lon, L_lat, D_lat as printed in §5.3, for both controllers. They are a DARE design
#   with identity weights at dT = 0.05 s in the thesis's ft/s units: that reproduces L_lon to two
#   digits (0.9144 −0.1114 −1.0174 …) and D_lon within 2 % (1.0081 vs 0.9857), and D_lat to the
#   printed digits (L_lat is not reproduced: its diagonal is 0.8-0.9 against the DARE's ~0.6).
#   State order [V_T α θ q] and [β φ p r] is the library's. Converted to SI with T = diag(0.3048,
#   1, 1, 1): L' = T L T⁻¹ (V_T row × 0.3048, V_T column ÷ 0.3048), D' = D T⁻¹ (V_T column
#   ÷ 0.3048); the lateral gains need no conversion. Used unchanged at the efficient MPC's 0.01 s
#   (ρ(A − L) = 0.567 lon, 0.228 lat: stable).
# - Table 5.11 limits: elevator ±0.4363, aileron ±0.3752, rudder ±0.4363 rad absolute; rates
#   1.04, 1.38, 2.08 rad/s; throttle −0.2 … +0.8 as a deviation from trim ("approximate"), i.e.
#   −0.14 … 0.86 absolute about the assumed δt₀ = 0.06 (this linear model has no physical
#   0 … 1 throttle; the runs use −0.132 … 0.203), 0.8 /s.
#
# Deviations, each measured necessary (python -m flightsim run; summary.json):
# 1. guidance.speed_gain_mps_per_rad −6.096 (−20 ft/s per rad) instead of −20 m/s per rad
#    (ERRATA reads Algorithm 2's ΔV = −20·Δθ in m/s). On this model the elevator moves V_T by
#    only 2.66 m/s per rad in steady state (DC gains V_T/δe 2.663, θ/δt 0.614, V_T/δt −0.305),
#    so ΔV = ±2 m/s at the |Δθ| = 0.1 rad limit is out of the elevator's reach; the MPCs then
#    chase V_T with the throttle (whose short-term effect on V_T has the opposite sign to its
#    steady one) and θ runs away. With −20 m/s/rad and everything else as below, both runs
#    diverge fault-free (altitude below 100 m: empc at 166.6 s, impc at 155.1 s) and with the
#    faults (171.4 s, 157.9 s). A longer look-ahead does not rescue it: with the acceptance
#    radius at 400 or 500 m the impc still diverges (158-160 s), and the empc flies the
#    fault-free helix at 500 m but climbs 4.6 km above it after the fault. In the thesis's own
#    ft/s state the law's −20 would be ft/s per rad, which is what this file uses. (The weak
#    elevator is the library's per-radian reading of the printed B; reduced_longitudinal.yaml
#    notes that B(4,2) = −0.1386 looks per degree, which would make it 57.3 × stronger.)
# 2. Observer-bank ε 5-10 × the thesis's: empc (5, 7500) lon and (2500, 20500) lat, ×10 of
#    (0.5, 750), (250, 2050); impc (0.75, 3500) lon, ×10 of (0.075, 350), and (750, 12000) lat,
#    ×5 and ×10 of (150, 1200). With the thesis's ε the effective-input estimate Û_f lags the
#    command, and f̂ false-alarms down to −1 in every transient (impc elevator 13.5 s below −0.05
#    before the fault, aileron 79 s) and the aileron's never settles after it (empc final error
#    −0.11). ×30 makes the adaptation unstable (NaN). Offline replays of the loop's recorded
#    states and inputs (the bank on its own) chose these.
# 3. bins: any (the DC bin may be dominant). On the helix the deflections are quasi-static, so
#    with the default "nonzero" f̂ is taken from a near-empty bin: the impc's elevator f̂ ends
#    0.24 short of the fault and never settles, the empc's takes 67 s to settle.
# 4. feed: measurement (the law sees the measured state; the bank only diagnoses), not the
#    thesis's observer feed, as in helix_faults.yaml. Measured when chosen, `estimate` gave the
#    impc 985 / 2895 m of faulted path error (RMS / max) against 458 / 1357 m; re-measured with
#    the current code (issue 19) it gives 439.9 / 1356.0 m against 456.7 / 1353.3 m, and the
#    empc 88.8 / 142.3 m against 89.0 / 142.3 m: no longer a reason, kept for the results' sake.
# 5. reconfigure_inputs [elevator] and [aileron] (as helix_faults.yaml): the bank assumes the
#    other actuator delivers its command (others: commanded, the thesis's bank), so after the
#    fault the elevator's and aileron's shortfall shows up in the throttle's and rudder's Û_f
#    (f̂ −0.35 to −1.0): reconfiguring those would act on a fault they do not have.
# Left as the thesis has it although it does not help: eq. 58 reconfiguration. Measured, the
# efficient MPC flies the faulted helix better without it (empc-noreconf: altitude error
# max 29.7 m against 64.2 m; path 86.2 / 142.3 m against 89.0 / 142.3 m): the elevator is at its
# limit much of the descent, where eq. 58's extra deflection cannot be applied.
#
# Compared with the thesis (§5.3.3; measured numbers in the lead's notes): the thesis says the
# I-MPC's θ is "pushed to its maximum constraint (−0.1 rad)" after the δe fault, with a large
# steady θ error, so it "fails to track the required helix trajectory altitude": here the
# impc's θ setpoint sits at trim − 0.1 rad for the whole descent while θ stays ~0.1 rad above it
# and the aircraft ends ~690 m above the helix. The thesis's E-MPC tracks the helix "correctly"
# with "near perfect tracking of θ": here the empc's θ also lags its saturated setpoint for
# ~60 s after the fault, the altitude error peaks at 64 m near 130 s and is back to ~0 by 165 s
# (fault free: 18 m). φ and ψ are little affected by the aileron fault itself, as the thesis
# says; but the impc's φ setpoint saturates at ±0.5 rad for ~49 s after 100 s and its ground
# track drifts up to 1.2 km outside the helix at the end: with the aircraft hundreds of metres
# above the waypoints it never enters their 300 m acceptance spheres, they are passed by their
# normal planes only, and the horizontal look-ahead collapses (median 73 m, 140-165 s, against
# 362 m fault free). The same happens with the elevator fault alone (aileron healthy). The
# §5.3.2 Simulation 1 (setpoint tracking) is not this file.
name: thesis_reduced_helix_faults
description: >-
  Semi-helix (8 km, 220°, ±500 m) under Algorithm 2 guidance on the thesis's §4.2.6 reduced-order
  longitudinal and lateral models (linear plant); efficient MPC with eq. 58 reconfiguration and
  integral-action MPC with Table 5.12's parameters and the §5.3 observer gains; elevator and
  aileron lose 50 % effectiveness at 97.5 s. 195 s.
duration_s: 195.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: {longitudinal: reduced_longitudinal, lateral: reduced_lateral}
linear_plant: {loe_applies_to: deviation}
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      horizons_s: [3.5, 3.5]
      Q: [1614.58, 150.0]        # thesis diag(150, 150) on (ft/s, rad)
      R: [1.0, 0.1]
      solver: hildreth           # the thesis's (the shipped default is active_set)
      estimator: &bank_lon
        type: observer_bank
        feed: measurement
        bins: any
        epsilon: [5.0, 7500.0]   # 10 × the thesis's (0.5, 750)
        ma_length: 40
        fft_length: 160
        L:                       # thesis L_lon, V_T in m/s
          - [0.91, -0.033528, -0.3048, -0.019812]
          - [-0.0328084, 0.58, -0.0047, 0.011]
          - [-0.3116798, -0.009, 0.57, 0.033]
          - [-0.0014764, -0.14, 0.0046, 0.57]
        D:                       # thesis D_lon, V_T column in 1/(m/s)
          - [3.2339239, 0.0005, 0.0148, 0.0015]
          - [0.0170604, -0.0002, -0.0004, -0.008]
      reconfiguration: eq58
      reconfigure_inputs: [elevator]
    lateral:
      cvs: [beta_rad, phi_rad]
      horizons_s: [2.2, 2.2]
      Q: [150.0, 150.0]
      R: [1.0, 0.1]
      solver: hildreth
      estimator: &bank_lat
        type: observer_bank
        feed: measurement
        bins: any
        epsilon: [2500.0, 20500.0]   # 10 × the thesis's (250, 2050)
        ma_length: 40
        fft_length: 160
        L:                       # thesis L_lat (rad; no conversion)
          - [0.87, 0.0027, -0.0073, -0.041]
          - [-0.027, 0.89, 0.043, 0.0037]
          - [-1.1, 9.2e-4, 0.8, 0.045]
          - [0.34, 4.4e-4, -0.0084, 0.87]
        D:                       # thesis D_lat
          - [0.002, -0.0007, -0.0254, -0.0012]
          - [1.0e-4, 1.0e-4, 0.0043, -0.0024]
      reconfiguration: eq58
      reconfigure_inputs: [aileron]
  - name: impc
    type: impc
    dt_s: 0.05
    longitudinal:
      cvs: [airspeed_mps, theta_rad]
      n_p: 9                     # 0.45 s
      n_c: 1
      Q: [1076.39, 900.0]        # thesis diag(100, 900) on (ft/s, rad)
      R: [1.0, 1.0]
      solver: hildreth
      estimator:
        <<: *bank_lon
        epsilon: [0.75, 3500.0]  # 10 × the thesis's (0.075, 350)
        ma_length: 8
        fft_length: 32
    lateral:
      cvs: [beta_rad, phi_rad]
      n_p: 10                    # "10.50, 0.00" read as 10 steps (0.5 s), N_c 1
      n_c: 1
      Q: [150.0, 150.0]
      R: [1.0, 1.0]
      solver: hildreth
      estimator:
        <<: *bank_lat
        epsilon: [750.0, 12000.0]  # 5 × and 10 × the thesis's (150, 1200)
        ma_length: 8
        fft_length: 32
guidance:
  trajectory: semi_helix
  radius_m: 8000.0
  turn_angle_rad: 3.839724354387525   # 220°
  climb_m: 500.0
  dt_s: 0.1
  speed_gain_mps_per_rad: -6.096      # −20 ft/s per rad (deviation 1 above)
faults:
  - {t_s: 97.5, surface: elevator, loe: -0.5}
  - {t_s: 97.5, surface: aileron, loe: -0.5}
limits:
  # Table 5.11; throttle −0.2 … +0.8 about the assumed 0.06 trim
  throttle: {min: -0.14, max: 0.86, rate_max_per_s: 0.8}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
  aileron: {min: -0.3752, max: 0.3752, rate_max_per_s: 1.38}
  rudder: {min: -0.4363, max: 0.4363, rate_max_per_s: 2.08}
outputs:
  plots: true
  settle_s: 20.0
