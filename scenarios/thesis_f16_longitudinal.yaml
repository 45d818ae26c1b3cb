# Thesis §5.1.1 (Tables 5.1-5.3, Figs. 5.1-5.4): the efficient MPC on the F-16 longitudinal model
# of §4.2.2 (aircraft/thesis/f16_longitudinal.yaml), flown on the linear plant, fault and noise
# free. Table 5.2: dT = 0.01 s, T = 60 s, N_p1 = 1.5 s (h), N_p2 = 2.0 s (v), Q = diag(1, 49),
# R = diag(20, 50), lambda tolerance 1e-6, PQP shift r = 0. Table 5.1: throttle 0..1 absolute,
# +-4.0 /s; elevator +-0.4363 rad, +-1.04 rad/s.
#
# Units. The model is ft-based and flightsim.plants.library.to_si converts it: the CVs are h_m and v_mps
# (m, m/s). Table 5.2's Q weights h in 1/ft^2 and v in 1/(ft/s)^2, so the same cost in SI is
# Q = diag(1, 49) / 0.3048^2 = diag(10.7639, 527.4312). The inputs (throttle, rad) are not
# converted, so R is Table 5.2's. Setpoints are deviations from trim in m and m/s.
#
# Setpoints (Fig. 5.1 is not in the text; "a step setpoint" and "a rapid change in setpoint between
# 5 s and 15 s"): v steps by +10 ft/s (3.048 m/s) at 1 s and holds; h makes the rapid change,
# +100 ft (30.48 m) from 5 s to 15 s. The N_p sweep (Fig. 5.4) is measured on the v step
# (summary.json: step_response.v_mps[0]; overshoot against the setpoint and against the final
# value, see flightsim/metrics.py).
#
# What to expect from this model: its throttle column is tiny (v' = 0.002 ft/s^2 per unit
# throttle, about 1e-4 of JSBSim's F-16), so speed is held through pitch and h and v cannot be
# held independently in steady state: at trim throttle the equilibria have v = -0.0465 h.
# Together with the efficient MPC's weight on the absolute input (R u, no integral action) this
# leaves steady-state offsets, largest on h (weight 1 against 49).
#
# Controllers: the constrained MPC with Hildreth and with PQP (Table 5.3 compares them), the
# unconstrained law with R = diag(2, 50) (Fig. 5.2: it exceeds the elevator limit; as an
# unconstrained controller its command is still clipped by the actuators, and summary.json's
# unconstrained_input reports the would-be excess), and the N_p sweep 0.5 / 1 / 2 / 3.5 s with
# equal horizons (thesis overshoot 45 % / 6.5 % / 0 / 0).
name: thesis_f16_longitudinal
description: >-
  Thesis §5.1.1: efficient MPC on the §4.2.2 F-16 longitudinal model (linear plant), Tables
  5.1-5.2; Hildreth and PQP, the unconstrained R = diag(2, 50) law, and the N_p sweep. v +10 ft/s
  step at 1 s, h +100 ft between 5 s and 15 s.
duration_s: 60.0
seed: 0
plant_dt_s: 0.01
plants: [linear]
model: f16_longitudinal
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [1.5, 2.0]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: hildreth
      solver_options: {tol: 1.0e-6}
  - name: empc-pqp
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [1.5, 2.0]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: pqp
      solver_options: {tol: 1.0e-6}
  - name: empc-unconstrained
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [1.5, 2.0]
      Q: [10.7639, 527.4312]
      R: [2.0, 50.0]
      constrained: false
  - name: empc-np0.5
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [0.5, 0.5]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: hildreth
  - name: empc-np1
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [1.0, 1.0]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: hildreth
  - name: empc-np2
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [2.0, 2.0]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: hildreth
  - name: empc-np3.5
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [3.5, 3.5]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: hildreth
setpoints:
  v_mps: [[0.0, 0.0], [1.0, 3.048]]
  h_m: [[0.0, 0.0], [5.0, 30.48], [15.0, 0.0]]
limits:
  # Table 5.1 (absolute; the trim throttle 0.06 leaves -0.06 .. +0.94 as a deviation)
  throttle: {min: 0.0, max: 1.0, rate_max_per_s: 4.0}
  elevator: {min: -0.4363, max: 0.4363, rate_max_per_s: 1.04}
divergence:
  max_abs_alpha_rad: 0.7
outputs:
  plots: true
  settle_s: 20.0
